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

"""The impact velocity of a collision: the robot's speed at the obstacle, and if it stood."""

import math

from mld_nav.benchmark.runner import RunKey, RunRecord
from mld_nav.benchmark.table import summaries
from mld_nav.harness import run_episode
from mld_nav.metrics import at_rest, compute_metrics, impact, RunMetrics, Trajectory
from mld_nav.planner_base import Planner
from mld_nav.types import Decision, Pose2D, Twist2D
import pytest
from sim_world.geometry import circle, rectangle
from sim_world.spec import DynamicObstacleSpec, LidarSpec, MotionSpec, RobotSpec, WorldSpec


class Constant(Planner):
    """Commands the same (v, omega) for ever."""

    name = 'constant'

    def __init__(self, v: float, omega: float = 0.0):
        self.cmd = Twist2D(v, omega)

    def reset(self, goal, static_map=None):
        pass

    def step(self, scan, pose, velocity, t):
        return Decision(self.cmd)


def world(static=(), dynamic=()):
    return WorldSpec('impact', 'custom', (0.0, 0.0, 10.0, 10.0), Pose2D(2.0, 5.0, 0.0),
                     (2.0, 9.0), 0.2, 20.0, RobotSpec(max_v=2.0), LidarSpec(noise_std=0.0),
                     tuple(static), tuple(dynamic))


def trajectory(v, omega, collision):
    traj = Trajectory()
    for i, (a, b, c) in enumerate(zip(v, omega, collision)):
        traj.add(0.1 * i, 0.1 * i, 0.0, 0.0, a, b, 1.0, c)
    return traj


def test_impact_is_the_velocity_of_the_last_sample_before_the_first_contact():
    # the contact sample says 0 (the world stops the robot); a later contact does not count
    assert impact([1.0, 0.8, 0.0, 0.5, 0.0], [0.0, 0.5, 0.0, 0.0, 0.0],
                  [False, False, True, False, True]) == (0.8, 0.5)
    assert impact([0.3, 0.0], [0.2, 0.0], [True, True]) == (0.3, 0.2)  # starts in contact
    assert all(math.isnan(x) for x in impact([1.0, 1.0], [0.0, 0.0], [False, False]))


@pytest.mark.parametrize('v, omega, rest', [(0.0, 0.0, True), (0.04, -0.09, True),
                                            (0.06, 0.0, False), (0.0, 1.0, False),
                                            (-0.3, 0.0, False)])
def test_at_rest_needs_both_speeds_under_their_thresholds(v, omega, rest):
    m = compute_metrics(trajectory([0.5, v, 0.0], [0.0, omega, 0.0], [False, False, True]),
                        (5.0, 0.0), 0.2, reason='collision')
    assert (m.impact_v, m.impact_omega, at_rest(m)) == (v, omega, rest)


def test_a_run_without_contact_is_not_at_rest_and_has_no_impact():
    m = compute_metrics(trajectory([0.0, 0.0], [0.0, 0.0], [False, False]), (5.0, 0.0), 0.2,
                        reason='timeout')
    assert not at_rest(m) and math.isnan(m.impact_v) and math.isnan(m.impact_omega)
    assert math.isnan(RunMetrics.from_dict(m.to_dict()).impact_v)  # JSON None -> nan


def test_a_mover_running_into_a_standing_robot_is_a_collision_at_rest():
    rammer = DynamicObstacleSpec(circle(0.0, 0.0, 0.2), 6.0, 5.0,
                                 MotionSpec('bounce', 1.0, math.pi), 'rammer')
    m = run_episode(world(dynamic=[rammer]), Constant(0.0)).metrics
    assert m.reason == 'collision' and m.collisions == 1
    assert (m.impact_v, m.impact_omega) == (0.0, 0.0) and at_rest(m)


def test_driving_into_a_box_is_a_collision_at_speed():
    # the base ramps 0 -> 1 m/s at acc_v 3 m/s^2 long before the box 3 m ahead
    m = run_episode(world(static=[rectangle(5.5, 5.0, 1.0, 1.0)]), Constant(1.0)).metrics
    assert m.reason == 'collision'
    assert m.impact_v == pytest.approx(1.0) and not at_rest(m)


def test_the_summary_counts_the_collisions_at_rest_among_the_collided_runs():
    def rec(seed, v, collided):
        m = RunMetrics(scenario='e', planner='p', seed=seed, reason='collision',
                       collisions=int(collided), impact_v=v, impact_omega=0.0)
        return RunRecord(RunKey('e', 'p', 'dynamic', seed), m)
    recs = [rec(0, 0.0, True), rec(1, 1.2, True), rec(2, 0.01, True), rec(3, 0.0, False)]
    (s,) = summaries({r.key: r for r in recs}, ['e'])
    assert (s.collisions, s.collided_at_rest) == (3, 2)
