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

"""The procedural families: valid, solvable, varied and deterministic worlds; registry; splits."""

import hashlib
import math
from pathlib import Path
import subprocess
import sys

from mld_nav.harness import run_episode
from mld_nav.types import Pose2D, Twist2D
import numpy as np
import pytest
import shapely
from shapely.geometry import Polygon
from sim_world.families import (FAMILIES, Family, FamilyError, get_family, LEVELS, LIDAR_PROFILES,
                                name_parts, ROBOT_PROFILES, split_pairs, split_seeds, SPLITS,
                                SUITES)
from sim_world.families.base import ARENA_SCALE, Draft, KEEP_CLEAR, MARGIN
from sim_world.families.check import freeze, START_CLEAR, world_problem
from sim_world.families.traffic import transit
from sim_world.motion import KeyframeMotion
from sim_world.optimal import optimal_lengths, reachable
from sim_world.spec import WorldSpec
from sim_world.validate import validate_spec
from sim_world.world import World

ROOT = Path(__file__).resolve().parents[1]
PER_SPLIT = 20  # seeds of each split per family
SEEDS = [s for split in ('train', 'validation', 'test') for s in SPLITS[split][:PER_SPLIT]]


@pytest.fixture(scope='module')
def worlds():
    """Map each family to [WorldSpec] for the first PER_SPLIT seeds of each split."""
    return {name: [fam.instantiate(seed) for seed in SEEDS] for name, fam in FAMILIES.items()}


def _keep_clear(spec: WorldSpec) -> float:
    return KEEP_CLEAR * ARENA_SCALE[name_parts(spec.name)['robot']]


def _clearance(spec: WorldSpec, xy) -> float:
    """Distance [m] from a point to the walls and the static obstacles."""
    x, y = xy
    xmin, ymin, xmax, ymax = spec.bounds
    d = min(x - xmin, xmax - x, y - ymin, ymax - y)
    if spec.static_obstacles:
        d = min(d, float(shapely.distance(shapely.points(x, y),
                                          list(spec.static_obstacles)).min()))
    return d


@pytest.mark.parametrize('family', list(FAMILIES))
def test_every_world_is_valid_and_solvable(worlds, family):
    for spec in worlds[family]:
        validate_spec(spec)
        r = spec.robot.circumradius
        ends = ((spec.start.x, spec.start.y), spec.goal)
        for xy in ends:
            assert _clearance(spec, xy) >= r + MARGIN, spec.name
        assert reachable(spec.bounds, spec.static_obstacles, r, *ends), spec.name
        to_point, to_disc = optimal_lengths(spec)
        assert math.isfinite(to_point) and to_disc <= to_point, spec.name
        assert to_point >= math.dist(*ends) - 1e-9
        # a robot at its top speed along the optimal path arrives in time, with room to spare
        assert spec.time_limit >= 2.0 * to_point / spec.robot.max_v, spec.name
        assert spec.category == family and name_parts(spec.name)['family'] == family


def _mover_distances(spec: WorldSpec, world: World) -> np.ndarray:
    """Distances [m] from the start and the goal to every mover in the arena now."""
    polys = [s.polygon for s in world.obstacle_states()[len(spec.static_obstacles):]]
    polys = [p for p in polys if p.intersects(shapely.box(*spec.bounds))]
    if not polys:
        return np.full((2, 1), np.inf)
    ends = shapely.points([(spec.start.x, spec.start.y), spec.goal])
    return shapely.distance(ends[:, None], np.asarray(polys, dtype=object)[None, :])


@pytest.mark.parametrize('family', list(FAMILIES))
def test_movers_keep_off_the_start_at_first(worlds, family):
    """In the simulator, the robot standing still: no mover near the start for 3 s."""
    # pedestrians only at t = 0: they keep off the robot by themselves
    for spec in worlds[family][::4]:
        world = World(spec)
        keep = _keep_clear(spec)
        assert _mover_distances(spec, world).min() >= keep - 1e-9, spec.name
        for _ in range(0 if family == 'crowd' else int(round(START_CLEAR / 0.1))):
            world.step(Twist2D(), 0.1)
            assert _mover_distances(spec, world)[0].min() >= keep - 1e-9, (spec.name, world.t)
        assert not world.collided


