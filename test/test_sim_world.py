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

"""World: collisions (no tunnelling), clearance, determinism and bad specs."""

import dataclasses
import math
import warnings

from mld_nav.types import Pose2D, Twist2D
import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon
from sim_world.collision import CONTACT_TOLERANCE
from sim_world.geometry import circle, rectangle
from sim_world.spec import DynamicObstacleSpec, LidarSpec, MotionSpec, RobotSpec, WorldSpec
from sim_world.world import World

with warnings.catch_warnings():
    warnings.simplefilter('ignore', RuntimeWarning)
    NAN_POLYGON = Polygon([(0, 0), (1, math.nan), (1, 0)])

FAST = RobotSpec(max_v=2.0, acc_v=1e9, acc_omega=1e9)


def make_spec(static=(), dynamic=(), start=Pose2D(2.0, 5.0, 0.0), robot=FAST, seed=0,
              lidar=None, bounds=(0.0, 0.0, 10.0, 10.0)):
    return WorldSpec('world', 'custom', bounds, start, (9.0, 5.0), 0.2, 60.0, robot,
                     lidar or LidarSpec(noise_std=0.0), tuple(static), tuple(dynamic),
                     seed=seed)


def test_footprint_touching_an_obstacle_is_a_collision():
    touching = rectangle(2.65, 5.0, 1.0, 1.0)  # left face at x = 2.15, the robot's front
    world = World(make_spec(static=[touching]))
    assert world.collided and world.clearance() == 0.0
    assert world.step(Twist2D(1.0, 0.0), 0.1) is True
    assert world.pose == Pose2D(2.0, 5.0, 0.0)
    assert world.velocity == Twist2D(0.0, 0.0)


def test_driving_into_a_box_stops_at_the_contact_pose():
    world = World(make_spec(static=[rectangle(4.5, 5.0, 1.0, 1.0)]))  # face at x = 4.0
    steps = 0
    while not world.step(Twist2D(1.0, 0.0), 0.1):
        steps += 1
        assert steps < 40
    front = world.pose.x + 0.15
    assert 4.0 <= front <= 4.0 + CONTACT_TOLERANCE
    assert world.clearance() == 0.0 and world.collided
    contact, t = world.pose, world.t
    assert world.step(Twist2D(1.0, 0.0), 0.1) is True  # stays collided, does not move
    assert world.pose == contact and world.t == pytest.approx(t + 0.1)


def test_moving_obstacle_driving_into_a_stopped_robot_is_a_collision():
    ob = DynamicObstacleSpec(circle(0.0, 0.0, 0.2), 6.0, 5.0,
                             MotionSpec('bounce', 1.0, math.pi), 'rammer')
    world = World(make_spec(dynamic=[ob]))
    hits = [world.step(Twist2D(0.0, 0.0), 0.1) for _ in range(50)]
    first = hits.index(True)
    # gap 6 - 0.2 - 2.15 = 3.65 m at 1 m/s: contact during the 37th step
    assert first == 36
    assert world.pose == Pose2D(2.0, 5.0, 0.0)
    assert all(hits[first:])


@pytest.mark.parametrize('dt', [0.1, 0.5])
def test_thin_wall_is_not_tunnelled_at_maximum_speed(dt):
    wall = rectangle(3.0, 5.0, 0.02, 4.0)  # 2 cm thick
    world = World(make_spec(static=[wall], start=Pose2D(2.0, 5.0, 0.0)))
    for _ in range(int(3.0 / dt)):
        if world.step(Twist2D(10.0, 0.0), dt):
            break
    assert world.collided
    assert world.pose.x + 0.15 == pytest.approx(2.99, abs=CONTACT_TOLERANCE)


def test_diagonal_thin_wall_while_turning_is_not_tunnelled():
    wall = rectangle(5.0, 5.0, 0.02, 6.0, math.radians(30.0))
    world = World(make_spec(static=[wall], start=Pose2D(3.0, 3.0, 0.3)))
    for _ in range(40):
        if world.step(Twist2D(2.0, 0.4), 0.2):
            break
    assert world.collided
    assert world.footprint().distance(wall) <= CONTACT_TOLERANCE
    assert world.footprint().intersection(wall).area < 1e-5


