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

"""The baselines' building blocks, against analytic values; bad input gives a defined stop."""

import math

from mld_nav.baselines.common import braking_speed, corridor_clear, points_in_robot_frame
from mld_nav.baselines.dwa import arc_poses, DWAPlanner
from mld_nav.baselines.vfh import valleys, VFHPlanner
from mld_nav.baselines.vo import time_to_collision
from mld_nav.planner_base import make_planner, RobotLimits
from mld_nav.types import Goal, Pose2D, Scan, Status, Twist2D
import numpy as np
import pytest

LIMITS = RobotLimits()
BASELINES = ('bug2', 'dwa', 'vfh', 'vo')


def ring_scan(ranges, mount=Pose2D()):
    n = len(ranges)
    return Scan(np.asarray(ranges, float), -math.pi, 2 * math.pi / max(n, 1), 0.05, 6.0, 0.0,
                mount)


def test_scan_points_apply_the_mount_and_drop_no_returns():
    ranges = np.full(4, np.inf)
    ranges[2] = 1.0  # beam at angle 0 of the sensor
    scan = ring_scan(ranges, mount=Pose2D(0.2, 0.0, math.pi / 2))
    pts = points_in_robot_frame(scan)
    assert pts.shape == (1, 2)
    assert pts[0] == pytest.approx([0.2, 1.0])


def test_corridor_and_braking_speed_match_the_stopping_distance():
    pts = np.array([[2.0, 0.0]])
    assert not corridor_clear(pts, 0.0, 2.5, 0.3)
    assert corridor_clear(pts, math.pi / 2, 2.5, 0.3)
    v = braking_speed(pts * 0.5, 0.0, LIMITS, margin=0.1)
    d = 1.0 - LIMITS.radius - 0.1
    assert v < LIMITS.max_v
    # v dt + v^2 / (2a) equals the free distance exactly
    assert v * LIMITS.control_period + v * v / (2 * LIMITS.acc_v) == pytest.approx(d)


def test_time_to_collision_head_on_apart_and_inside():
    u = np.array([[1.0, 0.0], [-1.0, 0.0], [0.0, 1.0]])
    p = np.array([[5.0, 0.0]])
    t = time_to_collision(u, p, np.zeros((1, 2)), np.array([1.0]))
    assert t[0, 0] == pytest.approx(4.0)  # closing at 1 m/s from 5 m to 1 m
    assert math.isinf(t[1, 0]) and math.isinf(t[2, 0])
    # the obstacle moves toward a standing robot at 2 m/s
    t = time_to_collision(np.zeros((1, 2)), p, np.array([[-2.0, 0.0]]), np.array([1.0]))
    assert t[0, 0] == pytest.approx(2.0)
    # already overlapping: 0 while approaching, never when leaving
    inside = np.array([[0.5, 0.0]])
    t = time_to_collision(u[:2], inside, np.zeros((1, 2)), np.array([1.0]))
    assert t[0, 0] == 0.0 and math.isinf(t[1, 0])


def test_arc_poses_close_a_full_circle():
    x, y, th = arc_poses(1.0, 2.0, 0.3, np.array(1.0), np.array(2.0), np.array(math.pi))
    assert (float(x), float(y)) == pytest.approx((1.0, 2.0), abs=1e-9)
    assert float(th) == pytest.approx(0.3 + 2 * math.pi)


def test_dynamic_window_is_the_acceleration_window_clipped_to_the_limits():
    dwa = DWAPlanner(LIMITS)
    v, w = dwa.dynamic_window(Twist2D(1.9, -2.8))
    assert v.min() == pytest.approx(1.6) and v.max() == pytest.approx(2.0)
    assert w.min() == pytest.approx(-3.0) and w.max() == pytest.approx(-2.2)
    ok = dwa.admissible(np.array([1.0, 1.0]), np.array([0.26, 0.27]))
    assert ok.tolist() == [False, True]  # needs 0.1 + 1/6 = 0.2667 m


def test_vfh_valleys_wrap_around_the_circle():
    blocked = np.zeros(12, dtype=bool)
    blocked[[3, 4, 8]] = True
    assert sorted(valleys(blocked)) == [(5, 7), (9, 2)]
    assert valleys(np.zeros(6, dtype=bool)) == [(0, 5)]
    assert valleys(np.ones(6, dtype=bool)) == []


def test_vfh_enlargement_blocks_the_sectors_within_gamma():
    vfh = VFHPlanner(LIMITS)
    pts = np.array([[1.0, 0.0]] * 5)  # five returns, 1 m ahead
    h = vfh.primary_histogram(pts, math.radians(5.0))
    gamma = math.asin((LIMITS.radius + vfh.config.safety_distance) / 1.0)
    covered = np.abs(vfh.angles) <= gamma
    assert np.all(h[covered] == pytest.approx(5 * (vfh.config.window ** 2 - 1.0)))
    assert np.all(h[~covered] == 0.0)


def test_vfh_wide_valley_offers_the_target_direction():
    vfh = VFHPlanner(LIMITS)
    masked = np.zeros(vfh.n, dtype=bool)
    masked[:10] = True  # only behind the robot is blocked
    target = math.radians(20.0)
    assert target in vfh.candidate_directions(masked, target)


@pytest.mark.parametrize('name', BASELINES)
def test_bad_input_gives_a_defined_stop(name):
    planner = make_planner(name, LIMITS)
    scan = ring_scan(np.full(360, 3.0))
    d = planner.step(scan, Pose2D(), Twist2D(), 0.0)
    assert d.status is Status.FAILED and 'no goal' in d.reason
    planner.reset(Goal(5.0, 0.0, 0.2))
    d = planner.step(scan, Pose2D(math.nan, 0.0, 0.0), Twist2D(), 0.1)
    assert (d.cmd.v, d.cmd.omega) == (0.0, 0.0) and 'non-finite pose' in d.reason
    d = planner.step(ring_scan([]), Pose2D(), Twist2D(), 0.2)
    assert (d.cmd.v, d.cmd.omega) == (0.0, 0.0) and 'empty scan' in d.reason
    d = planner.step(scan, Pose2D(5.05, 0.0, 0.0), Twist2D(), 0.3)
    assert d.status is Status.REACHED


@pytest.mark.parametrize('name', BASELINES)
def test_unknown_parameter_is_rejected(name):
    with pytest.raises(TypeError, match='no_such_gain'):
        make_planner(name, LIMITS, no_such_gain=1.0)


def test_bug2_rejects_a_bad_turn_direction():
    with pytest.raises(ValueError, match='turn_direction'):
        make_planner('bug2', LIMITS, turn_direction='up')
