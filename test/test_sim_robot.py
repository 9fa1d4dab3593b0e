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

"""Robot kinematics (eqs. 1-8): exact arcs, velocity and acceleration limits, bad commands."""

import math

from mld_nav.types import Pose2D, Twist2D
import pytest
from sim_world.robot import footprint_corners, integrate_arc, limit_command
from sim_world.spec import LidarSpec, RobotSpec, WorldSpec
from sim_world.world import World

FAST = RobotSpec(acc_v=1e9, acc_omega=1e9)  # reaches any command within one step


def make_spec(robot=FAST, start=Pose2D(20.0, 20.0, 0.0)):
    return WorldSpec('kin', 'custom', (0.0, 0.0, 40.0, 40.0), start, (39.0, 39.0), 0.2, 60.0,
                     robot, LidarSpec(noise_std=0.0), (), ())


def assert_pose(p: Pose2D, x: float, y: float, theta: float, tol: float = 1e-12) -> None:
    assert p.x == pytest.approx(x, abs=tol)
    assert p.y == pytest.approx(y, abs=tol)
    assert math.cos(p.theta - theta) == pytest.approx(1.0, abs=tol)


def test_straight_line_is_exact():
    p = integrate_arc(Pose2D(1.0, 2.0, 0.3), 1.5, 0.0, 2.0)
    assert_pose(p, 1.0 + 3.0 * math.cos(0.3), 2.0 + 3.0 * math.sin(0.3), 0.3)


def test_quarter_circle_is_exact():
    # v = 1 m/s, omega = pi/2 rad/s for 1 s: radius 2/pi, ends at (R, R) facing +y
    r = 2.0 / math.pi
    p = integrate_arc(Pose2D(0.0, 0.0, 0.0), 1.0, math.pi / 2.0, 1.0)
    assert_pose(p, r, r, math.pi / 2.0)


def test_full_circle_returns_to_start():
    p = integrate_arc(Pose2D(3.0, -1.0, 2.0), 0.7, math.pi / 2.0, 4.0)
    assert_pose(p, 3.0, -1.0, 2.0)


def test_negative_turn_rate_turns_clockwise():
    r = 2.0 / math.pi
    p = integrate_arc(Pose2D(0.0, 0.0, 0.0), 1.0, -math.pi / 2.0, 1.0)
    assert_pose(p, r, -r, -math.pi / 2.0)


def test_world_steps_follow_the_analytic_arc_whatever_the_step():
    world = World(make_spec())
    for _ in range(40):  # 40 x 0.05 s = 2 s at v = 1, omega = pi/2: half a circle
        assert not world.step(Twist2D(1.0, math.pi / 2.0), 0.05)
    r = 2.0 / math.pi
    assert_pose(world.pose, 20.0, 20.0 + 2.0 * r, math.pi, tol=1e-9)
    assert world.t == pytest.approx(2.0)
    assert world.velocity == Twist2D(1.0, math.pi / 2.0)


def test_velocity_limits_clamp_commands():
    r = RobotSpec(max_v=2.0, min_v=-0.5, max_omega=3.0)
    big = limit_command(Twist2D(10.0, 10.0), Twist2D(2.0, 3.0), r, 0.1)
    assert big == Twist2D(2.0, 3.0)
    neg = limit_command(Twist2D(-10.0, -10.0), Twist2D(-0.5, -3.0), r, 0.1)
    assert neg == Twist2D(-0.5, -3.0)


def test_acceleration_limits_ramp_the_velocity():
    world = World(make_spec(RobotSpec(max_v=2.0, acc_v=3.0, acc_omega=6.0)))
    world.step(Twist2D(2.0, 3.0), 0.1)
    assert world.velocity.v == pytest.approx(0.3)
    assert world.velocity.omega == pytest.approx(0.6)
    world.step(Twist2D(2.0, 3.0), 0.1)
    assert world.velocity.v == pytest.approx(0.6)
    # braking is limited too
    world.step(Twist2D(0.0, 0.0), 0.1)
    assert world.velocity.v == pytest.approx(0.3)
    assert world.velocity.omega == pytest.approx(0.6)


def test_reverse_is_blocked_when_min_v_is_zero():
    world = World(make_spec(RobotSpec(min_v=0.0, acc_v=1e9, acc_omega=1e9)))
    world.step(Twist2D(-1.0, 0.0), 0.1)
    assert world.velocity.v == 0.0
    assert world.pose == make_spec().start


@pytest.mark.parametrize('bad', [math.nan, math.inf, -math.inf])
def test_non_finite_command_is_treated_as_zero(bad):
    world = World(make_spec())
    world.step(Twist2D(bad, bad), 0.1)
    assert world.velocity == Twist2D(0.0, 0.0)
    assert world.pose == make_spec().start
    # when moving, a bad command is a stop request, limited by the deceleration
    slow = World(make_spec(RobotSpec(acc_v=3.0, acc_omega=6.0)))
    for _ in range(5):
        slow.step(Twist2D(1.0, 0.0), 0.1)
    assert slow.velocity.v == pytest.approx(1.0)
    slow.step(Twist2D(bad, 0.0), 0.1)
    assert slow.velocity.v == pytest.approx(0.7)


def test_footprint_is_the_rotated_square():
    corners = footprint_corners(Pose2D(1.0, 1.0, math.pi / 4.0), 0.2)
    radius = 0.1 * math.sqrt(2.0)
    assert corners[0] == pytest.approx((1.0, 1.0 + radius))
    world = World(make_spec(start=Pose2D(5.0, 6.0, 0.0)))
    assert world.footprint().bounds == pytest.approx((4.85, 5.85, 5.15, 6.15))
    assert world.footprint(Pose2D(0.0, 0.0, 0.0)).area == pytest.approx(0.09)


@pytest.mark.parametrize('dt', [0.0, -0.1, math.nan, math.inf])
def test_bad_step_length_raises(dt):
    world = World(make_spec())
    with pytest.raises(ValueError, match='dt'):
        world.step(Twist2D(1.0, 0.0), dt)
