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
Reading the sections of a scenario file: robot, lidar, moving obstacles, randomisation.

Each reader checks one mapping field by field (`sim_world.scenario_schema`) and returns spec
objects or small frozen records; `sim_world.scenario` assembles them.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
import math

from mld_nav.types import Pose2D
import shapely
from shapely import affinity
from shapely.geometry import Polygon
from sim_world.scenario_schema import check_mapping, Field, MAX_BEAMS, Where
from sim_world.scenario_shapes import make_shape, read_shape, SHAPE_TYPES
from sim_world.spec import LidarSpec, MOTION_KINDS, OdometrySpec, RobotSpec

__all__ = ['read_bounds', 'read_robot', 'read_odometry', 'read_lidar', 'read_dynamic',
           'read_randomisation',
           'Randomisation', 'ExtraObstacles', 'StaticItem', 'DynamicItem', 'MOTION_FIELDS',
           'ROUTE_KINDS']

_ROBOT_LIMITS = {'side': {'gt': 0.0}, 'max_v': {'gt': 0.0}, 'min_v': {'le': 0.0},
                 'max_omega': {'gt': 0.0}, 'acc_v': {'gt': 0.0}, 'acc_omega': {'gt': 0.0},
                 'wheel_separation': {'gt': 0.0}, 'control_delay': {'ge': 0.0},
                 'actuator_lag': {'ge': 0.0}}
_FOOTPRINTS = {
    'square': {'side': Field('number', required=True, gt=0.0)},
    'circle': {'radius': Field('number', required=True, gt=0.0)},
    'rectangle': {'length': Field('number', required=True, gt=0.0),
                  'width': Field('number', required=True, gt=0.0),
                  'offset': Field('point', default=(0.0, 0.0))},
    'polygon': {'points': Field('points', required=True, min_items=3)},
}

_SPEED = Field('number_or_range', ge=0.0)
_HEADING = Field('number_or_range')
MOTION_FIELDS: dict[str, dict[str, Field]] = {
    'bounce': {'speed': _SPEED, 'heading_deg': _HEADING},
    'random_walk': {'speed': _SPEED, 'heading_deg': _HEADING,
                    'turn_rate': Field('number', default=0.5, ge=0.0)},
    'patrol': {'speed': _SPEED, 'waypoints': Field('points', required=True, min_items=2),
               'loop': Field('bool', default=True)},
    'keyframes': {'keyframes': Field('list', required=True, min_items=3),
                  'period': Field('number', gt=0.0)},
    'transit': {'speed': _SPEED, 'waypoints': Field('points', required=True, min_items=2),
                'start_time': Field('number', default=0.0, ge=0.0),
                'smooth': Field('bool', default=False)},
    'social': {'speed': _SPEED, 'waypoints': Field('points', required=True, min_items=2),
               'start_time': Field('number', default=0.0, ge=0.0),
               'loop': Field('bool', default=False)},
    'static': {},
}
# kinds whose path gives the start position (its first point)
_PATH_KINDS = ('patrol', 'keyframes', 'transit', 'social')
ROUTE_KINDS = ('patrol', 'transit', 'social')  # kinds moving along `waypoints`


@dataclass(frozen=True, eq=False)
class StaticItem:
    """A static obstacle of the file: its nominal polygon and whether randomisation moves it."""

    polygon: Polygon  # [m] world frame, nominal (before randomisation)
    fixed: bool  # True: never moved by the randomisation block
    name: str


@dataclass(frozen=True, eq=False)
class DynamicItem:
    """A moving obstacle of the file; `motion` values may be ranges drawn per run."""

    name: str
    shape: Polygon  # [m] around its own origin
    position: tuple[float, float] | None  # [m]; None for patrol/keyframes (their path sets it)
    motion: dict  # checked motion fields (see MOTION_FIELDS)
    where: str  # its place in the file, for error messages


def read_bounds(v, where: Where) -> tuple[float, float, float, float]:
    """Read a rectangle [xmin, ymin, xmax, ymax] [m] with xmin < xmax and ymin < ymax."""
    ok = isinstance(v, list) and len(v) == 4 and all(
        isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c) for c in v)
    if not ok:
        raise where.error(f'must be [xmin, ymin, xmax, ymax] (four numbers), got {v!r}')
    xmin, ymin, xmax, ymax = map(float, v)
    if xmax <= xmin or ymax <= ymin:
        raise where.error(f'must have xmin < xmax and ymin < ymax, got {v!r}')
    return xmin, ymin, xmax, ymax


