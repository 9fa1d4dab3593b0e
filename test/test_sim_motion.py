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

"""Moving obstacles: bounce reflections, patrol order, bounded random walk, periodic keyframes."""

import math

from mld_nav.types import Pose2D, Twist2D
import numpy as np
import pytest
import shapely
from shapely import affinity
from sim_world.geometry import circle, rectangle
from sim_world.motion import RANDOM_WALK_TICK
from sim_world.spec import DynamicObstacleSpec, LidarSpec, MotionSpec, RobotSpec, WorldSpec
from sim_world.world import World


def make_spec(dynamic, static=(), bounds=(0.0, 0.0, 10.0, 10.0), seed=0,
              start=Pose2D(0.5, 0.5, 0.0), lidar=None):
    return WorldSpec('motion', 'custom', bounds, start, (9.0, 9.0), 0.2, 60.0, RobotSpec(),
                     lidar or LidarSpec(noise_std=0.0), tuple(static), tuple(dynamic),
                     seed=seed)


def square_obstacle(x, y, motion, side=0.2, name='ob'):
    return DynamicObstacleSpec(rectangle(0.0, 0.0, side, side), x, y, motion, name)


def state(world, name='ob'):
    return next(s for s in world.obstacle_states() if s.name == name)


def origin(world, name='ob'):
    """Return the position of the obstacle's local origin, its square's centre."""
    c = state(world, name).polygon.centroid
    return c.x, c.y


def run(world, seconds, dt=0.1):
    for _ in range(int(round(seconds / dt))):
        world.step(Twist2D(0.0, 0.0), dt)


def test_bounce_off_a_wall_mirrors_the_angle():
    speed, h = 1.0, math.radians(30.0)
    world = World(make_spec([square_obstacle(5.0, 5.0, MotionSpec('bounce', speed, h))]))
    # the right edge (x + 0.1) meets the wall x = 10 after (9.9 - 5) / cos(30 deg) s
    t_hit = 4.9 / (speed * math.cos(h))
    run(world, 7.0)
    s = state(world)
    assert (s.vx, s.vy) == pytest.approx((-speed * math.cos(h), speed * math.sin(h)), abs=1e-12)
    x, y = origin(world)
    assert x == pytest.approx(9.9 - speed * math.cos(h) * (7.0 - t_hit), abs=1e-9)
    assert y == pytest.approx(5.0 + speed * math.sin(h) * 7.0, abs=1e-9)


def test_bounce_off_a_slanted_obstacle_face():
    diamond = rectangle(6.0, 5.0, 2.0, 2.0, math.pi / 4.0)  # faces at 45 deg
    ob = square_obstacle(2.0, 5.5, MotionSpec('bounce', 1.0, 0.0))  # meets the upper-left face
    world = World(make_spec([ob], static=[diamond]))
    run(world, 4.0)
    s = state(world)
    # (1, 0) mirrored about the face normal (-1, 1)/sqrt(2) is (0, 1)
    assert (s.vx, s.vy) == pytest.approx((0.0, 1.0), abs=1e-12)
    assert not s.polygon.intersection(diamond).area > 1e-12


def test_bounce_stays_inside_a_u_trap_without_tunnelling():
    u_trap = shapely.Polygon([(3, 3), (7, 3), (7, 7), (3, 7), (3, 6.8), (6.8, 6.8), (6.8, 3.2),
                              (3, 3.2)])
    ob = square_obstacle(5.0, 5.0, MotionSpec('bounce', 2.0, 0.3), side=0.3)
    world = World(make_spec([ob], static=[u_trap], start=Pose2D(1.0, 1.0, 0.0)))
    for _ in range(300):
        world.step(Twist2D(0.0, 0.0), 0.1)
        poly = state(world).polygon
        assert poly.intersection(u_trap).area < 1e-9
        assert shapely.box(0.0, 0.0, 10.0, 10.0).contains(poly)


def test_moving_obstacles_pass_through_each_other():
    a = square_obstacle(3.0, 5.0, MotionSpec('bounce', 1.0, 0.0), name='a')
    b = square_obstacle(7.0, 5.0, MotionSpec('bounce', 1.0, math.pi), name='b')
    world = World(make_spec([a, b]))
    run(world, 3.0)
    assert origin(world, 'a') == pytest.approx((6.0, 5.0))
    assert origin(world, 'b') == pytest.approx((4.0, 5.0))


