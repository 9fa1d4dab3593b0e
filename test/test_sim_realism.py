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

"""Simulator realism: footprints, control delay and lag, odometry errors, latency, false echoes."""

from __future__ import annotations

import dataclasses
import math

from mld_nav.types import Pose2D, Twist2D
import numpy as np
import pytest
from shapely.geometry import box
from sim_world.geometry import circle
from sim_world.simulation import Simulation
from sim_world.spec import (DynamicObstacleSpec, LidarSpec, MotionSpec, OdometrySpec, RobotSpec,
                            WorldSpec)
from sim_world.world import World

FAST = {'acc_v': 1e9, 'acc_omega': 1e9}  # reaches any command within one step


def spec_with(robot=None, lidar=None, static=(), dynamic=(), start=Pose2D(2.0, 5.0, 0.0),
              **fields) -> WorldSpec:
    return WorldSpec('realism', 'custom', (0.0, 0.0, 20.0, 10.0), start, (18.0, 5.0), 0.3, 60.0,
                     robot or RobotSpec(**FAST), lidar or LidarSpec(noise_std=0.0),
                     tuple(static), tuple(dynamic), **fields)


def drive(world: World, cmd: Twist2D, seconds: float, dt: float = 0.1) -> None:
    for _ in range(int(round(seconds / dt))):
        world.step(cmd, dt)


# ----------------------------------------------------------------------------- footprints
def test_a_round_robot_is_as_far_from_a_wall_as_its_radius_says():
    wall = box(5.0, 0.0, 5.2, 10.0)
    w = World(spec_with(RobotSpec(footprint='circle', radius=0.1, **FAST), static=[wall],
                        start=Pose2D(4.5, 5.0, 0.7)))
    assert w.clearance() == pytest.approx(0.4, abs=1e-4)  # 5.0 - 4.5 - 0.1, any heading
    assert w.spec.robot.circumradius == 0.1


def test_an_offset_rectangle_collides_where_its_front_reaches():
    """A 0.6 m long body 0.5 m ahead of base_link: contact when base_link is 0.5 m short."""
    robot = RobotSpec(footprint='polygon', points=((0.5, 0.2), (-0.1, 0.2), (-0.1, -0.2),
                                                   (0.5, -0.2)), max_v=1.0, **FAST)
    wall = box(6.0, 0.0, 6.2, 10.0)
    w = World(spec_with(robot, static=[wall], start=Pose2D(4.0, 5.0, 0.0)))
    assert w.clearance() == pytest.approx(1.5, abs=1e-9)
    for _ in range(40):
        if w.step(Twist2D(1.0, 0.0), 0.1):
            break
    assert w.collided
    assert w.pose.x == pytest.approx(5.5, abs=2e-3)  # front at x = 6.0, base_link 0.5 behind
    assert robot.circumradius == pytest.approx(math.hypot(0.5, 0.2))


def test_footprint_outlines_are_counter_clockwise_and_centred_as_given():
    clockwise = RobotSpec(footprint='polygon', points=((1, 1), (1, -1), (-1, -1), (-1, 1)))
    pts = np.asarray(clockwise.outline())
    area2 = np.sum(pts[:, 0] * np.roll(pts[:, 1], -1) - np.roll(pts[:, 0], -1) * pts[:, 1])
    assert area2 > 0.0
    disc = np.asarray(RobotSpec(footprint='circle', radius=0.25).outline())
    assert np.allclose(np.hypot(disc[:, 0], disc[:, 1]), 0.25)


# ----------------------------------------------------------------------------- the base
def test_a_delayed_command_takes_effect_exactly_its_delay_later():
    w = World(spec_with(RobotSpec(control_delay=0.25, **FAST)))
    x0 = w.pose.x
    w.step(Twist2D(1.0, 0.0), 0.1)
    w.step(Twist2D(1.0, 0.0), 0.1)
    assert w.pose.x == x0  # 0.2 s: the first command is not applied yet
    w.step(Twist2D(1.0, 0.0), 0.1)  # applied from t = 0.25 s
    assert w.pose.x == pytest.approx(x0 + 0.05, abs=1e-12)
    w.step(Twist2D(0.0, 0.0), 0.1)  # the stop arrives only at 0.55 s
    assert w.pose.x == pytest.approx(x0 + 0.15, abs=1e-12)


def test_an_actuator_lag_follows_the_first_order_response():
    w = World(spec_with(RobotSpec(actuator_lag=0.2, max_v=2.0, **FAST)))
    drive(w, Twist2D(1.0, 0.0), 0.2)
    assert w.velocity.v == pytest.approx(1.0 - math.exp(-1.0), abs=1e-9)  # one time constant
    drive(w, Twist2D(1.0, 0.0), 1.8)
    assert w.velocity.v == pytest.approx(1.0, abs=1e-4)


def test_the_lag_stays_inside_the_acceleration_limit():
    w = World(spec_with(RobotSpec(actuator_lag=0.05, acc_v=1.0, acc_omega=1e9)))
    drive(w, Twist2D(2.0, 0.0), 0.5)
    assert w.velocity.v == pytest.approx(0.5, abs=1e-9)


