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

"""
Scenario files: one YAML file describes one of the paper's "arbitrary environments".

`load_scenario(path)` reads and validates a file (every error is a `ScenarioError` that names
the file, the field and the reason) into a `Scenario`: the nominal world plus its randomisation
block. `Scenario.instantiate(seed)` draws one concrete `WorldSpec` (`sim_world.scenario_random`);
same file + same seed -> same WorldSpec, bit for bit. The format is documented, with a complete
annotated example, in `docs/scenarios.md` and `config/scenarios/example_annotated.yaml`.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from pathlib import Path

from mld_nav.types import Pose2D
import shapely
from sim_world.optimal import reachable
from sim_world.scenario_read import (DynamicItem, Randomisation, read_bounds, read_dynamic,
                                     read_lidar, read_odometry, read_randomisation, read_robot,
                                     StaticItem)
from sim_world.scenario_schema import check_mapping, Field, MAX_NAME, ScenarioError, Where
from sim_world.scenario_shapes import make_shape, read_shape
from sim_world.scenario_yaml import decode_text, load_yaml, MAX_FILE_BYTES
from sim_world.spec import LidarSpec, OdometrySpec, RobotSpec, WorldSpec

__all__ = ['Scenario', 'ScenarioError', 'StaticItem', 'DynamicItem', 'load_scenario',
           'parse_scenario', 'scenario_path', 'PAPER_ENVIRONMENTS', 'PAPER_OPTIMAL_LENGTH',
           'CATEGORIES', 'SCENARIO_DIR']

CATEGORIES = ('convex', 'concave', 'maze', 'narrow', 'mix', 'custom')
# the paper's 20 environments, in Table 1 order
PAPER_ENVIRONMENTS = tuple(f'{c}_{i}' for c in CATEGORIES[:5] for i in range(1, 5))
# the paper's Table 1 "optimal length" per environment (MLD_PAPER_DIGEST.md), world units ~ m
PAPER_OPTIMAL_LENGTH = dict(zip(PAPER_ENVIRONMENTS, (
    13.12, 12.15, 13.16, 13.01, 12.90, 13.38, 11.44, 7.56, 15.89, 45.67,
    12.33, 8.88, 20.61, 14.94, 8.75, 9.65, 9.59, 12.04, 12.40, 23.20)))
SCENARIO_DIR = Path(__file__).resolve().parents[1] / 'config' / 'scenarios'
MAX_OBSTACLES = 1000  # static + moving + the most extra ones a file may ask for
MAX_VERTICES = 100_000  # polygon vertices of all of them
MAX_STEPS = 1_000_000  # time_limit x lidar rate: control steps of one run

_TOP = {
    'name': Field('str', required=True, max_len=MAX_NAME, one_line=True),
    'category': Field('str', required=True, choices=CATEGORIES),
    'description': Field('str', default=''),
    'bounds': Field('list', required=True),
    'start': Field('mapping', required=True),
    'goal': Field('mapping', required=True),
    'time_limit': Field('number', required=True, gt=0.0),
    'wall_thickness': Field('number', default=0.1, gt=0.0),
    'robot': Field('mapping', default={}),
    'lidar': Field('mapping', default={}),
    'odometry': Field('mapping', default={}),
    'control_rate': Field('number', default=0.0, ge=0.0),
    'static_obstacles': Field('list', default=[]),
    'dynamic_obstacles': Field('list', default=[]),
    'randomisation': Field('mapping', default={}),
}
_START = {'x': Field('number', required=True), 'y': Field('number', required=True),
          'theta_deg': Field('number', default=0.0)}
_GOAL = {'x': Field('number', required=True), 'y': Field('number', required=True),
         'tolerance': Field('number', default=0.3, gt=0.0)}
_STATIC_EXTRA = {'fixed': Field('bool', default=False)}


@dataclass(frozen=True, eq=False)
class Scenario:
    """A validated scenario file: the nominal world and what is re-drawn per run."""

    source: str  # the file it came from (as given)
    name: str
    category: str
    description: str
    bounds: tuple[float, float, float, float]  # [m] walled
    start: Pose2D
    goal: tuple[float, float]  # [m]
    goal_tolerance: float  # [m]
    time_limit: float  # [s]
    wall_thickness: float  # [m]
    robot: RobotSpec
    lidar: LidarSpec
    static: tuple[StaticItem, ...]
    dynamic: tuple[DynamicItem, ...]
    randomisation: Randomisation
    odometry: OdometrySpec = OdometrySpec()
    control_rate: float = 0.0  # [Hz] 0: the scan rate

    def instantiate(self, seed: int, dynamic: bool = True) -> WorldSpec:
        """Draw the concrete world for `seed`; dynamic=False freezes the moving obstacles."""
        from sim_world.scenario_random import instantiate
        return instantiate(self, seed, dynamic=dynamic)


def scenario_path(name: str | Path) -> Path:
    """Find a scenario file by path, or by name ('mix_1') in config/scenarios or the share dir."""
    p = Path(name)
    if p.suffix in ('.yaml', '.yml') or p.exists():
        return p
    dirs = [SCENARIO_DIR]
    try:
        from ament_index_python.packages import get_package_share_directory
        dirs.append(Path(get_package_share_directory('mld_nav')) / 'config' / 'scenarios')
    except Exception:  # not installed, or ament_index_python missing: source tree only
        pass
    for d in dirs:
        if (d / f'{name}.yaml').is_file():
            return d / f'{name}.yaml'
    known = ', '.join(sorted(q.stem for q in SCENARIO_DIR.glob('*.yaml')))
    raise ScenarioError(f'{name}: no such scenario (files in {SCENARIO_DIR}: {known})')


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a scenario file (a path, or a name such as 'mix_1')."""
    path = scenario_path(path)
    try:
        with Path(path).open('rb') as f:
            data = f.read(MAX_FILE_BYTES + 1)  # (a larger file is refused, not read whole)
    except OSError as exc:
        raise ScenarioError(f'{path}: cannot read: {exc.strerror or exc}') from None
    return parse_scenario(decode_text(data, str(path)), source=str(path))