def read_robot(data, where: Where) -> RobotSpec:
    """Read the `robot` section; defaults are the paper profile (RobotSpec's defaults)."""
    default = RobotSpec()
    table = {name: Field('number', default=getattr(default, name), **limits)
             for name, limits in _ROBOT_LIMITS.items()}
    table['footprint'] = Field('mapping')
    values = check_mapping(data, where, table)
    shape = values.pop('footprint')
    if shape is not None:
        values.update(_read_footprint(shape, where.key('footprint'), 'side' in data))
    return RobotSpec(**values)


def _read_footprint(data, where: Where, side_given: bool) -> dict:
    """`robot.footprint`: {type: square | circle | rectangle | polygon, ...} in the base frame."""
    kind = data.get('type') if isinstance(data, dict) else None
    if kind not in _FOOTPRINTS:
        raise where.key('type').error(f'must be one of {", ".join(_FOOTPRINTS)}; got {kind!r}')
    d = check_mapping(data, where, dict(type=Field('str'), **_FOOTPRINTS[kind]))
    if side_given and kind != 'square':
        raise where.error('robot.side is for the square footprint; give one or the other')
    if kind == 'square':
        return {'side': d['side']}
    if kind == 'circle':
        return {'footprint': 'circle', 'radius': d['radius']}
    if kind == 'rectangle':
        hx, hy = d['length'] / 2.0, d['width'] / 2.0
        ox, oy = d['offset']
        points = ((ox + hx, oy + hy), (ox - hx, oy + hy), (ox - hx, oy - hy), (ox + hx, oy - hy))
    else:
        points = tuple(tuple(map(float, p)) for p in d['points'])
        poly = Polygon(points)
        if not (poly.is_valid and poly.area > 0.0):
            raise where.key('points').error('must be a simple polygon of area > 0')
    return {'footprint': 'polygon', 'points': points}


def read_odometry(data, where: Where) -> OdometrySpec:
    """Read the `odometry` section: how odometry errs (defaults: it is the true pose)."""
    scale = Field('number', default=0.0, ge=-0.5, le=0.5)
    noise = Field('number', default=0.0, ge=0.0)
    table = {f.name: noise if f.name.endswith('_noise') else scale for f in fields(OdometrySpec)}
    return OdometrySpec(**check_mapping(data, where, table))


def read_lidar(data, where: Where) -> LidarSpec:
    """Read the `lidar` section (angles in degrees); defaults are the paper profile."""
    d = LidarSpec()
    table = {'beams': Field('int', default=d.beams, ge=1, le=MAX_BEAMS),
             'fov_deg': Field('number', default=360.0, gt=0.0, le=360.0),
             'angle_min_deg': Field('number'),
             'range_min': Field('number', default=d.range_min, ge=0.0),
             'range_max': Field('number', default=d.range_max, gt=0.0),
             'noise_std': Field('number', default=d.noise_std, ge=0.0),
             'dropout': Field('number', default=d.dropout, ge=0.0, le=1.0),
             'rate': Field('number', default=d.rate, gt=0.0),
             'latency': Field('number', default=d.latency, ge=0.0),
             'spurious': Field('number', default=d.spurious, ge=0.0, le=1.0),
             'mount': Field('mapping', default={})}
    v = check_mapping(data, where, table)
    if v['range_max'] <= v['range_min']:
        raise where.key('range_max').error(
            f'must be > range_min ({v["range_min"]:g}), got {v["range_max"]:g}')
    mount = check_mapping(v['mount'], where.key('mount'),
                          {'x': Field('number', default=0.0), 'y': Field('number', default=0.0),
                           'theta_deg': Field('number', default=0.0)})
    fov = math.radians(v['fov_deg'])
    amin = v['angle_min_deg']
    return LidarSpec(beams=v['beams'], fov=fov,
                     angle_min=-fov / 2.0 if amin is None else math.radians(amin),
                     range_min=v['range_min'], range_max=v['range_max'],
                     noise_std=v['noise_std'], dropout=v['dropout'], rate=v['rate'],
                     latency=v['latency'], spurious=v['spurious'],
                     mount=Pose2D(mount['x'], mount['y'], math.radians(mount['theta_deg'])))