# ----------------------------------------------------------------------------- odometry
def test_odometry_that_over_reports_by_one_percent_drifts_and_the_truth_does_not():
    program = [Twist2D(1.0, 0.4 * math.sin(0.2 * k)) for k in range(60)]
    runs = {}
    for name, odo in (('perfect', OdometrySpec()), ('drift', OdometrySpec(0.01, 0.01))):
        w = World(spec_with(odometry=odo))
        for cmd in program:
            w.step(cmd, 0.1)
        runs[name] = w
    perfect, drift = runs['perfect'], runs['drift']
    assert drift.pose == perfect.pose  # the robot moved exactly the same
    assert perfect.odometry_pose is perfect.pose
    assert drift.odometry_velocity.v == pytest.approx(1.01 * drift.velocity.v)
    d_true = math.hypot(drift.pose.x - 2.0, drift.pose.y - 5.0)
    d_odom = math.hypot(drift.odometry_pose.x - 2.0, drift.odometry_pose.y - 5.0)
    assert d_odom > d_true
    gap = math.hypot(drift.odometry_pose.x - drift.pose.x, drift.odometry_pose.y - drift.pose.y)
    assert 0.01 * 3.0 < gap < 0.03 * 6.0  # about 1 % of the 6 m driven (and a heading error)


def test_odometry_noise_is_seeded_and_a_robot_at_rest_reports_rest():
    odo = OdometrySpec(v_noise=0.05, omega_noise=0.05)
    a, b = World(spec_with(odometry=odo, seed=3)), World(spec_with(odometry=odo, seed=3))
    c = World(spec_with(odometry=odo, seed=4))
    for w in (a, b, c):
        drive(w, Twist2D(0.0, 0.0), 1.0)
        assert w.odometry_pose == w.pose and w.odometry_velocity == Twist2D(0.0, 0.0)
        drive(w, Twist2D(1.0, 0.0), 2.0)
    assert a.odometry_pose == b.odometry_pose
    assert a.odometry_pose != c.odometry_pose
    assert a.pose == c.pose


# ----------------------------------------------------------------------------- the lidar
def test_false_echoes_are_nearer_than_the_truth_and_leave_the_other_beams_alone():
    wall = box(8.0, 0.0, 8.2, 10.0)
    clean = World(spec_with(static=[wall])).scan().ranges
    noisy = World(spec_with(static=[wall], lidar=LidarSpec(noise_std=0.0, spurious=0.2))).scan()
    echo = noisy.ranges != clean
    assert 0.1 < echo.mean() < 0.3
    assert np.all(noisy.ranges[echo] < np.minimum(clean[echo], 6.0))
    assert np.all(noisy.ranges[echo] >= noisy.range_min)


def test_latency_delivers_a_scan_later_with_the_stamp_it_was_taken():
    spec = spec_with(lidar=LidarSpec(noise_std=0.0, latency=0.25))
    sim = Simulation(spec)
    seen = []
    for _ in range(8):
        obs = sim.observe()
        seen.append((round(obs.t, 9), obs.fresh, None if obs.scan is None else
                     round(obs.scan.stamp, 9)))
        sim.step(Twist2D(1.0, 0.0))
    assert seen[:3] == [(0.0, False, None), (0.1, False, None), (0.2, False, None)]
    # taken at 0.0 and delivered at the first tick at or after 0.25 s
    assert seen[3:6] == [(0.3, True, 0.0), (0.4, True, 0.1), (0.5, True, 0.2)]
    assert all(fresh for _, fresh, _ in seen[3:])


def test_a_scan_rate_below_the_control_rate_gives_new_scans_every_other_tick():
    spec = spec_with(lidar=LidarSpec(noise_std=0.0, rate=5.0), control_rate=10.0)
    sim = Simulation(spec)
    assert sim.period == pytest.approx(0.1)
    fresh = []
    for _ in range(6):
        fresh.append(sim.observe().fresh)
        sim.step(Twist2D(0.5, 0.0))
    assert fresh == [True, False, True, False, True, False]


def test_the_closed_loop_steps_the_planner_once_per_scan_delivered():
    from mld_nav.harness import run_episode
    spec = dataclasses.replace(spec_with(lidar=LidarSpec(noise_std=0.0, rate=5.0,
                                                         latency=0.1), control_rate=20.0),
                               time_limit=3.0)
    ep = run_episode(spec, 'mld', keep_decisions=True)
    traj = ep.metrics
    assert traj.reason == 'timeout'
    assert len(ep.trajectory.t) == 61  # 3 s at 20 Hz, and t = 0
    assert len(ep.decisions) == 15  # scans taken at 0, 0.2 .. 2.8 s, each 0.1 s later


# ----------------------------------------------------------------------------- movers
def _transit(start_time=1.0, speed=2.0):
    route = MotionSpec(kind='transit', speed=speed, waypoints=((22.0, 5.0),),
                       start_time=start_time)
    return DynamicObstacleSpec(circle(0.0, 0.0, 0.3, 16), -2.0, 5.0, route, 'passer')


