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

"""Sampling planners on hand-made static maps: paths found, collision-free, seeded, bounded."""

from __future__ import annotations

import math

from mld_nav.planner_base import make_planner, RobotLimits
from mld_nav.types import Goal, Pose2D, Scan, StaticMap, Status, Twist2D
import numpy as np
import pytest
import shapely
from shapely.geometry import box

PLANNERS = ('prm', 'rrt', 'rbb', 'gs')
CHORD = 5e-4  # [m] the buffered obstacles' polygonal arcs cut up to 0.3 mm into the circle
LIMITS = RobotLimits()  # paper profile: 0.3 m square, circumradius 0.212 m
EMPTY_SCAN = Scan(np.full(360, np.inf), -math.pi, 2 * math.pi / 360, 0.05, 6.0)


def _walls_with_gaps() -> StaticMap:
    """20 x 20 m: three walls, each with one 0.7 m passage, offset so the path zig-zags."""
    obstacles = []
    for y, gap in ((5.0, 17.0), (10.0, 3.0), (15.0, 12.0)):
        obstacles += [box(0.0, y - 0.15, gap - 0.35, y + 0.15),
                      box(gap + 0.35, y - 0.15, 20.0, y + 0.15)]
    obstacles += [box(7.0, 7.0, 8.0, 8.0), shapely.Point(14.0, 2.5).buffer(0.6),
                  shapely.Polygon([(4, 12), (6, 12), (5, 13.5)])]
    return StaticMap((0.0, 0.0, 20.0, 20.0), tuple(obstacles))


def _clutter() -> StaticMap:
    """15 x 15 m with 40 boxes on a jittered grid (the 'crowded' case)."""
    rng = np.random.default_rng(7)
    obstacles = []
    for i in range(1, 8):
        for j in range(1, 7):
            if len(obstacles) < 40:
                x, y = 2.0 * i + rng.uniform(-0.3, 0.3), 2.0 * j + rng.uniform(-0.3, 0.3)
                obstacles.append(box(x - 0.4, y - 0.4, x + 0.4, y + 0.4))
    return StaticMap((0.0, 0.0, 15.0, 15.0), tuple(obstacles))


MAPS = {'walls_with_gaps': (_walls_with_gaps, (1.0, 1.0), (18.0, 18.0)),
        'clutter': (_clutter, (0.5, 0.5), (14.5, 14.0))}


def _plan(name: str, static_map: StaticMap, start, goal, seed: int = 0, **params):
    planner = make_planner(name, LIMITS, seed=seed, **params)
    planner.reset(Goal(goal[0], goal[1], 0.2), static_map)
    decision = planner.step(EMPTY_SCAN, Pose2D(start[0], start[1], 0.0), Twist2D(), 0.0)
    return planner, decision


def assert_collision_free(path: np.ndarray, static_map: StaticMap, radius: float) -> None:
    """Every segment keeps `radius` from every obstacle and from the walls."""
    line = shapely.LineString(path)
    for obstacle in static_map.obstacles:
        assert line.distance(obstacle) >= radius - CHORD, f'path within {radius} of {obstacle}'
    xmin, ymin, xmax, ymax = static_map.bounds
    assert (path[:, 0] >= xmin + radius).all() and (path[:, 0] <= xmax - radius).all()
    assert (path[:, 1] >= ymin + radius).all() and (path[:, 1] <= ymax - radius).all()


@pytest.mark.parametrize('map_name', sorted(MAPS))
@pytest.mark.parametrize('name', PLANNERS)
def test_finds_a_collision_free_path_for_several_seeds(name, map_name):
    build, start, goal = MAPS[map_name]
    static_map = build()
    for seed in range(3):
        planner, decision = _plan(name, static_map, start, goal, seed)
        assert decision.status is Status.RUNNING, decision.reason
        path = planner.plans[-1].path
        assert path[0] == pytest.approx(start) and path[-1] == pytest.approx(goal)
        # planned against the circumradius plus the margin
        assert_collision_free(path, static_map, LIMITS.radius + planner.config.margin)
        assert decision.cmd.v <= LIMITS.acc_v * LIMITS.control_period + 1e-9


@pytest.mark.parametrize('name', PLANNERS)
def test_same_seed_same_path_other_seed_other_path(name):
    build, start, goal = MAPS['walls_with_gaps']
    paths = [_plan(name, build(), start, goal, seed)[0].plans[-1].path for seed in (5, 5, 6)]
    assert np.array_equal(paths[0], paths[1])
    assert not np.array_equal(paths[0], paths[2])


def test_a_replanning_planner_is_deterministic_after_reset():
    build, start, goal = MAPS['clutter']
    planner, _ = _plan('prm', build(), start, goal, 3)
    first = planner.plans[-1].path
    planner.reset(Goal(goal[0], goal[1], 0.2), build())
    planner.step(EMPTY_SCAN, Pose2D(start[0], start[1], 0.0), Twist2D(), 0.0)
    assert np.array_equal(first, planner.plans[-1].path)


