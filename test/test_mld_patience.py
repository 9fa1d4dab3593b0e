# Copyright 2026 mld_nav maintainers
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""Patience with moving obstacles: held back by their predictions, the robot takes them as is."""

import math
from types import SimpleNamespace

from mld_nav.harness import limits_for, run_episode
from mld_nav.mld.config import MLDConfig
from mld_nav.mld.patience import GiveWay, Patience, reactive_frame
from mld_nav.mld.planner import MLDPlanner
from mld_nav.planner_base import RobotLimits
from mld_nav.types import Goal, Pose2D, Twist2D
import numpy as np
from sim_world.families import get_family
from sim_world.scenario import load_scenario


def held_for(p: Patience, t0: float, t1: float, held: bool = True) -> None:
    """Count the decisions of 10 Hz from t0 to t1 as held (or not)."""
    for k in range(int(round((t1 - t0) / 0.1)) + 1):
        p.count(t0 + 0.1 * k, held)


def test_held_without_progress_for_the_patience_starts_a_spell_of_the_hold():
    p = Patience(patience=3.0, hold=6.0, progress=0.3)
    p.gained(10.0, 0.0)
    held_for(p, 0.0, 2.9)
    assert not p.impatient(2.9)
    p.gained(9.8, 2.9)  # 0.2 m is not progress
    held_for(p, 3.0, 3.0)
    assert p.impatient(3.0)
    held_for(p, 3.1, 8.9, held=False)
    assert p.impatient(8.9)  # a spell lasts its hold, held or not
    assert not p.impatient(9.0)  # nothing held since the spell began
    held_for(p, 9.1, 11.5)  # 2.6 s held
    assert not p.impatient(11.5)
    held_for(p, 11.6, 12.0)
    assert p.impatient(12.0)


def test_progress_or_free_decisions_keep_the_robot_patient():
    p = Patience(patience=3.0, hold=6.0, progress=0.3)
    for k in range(100):  # held all along, but gaining 0.4 m every 2 s
        t = 0.1 * k
        if k % 20 == 0:
            p.gained(10.0 - 0.02 * k, t)
        p.count(t, True)
        assert not p.impatient(t)
    q = Patience(patience=3.0, hold=6.0, progress=0.3)
    q.gained(10.0, 0.0)
    held_for(q, 0.0, 100.0, held=False)  # stalled among static obstacles only
    assert not q.impatient(100.0)
    held_for(q, 100.1, 103.1)
    assert q.impatient(103.1)
    q.reset()
    assert not q.impatient(103.2)


def test_patience_zero_is_never_impatient():
    p = Patience(patience=0.0, hold=6.0, progress=0.3)
    p.gained(10.0, 0.0)
    held_for(p, 0.0, 100.0)
    assert not p.impatient(100.0)


def test_the_reactive_frame_holds_each_mover_one_prediction_step_ahead(circles_scan):
    planner = MLDPlanner(RobotLimits(), seed=0)
    planner.reset(Goal(6.0, 0.0, 0.3))
    for k in range(12):  # a disc crossing the way ahead at 1 m/s
        t = 0.1 * k
        planner.step(circles_scan(Pose2D(), [(2.0, -1.5 + t, 0.25)]), Pose2D(), Twist2D(), t)
    frame = planner.tracker.frame
    assert frame.dyn_future.shape[0] == 1 and frame.times.size > 1
    spread = np.ptp(frame.dyn_future[0, :, 1])
    assert spread > 1.0  # the prediction sweeps the robot's way
    still = reactive_frame(frame)
    assert still.times.tolist() == frame.times[:1].tolist()
    assert still.dyn_future.shape == (1, 1, 2)
    np.testing.assert_array_equal(still.dyn_future[:, 0], frame.dyn_future[:, 0])
    assert not still.dyn_velocity.any()
    np.testing.assert_array_equal(still.dyn_radius, frame.dyn_radius)
    assert still.segments is frame.segments  # the shield still sees every point


def test_in_a_crowd_the_impatient_robot_arrives_where_the_patient_one_runs_out_of_time():
    # the train split's crowd seed 5: a Jackal among 30-40 pedestrians, 36 s to cross the hall
    spec = get_family('crowd').instantiate(5)
    assert spec.name.startswith('crowd_hard_jackal')
    assert MLDConfig().patience == 3.0  # on by default
    planner = MLDPlanner(limits_for(spec), seed=spec.seed)
    m = run_episode(spec, planner).metrics
    assert m.reason == 'reached' and m.collisions == 0, m.reason
    assert planner.give_way.seen  # the walkers were seen making way
    assert run_episode(spec, 'mld', planner_params={'patience': 0.0}).metrics.reason == 'timeout'


def test_a_spell_lasts_the_rest_of_a_crowd_crossing_where_a_short_one_runs_out_of_time():
    # the train split's crowd seed 42: a Jackal among 20-29 pedestrians; with spells of 6 s the
    # robot, patient again between them, waits for their predicted paths until its time is up
    p = Patience(MLDConfig().patience, MLDConfig().patience_hold, 0.3)
    held_for(p, 0.0, 3.0)
    assert p.impatient(3.0) and p.impatient(90.0)  # not held since, still impatient
    spec = get_family('crowd').instantiate(42)
    assert spec.name.startswith('crowd_medium_jackal')
    m = run_episode(spec, 'mld').metrics
    assert m.reason == 'reached' and m.collisions == 0, m.reason
    short = run_episode(spec, 'mld', planner_params={'patience_hold': 6.0}).metrics
    assert short.reason == 'timeout'


class Believer(GiveWay):
    """A GiveWay that takes every mover for one that makes way."""

    def observe(self, frame, xy, radius, t):
        self.seen = True


def test_among_random_walkers_that_never_made_way_the_robot_stays_patient():
    # the paper's mix_4 seed 2 (25 random walkers): impatient whenever held it is hit
    spec = load_scenario('mix_4').instantiate(2, dynamic=True)
    planner = MLDPlanner(limits_for(spec), seed=spec.seed)
    m = run_episode(spec, planner).metrics
    assert m.reason == 'reached' and m.collisions == 0, m.reason
    credulous = MLDPlanner(limits_for(spec), seed=spec.seed)
    credulous.give_way = Believer()
    assert run_episode(spec, credulous).metrics.reason == 'collision'


def movers(centres, velocities, ids, radius=0.3):
    """Return the moving-obstacle arrays of a tracker frame (what GiveWay reads)."""
    return SimpleNamespace(dyn_centre=np.array(centres, float).reshape(-1, 2),
                           dyn_velocity=np.array(velocities, float).reshape(-1, 2),
                           dyn_radius=np.full(len(ids), radius), dyn_id=np.array(ids, np.int64))


def walk(give_way, path, robot=lambda t: (0.0, 0.0), t1=2.0, ids=(7,), t0=0.0):
    """Show `give_way` a mover at path(t) = (centre, velocity) every 0.1 s from t0 to t1."""
    for k in range(int(round((t1 - t0) / 0.1)) + 1):
        t = t0 + 0.1 * k
        c, v = path(t)
        give_way.observe(movers([c], [v], ids), np.array(robot(t)), 0.3, t)


def test_a_mover_that_keeps_its_path_at_the_standing_robot_has_not_given_way():
    g = GiveWay()
    walk(g, lambda t: ((3.0 - t, 0.2), (-1.0, 0.0)))  # straight at it, 0.2 m off its centre
    assert not g.seen


def turning(t, y0=0.0, sense=1.0):
    """Return (centre, velocity) at t of a mover heading at the robot, turning 0.5 rad/s."""
    a = math.pi + sense * 0.5 * t
    return (2.5 - 0.8 * t, y0 + sense * 0.2 * t * t), (math.cos(a), math.sin(a))


def test_a_mover_that_turns_off_its_collision_course_has_made_way():
    # the closest approach of its straight path opens by about 1 m/s
    g = GiveWay(movers=1)
    walk(g, turning, t1=0.2)
    assert not g.seen  # not yet the 0.3 s of evidence
    walk(g, turning, t0=0.3, t1=1.0)
    assert g.seen


def test_three_movers_that_made_way_are_a_crowd_one_may_have_turned_at_random():
    g = GiveWay()
    assert g.movers == 3
    walk(g, turning)
    assert not g.seen
    for k in range(3):  # three walkers, each making way on its own side
        for step in range(11):
            t = 0.1 * step
            c, v = turning(t, y0=0.05 * k, sense=(-1.0) ** k)
            g.observe(movers([c], [v], [10 + k]), np.zeros(2), 0.3, 10.0 * (k + 1) + t)
    assert g.seen


def test_the_robot_driving_is_no_evidence_and_far_or_receding_movers_are_not_looked_at():
    g = GiveWay(movers=1)
    walk(g, turning, robot=lambda t: (0.5 * t, 0.0))  # the robot drives at 0.5 m/s
    assert not g.seen
    g.reset()
    walk(g, lambda t: ((6.0, 0.1 * t * t), (-1.0, 0.2 * t)))  # 5 m off: beyond the reach
    walk(g, lambda t: ((1.0 + t, 0.0), (1.0, 0.1 * t)))  # walking away from the robot
    assert not g.seen
