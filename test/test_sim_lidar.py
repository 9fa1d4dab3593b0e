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

"""Simulated lidar: analytic ranges, LaserScan conventions, mounting, noise and dropout."""

import math

from mld_nav.types import Pose2D, Twist2D
import numpy as np
import pytest
import shapely
from shapely.geometry import LineString
from sim_world.geometry import circle, rectangle, regular_polygon, wall_polygons
from sim_world.spec import DynamicObstacleSpec, LidarSpec, MotionSpec, RobotSpec, WorldSpec
from sim_world.world import World

ROOM = (0.0, 0.0, 10.0, 10.0)


def make_spec(static=(), dynamic=(), start=Pose2D(2.0, 5.0, 0.0), bounds=ROOM, seed=0,
              **lidar):
    lidar.setdefault('noise_std', 0.0)
    lidar.setdefault('range_max', 20.0)
    return WorldSpec('lidar', 'custom', bounds, start, (9.0, 5.0), 0.2, 60.0, RobotSpec(),
                     LidarSpec(**lidar), tuple(static), tuple(dynamic), seed=seed)


def oracle_ranges(world: World) -> np.ndarray:
    """Return the true ranges by shapely: each beam a long line, its nearest intersection."""
    spec, scan = world.spec, world.scan()
    sensor = world.pose.compose(spec.lidar.mount)
    obstacles = list(wall_polygons(spec.bounds, spec.wall_thickness))
    obstacles += list(spec.static_obstacles) + [s.polygon for s in world.obstacle_states()
                                                if s.name.startswith('dyn')]
    everything = shapely.union_all(obstacles).boundary
    out = np.full(len(scan), np.inf)
    for k, a in enumerate(scan.angles + sensor.theta):
        end = (sensor.x + 100.0 * math.cos(a), sensor.y + 100.0 * math.sin(a))
        hit = LineString([(sensor.x, sensor.y), end]).intersection(everything)
        if not hit.is_empty:
            pts = shapely.get_coordinates(hit)
            out[k] = np.hypot(pts[:, 0] - sensor.x, pts[:, 1] - sensor.y).min()
    out[out > spec.lidar.range_max] = np.inf
    return out


def room_range(x: float, y: float, angle: float, bounds=ROOM) -> float:
    c, s = math.cos(angle), math.sin(angle)
    tx = (bounds[2] - x) / c if c > 1e-12 else (bounds[0] - x) / c if c < -1e-12 else math.inf
    ty = (bounds[3] - y) / s if s > 1e-12 else (bounds[1] - y) / s if s < -1e-12 else math.inf
    return min(tx, ty)


def test_ranges_in_an_empty_room_equal_the_analytic_wall_distance():
    world = World(make_spec())
    scan = world.scan()
    expected = [room_range(2.0, 5.0, a) for a in scan.angles]
    assert scan.ranges == pytest.approx(expected, abs=1e-9)
    assert scan.ranges[180] == pytest.approx(8.0)  # beam 180 looks along +x (angle 0)
    assert scan.ranges[0] == pytest.approx(2.0)  # angle_min = -pi looks along -x


def test_range_to_a_circle_is_the_analytic_distance():
    r, n = 0.5, 720
    world = World(make_spec(static=[circle(6.0, 5.0, r, n)]))
    scan = world.scan()
    assert scan.ranges[180] == pytest.approx(4.0 - r, abs=1e-12)  # straight at a vertex
    sag = r * (1.0 - math.cos(math.pi / n))  # polygon vs true circle
    for k in range(176, 185):  # +-4 deg: every beam meets the circle
        a = scan.angles[k]
        b = 4.0 * math.cos(a)
        disc = b * b - (16.0 - r * r)
        assert disc > 0.0
        assert scan.ranges[k] == pytest.approx(b - math.sqrt(disc), abs=sag * 4.0 + 1e-12)


def test_range_to_a_rotated_box_is_the_analytic_distance():
    box = rectangle(6.0, 5.0, 1.0, 1.0, math.pi / 4.0)  # a diamond, corner towards the robot
    world = World(make_spec(static=[box]))
    scan = world.scan()
    assert scan.ranges[180] == pytest.approx(4.0 - math.sqrt(0.5), abs=1e-12)
    # a beam at a small angle a > 0 meets the upper-left face x - y = 1 - sqrt(0.5)
    c = 1.0 - math.sqrt(0.5)
    for k in (181, 182, 185):
        a = scan.angles[k]
        expected = (c - 2.0 + 5.0) / (math.cos(a) - math.sin(a))
        assert scan.ranges[k] == pytest.approx(expected, abs=1e-12)


def test_mount_offset_and_rotation_are_applied():
    mount = Pose2D(0.1, 0.05, math.pi / 2.0)  # looks to the robot's left
    world = World(make_spec(start=Pose2D(2.0, 5.0, 0.0), mount=mount))
    scan = world.scan()
    assert scan.mount == mount
    # sensor at (2.1, 5.05); its angle 0 is world +y, its angle -pi is world -y
    assert scan.ranges[180] == pytest.approx(10.0 - 5.05)
    assert scan.ranges[0] == pytest.approx(5.05)
    expected = [room_range(2.1, 5.05, a + math.pi / 2.0) for a in scan.angles]
    assert scan.ranges == pytest.approx(expected, abs=1e-9)


