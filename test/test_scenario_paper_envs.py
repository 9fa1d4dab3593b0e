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

"""The paper's 20 environments: valid for every seed 0..99, varied, and near Table 1's lengths."""

from __future__ import annotations

import math

import pytest
import shapely
from shapely import affinity
from sim_world.optimal import optimal_path, reachable
from sim_world.scenario import (load_scenario, PAPER_ENVIRONMENTS, PAPER_OPTIMAL_LENGTH,
                                SCENARIO_DIR)

SEEDS = range(100)
KEEP_CLEAR = 1.5  # [m] moving obstacles start this far from start and goal
MARGIN = 0.1  # [m] start/goal clearance beyond the circumradius


@pytest.fixture(scope='module')
def scenarios():
    return {name: load_scenario(name) for name in PAPER_ENVIRONMENTS}


def test_the_twenty_files_exist_in_table_order():
    assert PAPER_ENVIRONMENTS[:4] == ('convex_1', 'convex_2', 'convex_3', 'convex_4')
    assert PAPER_ENVIRONMENTS[-1] == 'mix_4' and len(PAPER_ENVIRONMENTS) == 20
    files = {p.stem for p in SCENARIO_DIR.glob('*.yaml')}
    assert set(PAPER_ENVIRONMENTS) <= files


def _check_world(spec, name: str, seed: int) -> None:
    where = f'{name} seed {seed}'
    r = spec.robot.circumradius
    statics = list(spec.static_obstacles)
    xmin, ymin, xmax, ymax = spec.bounds
    for x, y in ((spec.start.x, spec.start.y), spec.goal):
        assert min(x - xmin, xmax - x, y - ymin, ymax - y) >= r + MARGIN, where
        assert shapely.distance(shapely.points(x, y), statics).min() >= r + MARGIN, where
    assert reachable(spec.bounds, statics, r, (spec.start.x, spec.start.y), spec.goal), where
    ends = shapely.points([(spec.start.x, spec.start.y), spec.goal])
    box = shapely.box(*spec.bounds)
    for d in spec.dynamic_obstacles:
        poly = affinity.translate(d.shape, d.x, d.y)
        assert shapely.distance(poly, ends).min() >= KEEP_CLEAR, (where, d.name)
        assert box.contains(poly) and not shapely.intersects(poly, statics).any(), where
        if d.motion.kind != 'static':
            assert 0.2 <= d.motion.speed <= min(1.5, spec.robot.max_v), (where, d.name)


@pytest.mark.parametrize('name', PAPER_ENVIRONMENTS)
def test_every_seed_gives_a_valid_solvable_world(scenarios, name):
    sc = scenarios[name]
    assert sc.name == name and sc.category == name.split('_')[0]
    counts = set()
    for seed in SEEDS:
        spec = sc.instantiate(seed)
        _check_world(spec, name, seed)
        counts.add((len(spec.static_obstacles), len(spec.dynamic_obstacles)))
    n_moving = {m for _, m in counts}
    if name == 'mix_4':  # the paper's showcase: 25 static and 25 moving obstacles
        assert counts == {(25, 25)}
    else:
        assert min(n_moving) >= 3 and max(n_moving) <= 12


@pytest.mark.parametrize('name', PAPER_ENVIRONMENTS)
def test_optimal_path_is_a_collision_free_witness(scenarios, name):
    for seed in (0, 1):
        spec = scenarios[name].instantiate(seed)
        length, path = optimal_path(spec)
        assert path[0] == (spec.start.x, spec.start.y) and path[-1] == spec.goal
        segs = shapely.linestrings([[a, b] for a, b in zip(path[:-1], path[1:])])
        r = spec.robot.circumradius
        clearance = shapely.distance(segs[:, None], list(spec.static_obstacles)).min()
        assert clearance >= r - 1e-6, (name, seed, clearance)
        inner = shapely.box(*spec.bounds).buffer(-r + 1e-6)
        assert shapely.covers(inner, segs).all(), (name, seed)
        assert length == pytest.approx(sum(shapely.length(segs)))
        assert spec.time_limit >= 3.0 * length / 1.0 + 10.0, (name, spec.time_limit, length)


@pytest.mark.parametrize('name', PAPER_ENVIRONMENTS)
def test_optimal_length_near_the_papers_table_1(scenarios, name):
    length, _ = optimal_path(scenarios[name].instantiate(0))
    assert length == pytest.approx(PAPER_OPTIMAL_LENGTH[name], rel=0.05)


def test_showcase_is_the_papers_fig_7_setting(scenarios):
    sc = scenarios['mix_4']
    assert (sc.start.x, sc.start.y) == (0.0, 0.0) and sc.goal == (15.0, 15.0)
    length, _ = optimal_path(sc.instantiate(0))
    assert math.hypot(15, 15) < length < PAPER_OPTIMAL_LENGTH['mix_4'] * 1.05


def test_all_motion_models_and_shape_kinds_are_used(scenarios):
    kinds = {d.motion['kind'] for sc in scenarios.values() for d in sc.dynamic}
    assert {'bounce', 'patrol', 'random_walk', 'keyframes'} <= kinds
    speeds = [d.motion.speed for name in PAPER_ENVIRONMENTS
              for d in scenarios[name].instantiate(0).dynamic_obstacles]
    assert min(speeds) >= 0.2 and max(speeds) <= 1.5 and max(speeds) > 1.0
