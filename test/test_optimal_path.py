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

"""Optimal path length: analytic cases, a fine-grid search, unreachable goals and the table CLI."""

from __future__ import annotations

import math

from mld_nav.types import Pose2D
import numpy as np
import pytest
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
import shapely
from shapely import affinity
from shapely.geometry import box, LineString, Point
from sim_world.optimal import main, optimal_path, shortest_path
from sim_world.scenario import load_scenario
from sim_world.spec import LidarSpec, RobotSpec, WorldSpec

R = RobotSpec().circumradius  # 0.212 m


def world(obstacles, start=(1.0, 5.0), goal=(9.0, 5.0), bounds=(0.0, 0.0, 10.0, 10.0)):
    return WorldSpec(name='t', category='custom', bounds=bounds, start=Pose2D(*start),
                     goal=goal, goal_tolerance=0.3, time_limit=60.0, robot=RobotSpec(),
                     lidar=LidarSpec(), static_obstacles=tuple(obstacles), dynamic_obstacles=())


def clearance(spec, path) -> float:
    segs = shapely.linestrings([[a, b] for a, b in zip(path[:-1], path[1:])])
    return float(shapely.distance(segs[:, None], list(spec.static_obstacles)).min())


def test_empty_world_is_the_straight_line():
    length, path = optimal_path(world([]))
    assert length == pytest.approx(8.0, abs=1e-12)
    assert path == [(1.0, 5.0), (9.0, 5.0)]


def test_around_a_disc_matches_the_analytic_length():
    radius = 1.0
    disc = Point(5.0, 5.0).buffer(radius, quad_segs=32)
    rho, d = radius + R, 4.0  # inflated radius; centre to start and to goal
    exact = 2.0 * math.sqrt(d * d - rho * rho) + rho * (math.pi - 2.0 * math.acos(rho / d))
    length, path = optimal_path(world([disc]))
    assert exact <= length <= exact * 1.01
    assert clearance(world([disc]), path) >= R


def test_through_the_gap_of_a_wall():
    wall = [box(4.9, 0.0, 5.1, 6.0), box(4.9, 6.8, 5.1, 10.0)]  # a 0.8 m passage at y 6..6.8
    spec = world(wall, start=(1.0, 2.0), goal=(9.0, 2.0))
    length, path = optimal_path(spec)
    crossing = LineString(path).intersection(LineString([(5.0, 0.0), (5.0, 10.0)]))
    assert 6.0 + R <= crossing.y <= 6.8 - R
    # via the two inflated corners at (4.9 .. 5.1, 6.0): at least the two straight legs to (5, 6.2)
    assert length >= 2 * math.hypot(4.0, 4.0 + R) and clearance(spec, path) >= R


def test_unreachable_goal_and_blocked_start_give_inf():
    wall = box(4.9, 0.0, 5.1, 10.0)
    assert optimal_path(world([wall])) == (math.inf, [])
    assert optimal_path(world([Point(1.0, 5.0).buffer(0.5)])) == (math.inf, [])
    slot = [box(4.9, 0.0, 5.1, 4.8), box(4.9, 5.2, 5.1, 10.0)]  # 0.4 m < the robot's 0.42 m
    assert optimal_path(world(slot))[0] == math.inf


def test_goal_next_to_a_wall_of_the_bounds():
    length, _ = shortest_path((0, 0, 10, 10), [], R, (R + 0.01, R + 0.01), (9.0, R + 0.01))
    assert length == pytest.approx(9.0 - R - 0.01)
    assert shortest_path((0, 0, 10, 10), [], R, (0.1, 5.0), (9.0, 5.0)) == (math.inf, [])


def grid_length(spec, h: float = 0.05) -> float:
    """Shortest path on a 16-connected grid of free cell centres (exact clearance > r)."""
    xmin, ymin, xmax, ymax = spec.bounds
    xs, ys = np.arange(xmin + h / 2, xmax, h), np.arange(ymin + h / 2, ymax, h)
    gx, gy = np.meshgrid(xs, ys, indexing='ij')
    union = shapely.union_all(list(spec.static_obstacles))
    wall = np.minimum.reduce([gx - xmin, xmax - gx, gy - ymin, ymax - gy])
    free = (shapely.distance(union, shapely.points(gx.ravel(), gy.ravel())).reshape(gx.shape)
            > R) & (wall > R)
    n, m = free.shape
    ids = np.arange(n * m).reshape(n, m)

    def window(arr, di, dj, oi=0, oj=0):  # arr at (i + oi, j + oj) for every start cell (i, j)
        i0, i1, j0, j1 = max(0, -di), n - max(0, di), max(0, -dj), m - max(0, dj)
        return arr[i0 + oi:i1 + oi, j0 + oj:j1 + oj]

    rows, cols, w = [], [], []
    for di, dj in ((1, 0), (0, 1), (1, 1), (1, -1), (2, 1), (1, 2), (2, -1), (1, -2)):
        ok = window(free, di, dj) & window(free, di, dj, di, dj)
        sj = 1 if dj > 0 else -1
        beside = {2: [(1, 0), (1, sj)], 1: [(0, sj), (1, sj)]}[abs(di)] if \
            abs(di) + abs(dj) == 3 else []
        for oi, oj in beside:  # a knight move also needs the two cells it passes between
            ok &= window(free, di, dj, oi, oj)
        ia, ib = window(ids, di, dj)[ok], window(ids, di, dj, di, dj)[ok]
        rows.append(ia), cols.append(ib), w.append(np.full(len(ia), h * math.hypot(di, dj)))
    g = coo_matrix((np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))),
                   shape=(n * m, n * m)).tocsr()

    def cell(x, y):
        return int(ids[int((x - xmin) / h), int((y - ymin) / h)])

    dist = dijkstra(g, directed=False, indices=cell(spec.start.x, spec.start.y))
    return float(dist[cell(*spec.goal)])