def test_patrol_visits_its_waypoints_in_order_and_loops():
    m = MotionSpec('patrol', 1.0, waypoints=((4.0, 1.0), (4.0, 5.0)), loop=True)
    world = World(make_spec([square_obstacle(1.0, 1.0, m)], start=Pose2D(8.0, 8.0, 0.0)))
    checkpoints = {3.0: (4.0, 1.0), 5.0: (4.0, 3.0), 7.0: (4.0, 5.0), 12.0: (1.0, 1.0),
                   15.0: (4.0, 1.0)}  # the return leg (4, 5) -> (1, 1) is 5 m long
    for t_check, xy in checkpoints.items():
        run(world, t_check - world.t)
        assert origin(world) == pytest.approx(xy, abs=1e-9)
    run(world, 0.5)
    s = state(world)
    assert (s.vx, s.vy) == pytest.approx((0.0, 1.0))  # second leg again, going +y


def test_patrol_without_loop_goes_back_along_its_route():
    m = MotionSpec('patrol', 0.5, waypoints=((3.0, 1.0), (3.0, 2.0)), loop=False)
    world = World(make_spec([square_obstacle(1.0, 1.0, m)], start=Pose2D(8.0, 8.0, 0.0)))
    for t_check, xy in {4.0: (3.0, 1.0), 6.0: (3.0, 2.0), 8.0: (3.0, 1.0),
                        12.0: (1.0, 1.0), 16.0: (3.0, 1.0)}.items():
        run(world, t_check - world.t)
        assert origin(world) == pytest.approx(xy, abs=1e-9)


def test_random_walk_turns_within_its_bound_and_stays_in_bounds():
    turn = 0.8
    m = MotionSpec('random_walk', 1.0, 0.3, turn_rate=turn)
    world = World(make_spec([square_obstacle(50.0, 50.0, m)], bounds=(0, 0, 100, 100)))
    headings = []
    for _ in range(200):
        world.step(Twist2D(0.0, 0.0), RANDOM_WALK_TICK)
        s = state(world)
        headings.append(math.atan2(s.vy, s.vx))
        assert math.hypot(s.vx, s.vy) == pytest.approx(1.0)
    turns = np.abs(np.angle(np.exp(1j * np.diff(headings))))
    assert turns.max() <= turn * RANDOM_WALK_TICK + 1e-12
    assert turns.max() > 0.8 * turn * RANDOM_WALK_TICK  # it does turn
    small = World(make_spec([square_obstacle(2.0, 2.0, MotionSpec('random_walk', 2.0, 1.0))],
                            bounds=(0, 0, 4, 4), start=Pose2D(3.5, 3.5, 0.0)))
    for _ in range(300):
        small.step(Twist2D(0.0, 0.0), 0.1)
        assert shapely.box(0.0, 0.0, 4.0, 4.0).contains(state(small).polygon)


def test_keyframes_pass_through_each_keyframe_and_repeat():
    kf = ((0.0, 2.0, 2.0), (2.0, 6.0, 2.0), (5.0, 6.0, 6.0), (7.0, 3.0, 5.0))
    world = World(make_spec([square_obstacle(0.0, 0.0, MotionSpec('keyframes', keyframes=kf,
                                                                  period=9.0))],
                            start=Pose2D(9.0, 9.0, 0.0)))
    assert origin(world) == pytest.approx((2.0, 2.0), abs=1e-9)
    for lap in range(2):
        for t, x, y in kf:
            run(world, lap * 9.0 + t - world.t)
            assert origin(world) == pytest.approx((x, y), abs=1e-9)
    run(world, 18.0 - world.t)
    assert origin(world) == pytest.approx((2.0, 2.0), abs=1e-9)


def test_keyframes_closed_by_the_last_keyframe_when_period_is_zero():
    kf = ((0.0, 2.0, 2.0), (2.0, 6.0, 2.0), (4.0, 4.0, 5.0), (6.0, 2.0, 2.0))
    world = World(make_spec([square_obstacle(0.0, 0.0, MotionSpec('keyframes', keyframes=kf))],
                            start=Pose2D(9.0, 9.0, 0.0)))
    run(world, 8.0)  # 6 s period: 8 s is keyframe 1 again
    assert origin(world) == pytest.approx((6.0, 2.0), abs=1e-9)