def _read_keyframes(m: dict, where: Where) -> None:
    kf = []
    for i, k in enumerate(m['keyframes']):
        w = where.key('keyframes').index(i)
        ok = isinstance(k, list) and len(k) == 3 and all(
            isinstance(c, (int, float)) and not isinstance(c, bool) and math.isfinite(c)
            for c in k)
        if not ok:
            raise w.error(f'must be [t, x, y] (three numbers), got {k!r}')
        if kf and k[0] <= kf[-1][0]:
            raise w.error(f't must increase strictly, got {k[0]:g} after {kf[-1][0]:g}')
        kf.append(tuple(map(float, k)))
    if kf[0][0] != 0.0:
        raise where.key('keyframes').index(0).error(f't must be 0, got {kf[0][0]:g}')
    last = kf[-1][0]
    period = m['period'] if m['period'] is not None else last * len(kf) / (len(kf) - 1)
    if period <= last:
        raise where.key('period').error(f'must be > the last keyframe time {last:g}, '
                                        f'got {period:g}')
    m['keyframes'], m['period'] = tuple(kf), period


def read_motion(data, where: Where, robot: RobotSpec) -> dict:
    """Read a `motion` mapping: kind plus the fields of that kind (others are errors)."""
    kind = data.get('kind') if isinstance(data, dict) else None
    if kind not in MOTION_KINDS:
        raise where.key('kind').error(f'must be one of {", ".join(MOTION_KINDS)}; got {kind!r}')
    m = check_mapping(data, where, dict(kind=Field('str'), **MOTION_FIELDS[kind]))
    if kind == 'keyframes':
        _read_keyframes(m, where)
    return m


def _path_points(m: dict) -> tuple[tuple[float, float], ...]:
    if m['kind'] in ROUTE_KINDS:
        return m['waypoints']
    return tuple((x, y) for _, x, y in m['keyframes'])


def read_dynamic(data, where: Where, robot: RobotSpec, bounds):
    """One `dynamic_obstacles` item: name, shape (around its origin), position, motion."""
    d = check_mapping(data, where, {'name': Field('str', default=''),
                                    'shape': Field('mapping', required=True),
                                    'position': Field('point'),
                                    'motion': Field('mapping', required=True)})
    shape = make_shape(read_shape(d['shape'], where.key('shape')), where.key('shape'))
    motion = read_motion(d['motion'], where.key('motion'), robot)
    box = shapely.box(*bounds)
    if motion['kind'] in _PATH_KINDS:
        if d['position'] is not None:
            raise where.key('position').error(
                f'not used for motion kind {motion["kind"]}: its first point is the start')
        for i, (x, y) in enumerate(_path_points(motion)):
            if motion['kind'] == 'transit':
                break  # a transit enters and leaves the arena: its ends may lie outside
            if not box.contains(affinity.translate(shape, x, y)):
                key = 'waypoints' if motion['kind'] in ROUTE_KINDS else 'keyframes'
                raise where.key('motion').key(key).index(i).error(
                    f'the obstacle at ({x:g}, {y:g}) does not fit inside the bounds')
        position = None
    else:
        if d['position'] is None:
            raise where.key('position').error('missing required field')
        position = d['position']
        if not box.contains(affinity.translate(shape, *position)):
            raise where.key('position').error(
                f'the obstacle at {list(position)} does not fit inside the bounds')
    return DynamicItem(d['name'] or where.path, shape, position, motion, where.path)


@dataclass(frozen=True, eq=False)
class ExtraObstacles:
    """Obstacles added at random per run: how many, where, which shapes and (moving) motions."""

    count: tuple[int, int]  # drawn uniformly in [lo, hi]
    region: tuple[float, float, float, float]  # [m] where their reference point is placed
    shapes: tuple[dict, ...]  # shape templates around (0, 0); numbers may be [lo, hi]
    gap: float  # [m] minimum distance to the other obstacles
    motions: tuple[str, ...] = ()  # moving extras: kinds drawn from (bounce, random_walk)
    speed: tuple[float, float] = (0.2, 1.0)  # [m/s]
    turn_rate: float = 0.5  # [rad/s] random walk


