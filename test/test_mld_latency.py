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

"""The command delay: exact arcs, the forecast state, the tracker's frame moved by the lead."""

import math

from mld_nav.harness import limits_for
from mld_nav.mld.latency import arc, CommandForecast, shifted_frame
from mld_nav.mld.planner import MLDPlanner
from mld_nav.mld.tracking import TrackFrame
from mld_nav.planner_base import RobotLimits
from mld_nav.types import Goal, Pose2D, Scan, Twist2D
import numpy as np
import pytest
from sim_world.spec import LidarSpec, RobotSpec, WorldSpec
from sim_world.world import World


def close(a: Pose2D, b: Pose2D, tol=1e-12) -> bool:
    return (abs(a.x - b.x) <= tol and abs(a.y - b.y) <= tol
            and abs(math.remainder(a.theta - b.theta, 2.0 * math.pi)) <= tol)


# ----------------------------------------------------------------------------- arc
def test_arc_at_zero_yaw_rate_is_the_straight_line():
    p = arc(Pose2D(1.0, 2.0, 0.3), 2.0, 0.0, 1.5)
    assert close(p, Pose2D(1.0 + 3.0 * math.cos(0.3), 2.0 + 3.0 * math.sin(0.3), 0.3))
    back = arc(Pose2D(1.0, 2.0, 0.3), -1.0, 0.0, 1.0)  # reversing
    assert close(back, Pose2D(1.0 - math.cos(0.3), 2.0 - math.sin(0.3), 0.3))


def test_arc_follows_the_circle_of_radius_v_over_omega():
    v, w = 1.0, 0.5  # radius 2 m, centre at (0, 2) from the origin facing +x
    for h in (0.3, 1.0, math.pi, 2.0 * math.pi):  # up to a half turn (h = 2 pi: theta = pi)
        p = arc(Pose2D(0.0, 0.0, 0.0), v, w, h)
        phi = w * h
        assert close(p, Pose2D(2.0 * math.sin(phi), 2.0 * (1.0 - math.cos(phi)), phi), 1e-12)
        assert math.hypot(p.x, p.y - 2.0) == pytest.approx(2.0, abs=1e-12)
    assert close(arc(Pose2D(), v, w, 4.0 * math.pi), Pose2D(), 1e-12)  # a whole turn
    spin = arc(Pose2D(1.0, 1.0, 0.0), 0.0, 2.0, 0.5)  # on the spot
    assert close(spin, Pose2D(1.0, 1.0, 1.0))


def test_arc_is_continuous_at_a_tiny_yaw_rate():
    straight = arc(Pose2D(0.0, 0.0, 0.7), 1.5, 0.0, 0.4)
    assert close(arc(Pose2D(0.0, 0.0, 0.7), 1.5, 1e-8, 0.4), straight, 1e-8)


# ----------------------------------------------------------------------------- the forecast
LIMITS = RobotLimits(max_v=2.0, acc_v=3.0, acc_omega=6.0, control_delay=0.1)


def test_no_delay_forecasts_the_measured_state_itself():
    f = CommandForecast(RobotLimits())
    pose, vel = Pose2D(1.0, 2.0, 0.5), Twist2D(1.0, 0.3)
    f.record(0.0, Twist2D(2.0, -1.0))
    assert f.forecast(pose, vel, 0.1) == (pose, vel)


def test_a_command_equal_to_the_velocity_forecasts_its_arc():
    f = CommandForecast(LIMITS)
    pose, vel = Pose2D(1.0, -1.0, 0.2), Twist2D(1.0, 0.5)
    assert close(f.forecast(pose, vel, 0.0)[0], arc(pose, 1.0, 0.5, 0.1))  # nothing sent yet
    f.record(0.0, vel)
    f.record(0.05, vel)
    ahead, v = f.forecast(pose, vel, 0.1)
    assert close(ahead, arc(pose, 1.0, 0.5, 0.1)) and v == vel


def test_a_step_sent_half_the_delay_ago_takes_effect_half_the_delay_ahead():
    """0 -> 1 m/s sent 0.05 s ago (acc_v 3): rest for 0.05 s, then a piece at 3 x 0.05 m/s."""
    f = CommandForecast(LIMITS)
    f.record(0.05, Twist2D(1.0, 0.0))
    ahead, v = f.forecast(Pose2D(), Twist2D(), 0.1)
    # the base's model (sim_world.robot.limit_command): the velocity reached in a piece is
    # held over it
    assert v.v == pytest.approx(3.0 * 0.05) and v.omega == 0.0
    assert close(ahead, Pose2D(0.15 * 0.05, 0.0, 0.0))


def test_a_command_past_the_acceleration_limits_is_followed_within_them():
    f = CommandForecast(LIMITS)
    f.record(0.0, Twist2D(5.0, 9.0))  # above max_v and max_omega, far above what one step reaches
    _, v = f.forecast(Pose2D(), Twist2D(), 0.1)  # in force from now
    assert (v.v, v.omega) == pytest.approx((3.0 * 0.1, 6.0 * 0.1))


def test_a_clock_that_does_not_advance_clears_the_queue():
    f = CommandForecast(LIMITS)
    f.record(0.0, Twist2D(1.0, 0.0))
    f.record(0.1, Twist2D(1.0, 0.0))
    f.record(0.05, Twist2D(0.0, 0.0))  # back in time: only this one is kept
    ahead, v = f.forecast(Pose2D(), Twist2D(), 0.1)
    assert ahead == Pose2D() and v == Twist2D()  # the stop, from rest; the 1 m/s are gone
    f.reset()
    assert close(f.forecast(Pose2D(), Twist2D(0.5, 0.0), 0.2)[0], Pose2D(0.05, 0.0, 0.0))


