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

from mld_nav.harness import run_episode
from mld_nav.mld.config import MLDConfig
from mld_nav.mld.patience import Patience, reactive_frame
from mld_nav.mld.planner import MLDPlanner
from mld_nav.planner_base import RobotLimits
from mld_nav.types import Goal, Pose2D, Twist2D
import numpy as np
from sim_world.families import get_family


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
    # the train split's crowd seed 1: a Jackal among 30-40 pedestrians, 36 s to cross the hall
    spec = get_family('crowd').instantiate(1)
    assert spec.name.startswith('crowd_hard_jackal')
    m = run_episode(spec, 'mld', planner_params={'patience': 3.0}).metrics
    assert m.reason == 'reached' and m.collisions == 0, m.reason
    assert MLDConfig().patience == 0.0  # off unless asked for
    assert run_episode(spec, 'mld').metrics.reason == 'timeout'
