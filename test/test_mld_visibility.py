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

"""What a lidar of under 360 deg does not see: the base does not reverse into it."""

import math

from mld_nav.mld.evasion import evasive_command, StaticContact
from mld_nav.mld.planner import MLDPlanner
from mld_nav.mld.visibility import motion_limits, rear_in_view
from mld_nav.planner_base import RobotLimits
from mld_nav.types import Goal, Pose2D, Twist2D
import numpy as np
import pytest
from sim_world.robot import integrate_arc

FOV = 1.5 * math.pi  # a 270 deg Hokuyo


@pytest.mark.parametrize('fov, mount, covered', [
    (2.0 * math.pi, 0.0, True),  # all round
    (FOV, 0.0, False),  # 270 deg ahead: 90 deg behind unseen
    (FOV, math.pi, True),  # the same turned to look back
    (math.pi, math.pi, True),  # exactly the rear half-plane
    (math.pi, 0.0, False),  # exactly the front one
])
def test_rear_in_view_is_whether_the_beams_cover_the_rear_half_plane(fov, mount, covered):
    beams = 360
    inc = fov / beams
    assert rear_in_view(-0.5 * fov + 0.5 * inc, inc, beams, mount) is covered
    # the same beams listed the other way round (a negative increment)
    assert rear_in_view(0.5 * fov - 0.5 * inc, -inc, beams, mount) is covered


def test_without_a_view_of_the_rear_the_base_only_brakes_out_of_a_reverse():
    lim = RobotLimits(min_v=-1.0, acc_v=3.0, control_period=0.1)
    assert motion_limits(lim, True, 0.0) is lim
    assert motion_limits(lim, False, 0.0).min_v == 0.0
    assert motion_limits(lim, False, -1.0).min_v == pytest.approx(-0.7)  # one period of braking
    assert motion_limits(lim, False, 0.5).min_v == 0.0
    assert motion_limits(RobotLimits(min_v=0.0), False, 0.0).min_v == 0.0


@pytest.mark.parametrize('rear_seen', [True, False])
def test_pinned_in_a_corner_the_evasion_backs_off_only_into_a_rear_it_sees(rear_seen):
    # a wall 0.6 m ahead, one 0.3 m to the right, an obstacle sweeping across in front: with
    # the rear in view backing off is the escape; without it the fan never commands a reverse
    walls = np.vstack((np.stack((np.full(100, 0.6), np.linspace(-1.0, 1.0, 100)), 1),
                       np.stack((np.linspace(-1.0, 0.6, 80), np.full(80, -0.3)), 1)))
    base = RobotLimits(min_v=-0.4)
    contact = StaticContact(walls, base)
    radius, times = 0.2 + base.radius, 0.1 * np.arange(1, 21)
    pose, vel, least_v = Pose2D(0, 0, 0), Twist2D(), 0.0
    for k in range(25):
        t0 = 0.1 * k
        future = np.stack((np.full(times.size, 0.35), 1.0 - (t0 + times)), axis=1)[None]
        lim = motion_limits(base, rear_seen, vel.v)
        vel = evasive_command(pose, vel, lim, contact, future, np.array([radius]), times,
                              np.array([5.0, 0.0]), 1.5, 0.03, (5, 13)).cmd
        least_v = min(least_v, vel.v)
        pose = integrate_arc(pose, vel.v, vel.omega, 0.1)
    assert (least_v < -0.1) is rear_seen, least_v


@pytest.mark.parametrize('fov, beams, may_reverse', [(FOV, 540, False), (2 * math.pi, 720, True)])
def test_the_planner_takes_the_rear_from_each_scan(fov, beams, may_reverse, circles_scan):
    planner = MLDPlanner(RobotLimits(min_v=-0.5))
    planner.reset(Goal(5.0, 0.0))
    planner.step(circles_scan(Pose2D(), [(2.0, 1.0, 0.3)], fov, beams), Pose2D(), Twist2D(),
                 0.0)
    assert (planner._moves(Twist2D()).min_v < 0.0) is may_reverse