@dataclass(frozen=True, eq=False)
class Randomisation:
    """What is re-drawn per run, and from which ranges (the paper's arbitrary environments)."""

    static_xy: float = 0.0  # [m] static obstacles shift uniformly in [-xy, xy] on each axis
    static_angle_deg: float = 0.0  # [deg] ... and turn about their centroid in [-a, a]
    dynamic_xy: float = 0.0  # [m] moving obstacles' start (patrol/keyframe paths) shift
    dynamic_speed: tuple[float, float] | None = None  # [m/s] for motions without a speed
    dynamic_heading_deg: tuple[float, float] = (0.0, 360.0)  # for bounce/random_walk
    extra_static: ExtraObstacles | None = None
    extra_dynamic: ExtraObstacles | None = None
    keep_clear: float = 1.5  # [m] moving obstacles start at least this far from start/goal
    margin: float = 0.1  # [m] start/goal clearance beyond the robot's circumradius
    max_attempts: int = 200  # rejection sampling bound per seed


def _int_range(v, where: Where) -> tuple[int, int]:
    if isinstance(v, tuple):
        lo, hi = v
    else:
        lo = hi = v
    if lo != int(lo) or hi != int(hi):
        raise where.error(f'must be whole numbers, got {v!r}')
    return int(lo), int(hi)


def _read_templates(shapes: list, where: Where) -> tuple[dict, ...]:
    out = []
    for i, s in enumerate(shapes):
        w = where.index(i)
        p = read_shape(s, w, template=True)
        for name, f in SHAPE_TYPES[p['type']].items():
            if f.kind == 'int' and p[name] is not None:
                p[name] = _int_range(p[name], w.key(name))
        out.append(p)
    return tuple(out)


def _read_extra(data, where: Where, bounds, robot: RobotSpec, moving: bool):
    if data is None:
        return None
    table = {'count': Field('number_or_range', required=True, ge=0.0),
             'region': Field('list', default=list(bounds)),
             'shapes': Field('list', required=True, min_items=1),
             'gap': Field('number', default=0.2, ge=0.0)}
    if moving:
        table.update(motions=Field('list', default=['bounce'], min_items=1),
                     speed=Field('range', default=(0.2, 1.0), ge=0.0),
                     turn_rate=Field('number', default=0.5, ge=0.0))
    d = check_mapping(data, where, table)
    region = read_bounds(d['region'], where.key('region'))
    extra = {'count': _int_range(d['count'], where.key('count')), 'region': region,
             'shapes': _read_templates(d['shapes'], where.key('shapes')), 'gap': d['gap']}
    if moving:
        for i, k in enumerate(d['motions']):
            if k not in ('bounce', 'random_walk'):
                raise where.key('motions').index(i).error(
                    f'must be bounce or random_walk, got {k!r}')
        extra.update(motions=tuple(d['motions']), speed=d['speed'], turn_rate=d['turn_rate'])
    return ExtraObstacles(**extra)


def read_randomisation(data, where: Where, bounds, robot: RobotSpec) -> Randomisation:
    """Read the `randomisation` block; an absent block means nothing is re-drawn."""
    d = check_mapping(data, where, {
        'static': Field('mapping', default={}), 'dynamic': Field('mapping', default={}),
        'extra_static': Field('mapping'), 'extra_dynamic': Field('mapping'),
        'keep_clear': Field('number', default=1.5, ge=0.0),
        'margin': Field('number', default=0.1, ge=0.0),
        'max_attempts': Field('int', default=200, ge=1)})
    st = check_mapping(d['static'], where.key('static'), {
        'xy': Field('number', default=0.0, ge=0.0),
        'angle_deg': Field('number', default=0.0, ge=0.0)})
    dy = check_mapping(d['dynamic'], where.key('dynamic'), {
        'xy': Field('number', default=0.0, ge=0.0), 'speed': Field('range', ge=0.0),
        'heading_deg': Field('range', default=(0.0, 360.0))})
    return Randomisation(
        static_xy=st['xy'], static_angle_deg=st['angle_deg'], dynamic_xy=dy['xy'],
        dynamic_speed=dy['speed'], dynamic_heading_deg=dy['heading_deg'],
        extra_static=_read_extra(d['extra_static'], where.key('extra_static'), bounds, robot,
                                 False),
        extra_dynamic=_read_extra(d['extra_dynamic'], where.key('extra_dynamic'), bounds,
                                  robot, True),
        keep_clear=d['keep_clear'], margin=d['margin'], max_attempts=d['max_attempts'])
