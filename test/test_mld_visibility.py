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

"""What a lidar of under 360 deg does not see: no blind reverse, movers kept out of view."""

import math

from mld_nav.mld.config import MLDConfig
from mld_nav.mld.evasion import evasive_command, StaticContact
from mld_nav.mld.tracking import ObstacleTracker, out_of_view
from mld_nav.mld.visibility import motion_limits, rear_in_view
from mld_nav.planner_base import RobotLimits
from mld_nav.types import Pose2D, Scan, Twist2D
import numpy as np
import pytest
from sim_world.robot import integrate_arc

FOV = 1.5 * math.pi  # a 270 deg Hokuyo


def sector_scan(pose: Pose2D, circles, fov: float = FOV, beams: int = 540) -> Scan:
    """Ray-cast circles (cx, cy, r) from `pose` over `fov` centred ahead (range 6 m)."""
    inc = fov / beams
    rel_ang = -0.5 * fov + 0.5 * inc + inc * np.arange(beams)
    ang = rel_ang + pose.theta
    d = np.stack((np.cos(ang), np.sin(ang)), axis=1)
    ranges = np.full(beams, np.inf)
    for cx, cy, r in circles:
        rel = np.array([cx - pose.x, cy - pose.y])
        b = d @ rel
        disc = b * b - (rel @ rel - r * r)
        t = np.where(disc > 0, b - np.sqrt(np.maximum(disc, 0)), np.inf)
        ranges = np.minimum(ranges, np.where(t > 0, t, np.inf))
    ranges[ranges > 6.0] = np.inf
    return Scan(ranges, float(rel_ang[0]), inc, 0.05, 6.0)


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


def test_out_of_view_is_the_sector_behind_a_270_degree_lidar_and_beyond_its_range():
    scan = sector_scan(Pose2D(), [])
    pts = np.array([[1.0, 0.0], [-1.0, 0.0], [-1.0, 1.1], [-1.0, 0.9], [7.0, 0.0]])
    # straight ahead, straight behind, 132 deg (in view), 138 deg (not), beyond range
    assert out_of_view(scan, Pose2D(), pts).tolist() == [False, True, False, True, True]
    # the robot turned round: ahead and behind swap
    turned = out_of_view(scan, Pose2D(0.0, 0.0, math.pi), pts[:2])
    assert turned.tolist() == [True, False]
    full = sector_scan(Pose2D(), [], fov=2.0 * math.pi, beams=720)
    assert out_of_view(full, Pose2D(), pts).tolist() == [False] * 4 + [True]


def _run_past(fov: float, beams: int):
    """A mover passing the robot at 1 m/s into the sector behind it; per scan its tracks."""
    tracker = ObstacleTracker(MLDConfig())
    pose, seen = Pose2D(), []
    for k in range(45):
        t = 0.1 * k
        centre = (1.5 - 1.0 * t, 0.6)
        tracker.update(sector_scan(pose, [(*centre, 0.25)], fov, beams), pose, t)
        f = tracker.frame
        near = [float(np.hypot(*(c - centre))) for c in f.dyn_centre]
        seen.append(min(near) if near else math.inf)
    return seen


def test_a_mover_that_leaves_the_view_is_still_predicted_where_it_goes():
    # it crosses 135 deg (out of view) at x = -0.6, t = 2.1 s; track_max_coast (15) scans later
    # it is forgotten; while kept, its predicted centre follows the true one
    seen = _run_past(FOV, 540)
    assert max(seen[10:20]) < 0.3  # tracked in view
    assert max(seen[22:34]) < 0.3  # out of view for 1.2 s, still predicted where it is
    assert seen[-1] == math.inf  # and dropped at last
    # seen all round it is measured all the way
    assert max(_run_past(2.0 * math.pi, 720)[10:]) < 0.3