def test_pedestrians_start_apart_and_away_from_start_and_goal(worlds):
    for spec in worlds['crowd']:
        assert 10 <= len(spec.dynamic_obstacles) <= 40
        assert {ob.motion.kind for ob in spec.dynamic_obstacles} == {'social'}
        standing = [ob for ob in spec.dynamic_obstacles if ob.motion.start_time == 0.0]
        polys = [shapely.transform(ob.shape, lambda p, ob=ob: p + (ob.x, ob.y))
                 for ob in standing]
        ends = shapely.points([(spec.start.x, spec.start.y), spec.goal])
        assert shapely.distance(ends[:, None], np.asarray(polys)[None, :]).min() >= \
            _keep_clear(spec) - 1e-9
        for i, p in enumerate(polys):
            assert not shapely.intersects(p, polys[:i]).any(), spec.name


@pytest.mark.parametrize('family', list(FAMILIES))
def test_frozen_world_is_the_world_at_t0_and_solvable(worlds, family):
    for spec in worlds[family][::4]:
        frozen = get_family(family).instantiate(spec.seed, dynamic=False)
        assert [p.wkb for p in frozen.static_obstacles] == [p.wkb for p in spec.static_obstacles]
        assert all(ob.motion.kind == 'static' for ob in frozen.dynamic_obstacles)
        polys = [shapely.transform(ob.shape, lambda p, ob=ob: p + (ob.x, ob.y))
                 for ob in frozen.dynamic_obstacles]
        arena = shapely.box(*spec.bounds)
        assert all(p.intersects(arena) for p in polys)
        ends = ((spec.start.x, spec.start.y), spec.goal)
        assert reachable(spec.bounds, list(spec.static_obstacles) + polys,
                         spec.robot.circumradius, *ends), spec.name
        states = World(spec).obstacle_states()[len(spec.static_obstacles):]  # the World's t = 0
        here = sorted(round(s.polygon.centroid.x, 9) for s in states
                      if s.polygon.intersects(arena))
        assert here == sorted(round(p.centroid.x, 9) for p in polys), spec.name


def test_every_profile_and_level_is_drawn_in_every_family(worlds):
    for family, specs in worlds.items():
        parts = [name_parts(s.name) for s in specs]
        assert {p['robot'] for p in parts} == set(ROBOT_PROFILES), family
        assert {p['lidar'] for p in parts} == set(LIDAR_PROFILES), family
        assert {p['level'] for p in parts} == set(LEVELS), family
        for spec, p in zip(specs, parts):
            assert spec.robot == ROBOT_PROFILES[p['robot']]
            assert spec.lidar == LIDAR_PROFILES[p['lidar']]


def test_profiles_are_the_documented_robots_and_lidars():
    tb, jackal, paper = (ROBOT_PROFILES[k] for k in ('turtlebot3', 'jackal', 'paper'))
    assert (tb.footprint, tb.radius, tb.max_v, tb.max_omega, tb.acc_v, tb.acc_omega) == (
        'circle', 0.1, 0.22, 2.84, 2.5, 3.2)
    assert jackal.footprint == 'polygon' and jackal.max_v == 1.0
    xs, ys = zip(*jackal.points)
    assert (max(xs) - min(xs), max(ys) - min(ys)) == pytest.approx((0.51, 0.43))
    assert (max(xs) + min(xs), max(ys) + min(ys)) == (0.0, 0.0)  # centred on base_link
    assert paper == paper.__class__()
    beams = {k: (v.beams, round(math.degrees(v.fov)), v.range_max, v.rate)
             for k, v in LIDAR_PROFILES.items()}
    assert beams == {'lds': (360, 360, 3.5, 10.0), 'hokuyo_720': (720, 270, 30.0, 10.0),
                     'hokuyo_1081': (1081, 270, 30.0, 10.0)}
    assert math.degrees(LIDAR_PROFILES['hokuyo_1081'].angle_increment) == pytest.approx(0.25)