@pytest.mark.parametrize('enclosed', ('goal', 'start'))
@pytest.mark.parametrize('name', PLANNERS)
def test_an_enclosed_goal_or_start_fails_with_a_reason_after_bounded_work(name, enclosed):
    room = (box(8, 8, 12, 8.2), box(8, 11.8, 12, 12), box(8, 8, 8.2, 12), box(11.8, 8, 12, 12))
    static_map = StaticMap((0.0, 0.0, 20.0, 20.0), room)
    inside, outside = (10.0, 10.0), (2.0, 2.0)
    start, goal = (outside, inside) if enclosed == 'goal' else (inside, outside)
    planner, decision = _plan(name, static_map, start, goal, 0,
                              max_samples=2000, rrt_max_iterations=3000)
    assert decision.status is Status.FAILED
    assert decision.cmd == Twist2D(0.0, 0.0)
    assert 'no path' in decision.reason and name in decision.reason
    assert planner.plans[-1].samples <= 3001


@pytest.mark.parametrize('name', PLANNERS)
def test_a_goal_inside_an_obstacle_fails_at_once(name):
    build, start, _ = MAPS['walls_with_gaps']
    _, decision = _plan(name, build(), start, (7.5, 7.5))
    assert decision.status is Status.FAILED
    assert 'goal (7.50, 7.50) is inside an obstacle' in decision.reason


def test_a_start_on_the_planning_margin_steps_off_it():
    static_map = StaticMap((0.0, 0.0, 10.0, 10.0), (box(4.0, 0.0, 4.2, 6.0),))
    start = (4.2 + LIMITS.radius + 0.01, 3.0)  # free for the robot, inside the margin
    planner, decision = _plan('gs', static_map, start, (2.0, 3.0))
    assert decision.status is Status.RUNNING, decision.reason
    path = planner.plans[-1].path
    assert path[0] == pytest.approx(start)
    assert_collision_free(path, static_map, LIMITS.radius)
    assert_collision_free(path[1:], static_map, LIMITS.radius + planner.config.margin)


@pytest.mark.parametrize('name', PLANNERS)
def test_interface_errors_are_decisions_not_exceptions(name):
    planner = make_planner(name, LIMITS)
    assert planner.map_based is True and planner.name == name
    decision = planner.step(EMPTY_SCAN, Pose2D(), Twist2D(), 0.0)
    assert decision.status is Status.FAILED and 'before reset' in decision.reason
    planner.reset(Goal(5.0, 5.0), None)
    decision = planner.step(EMPTY_SCAN, Pose2D(), Twist2D(), 0.0)
    assert decision.status is Status.FAILED and 'static map' in decision.reason
    planner.reset(Goal(5.0, 5.0), StaticMap((0.0, 0.0, 10.0, 10.0), ()))
    decision = planner.step(EMPTY_SCAN, Pose2D(math.nan, 1.0, 0.0), Twist2D(), 0.0)
    assert decision.status is Status.RUNNING and decision.cmd == Twist2D(0.0, 0.0)
    planner.reset(Goal(math.nan, 5.0), StaticMap((0.0, 0.0, 10.0, 10.0), ()))
    decision = planner.step(EMPTY_SCAN, Pose2D(1.0, 1.0, 0.0), Twist2D(), 0.0)
    assert decision.status is Status.FAILED and 'not finite' in decision.reason
    planner.reset(Goal(5.0, 5.0), StaticMap((0.0, 0.0, 0.3, 10.0), ()))
    decision = planner.step(EMPTY_SCAN, Pose2D(0.15, 1.0, 0.0), Twist2D(), 0.0)
    assert decision.status is Status.FAILED and 'no room' in decision.reason


def test_unknown_parameter_or_bad_seed_is_refused_by_name():
    with pytest.raises(ValueError, match='unknown sampling parameter.*samples_n'):
        make_planner('rbb', LIMITS, samples_n=3)
    with pytest.raises(ValueError, match='seed must be an integer >= 0'):
        make_planner('prm', LIMITS, seed=-1)


def test_single_tree_rrt_of_lavalle_1998_also_finds_a_free_path():
    build, start, goal = MAPS['clutter']
    static_map = build()
    planner, decision = _plan('rrt', static_map, start, goal, 1, rrt_bidirectional=False)
    assert decision.status is Status.RUNNING, decision.reason
    path = planner.plans[-1].path
    assert path[0] == pytest.approx(start) and path[-1] == pytest.approx(goal)
    assert_collision_free(path, static_map, LIMITS.radius + planner.config.margin)


def test_planning_happens_in_the_first_step_not_in_reset():
    build, start, goal = MAPS['clutter']
    planner = make_planner('prm', LIMITS, seed=0)
    planner.reset(Goal(goal[0], goal[1], 0.2), build())
    assert planner.plans == []  # reset only stores the goal and the map
    decision = planner.step(EMPTY_SCAN, Pose2D(start[0], start[1], 0.0), Twist2D(), 0.0)
    assert len(planner.plans) == 1 and planner.plans[0].seconds > 0.0
    assert decision.debug.path[0] == pytest.approx(start)
    planner.step(EMPTY_SCAN, Pose2D(start[0], start[1], 0.0), decision.cmd, 0.1)
    assert len(planner.plans) == 1  # no replan on a clear scan