def test_clearance_equals_the_analytic_distance():
    world = World(make_spec(static=[rectangle(4.5, 5.0, 1.0, 1.0)]))
    assert world.clearance() == pytest.approx(4.0 - 2.15, abs=1e-12)
    near_wall = World(make_spec(start=Pose2D(5.0, 0.5, math.pi / 4.0)))  # corner points down
    assert near_wall.clearance() == pytest.approx(0.5 - 0.15 * math.sqrt(2.0), abs=1e-12)
    ob = DynamicObstacleSpec(rectangle(0.0, 0.0, 0.4, 0.4), 5.0, 7.0,
                             MotionSpec('bounce', 0.5, math.pi / 2.0), 'up')
    moving = World(make_spec(dynamic=[ob], start=Pose2D(5.0, 5.0, 0.0)))
    assert moving.clearance() == pytest.approx(7.0 - 0.2 - 5.15, abs=1e-12)
    moving.step(Twist2D(0.0, 0.0), 1.0)  # moved 0.5 m away
    assert moving.clearance() == pytest.approx(7.5 - 0.2 - 5.15, abs=1e-12)


def _run(spec, steps=80):
    world = World(spec)
    record = []
    for k in range(steps):
        scan = world.scan()
        cmd = Twist2D(1.0 + 0.5 * math.sin(k), 0.8 * math.cos(0.3 * k))
        world.step(cmd, 0.1)
        states = world.obstacle_states()
        record.append((scan.ranges.tobytes(), world.pose, world.velocity, world.clearance(),
                       tuple(shapely.to_wkb(s.polygon) for s in states)))
        if world.collided:
            break
    return record


def _busy_spec(seed):
    motions = [MotionSpec('bounce', 1.0, 0.4), MotionSpec('random_walk', 0.8, 2.0),
               MotionSpec('patrol', 0.6, waypoints=((7.0, 8.0), (8.0, 2.0))),
               MotionSpec('keyframes', keyframes=((0, 6, 6), (2, 8, 6), (4, 7, 8)), period=6)]
    dyn = [DynamicObstacleSpec(circle(0.0, 0.0, 0.25), 6.0 + i * 0.5, 3.0 + i, m, f'd{i}')
           for i, m in enumerate(motions)]
    return make_spec(static=[circle(5.0, 8.0, 0.6)], dynamic=dyn, seed=seed,
                     start=Pose2D(1.0, 1.0, 0.5), lidar=LidarSpec(noise_std=0.02, dropout=0.1))


def test_same_spec_and_seed_give_bit_identical_runs():
    a, b = _run(_busy_spec(11)), _run(_busy_spec(11))
    assert len(a) > 10
    assert a == b
    c = _run(_busy_spec(12))
    assert a[0][0] != c[0][0]  # the noise differs with the seed


@pytest.mark.parametrize('field, value, match', [
    ('static_obstacles', (Polygon(),), r'static_obstacles\[0\]: empty'),
    ('static_obstacles', (Polygon([(0, 0), (1, 1), (2, 2)]),), r'static_obstacles\[0\]'),
    ('static_obstacles', (Polygon([(0, 0), (2, 2), (2, 0), (0, 2)]),), 'invalid polygon'),
    ('static_obstacles', (NAN_POLYGON,), 'finite'),
    ('start', Pose2D(math.nan, 1.0, 0.0), r'start\.x'),
    ('start', Pose2D(12.0, 1.0, 0.0), r'start: must lie inside bounds'),
    ('goal', (1.0, math.inf), r'goal\[1\]'),
    ('bounds', (0.0, 0.0, -1.0, 5.0), 'bounds'),
    ('seed', -1, 'seed: must be an integer >= 0'),
    ('wall_thickness', 0.0, 'wall_thickness'),
    ('time_limit', math.nan, 'time_limit'),
    ('robot', RobotSpec(side=0.0), r'robot\.side'),
    ('robot', RobotSpec(max_v=math.nan), r'robot\.max_v'),
    ('lidar', LidarSpec(noise_std=math.nan), r'lidar\.noise_std'),
    ('lidar', LidarSpec(beams=0), r'lidar\.beams'),
    ('lidar', LidarSpec(range_min=7.0, range_max=6.0), r'lidar\.range_max'),
    ('lidar', LidarSpec(dropout=1.5), r'lidar\.dropout'),
    ('lidar', LidarSpec(mount=Pose2D(0.0, math.nan, 0.0)), r'lidar\.mount\.y'),
])
def test_bad_spec_raises_naming_the_field(field, value, match):
    spec = dataclasses.replace(make_spec(), **{field: value})
    with pytest.raises(ValueError, match=match):
        World(spec)