def _fingerprint(spec: WorldSpec) -> str:
    """Every field of a WorldSpec, polygons by WKB, floats by their exact repr."""
    parts = [repr((spec.name, spec.category, spec.bounds, spec.start, spec.goal,
                   spec.goal_tolerance, spec.time_limit, spec.robot, spec.lidar, spec.seed,
                   spec.wall_thickness, spec.odometry, spec.control_rate))]
    parts += [p.wkb_hex for p in spec.static_obstacles]
    parts += [repr((ob.shape.wkb_hex, ob.x, ob.y, ob.motion, ob.name))
              for ob in spec.dynamic_obstacles]
    return hashlib.sha256('\n'.join(parts).encode()).hexdigest()


@pytest.mark.parametrize('family', list(FAMILIES))
def test_same_seed_same_world_bit_for_bit(worlds, family):
    fam = get_family(family)
    for spec in worlds[family][::8]:
        again = fam.draw(spec.seed)  # drawn anew, not the cached world
        assert again is not spec and _fingerprint(again) == _fingerprint(spec)
        assert [p.wkb for p in again.static_obstacles] == [p.wkb for p in spec.static_obstacles]
    assert _fingerprint(worlds[family][0]) != _fingerprint(worlds[family][1])


def test_same_seed_same_world_in_a_fresh_interpreter(worlds):
    seeds = SEEDS[::15]
    code = ('import sys; sys.path.insert(0, {root!r}); sys.path.insert(0, {test!r}); '
            'from test_families import _fingerprint; from sim_world.families import FAMILIES; '
            'print(" ".join(_fingerprint(f.instantiate(s)) for f in FAMILIES.values() '
            'for s in {seeds!r}))').format(root=str(ROOT), test=str(ROOT / 'test'), seeds=seeds)
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=600, env={'PYTHONHASHSEED': '123', 'PATH': ''}, cwd=ROOT)
    assert out.returncode == 0, out.stderr
    want = [_fingerprint(worlds[f][SEEDS.index(s)]) for f in FAMILIES for s in seeds]
    assert out.stdout.split() == want


def test_family_specific_draws(worlds):
    for spec in worlds['obstacle_field']:
        assert not spec.dynamic_obstacles
        for p in spec.static_obstacles:  # 0.15 m cylinders: octagons touching the circle
            assert len(p.exterior.coords) == 9
            assert p.bounds[2] - p.bounds[0] == pytest.approx(0.15)
    for spec in worlds['crossing']:
        v = spec.robot.max_v
        for ob in spec.dynamic_obstacles:
            if ob.motion.kind == 'keyframes':
                m = KeyframeMotion(ob)
                ts = np.linspace(0.0, ob.motion.period, 500, endpoint=False)
                speed = max(math.hypot(*m.velocity(float(t))) for t in ts)
            else:
                assert ob.motion.kind == 'transit' and ob.motion.smooth
                speed = ob.motion.speed
            assert 0.3 * v - 1e-6 <= speed <= 2.0 * v + 1e-6, (spec.name, ob.name)
    kinds = {ob.motion.kind for spec in worlds['cluttered_room'] for ob in spec.dynamic_obstacles}
    assert kinds == {'random_walk', 'patrol'}


def test_registry_and_bad_input():
    assert tuple(FAMILIES) == SUITES['generalisation']
    assert all(isinstance(f, Family) and f.description and f.levels for f in FAMILIES.values())
    with pytest.raises(FamilyError, match='no such family .*obstacle_field, crossing, corridor'):
        get_family('corridors')
    with pytest.raises(ValueError, match="'mix_1': not the name of a family world"):
        name_parts('mix_1')
    for bad in (-1, 1.5, True, '3'):
        with pytest.raises(FamilyError, match='seed: must be an integer >= 0'):
            get_family('crossing').instantiate(bad)


def _boxed_goal(ctx):
    """Return a layout whose goal is walled in: never solvable."""
    ring = shapely.box(6.0, 1.0, 9.0, 4.0).difference(shapely.box(6.5, 1.5, 8.5, 3.5))
    return Draft((0.0, 0.0, 10.0, 5.0), Pose2D(1.0, 2.5, 0.0), (7.5, 2.5), [ring])


def test_no_solvable_world_is_a_clear_error():
    fam = Family('boxed', 'goal walled in', 'none', _boxed_goal)
    with pytest.raises(FamilyError, match=r'boxed: seed 4: no solvable world in \d+ attempts; '
                                          r'last: goal: unreachable through the static'):
        fam.instantiate(4)


