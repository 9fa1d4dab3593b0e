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

"""Evasion and the stopping shield (evasion.py): geometry, rollouts, the choices they make."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
from mld_nav.mld.config import MLDConfig
from mld_nav.mld.evasion import (evasive_command, held_contact, rollout, shield, square_distance,
                                 SQUARE_FLOOR, SQUARE_MIN, StaticContact)
from mld_nav.mld.tracking import ObstacleTracker
from mld_nav.planner_base import RobotLimits
from mld_nav.types import Pose2D, Scan, Twist2D
import numpy as np
import pytest
from sim_world.robot import integrate_arc

LIM = RobotLimits()  # 0.3 m square, 2 m/s, 3 m/s^2, 10 Hz


def wall(x0, x1, y, step=0.02):
    """Points along a horizontal wall."""
    xs = np.arange(x0, x1 + 1e-9, step)
    return np.stack((xs, np.full(xs.size, y)), axis=1)


@pytest.mark.parametrize('point, expected', [
    ((0.3, 0.0), 0.15), ((0.0, -0.4), 0.25), ((0.25, 0.25), math.hypot(0.1, 0.1)),
    ((0.05, 0.0), -0.10), ((0.0, 0.0), -0.15), ((0.15, 0.1), 0.0),
])
def test_square_distance_is_the_analytic_one(point, expected):
    assert float(square_distance(np.array(point), 0.15)) == pytest.approx(expected, abs=1e-12)


@settings(max_examples=60, deadline=None, derandomize=True)
@given(seed=st.integers(0, 10_000), cap=st.floats(0.01, 1.0))
def test_footprint_clearance_equals_brute_force(seed, cap):
    rng = np.random.default_rng(seed)
    points = rng.uniform(-1.0, 1.0, (80, 2))
    poses = np.column_stack((rng.uniform(-1, 1, (30, 2)), rng.uniform(-math.pi, math.pi, 30)))
    got = StaticContact(points, LIM).clearance(poses, cap)
    for pose, value in zip(poses, got):
        rel = points - pose[:2]
        c, s = math.cos(pose[2]), math.sin(pose[2])
        local = np.stack((rel[:, 0] * c + rel[:, 1] * s, rel[:, 1] * c - rel[:, 0] * s), 1)
        assert value == pytest.approx(min(float(square_distance(local, 0.15).min()), cap),
                                      abs=1e-9)


def test_rollout_ramps_at_the_acceleration_limit():
    poses = rollout(Pose2D(0, 0, 0), Twist2D(), np.array([1.0]), np.array([0.0]), LIM, 0.1, 5)
    # v = 0.3, 0.6, 0.9, 1.0, 1.0 m/s over 0.1 s steps
    assert poses[0, :, 0] == pytest.approx([0.03, 0.09, 0.18, 0.28, 0.38])
    assert poses[0, :, 1] == pytest.approx(np.zeros(5))


def test_rollout_follows_the_exact_arc():
    start, vel = Pose2D(1.0, -2.0, 0.7), Twist2D(1.2, 1.5)
    poses = rollout(start, vel, np.array([1.2]), np.array([1.5]), LIM, 0.1, 10)
    exact = integrate_arc(start, 1.2, 1.5, 1.0)
    assert (poses[0, -1, 0], poses[0, -1, 1], poses[0, -1, 2]) == pytest.approx(
        (exact.x, exact.y, exact.theta), abs=2e-3)


def test_shield_slows_a_robot_that_could_not_stop_before_a_wall():
    points = np.stack((np.full(50, 0.8), np.linspace(-0.5, 0.5, 50)), axis=1)  # x = 0.8 m
    contact = StaticContact(points, LIM)
    fast = Twist2D(2.0, 0.0)
    # one more step at 2 m/s and a full stop would need 0.77 m: the front would reach 0.92 m
    cmd, changed = shield(fast, Pose2D(0.0, 0.0, 0.0), fast, LIM, contact, 0.05)
    assert changed and cmd.v < 2.0
    # and the robot that obeys it every step stops clear of the wall
    pose, vel = Pose2D(0.0, 0.0, 0.0), fast
    for _ in range(20):
        vel, _ = shield(Twist2D(2.0, 0.0), pose, vel, LIM, contact, 0.05)
        pose = integrate_arc(pose, vel.v, vel.omega, 0.1)
    assert vel.v == pytest.approx(0.0, abs=1e-9)
    assert 0.8 - (pose.x + 0.15) >= 0.04


def test_shield_leaves_a_free_command_alone():
    contact = StaticContact(wall(-1.0, 5.0, 1.0), LIM)  # a wall alongside, 0.85 m away
    cmd = Twist2D(2.0, 0.0)
    assert shield(cmd, Pose2D(0.0, 0.0, 0.0), cmd, LIM, contact, 0.05) == (cmd, False)


def test_shield_stops_a_turn_in_place_before_a_corner_swings_into_a_wall():
    # the wall is 0.18 m from the centre: clear of the square's side (0.15), not of its corners
    contact = StaticContact(wall(-1.0, 1.0, 0.18), LIM)
    pose, vel, changed = Pose2D(0.0, 0.0, 0.0), Twist2D(), []
    for _ in range(20):
        vel, c = shield(Twist2D(0.0, 3.0), pose, vel, LIM, contact, 0.02)
        changed.append(c)
        pose = integrate_arc(pose, vel.v, vel.omega, 0.1)
        assert contact.now(pose) >= 0.015
    assert any(changed)
    assert pose.theta < math.pi / 4  # it never swung the corner past the wall


def test_when_no_command_keeps_the_margin_the_shield_keeps_the_turn_that_clears():
    # at 2 m/s in a hard right turn, a wall 0.65 m ahead: no command keeps the 5 cm margin,
    # and the hardest brake (which also releases the turn) would run the corner into it
    contact = StaticContact(np.stack((np.full(200, 0.65), np.linspace(-2.0, 1.0, 200)), 1), LIM)
    pose, vel = Pose2D(0.0, 0.0, 0.0), Twist2D(2.0, -3.0)
    cmd, changed = shield(vel, pose, vel, LIM, contact, 0.05)
    assert changed and cmd == Twist2D(1.7, -3.0)  # brakes, holds the turn
    for _ in range(15):
        vel, _ = shield(Twist2D(2.0, -1.0), pose, vel, LIM, contact, 0.05)
        pose = integrate_arc(pose, vel.v, vel.omega, 0.1)
        assert contact.now(pose) > 0.0  # the corner never reaches the wall


def test_shield_lets_a_robot_stopped_inside_its_margin_turn_until_the_floor():
    # stopped with its front 4.5 cm from a wall, inside the 5 cm margin: turning in place
    # swings a front corner closer. The shield lets it turn (allowing only a stop would hold
    # it there for good) but never lets the footprint come within SQUARE_FLOOR of the wall
    points = np.stack((np.full(60, 0.195), np.linspace(-0.6, 0.6, 60)), axis=1)
    contact = StaticContact(points, LIM)
    pose, vel = Pose2D(0.0, 0.0, 0.0), Twist2D()
    assert contact.now(pose) == pytest.approx(0.045, abs=1e-9)
    cmd, changed = shield(Twist2D(0.0, 0.6), pose, vel, LIM, contact, 0.05)
    assert not changed and cmd.omega > 0.0
    turned = []
    for _ in range(30):
        vel, _ = shield(Twist2D(0.0, 3.0), pose, vel, LIM, contact, 0.05)
        pose = integrate_arc(pose, vel.v, vel.omega, 0.1)
        turned.append(pose.theta)
        assert contact.now(pose) >= SQUARE_FLOOR - 1e-9
    assert turned[-1] > 0.1  # it did turn


@pytest.mark.parametrize('gap', [0.015, 0.005])
def test_inside_the_floor_the_bound_is_now_but_never_below_the_minimum(gap):
    # a wall `gap` from the square's front: a turn that swings a corner closer is refused; at
    # 5 mm (under SQUARE_MIN) even standing still does not meet the bound (the noisy "now"
    # cannot walk the bound into the wall), so the shield can only brake
    points = np.stack((np.full(60, 0.15 + gap), np.linspace(-0.6, 0.6, 60)), axis=1)
    contact = StaticContact(points, LIM)
    pose = Pose2D(0.0, 0.0, 0.0)
    square, _, _ = contact.needs(pose, 0.05)
    assert square == pytest.approx(max(gap, SQUARE_MIN))
    cmd, changed = shield(Twist2D(0.0, 0.6), pose, Twist2D(), LIM, contact, 0.05)
    assert changed and cmd == Twist2D(0.0, 0.0)
    here = np.array([[pose.x, pose.y, pose.theta]])
    assert bool(contact.safe(here, contact.needs(pose, 0.05))[0]) == (gap >= SQUARE_MIN)


def crossing(t0, times, start, velocity):
    """Predicted centres (1, K, 2) of an obstacle moving from `start` at `velocity`."""
    t = t0 + times
    return np.stack((start[0] + velocity[0] * t, start[1] + velocity[1] * t), axis=1)[None]


def evade_loop(contact, start, velocity, radius, steps=20, lim=LIM):
    """Run the robot evading every step; return the smallest gap to the obstacle [m]."""
    times = 0.1 * np.arange(1, 21)
    pose, vel, worst = Pose2D(0, 0, 0), Twist2D(), math.inf
    for k in range(steps):
        future = crossing(0.1 * k, times, start, velocity)
        vel = evasive_command(pose, vel, lim, contact, future, np.array([radius]),
                              times, np.array([5.0, 0.0]), 1.5, 0.03, (5, 13)).cmd
        pose = integrate_arc(pose, vel.v, vel.omega, 0.1)
        worst = min(worst, math.hypot(pose.x - future[0, 0, 0], pose.y - future[0, 0, 1])
                    - radius)
        assert contact.now(pose) >= 0.03
    return worst


def test_evasion_gets_out_of_the_way_of_a_head_on_obstacle():
    # 2.5 m ahead, coming at 1.5 m/s straight at a robot standing still (contact at 1.3 s)
    radius = 0.2 * 1.2 + LIM.radius
    assert evade_loop(StaticContact(np.zeros((0, 2)), LIM), (2.5, 0.0), (-1.5, 0.0),
                      radius) >= 0.03


@pytest.mark.parametrize('cmd, meets', [
    (Twist2D(2.0, 0.0), True),  # straight at it: contact within the horizon
    (Twist2D(0.0, 0.0), True),  # standing still: it comes anyway
    (Twist2D(2.0, 3.0), False),  # turning hard out of its way
])
def test_held_contact_is_the_fans_own_verdict_on_the_preferred_command(cmd, meets):
    # an obstacle 2.5 m ahead coming at 1.5 m/s: the one-command check the planner makes
    # before it rolls out the fan gives the fan's preferred_ttc, to the time step
    times = 0.1 * np.arange(1, 21)
    future = crossing(0.0, times, (2.5, 0.0), (-1.5, 0.0))
    radius = np.array([0.2 * 1.2 + LIM.radius])
    contact = StaticContact(np.zeros((0, 2)), LIM)
    ev = evasive_command(Pose2D(), Twist2D(), LIM, contact, future, radius, times,
                         np.array([5.0, 0.0]), 1.5, 0.03, (5, 13), preferred=cmd)
    ttc = held_contact(Pose2D(), Twist2D(), LIM, cmd, future, radius, times, 1.5, 0.03)
    assert ttc == ev.preferred_ttc
    assert math.isfinite(ttc) == meets


def test_evasion_turns_away_from_a_wall_when_the_obstacle_comes_from_behind():
    # a wall 0.8 m ahead, an obstacle from behind at 1.2 m/s: running straight is no escape
    contact = StaticContact(np.stack((np.full(80, 0.8), np.linspace(-2.0, 2.0, 80)), 1), LIM)
    radius = 0.2 * 1.2 + LIM.radius
    assert evade_loop(contact, (-2.0, 0.0), (1.2, 0.0), radius) >= 0.03


@pytest.mark.parametrize('min_v, escapes', [(-0.4, True), (0.0, False)])
def test_evasion_backs_away_when_pinned_and_the_base_can_reverse(min_v, escapes):
    # in a corner (a wall 0.6 m ahead, one 0.3 m to the right), an obstacle sweeping across
    # just in front of the robot at 1 m/s from the left: ahead and left run into it, right is
    # the wall, and turning round swings a corner into it; only backing off clears it
    walls = np.vstack((np.stack((np.full(100, 0.6), np.linspace(-1.0, 1.0, 100)), 1),
                       np.stack((np.linspace(-1.0, 0.6, 80), np.full(80, -0.3)), 1)))
    contact = StaticContact(walls, LIM)
    radius = 0.2 + LIM.radius
    lim, times = RobotLimits(min_v=min_v), 0.1 * np.arange(1, 21)
    pose, vel, gap, wall_gap = Pose2D(0, 0, 0), Twist2D(), math.inf, math.inf
    for k in range(25):
        future = crossing(0.1 * k, times, (0.35, 1.0), (0.0, -1.0))
        vel = evasive_command(pose, vel, lim, contact, future, np.array([radius]), times,
                              np.array([5.0, 0.0]), 1.5, 0.03, (5, 13)).cmd
        pose = integrate_arc(pose, vel.v, vel.omega, 0.1)
        gap = min(gap, math.hypot(pose.x - future[0, 0, 0], pose.y - future[0, 0, 1]) - radius)
        wall_gap = min(wall_gap, contact.now(pose))
    assert (min(gap, wall_gap) >= 0.03) is escapes, (gap, wall_gap)
    assert not escapes or pose.x < -0.05  # it got out by backing off


def flat_wall_scan(n=360):
    """Return a flat wall along y = 1 (x in -1..1) seen from the origin."""
    ang = -math.pi + 2 * math.pi / n * np.arange(n)
    with np.errstate(divide='ignore'):
        r = np.where(np.sin(ang) > 0, 1.0 / np.sin(ang), np.inf)
    r[np.abs(r * np.cos(ang)) > 1.0] = np.inf
    return Scan(r, -math.pi, 2 * math.pi / n, 0.05, 6.0)


def test_a_track_whose_scans_agree_unmoved_sheds_a_velocity_it_cannot_observe():
    # a face seen along itself does not constrain motion along it: inject such a velocity
    cfg = MLDConfig()
    tracker = ObstacleTracker(cfg)
    pose, scan = Pose2D(0, 0, 0), flat_wall_scan()
    for k in range(3):
        tracker.update(scan, pose, 0.1 * k)
    assert tracker._ids.size == 1
    tracker._vel[0] = (0.6, 0.0)  # along the face
    tracker._dynamic[0] = True
    tracks = []
    for k in range(3, 3 + cfg.still_scans + 2):
        tracks = tracker.update(scan, pose, 0.1 * k)
    (track,) = tracks
    assert not track.dynamic
    assert (track.vx, track.vy) == (0.0, 0.0)
    assert tracker.frame.dyn_future.shape[0] == 0


@pytest.mark.parametrize('velocity, threatened', [((-1.5, 0.0), True), ((1.5, 0.0), False),
                                                  ((0.0, 1.5), False)])
def test_evasion_says_whether_stopping_where_it_stands_would_be_hit(velocity, threatened):
    times = 0.1 * np.arange(1, 21)
    future = crossing(0.0, times, (1.5, 0.0), velocity)
    radius = np.array([0.2 * 1.2 + LIM.radius])
    got = evasive_command(Pose2D(0, 0, 0), Twist2D(), LIM, StaticContact(np.zeros((0, 2)), LIM),
                          future, radius, times, np.array([5.0, 0.0]), 1.5, 0.03, (5, 13))
    assert got.threatened is threatened
    assert got.preferred_ttc == math.inf


@pytest.mark.parametrize('threat_margin, threatened', [(None, False), (0.03, False),
                                                       (0.15, True)])
def test_a_stop_an_obstacle_would_pass_by_centimetres_is_a_threat_within_the_margin(
        threat_margin, threatened):
    # an obstacle passing the stopped robot 8 cm clear of its padded disc (mix_4 seed 336:
    # such a robot braked, evaded, braked, and was hit when the obstacle bounced back)
    times = 0.1 * np.arange(1, 21)
    radius = 0.2 * 1.2 + LIM.radius
    future = crossing(0.0, times, (1.5, radius + 0.08), (-1.2, 0.0))
    got = evasive_command(Pose2D(0, 0, 0), Twist2D(), LIM, StaticContact(np.zeros((0, 2)), LIM),
                          future, np.array([radius]), times, np.array([5.0, 0.0]), 1.5, 0.03,
                          (5, 13), threat_margin=threat_margin)
    assert got.threatened is threatened