def test_270_degree_scan_with_1081_beams_matches_the_oracle():
    fov = math.radians(270.0)
    static = [circle(5.0, 7.0, 0.4), rectangle(7.0, 3.0, 1.2, 0.5, 0.4),
              regular_polygon(5, 0.6, 4.0, 2.0, 0.2)]
    spec = make_spec(static=static, start=Pose2D(3.0, 4.5, 0.3), beams=1081, fov=fov,
                     angle_min=-fov / 2.0, mount=Pose2D(0.08, -0.03, 0.1))
    world = World(spec)
    scan = world.scan()
    assert len(scan) == 1081
    assert scan.angle_min == pytest.approx(-fov / 2.0)
    assert scan.angle_increment == pytest.approx(fov / 1080.0)
    assert scan.angles[-1] == pytest.approx(fov / 2.0)
    assert scan.ranges == pytest.approx(oracle_ranges(world), abs=1e-9)


def test_cluttered_world_with_moving_obstacles_matches_the_oracle():
    rng = np.random.default_rng(7)
    static = [circle(*rng.uniform(1.0, 9.0, 2), rng.uniform(0.2, 0.6)) for _ in range(8)]
    static = [p for p in static if p.distance(shapely.Point(5.0, 5.0)) > 0.4]
    u_trap = shapely.Polygon([(7, 7), (9, 7), (9, 9), (7, 9), (7, 8.8), (8.8, 8.8), (8.8, 7.2),
                              (7, 7.2)])
    dyn = [DynamicObstacleSpec(rectangle(0, 0, 0.6, 0.3, 0.5), 3.0, 5.0,
                               MotionSpec('bounce', 0.5, 1.0), 'dyn_a')]
    world = World(make_spec(static=static + [u_trap], dynamic=dyn, start=Pose2D(5, 5, 1.0)))
    world.step(Twist2D(0.0, 0.0), 0.3)
    assert world.scan().ranges == pytest.approx(oracle_ranges(world), abs=1e-9)


def test_beams_are_ordered_counter_clockwise():
    left = circle(2.0, 7.0, 0.3)  # at +90 deg from a robot facing +x
    world = World(make_spec(static=[left], range_max=3.0))
    ranges = world.scan().ranges
    k_left = int(np.argmin(ranges))
    assert k_left == 270  # angle_min + 270 * 1 deg = +90 deg
    right = World(make_spec(static=[circle(2.0, 3.0, 0.3)], range_max=3.0)).scan().ranges
    assert int(np.argmin(right)) == 90


def test_no_return_reads_plus_inf():
    spec = make_spec(bounds=(-50.0, -50.0, 50.0, 50.0), start=Pose2D(0.0, 0.0, 0.0),
                     range_max=6.0, static=[circle(5.0, 0.0, 0.5)])
    ranges = World(spec).scan().ranges
    assert ranges[180] == pytest.approx(4.5)
    assert np.isposinf(ranges[:170]).all() and np.isposinf(ranges[191:]).all()


def test_below_range_min_reads_range_min():
    spec = make_spec(static=[rectangle(2.6, 5.0, 0.2, 2.0)], range_min=0.6)  # face at 0.5 m
    ranges = World(spec).scan().ranges
    assert ranges[180] == 0.6
    assert ranges[0] == pytest.approx(2.0)


def test_noise_has_the_configured_standard_deviation():
    sigma = 0.05
    world = World(make_spec(noise_std=sigma, seed=3))
    truth = np.array([room_range(2.0, 5.0, a) for a in world.scan().angles])
    errors = np.concatenate([world.scan().ranges - truth for _ in range(60)])
    assert abs(errors.mean()) < 0.003
    assert errors.std() == pytest.approx(sigma, rel=0.03)


def test_dropout_fraction_is_the_configured_probability():
    world = World(make_spec(dropout=0.2, seed=5))
    drops = np.concatenate([np.isposinf(world.scan().ranges) for _ in range(60)])
    assert drops.mean() == pytest.approx(0.2, abs=0.01)


def test_scan_stamp_and_geometry_follow_the_spec():
    world = World(make_spec(beams=90))
    world.step(Twist2D(0.0, 0.0), 0.25)
    scan = world.scan()
    assert scan.stamp == pytest.approx(0.25)
    assert scan.angle_increment == pytest.approx(2.0 * math.pi / 90)
    assert scan.range_max == 20.0 and scan.range_min == 0.05


@pytest.mark.parametrize('seed', [0, 1, 2, 3])
def test_random_worlds_and_sensors_match_the_oracle(seed):
    rng = np.random.default_rng(100 + seed)
    boxes = [rectangle(*rng.uniform(1.0, 9.0, 2), *rng.uniform(0.05, 1.5, 2), rng.uniform(0, 3))
             for _ in range(6)]
    ngons = [regular_polygon(int(rng.integers(3, 9)), rng.uniform(0.1, 0.6),
                             *rng.uniform(1.0, 9.0, 2), rng.uniform(0, 3)) for _ in range(6)]
    static = boxes + ngons
    blocked = shapely.union_all(static)
    while True:
        x, y, th = *rng.uniform(0.5, 9.5, 2), rng.uniform(-3.0, 3.0)
        if blocked.distance(shapely.Point(x, y)) > 0.3:
            break
    fov = float(rng.choice([2.0 * math.pi, math.radians(270.0), math.radians(90.0)]))
    beams = int(rng.choice([90, 360, 541]))
    spec = make_spec(static=static, start=Pose2D(x, y, th), beams=beams, fov=fov,
                     angle_min=float(rng.uniform(-math.pi, 0.0)),
                     range_max=float(rng.uniform(2.0, 8.0)),
                     mount=Pose2D(*rng.uniform(-0.1, 0.1, 2), rng.uniform(-1, 1)))
    world = World(spec)
    assert world.scan().ranges == pytest.approx(oracle_ranges(world), abs=1e-9)