def _spec(**kw) -> WorldSpec:
    base = {'name': 't', 'category': 'custom', 'bounds': (0.0, 0.0, 10.0, 5.0),
            'start': Pose2D(1.0, 2.5, 0.0), 'goal': (9.0, 2.5), 'goal_tolerance': 0.3,
            'time_limit': 60.0, 'robot': ROBOT_PROFILES['paper'], 'lidar': LIDAR_PROFILES['lds'],
            'static_obstacles': (), 'dynamic_obstacles': ()}
    base.update(kw)
    return WorldSpec(**base)


def test_world_problem_names_each_broken_rule():
    assert world_problem(_spec(), 1.0, 0.1) == ''
    wall = Polygon([(5.0, 0.0), (5.2, 0.0), (5.2, 5.0), (5.0, 5.0)])
    assert 'unreachable through the static' in world_problem(_spec(static_obstacles=(wall,)),
                                                             1.0, 0.1)
    post = shapely.box(1.2, 2.4, 1.4, 2.6)
    assert world_problem(_spec(static_obstacles=(post,)), 1.0, 0.1).startswith('start:')
    near = transit('near', 0.2, [(1.5, 3.5), (9.0, 4.5)], 1.0)
    assert 'appears 0.' in world_problem(_spec(dynamic_obstacles=(near,)), 1.0, 0.1)
    over = transit('over', 0.2, [(-1.0, 2.5), (11.0, 2.5)], 1.0, start_time=0.5)
    assert 'passes -0.20 m from the start within 3 s' in world_problem(
        _spec(dynamic_obstacles=(over,)), 1.0, 0.1)
    later = transit('later', 0.2, [(-1.0, 2.5), (11.0, 2.5)], 1.0, start_time=4.0)
    assert world_problem(_spec(dynamic_obstacles=(later,)), 1.0, 0.1) == ''
    gap = (shapely.box(5.0, 0.0, 5.2, 2.0), shapely.box(5.0, 3.0, 5.2, 5.0))
    plug = transit('plug', 0.3, [(5.1, 2.5), (5.1, 2.6)], 0.01)
    assert world_problem(_spec(static_obstacles=gap), 1.0, 0.1) == ''
    assert 'unreachable with the movers frozen' in world_problem(
        _spec(static_obstacles=gap, dynamic_obstacles=(plug,)), 1.0, 0.1)
    assert freeze(_spec(dynamic_obstacles=(later,))).dynamic_obstacles == ()


def test_splits_are_fixed_disjoint_and_sized():
    assert set(SPLITS) == {'train', 'validation', 'test'}
    seen = [set(SPLITS[s]) for s in SPLITS]
    assert all(not (a & b) for i, a in enumerate(seen) for b in seen[i + 1:])
    assert len(SPLITS['validation']) == len(SPLITS['test']) == 100
    pairs = split_pairs('validation')
    assert len(pairs) == len(set(pairs)) == 600
    assert [f for f, _ in pairs[::100]] == list(SUITES['generalisation'])
    assert list(split_seeds('test', 'crowd')) == list(SPLITS['test'])
    with pytest.raises(ValueError, match='split: must be one of train, validation, test'):
        split_pairs('dev')
    with pytest.raises(ValueError, match='suite: must be one of generalisation'):
        split_pairs('validation', suite='paper')
    with pytest.raises(ValueError, match='family: must be one of obstacle_field'):
        split_seeds('test', 'maze')


# easy worlds of the train split with the paper robot (short runs), where MLD arrives
SMOKE = {'obstacle_field': 3, 'crossing': 11, 'corridor': 19, 'doors': 5, 'cluttered_room': 4,
         'crowd': 33}


@pytest.mark.parametrize('family', list(SMOKE))
def test_mld_reaches_the_goal_in_an_easy_world(family):
    spec = get_family(family).instantiate(SMOKE[family])
    assert name_parts(spec.name)['level'] == 'easy'
    m = run_episode(spec, 'mld').metrics
    assert m.reason == 'reached' and m.success, (spec.name, m.reason)
