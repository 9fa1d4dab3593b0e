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

"""MLD arrives within `arrival_share` of the goal tolerance: in one step and in closed loop."""

import math

from mld_nav.harness import run_episode
from mld_nav.mld.planner import MLDPlanner
from mld_nav.planner_base import RobotLimits
from mld_nav.types import Goal, Pose2D, Scan, Status, Twist2D
import numpy as np
import pytest
from sim_world.faults import apply_faults
from sim_world.spec import LidarSpec, RobotSpec, WorldSpec

TOLERANCE = 0.2  # [m]


def free_scan(n=360):
    return Scan(np.full(n, np.inf), -math.pi, 2 * math.pi / n, 0.05, 6.0)


def step_at(distance: float, **config) -> tuple:
    """Return the decision of one step `distance` [m] short of the goal, straight ahead."""
    p = MLDPlanner(RobotLimits(), **config)
    p.reset(Goal(distance, 0.0, TOLERANCE))
    return p.step(free_scan(), Pose2D(), Twist2D(0.2, 0.0), 0.0)


def test_inside_the_tolerance_but_outside_the_default_share_the_robot_keeps_going():
    d = step_at(0.9 * TOLERANCE)
    assert d.status is Status.RUNNING
    assert d.cmd.v > 0.0  # still driving for the goal


def test_within_the_share_the_goal_is_reached():
    d = step_at(0.2 * TOLERANCE)
    assert d.status is Status.REACHED and d.reason == 'goal reached'
    assert d.cmd.v < 0.2  # braking


def test_the_share_is_what_decides():
    assert step_at(0.9 * TOLERANCE, arrival_share=1.0).status is Status.REACHED
    assert step_at(0.3 * TOLERANCE, arrival_share=0.25).status is Status.RUNNING


def free_world() -> WorldSpec:
    return WorldSpec('free', 'custom', (0.0, 0.0, 20.0, 10.0), Pose2D(2.0, 5.0, 0.0),
                     (18.0, 5.0), 0.3, 60.0, RobotSpec(), LidarSpec(), (), ())


@pytest.mark.parametrize('preset', ['clean', 'odom_drift1pct'])
def test_a_free_world_is_crossed_to_the_goal(preset):
    m = run_episode(apply_faults(free_world(), preset), 'mld').metrics
    assert m.success and m.reason == 'reached' and m.collisions == 0


def test_drifting_odometry_would_stop_the_robot_short_at_the_tolerance_edge():
    """1 % long odometry over 16 m: 0.16 m of drift, more than the tolerance's outer part."""
    spec = apply_faults(free_world(), 'odom_drift1pct')
    ep = run_episode(spec, 'mld', planner_params={'arrival_share': 1.0})
    assert not ep.metrics.success and ep.metrics.reason == 'stuck'
    x, y = ep.trajectory.x[-1], ep.trajectory.y[-1]
    assert math.hypot(x - 18.0, y - 5.0) > spec.goal_tolerance  # stopped outside the goal