def parse_scenario(text: str, source: str = '<string>') -> Scenario:
    """Validate the YAML text of a scenario; errors name `source`, the field and the reason."""
    data = load_yaml(text, source)
    top = Where(source)
    d = check_mapping(data, top, _TOP)
    bounds = read_bounds(d['bounds'], top.key('bounds'))
    robot = read_robot(d['robot'], top.key('robot'))
    start = check_mapping(d['start'], top.key('start'), _START)
    goal = check_mapping(d['goal'], top.key('goal'), _GOAL)
    statics = tuple(_read_static(item, top.key('static_obstacles').index(i))
                    for i, item in enumerate(d['static_obstacles']))
    dynamics = tuple(read_dynamic(item, top.key('dynamic_obstacles').index(i), robot, bounds)
                     for i, item in enumerate(d['dynamic_obstacles']))
    sc = Scenario(
        source=source, name=d['name'], category=d['category'], description=d['description'],
        bounds=bounds, start=Pose2D(start['x'], start['y'], math.radians(start['theta_deg'])),
        goal=(goal['x'], goal['y']), goal_tolerance=goal['tolerance'],
        time_limit=d['time_limit'], wall_thickness=d['wall_thickness'], robot=robot,
        lidar=read_lidar(d['lidar'], top.key('lidar')), static=statics, dynamic=dynamics,
        randomisation=read_randomisation(d['randomisation'], top.key('randomisation'), bounds,
                                         robot),
        odometry=read_odometry(d['odometry'], top.key('odometry')),
        control_rate=d['control_rate'])
    _check_budget(sc, top)
    _check_nominal(sc, top)
    return sc


def _template_vertices(p: dict) -> int:
    """At most how many vertices a shape template (extra obstacles) draws."""
    hi = {k: (v[1] if isinstance(v, tuple) and len(v) == 2 else v) for k, v in p.items()}
    if p['type'] == 'polygon':
        return len(p['points'])
    if p['type'] in ('circle', 'bowl'):
        return 2 * int(hi.get('segments') or 20) + 2
    return int(hi.get('sides') or 0) + 8