def test_static_kind_never_moves_and_is_not_dynamic():
    world = World(make_spec([square_obstacle(5.0, 5.0, MotionSpec('static', 1.0, 0.5))]))
    run(world, 3.0)
    s = state(world)
    assert origin(world) == pytest.approx((5.0, 5.0))
    assert (s.vx, s.vy, s.dynamic) == (0.0, 0.0, False)


def test_noise_settings_do_not_change_the_random_walks():
    ob = [square_obstacle(5.0, 5.0, MotionSpec('random_walk', 1.0, 0.2, turn_rate=2.0))]
    quiet = World(make_spec(ob, seed=4, lidar=LidarSpec(noise_std=0.0)))
    noisy = World(make_spec(ob, seed=4, lidar=LidarSpec(noise_std=0.1, dropout=0.3)))
    for _ in range(50):
        quiet.step(Twist2D(0.0, 0.0), 0.1)
        noisy.scan()
        noisy.step(Twist2D(0.0, 0.0), 0.1)
    assert origin(quiet) == origin(noisy)
    other = World(make_spec(ob, seed=5))
    run(other, 5.0)
    assert origin(other) != origin(quiet)


def test_obstacle_states_list_static_then_moving_obstacles():
    static = (circle(8.0, 8.0, 0.5),)
    world = World(make_spec([square_obstacle(5.0, 5.0, MotionSpec('bounce', 0.5, 0.0))],
                            static=static))
    states = world.obstacle_states()
    assert [s.name for s in states] == ['static_0', 'ob']
    assert states[0].dynamic is False and states[0].polygon.equals(static[0])
    assert states[1].dynamic is True and (states[1].vx, states[1].vy) == (0.5, 0.0)
    assert world.static_map().bounds == (0.0, 0.0, 10.0, 10.0)
    assert world.static_map().obstacles == static


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_bouncers_never_enter_static_obstacles_in_random_worlds(seed):
    rng = np.random.default_rng(seed)
    static = [rectangle(*rng.uniform(1.5, 8.5, 2), *rng.uniform(0.3, 1.5, 2), rng.uniform(0, 3))
              for _ in range(6)] + [circle(*rng.uniform(1.5, 8.5, 2), 0.4) for _ in range(4)]
    blocked = shapely.union_all(static)
    dyn = []
    while len(dyn) < 6:
        x, y = rng.uniform(0.5, 9.5, 2)
        shape = rectangle(0.0, 0.0, *rng.uniform(0.1, 0.5, 2), rng.uniform(0, 3))
        if not affinity.translate(shape, x, y).buffer(0.01).intersects(blocked):
            kind = 'bounce' if len(dyn) % 2 else 'random_walk'
            motion = MotionSpec(kind, rng.uniform(0.5, 2.0), rng.uniform(-3, 3), turn_rate=3.0)
            dyn.append(DynamicObstacleSpec(shape, x, y, motion, f'm{len(dyn)}'))
    world = World(make_spec(dyn, static=static, seed=seed, start=Pose2D(0.3, 0.3, 0.0)))
    arena = shapely.box(0.0, 0.0, 10.0, 10.0)
    for _ in range(150):
        world.step(Twist2D(0.0, 0.0), 0.1)
        for s in world.obstacle_states()[len(static):]:
            assert s.polygon.intersection(blocked).area < 1e-9, s.name
            assert arena.buffer(1e-9).contains(s.polygon), s.name


def test_patrol_whose_route_is_a_single_point_stands_still():
    for loop in (True, False):
        m = MotionSpec('patrol', 1.0, waypoints=((5.0, 5.0),), loop=loop)
        world = World(make_spec([square_obstacle(5.0, 5.0, m)]))
        run(world, 1.0)
        s = state(world)
        assert origin(world) == pytest.approx((5.0, 5.0))
        assert (s.vx, s.vy) == (0.0, 0.0)


def test_two_keyframes_with_a_longer_period_loop_through_both():
    kf = ((0.0, 3.0, 3.0), (2.0, 6.0, 3.0))
    m = MotionSpec('keyframes', keyframes=kf, period=5.0)
    world = World(make_spec([square_obstacle(3.0, 3.0, m)], start=Pose2D(9.0, 9.0, 0.0)))
    run(world, 2.0)
    assert origin(world) == pytest.approx((6.0, 3.0), abs=1e-9)
    run(world, 3.0)
    assert origin(world) == pytest.approx((3.0, 3.0), abs=1e-9)