def _random_field(seed: int):
    rng = np.random.default_rng(seed)
    obstacles = []
    while len(obstacles) < 8:
        x, y = rng.uniform(2.0, 8.0, 2)
        shape = (Point(x, y).buffer(rng.uniform(0.3, 0.7), quad_segs=6) if rng.random() < 0.5
                 else affinity.rotate(box(x - 0.6, y - 0.25, x + 0.6, y + 0.25),
                                      rng.uniform(0, 180)))
        if shape.distance(Point(1.0, 1.0)) > 0.6 and shape.distance(Point(9.0, 9.0)) > 0.6:
            obstacles.append(shape)
    return world(obstacles, start=(1.0, 1.0), goal=(9.0, 9.0))


@pytest.mark.parametrize('make', [
    lambda: _random_field(1), lambda: _random_field(2),
    lambda: load_scenario('concave_4').instantiate(0),
    lambda: load_scenario('maze_4').instantiate(0),
    lambda: load_scenario('maze_2').instantiate(0),  # collinear walls: vertex-grazing segments
], ids=['field_1', 'field_2', 'concave_4', 'maze_4', 'maze_2'])
def test_agrees_with_a_fine_grid_search(make):
    spec = make()
    length, path = optimal_path(spec)
    grid = grid_length(spec)
    # the grid is longer by its discretisation (16-connected: <= 2.7 %), the visibility graph by
    # its slightly fatter inflation (g = 0.251 m instead of 0.212 m)
    assert 0.99 * length <= grid <= 1.03 * length, (length, grid)
    assert clearance(spec, path) >= R - 1e-9


def test_main_prints_the_table(capsys):
    assert main(['convex_1', 'maze_4', '--seeds', '3']) == 0
    rows = [r for r in capsys.readouterr().out.splitlines() if r.startswith('| convex_1')
            or r.startswith('| maze_4')]
    assert len(rows) == 2
    cells = [c.strip() for c in rows[0].strip('|').split('|')]
    seed0 = optimal_path(load_scenario('convex_1').instantiate(0))[0]
    assert float(cells[1]) == pytest.approx(seed0, abs=0.006)
    assert float(cells[3]) == pytest.approx(math.hypot(10.65 - 1.5, 10.65 - 1.5), abs=0.006)
    assert cells[4] == '13.12' and cells[5] == '3/3'


def test_main_reports_a_bad_scenario(capsys):
    assert main(['no_such_world', '--seeds', '1']) == 1
    assert 'no_such_world: no such scenario' in capsys.readouterr().err


# the lead's report: MLD drove 13.02 m in convex_1 seed 0 where optimal said 13.11 m. The run
# stops on entering the 0.3 m goal disc, the optimum goes to the goal point. Its trajectory
# (simplified to 1 cm):
MLD_CONVEX_1 = [
    (1.5, 1.5), (1.626, 1.629), (1.781, 1.849), (2.048, 2.364), (2.379, 3.072), (2.675, 3.587),
    (3.052, 4.341), (3.24, 4.639), (3.38, 4.801), (4.993, 6.228), (5.291, 6.459),
    (5.696, 6.742), (5.861, 6.884), (6.141, 7.242), (6.54, 7.707), (7.167, 8.587),
    (7.373, 8.83), (7.554, 9.015), (7.838, 9.219), (8.241, 9.448), (10.407, 10.532)]


def test_optimal_is_no_longer_than_a_known_feasible_path():
    spec = load_scenario('convex_1').instantiate(0)
    feasible = LineString(MLD_CONVEX_1)
    assert clearance(spec, MLD_CONVEX_1) > 0.39  # far more than the 0.251 m inflation
    end = MLD_CONVEX_1[-1]
    assert math.dist(end, spec.goal) <= spec.goal_tolerance
    to_end, _ = shortest_path(spec.bounds, spec.static_obstacles, R, MLD_CONVEX_1[0], end)
    assert to_end <= feasible.length
    to_disc, path = optimal_path(spec, to_tolerance=True)
    assert to_disc <= feasible.length < optimal_path(spec)[0]
    assert math.dist(path[-1], spec.goal) == pytest.approx(spec.goal_tolerance)
    assert to_disc == pytest.approx(optimal_path(spec)[0] - spec.goal_tolerance)


def test_to_tolerance_when_the_start_is_already_close():
    spec = world([], start=(8.8, 5.0), goal=(9.0, 5.0))
    assert optimal_path(spec, to_tolerance=True) == (0.0, [(8.8, 5.0)])
