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

"""Scenario.instantiate: determinism, what the randomisation block re-draws, and its bounds."""

from __future__ import annotations

import dataclasses
import math

import pytest
import shapely
from shapely import affinity
from sim_world.scenario import load_scenario, SCENARIO_DIR, scenario_path
from sim_world.spec import WorldSpec

EXAMPLE = SCENARIO_DIR / 'example_annotated.yaml'


def fingerprint(spec: WorldSpec) -> tuple:
    """Every field of a WorldSpec, polygons as exact WKB bytes: equal iff bit-for-bit equal."""
    out = []
    for f in dataclasses.fields(spec):
        v = getattr(spec, f.name)
        if f.name == 'static_obstacles':
            v = tuple(shapely.to_wkb(p) for p in v)
        elif f.name == 'dynamic_obstacles':
            v = tuple((shapely.to_wkb(d.shape), d.x, d.y, d.motion, d.name) for d in v)
        out.append((f.name, v))
    return tuple(out)


@pytest.fixture(scope='module')
def example():
    return load_scenario(EXAMPLE)


def test_same_file_same_seed_same_world_bit_for_bit(example):
    again = load_scenario(str(EXAMPLE))
    for seed in (0, 7, 123456789):
        assert fingerprint(example.instantiate(seed)) == fingerprint(again.instantiate(seed))


def test_different_seeds_differ(example):
    a, b = example.instantiate(1), example.instantiate(2)
    assert fingerprint(a) != fingerprint(b)
    assert a.seed == 1 and b.seed == 2


def test_fixed_obstacles_never_move_and_others_stay_in_their_jitter_range(example):
    nominal = [s.polygon for s in example.static]
    for seed in range(20):
        spec = example.instantiate(seed)
        for item, poly in zip(example.static, spec.static_obstacles):
            if item.fixed:
                assert shapely.to_wkb(poly) == shapely.to_wkb(item.polygon)
            else:  # shifted by U(-0.3, 0.3) per axis, turned about its centroid (area kept)
                d = poly.centroid.distance(item.polygon.centroid)
                assert d <= 0.3 * math.sqrt(2) + 1e-9
                assert poly.area == pytest.approx(item.polygon.area, rel=1e-9)
        extras = spec.static_obstacles[len(nominal):]
        assert 1 <= len(extras) <= 3


def test_moving_obstacles_drawn_within_their_ranges(example):
    speeds = set()
    for seed in range(20):
        spec = example.instantiate(seed)
        movers = {d.name: d for d in spec.dynamic_obstacles}
        assert 1 <= len(movers) - 7 <= 2  # seven from the file, one or two extra
        b = movers['bouncer'].motion
        assert b.kind == 'bounce' and 0.3 <= b.speed <= 1.0
        speeds.add(b.speed)
        assert movers['wanderer'].motion.speed == 0.5
        assert movers['wanderer'].motion.turn_rate == 0.8
        assert abs(movers['wanderer'].x - 10.5) <= 0.5 and abs(movers['wanderer'].y - 1.5) <= 0.5
        g = movers['guard']  # patrol: starts at the first waypoint, the path shifts as a whole
        assert len(g.motion.waypoints) == 1
        (wx, wy), = g.motion.waypoints
        assert (wx - g.x, wy - g.y) == pytest.approx((4.5, 0.0))
        o = movers['orbiter'].motion
        assert (movers['orbiter'].x, movers['orbiter'].y) == o.keyframes[0][1:]
        assert o.period == 12 and [k[0] for k in o.keyframes] == [0, 4, 8]
        assert movers['post'].motion.kind == 'static'
        p = movers['passer']  # transit: enters from outside the walls; the route shifts whole
        assert abs(p.x + 1.0) <= 0.5 and abs(p.y - 3.0) <= 0.5 and p.x < 0.0
        assert p.motion.start_time == 5.0 and p.motion.smooth
        assert p.motion.waypoints[-1] == pytest.approx((p.x + 14.0, p.y + 0.1))
        walker = movers['walker']  # social: a pedestrian, looping through its waypoints
        assert walker.motion.kind == 'social' and walker.motion.loop
        assert walker.motion.speed == 1.2 and len(walker.motion.waypoints) == 2
        for name, d in movers.items():
            if name.startswith('extra_dynamic_'):
                assert d.motion.kind in ('bounce', 'random_walk')
                assert 0.2 <= d.motion.speed <= 1.0
    assert len(speeds) == 20  # re-drawn every run


def test_moving_obstacles_start_clear(example):
    for seed in range(20):
        spec = example.instantiate(seed)
        statics = list(spec.static_obstacles)
        ends = shapely.points([(spec.start.x, spec.start.y), spec.goal])
        box = shapely.box(*spec.bounds)
        for d in spec.dynamic_obstacles:
            poly = affinity.translate(d.shape, d.x, d.y)
            assert box.contains(poly) or d.motion.kind == 'transit', d.name
            assert shapely.distance(poly, ends).min() >= 1.5, d.name
            assert shapely.distance(poly, statics).min() >= 0.05, d.name


def test_frozen_world_has_the_same_layout_and_nothing_moves(example):
    live, frozen = example.instantiate(5), example.instantiate(5, dynamic=False)
    assert [shapely.to_wkb(p) for p in live.static_obstacles] == \
        [shapely.to_wkb(p) for p in frozen.static_obstacles]
    assert [(d.name, d.x, d.y) for d in live.dynamic_obstacles] == \
        [(d.name, d.x, d.y) for d in frozen.dynamic_obstacles]
    assert {d.motion.kind for d in frozen.dynamic_obstacles} == {'static'}
    assert {d.motion.kind for d in live.dynamic_obstacles} == \
        {'bounce', 'random_walk', 'patrol', 'keyframes', 'transit', 'social', 'static'}


def test_robot_lidar_and_goal_from_the_file(example):
    spec = example.instantiate(0)
    assert spec.robot.side == 0.3 and spec.robot.max_v == 2.0
    assert spec.lidar.beams == 360 and spec.lidar.fov == pytest.approx(2 * math.pi)
    assert spec.lidar.angle_min == pytest.approx(-math.pi)
    assert spec.start.theta == pytest.approx(math.radians(30))
    assert spec.goal == (10.5, 8.5) and spec.goal_tolerance == 0.3
    assert spec.time_limit == 80 and spec.category == 'custom'


def test_scenario_path_by_name_and_by_file():
    assert scenario_path('mix_1') == SCENARIO_DIR / 'mix_1.yaml'
    assert scenario_path(str(EXAMPLE)) == EXAMPLE
    assert load_scenario('mix_1').name == 'mix_1'


def test_scenario_path_finds_the_installed_share_dir(tmp_path, monkeypatch):
    import sys
    import types

    import sim_world.scenario as scenario
    share = tmp_path / 'share' / 'mld_nav'
    (share / 'config' / 'scenarios').mkdir(parents=True)
    (share / 'config' / 'scenarios' / 'only_installed.yaml').write_text(EXAMPLE.read_text())
    fake = types.ModuleType('ament_index_python.packages')
    fake.get_package_share_directory = lambda pkg: str(share) if pkg == 'mld_nav' else None
    monkeypatch.setitem(sys.modules, 'ament_index_python.packages', fake)
    monkeypatch.setattr(scenario, 'SCENARIO_DIR', tmp_path / 'empty_source_tree')
    path = scenario.scenario_path('only_installed')
    assert path == share / 'config' / 'scenarios' / 'only_installed.yaml'
    assert scenario.load_scenario('only_installed').name == 'example_annotated'