def _check_budget(sc: Scenario, top: Where) -> None:
    """Check the counts together: obstacles, their vertices and the steps of a run stay bounded."""
    extras = [e for e in (sc.randomisation.extra_static, sc.randomisation.extra_dynamic) if e]
    obstacles = len(sc.static) + len(sc.dynamic) + sum(e.count[1] for e in extras)
    if obstacles > MAX_OBSTACLES:
        raise top.error(f'{obstacles} obstacles (static, moving and extra), more than '
                        f'{MAX_OBSTACLES}')
    polygons = [s.polygon for s in sc.static] + [d.shape for d in sc.dynamic]
    vertices = int(sum(shapely.get_num_coordinates(polygons))) + sum(
        e.count[1] * max(_template_vertices(t) for t in e.shapes) for e in extras)
    if vertices > MAX_VERTICES:
        raise top.error(f'the obstacles have up to {vertices} vertices, more than '
                        f'{MAX_VERTICES}')
    rate = max(sc.lidar.rate, sc.control_rate)  # [Hz] the ticks of the closed loop
    steps = sc.time_limit * rate
    if steps > MAX_STEPS:
        raise top.key('time_limit').error(
            f'{sc.time_limit:g} s at {rate:g} Hz (lidar or control rate) is {steps:.3g} steps, '
            f'more than {MAX_STEPS}')
    if math.dist((sc.start.x, sc.start.y), sc.goal) <= sc.goal_tolerance:
        raise top.key('goal').key('tolerance').error(
            f'the start is within the tolerance ({sc.goal_tolerance:g} m) of the goal: the run '
            'would be over before it starts')


def _read_static(item, where: Where) -> StaticItem:
    p = read_shape(item, where, extra=_STATIC_EXTRA)
    return StaticItem(make_shape(p, where), p['fixed'], p['name'] or where.path)


def point_clearance_error(sc: Scenario, x: float, y: float, polygons, names) -> str:
    """Why (x, y) is not a free robot position with the margin, or '' when it is."""
    r, margin = sc.robot.circumradius, sc.randomisation.margin
    xmin, ymin, xmax, ymax = sc.bounds
    wall = min(x - xmin, xmax - x, y - ymin, ymax - y)
    if wall < r + margin:
        return (f'({x:g}, {y:g}) is outside the bounds or within circumradius {r:.3f} m + '
                f'margin {margin:g} m of a wall')
    if len(polygons):
        dist = shapely.distance(shapely.points(x, y), list(polygons))
        k = int(dist.argmin())
        if dist[k] < r + margin:
            return (f'({x:g}, {y:g}) is inside or within circumradius {r:.3f} m + margin '
                    f'{margin:g} m of {names[k]} (distance {dist[k]:.3f} m)')
    return ''


def _check_nominal(sc: Scenario, top: Where) -> None:
    """Start and goal free, and the goal reachable, in the nominal (un-randomised) world."""
    polys = [s.polygon for s in sc.static]
    names = [s.name for s in sc.static]
    for key, (x, y) in (('start', (sc.start.x, sc.start.y)), ('goal', sc.goal)):
        why = point_clearance_error(sc, x, y, polys, names)
        if why:
            raise top.key(key).error(why)
    _check_lanes(sc, top, polys, names)
    if not reachable(sc.bounds, polys, sc.robot.circumradius, (sc.start.x, sc.start.y),
                     sc.goal):
        raise top.key('goal').error(
            f'unreachable: no collision-free path from the start for the robot (circumradius '
            f'{sc.robot.circumradius:.3f} m) through the static obstacles')


def _check_lanes(sc: Scenario, top: Where, polys, names) -> None:
    """Check that no patrol or keyframed path runs through a static obstacle (nominal world)."""
    from sim_world.scenario_random import path_lane
    for i, item in enumerate(sc.dynamic):
        lane = path_lane(item, 0.0)
        if lane is None or not polys:
            continue
        hits = shapely.intersects(lane, polys)
        if hits.any():
            key = 'keyframes' if item.motion['kind'] == 'keyframes' else 'waypoints'
            raise top.key('dynamic_obstacles').index(i).key('motion').key(key).error(
                f'the path of {item.name} runs through {names[int(hits.argmax())]}')