def test_a_transit_enters_crosses_and_leaves_the_arena():
    w = World(spec_with(dynamic=[_transit()], start=Pose2D(2.0, 2.0, 0.0)))
    names = []
    for _ in range(140):
        names.append(bool(w.obstacle_states()))
        w.step(Twist2D(), 0.1)
    present = np.flatnonzero(names)
    # 24 m at 2 m/s from t = 1 s: there from 1 s to 13 s
    assert present[0] == 10 and present[-1] == 130


def test_an_absent_mover_is_neither_seen_nor_met():
    ob = _transit(start_time=30.0)
    w = World(spec_with(dynamic=[ob], start=Pose2D(2.0, 5.0, 0.0)))
    empty = World(spec_with(start=Pose2D(2.0, 5.0, 0.0)))
    assert np.array_equal(w.scan().ranges, empty.scan().ranges)
    assert w.clearance() == empty.clearance()


def test_a_mover_three_times_faster_than_the_robot_hits_it_without_tunnelling():
    """A 0.1 m disc at 6 m/s crosses the robot's path: continuous collision finds the hit."""
    ball = DynamicObstacleSpec(circle(0.0, 0.0, 0.05, 12), 2.0, 9.0,
                               MotionSpec(kind='bounce', speed=6.0, heading=-math.pi / 2))
    w = World(spec_with(RobotSpec(max_v=2.0), dynamic=[ball], start=Pose2D(2.0, 5.0, 0.0)))
    for _ in range(20):
        if w.step(Twist2D(), 0.1):
            break
    assert w.collided
    assert w.t == pytest.approx(0.7, abs=1e-9)  # reached y = 5.2 at 0.63 s, inside that step


def test_keyframe_velocities_are_the_derivative_of_their_positions_within_the_bound():
    kf = ((0.0, 5.0, 5.0), (2.0, 8.0, 6.0), (4.0, 6.0, 8.0))
    ob = DynamicObstacleSpec(circle(0.0, 0.0, 0.2, 12), 5.0, 5.0,
                             MotionSpec(kind='keyframes', keyframes=kf, period=6.0))
    w = World(spec_with(dynamic=[ob], start=Pose2D(1.0, 1.0, 0.0)))
    motion = w._motions[0]
    ts = np.linspace(0.0, 12.0, 1201)
    xy = np.array([motion.position(t) for t in ts])
    v = np.array([motion.velocity(t) for t in ts])
    fd = np.gradient(xy, ts, axis=0)
    assert np.allclose(v[1:-1], fd[1:-1], atol=2e-3 * np.abs(v).max())
    assert np.hypot(v[:, 0], v[:, 1]).max() <= motion.speed_bound


# ----------------------------------------------------------------------------- crowds
def _pedestrian(x, y, waypoints, start_time=0.0, speed=1.2, name='p'):
    walk = MotionSpec(kind='social', speed=speed, waypoints=tuple(waypoints),
                      start_time=start_time, loop=False)
    return DynamicObstacleSpec(circle(0.0, 0.0, 0.25, 24), x, y, walk, name)


def test_pedestrians_walk_round_a_standing_robot_and_leave():
    """Five walk straight at a robot standing in their corridor; nobody touches it."""
    crowd = [_pedestrian(18.0, 3.5 + 0.75 * i, [(1.0, 3.5 + 0.75 * i)],
                         start_time=0.4 * i, name=f'p{i}') for i in range(5)]
    w = World(spec_with(dynamic=crowd, start=Pose2D(9.0, 5.0, 0.0)))
    least = np.inf
    for _ in range(300):
        assert not w.step(Twist2D(), 0.1)
        least = min(least, w.clearance())
    assert least > 0.0
    assert w.obstacle_states() == []  # every one reached its last waypoint and left


def test_a_crowd_run_is_the_same_run_bit_for_bit():
    crowd = [_pedestrian(18.0, 2.0 + i, [(1.0, 8.0 - i), (18.0, 2.0 + i)], name=f'p{i}')
             for i in range(6)]
    runs = []
    for _ in range(2):
        w = World(spec_with(dynamic=crowd, start=Pose2D(2.0, 5.0, 0.0)))
        for k in range(80):
            w.step(Twist2D(0.8, 0.3 * math.sin(0.1 * k)), 0.1)
        runs.append([(s.name, s.polygon.wkb, s.vx, s.vy) for s in w.obstacle_states()]
                    + [w.pose, w.collided])
    assert runs[0] == runs[1]


def test_the_planner_gets_the_worlds_true_footprint():
    from mld_nav.harness import limits_for
    disc = limits_for(spec_with(RobotSpec(footprint='circle', radius=0.105)))
    assert (disc.shape, disc.radius) == ('circle', 0.105)
    offset = ((0.5, 0.2), (-0.1, 0.2), (-0.1, -0.2), (0.5, -0.2))
    poly = limits_for(spec_with(RobotSpec(footprint='polygon', points=offset)))
    assert poly.shape == 'polygon' and set(poly.polygon) == set(offset)
    square = limits_for(spec_with(RobotSpec(side=0.3)))
    assert (square.shape, square.footprint_side) == ('square', 0.3)