@pytest.mark.parametrize('shape, motion, match', [
    (Polygon(), MotionSpec(), r'dynamic_obstacles\[0\] \(bad\)\.shape: empty'),
    (circle(0, 0, 0.2), MotionSpec('teleport'), r'motion\.kind'),
    (circle(0, 0, 0.2), MotionSpec(speed=math.nan), r'motion\.speed'),
    (circle(0, 0, 0.2), MotionSpec(speed=-1.0), r'motion\.speed'),
    (circle(0, 0, 0.2), MotionSpec('patrol'), r'motion\.waypoints'),
    (circle(0, 0, 0.2), MotionSpec('keyframes', keyframes=((0, 1, 1), (0, 2, 2)), period=3),
     'strictly increasing'),
    (circle(0, 0, 0.2), MotionSpec('keyframes', keyframes=((0, 1, 1), (1, 2, 2), (2, 3, 1))),
     r'motion\.period'),
    (circle(0, 0, 0.2), MotionSpec('keyframes', keyframes=((0, 1, 1), (4, 2, 2)), period=3),
     r'motion\.period'),
])
def test_bad_moving_obstacle_raises_naming_the_field(shape, motion, match):
    spec = make_spec(dynamic=[DynamicObstacleSpec(shape, 5.0, 5.0, motion, 'bad')])
    with pytest.raises(ValueError, match=match):
        World(spec)


def test_scan_sees_moving_obstacles_where_they_are_now():
    ob = DynamicObstacleSpec(rectangle(0.0, 0.0, 0.2, 2.0), 6.0, 5.0,
                             MotionSpec('bounce', 1.0, math.pi), 'wall')
    world = World(make_spec(dynamic=[ob]))
    assert world.scan().ranges[180] == pytest.approx(3.9)
    world.step(Twist2D(0.0, 0.0), 1.5)
    assert world.scan().ranges[180] == pytest.approx(2.4)


@pytest.mark.parametrize('seed', [3, 4, 5])
def test_random_drives_never_overlap_an_obstacle_before_the_contact(seed):
    rng = np.random.default_rng(seed)
    static = [rectangle(*rng.uniform(2.0, 8.0, 2), *rng.uniform(0.02, 1.2, 2), rng.uniform(0, 3))
              for _ in range(8)]
    dyn = [DynamicObstacleSpec(circle(0.0, 0.0, 0.3), 8.5, 8.5,
                               MotionSpec('bounce', 1.5, rng.uniform(-3, 3)), 'mover')]
    world = World(make_spec(static=static, dynamic=dyn, start=Pose2D(1.0, 1.0, 0.7)))
    for _ in range(100):
        cmd = Twist2D(rng.uniform(0.0, 2.0), rng.uniform(-3.0, 3.0))
        hit = world.step(cmd, rng.choice([0.05, 0.1, 0.3]))
        fp = world.footprint()
        overlap = max(fp.intersection(o).area for o in static)
        if hit:  # (a mover goes on moving after the contact, so only static overlap is bounded)
            assert world.clearance() == 0.0
            assert overlap < 0.3 * CONTACT_TOLERANCE  # side x overlap depth
            break
        mover = world.obstacle_states()[-1].polygon
        assert overlap == 0.0 and not fp.intersects(mover) and world.clearance() > 0.0


def test_time_is_the_correctly_rounded_sum_of_the_steps():
    world = World(make_spec())
    for _ in range(150):
        world.step(Twist2D(0.0, 0.0), 0.1)
    assert world.t == 15.0  # a plain running sum would give 14.999999999999963
    assert world.scan().stamp == 15.0


def test_turning_in_place_next_to_a_wall_stops_when_a_corner_touches():
    # centre 0.16 m from the wall x = 10: the corner reaches it when
    # 0.15 (cos(theta) + sin(theta)) = 0.16
    world = World(make_spec(start=Pose2D(9.84, 5.0, 0.0)))
    while not world.step(Twist2D(0.0, 1.0), 0.1):
        assert world.t < 1.0
    theta = math.asin(0.16 / (0.15 * math.sqrt(2.0))) - math.pi / 4.0
    assert world.pose.theta == pytest.approx(theta, abs=CONTACT_TOLERANCE / 0.2)
    assert (world.pose.x, world.pose.y) == (9.84, 5.0)


def test_head_on_robot_and_mover_meet_halfway():
    ob = DynamicObstacleSpec(rectangle(0.0, 0.0, 0.3, 0.3), 4.3, 5.0,
                             MotionSpec('bounce', 1.0, math.pi), 'oncoming')
    world = World(make_spec(dynamic=[ob]))  # gap 4.3 - 0.15 - 2.15 = 2 m, closing at 2 m/s
    while not world.step(Twist2D(1.0, 0.0), 0.1):
        assert world.t < 2.0
    assert world.pose.x == pytest.approx(3.0, abs=CONTACT_TOLERANCE)
    assert world.t == pytest.approx(1.0)


def test_reversing_into_a_wall_is_a_collision():
    robot = RobotSpec(min_v=-0.5, acc_v=1e9, acc_omega=1e9)
    world = World(make_spec(start=Pose2D(0.5, 5.0, 0.0), robot=robot))
    while not world.step(Twist2D(-1.0, 0.0), 0.1):
        assert world.t < 2.0
    assert world.pose.x == pytest.approx(0.15, abs=CONTACT_TOLERANCE)