def test_a_second_command_at_the_same_time_replaces_the_first_and_keeps_the_older():
    f, g = CommandForecast(LIMITS), CommandForecast(LIMITS)
    for q in (f, g):
        q.record(0.0, Twist2D(1.0, 0.0))
    f.record(0.05, Twist2D(1.0, 0.0))
    f.record(0.05, Twist2D(0.0, 0.0))  # the node capped the step at 0.05 to a stop
    g.record(0.05, Twist2D(0.0, 0.0))
    assert f.forecast(Pose2D(), Twist2D(1.0, 0.0), 0.1) == \
        g.forecast(Pose2D(), Twist2D(1.0, 0.0), 0.1)
    ahead, _ = f.forecast(Pose2D(), Twist2D(1.0, 0.0), 0.1)
    assert ahead.x > 0.0  # the 1 m/s sent at 0.0 still drives the base


def test_the_planner_forecasts_on_the_command_the_node_sent():
    lim = RobotLimits(control_delay=0.3)
    planners = MLDPlanner(lim), MLDPlanner(lim)
    scan = Scan(np.full(360, np.inf), -math.pi, 2 * math.pi / 360, 0.05, 6.0)
    for p in planners:
        p.reset(Goal(5.0, 0.0))
        assert p.step(scan, Pose2D(), Twist2D(1.0, 0.0), 0.0).cmd.v > 0.5  # open space
    planners[1].sent(Twist2D(0.0, 0.0), 0.0)  # capped to a stop by the node
    free, capped = (p.forecast.forecast(Pose2D(), Twist2D(1.0, 0.0), 0.1)[0] for p in planners)
    assert capped.x < free.x - 0.05  # braking from 0.2 s on, not driving on
    assert planners[1]._last_cmd == Twist2D(0.0, 0.0)


def world_with_delay(delay: float) -> World:
    robot = RobotSpec(control_delay=delay, max_v=2.0, acc_v=3.0, acc_omega=6.0)
    return World(WorldSpec('delay', 'custom', (0.0, 0.0, 20.0, 10.0), Pose2D(2.0, 5.0, 0.0),
                           (18.0, 5.0), 0.3, 60.0, robot, LidarSpec(noise_std=0.0), (), ()))


@pytest.mark.parametrize('delay, dt', [(0.1, 0.1), (0.2, 0.1), (0.15, 0.05)])
def test_the_forecast_is_where_the_simulated_base_is_after_the_delay(delay, dt):
    world = world_with_delay(delay)
    f = CommandForecast(limits_for(world.spec))
    ahead = int(round(delay / dt))
    commands = [Twist2D(2.0, 0.0)] * 8 + [Twist2D(1.0, 2.5)] * 6 + [Twist2D(0.0, -3.0)] * 6
    forecasts, poses = [], []
    for k, cmd in enumerate(commands):
        t = k * dt
        forecasts.append(f.forecast(world.pose, world.velocity, t))
        poses.append((world.pose, world.velocity))
        f.record(t, cmd)
        world.step(cmd, dt)
    poses.append((world.pose, world.velocity))
    for k in range(len(commands) - ahead + 1):
        (pose, vel), (true_pose, true_vel) = forecasts[k], poses[k + ahead]
        assert close(pose, true_pose, 1e-9), k
        assert (vel.v, vel.omega) == pytest.approx((true_vel.v, true_vel.omega), abs=1e-9)


@pytest.mark.parametrize('value', [-1.0, math.nan, 11.0])
def test_a_control_delay_outside_zero_to_ten_seconds_is_refused(value):
    with pytest.raises(ValueError, match=r'control_delay must be in \[0, 10\] s, got'):
        RobotLimits(control_delay=value)


# ----------------------------------------------------------------------------- the tracks
def frame_of(centre, velocity, times=np.arange(1, 31) * 0.1):
    """Return a TrackFrame of constant-velocity tracks (the parts shifted_frame reads)."""
    centre, velocity = np.asarray(centre, float), np.asarray(velocity, float)
    future = centre[:, None, :] + velocity[:, None, :] * times[None, :, None]
    return TrackFrame(None, None, np.zeros(0, bool), np.zeros(0, bool), (), centre, velocity,
                      np.full(len(centre), 0.3), future, times, np.ones(len(centre), int),
                      np.arange(len(centre)))


def test_no_lead_or_no_tracks_leave_the_frame_as_it_is():
    frame = frame_of([[1.0, 2.0]], [[1.0, 0.0]])
    assert shifted_frame(frame, 0.0) is frame
    empty = frame_of(np.zeros((0, 2)), np.zeros((0, 2)))
    assert shifted_frame(empty, 0.3) is empty


def test_a_lead_moves_constant_velocity_tracks_by_v_lead():
    times = np.arange(1, 31) * 0.1
    centre, vel = np.array([[1.0, 2.0], [-3.0, 0.5]]), np.array([[1.0, -0.5], [0.0, 2.0]])
    frame = frame_of(centre, vel, times)
    lead = 0.15  # between two prediction times
    out = shifted_frame(frame, lead)
    assert np.allclose(out.dyn_centre, centre + vel * lead, atol=1e-12)
    want = centre[:, None, :] + vel[:, None, :] * (times + lead)[None, :, None]
    assert np.allclose(out.dyn_future, want, atol=1e-12)  # past the horizon too
    assert out.dyn_velocity is frame.dyn_velocity and out.times is frame.times
    assert np.array_equal(frame.dyn_centre, centre)  # the tracker's own frame is untouched
