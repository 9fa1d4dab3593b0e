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
Drawing one concrete world from a scenario: the paper's "arbitrary environment" for a seed.

Everything random comes from one `numpy.random.Generator(PCG64(seed))`, drawn in a fixed order,
so the same file and seed give the same `WorldSpec` bit for bit. Invalid draws are rejected
(start or goal not free, goal unreachable, a moving obstacle on a static one, outside the
walls or within `keep_clear` of the start or goal) with a bounded number of attempts; when they
run out a `ScenarioError` says why the last attempt failed.
"""

from __future__ import annotations

from dataclasses import replace
import math
import numbers

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon
from sim_world.optimal import reachable
from sim_world.scenario_read import ExtraObstacles, ROUTE_KINDS
from sim_world.scenario_schema import ScenarioError, Where
from sim_world.scenario_shapes import make_shape, SHAPE_TYPES
from sim_world.spec import DynamicObstacleSpec, MotionSpec, WorldSpec

__all__ = ['instantiate', 'PLACE_TRIES', 'DEFAULT_SPEED']

PLACE_TRIES = 50  # placements tried per obstacle within one attempt
DEFAULT_SPEED = 0.5  # [m/s] a motion with no speed and no randomisation.dynamic.speed
_TOUCH = 0.05  # [m] moving obstacles start at least this far from static and other moving ones


class _Reject(Exception):
    """This attempt failed; the message says why (reported if all attempts fail)."""


def _draw(rng: np.random.Generator, v, integer: bool = False):
    """Return a value that may be a [lo, hi] range: drawn uniformly (integers inclusive)."""
    if not isinstance(v, tuple):
        return v
    lo, hi = v
    return int(rng.integers(lo, hi + 1)) if integer else float(rng.uniform(lo, hi))


def _moved(poly: Polygon, angle_deg: float, origin, dx: float, dy: float) -> Polygon:
    """`poly` turned by angle_deg about `origin`, then shifted by (dx, dy): one transform."""
    c, s = math.cos(math.radians(angle_deg)), math.sin(math.radians(angle_deg))
    ox, oy = origin
    rot = np.array([[c, s], [-s, c]])
    shift = np.array([ox + dx, oy + dy])
    return shapely.transform(poly, lambda xy: (xy - (ox, oy)) @ rot + shift)


def _draw_template(rng: np.random.Generator, shapes: tuple[dict, ...], where: Where) -> Polygon:
    """One shape of a template list, its ranged numbers drawn, turned by a random angle."""
    i = int(rng.integers(len(shapes)))
    t = shapes[i]
    table = SHAPE_TYPES[t['type']]
    p = {k: _draw(rng, v, table[k].kind == 'int')
         if k in table and table[k].kind in ('number', 'int') else v for k, v in t.items()}
    try:
        poly = make_shape(p, where.index(i))
    except ScenarioError as exc:  # e.g. a U whose drawn arms are thicker than its opening
        raise ScenarioError(f'{exc} (drawn from the ranges of this template)') from None
    return _moved(poly, float(rng.uniform(0.0, 360.0)), (0.0, 0.0), 0.0, 0.0)


def _jittered_statics(sc, rng: np.random.Generator) -> list[Polygon]:
    rz = sc.randomisation
    out = []
    for item in sc.static:
        dx, dy = rng.uniform(-1.0, 1.0, 2) * rz.static_xy
        angle = float(rng.uniform(-1.0, 1.0)) * rz.static_angle_deg
        if item.fixed or (rz.static_xy == 0.0 and rz.static_angle_deg == 0.0):
            out.append(item.polygon)
            continue
        c = item.polygon.centroid
        out.append(_moved(item.polygon, angle, (c.x, c.y), float(dx), float(dy)))
    return out


def _reach(shape: Polygon) -> float:
    """Radius [m] of the circle about the local origin that holds the shape."""
    return float(np.hypot(*np.asarray(shape.exterior.coords).T).max())


def path_lane(item, margin: float):
    """Return the area a scripted mover (patrol, keyframes) sweeps grown by margin [m], or None."""
    m = item.motion
    if m['kind'] in ROUTE_KINDS:
        if m['kind'] == 'social':
            return None  # a pedestrian walks round what is in its way
        pts = list(m['waypoints'])
        pts += pts[:1] if m.get('loop') and len(pts) > 2 else []
    elif m['kind'] == 'keyframes':
        pts = [(x, y) for _, x, y in m['keyframes']]
        pts += pts[:1]
    else:
        return None
    return LineString(pts).buffer(_reach(item.shape) + margin, quad_segs=4)


def _mover_lanes(sc):
    """Where the scripted movers may sweep (with their xy jitter): extra obstacles keep off."""
    lanes = [path_lane(item, sc.randomisation.dynamic_xy + _TOUCH) for item in sc.dynamic]
    lanes = [lane for lane in lanes if lane is not None]
    return shapely.union_all(lanes) if lanes else None


def _place_extra_statics(sc, rng, statics: list[Polygon]) -> None:
    ex: ExtraObstacles | None = sc.randomisation.extra_static
    if ex is None:
        return
    box = shapely.box(*sc.bounds)
    keep = sc.robot.circumradius + sc.randomisation.margin + 0.3
    ends = shapely.points([(sc.start.x, sc.start.y), sc.goal])
    lanes = _mover_lanes(sc)
    for k in range(_draw(rng, ex.count, integer=True)):
        for _ in range(PLACE_TRIES):
            shape = _draw_template(rng, ex.shapes, Where(sc.source, 'randomisation.extra_static'
                                                         '.shapes'))
            x, y = rng.uniform(ex.region[:2], ex.region[2:])
            poly = _moved(shape, 0.0, (0.0, 0.0), float(x), float(y))
            if not box.contains(poly) or shapely.distance(poly, ends).min() < keep:
                continue
            if lanes is not None and poly.intersects(lanes):
                continue
            if statics and shapely.distance(poly, statics).min() < ex.gap:
                continue
            statics.append(poly)
            break
        else:
            raise _Reject(f'randomisation.extra_static: no room for obstacle {k} '
                          f'in {PLACE_TRIES} tries')


def _draw_statics(sc, rng) -> list[Polygon]:
    from sim_world.scenario import point_clearance_error
    statics = _jittered_statics(sc, rng)
    _place_extra_statics(sc, rng, statics)
    names = [s.name for s in sc.static] + [
        f'randomisation.extra_static[{k}]' for k in range(len(statics) - len(sc.static))]
    for key, (x, y) in (('start', (sc.start.x, sc.start.y)), ('goal', sc.goal)):
        why = point_clearance_error(sc, x, y, statics, names)
        if why:
            raise _Reject(f'{key}: {why}')
    if not reachable(sc.bounds, statics, sc.robot.circumradius, (sc.start.x, sc.start.y),
                     sc.goal):
        raise _Reject('goal: unreachable from the start through the drawn static obstacles')
    return statics


def _footprint_ok(sc, swept: Polygon, start_shape: Polygon, statics, movers,
                  gap: float = _TOUCH, inside: bool = True) -> str:
    """Why a moving obstacle may not start here (or sweep its path here), '' if it may."""
    if inside and not shapely.box(*sc.bounds).contains(swept):
        return 'does not fit inside the bounds'
    if statics and shapely.distance(swept, statics).min() < gap:
        return 'touches a static obstacle'
    ends = shapely.points([(sc.start.x, sc.start.y), sc.goal])
    d = shapely.distance(start_shape, ends)
    if d.min() < sc.randomisation.keep_clear:
        where = 'start' if d[0] <= d[1] else 'goal'
        return f'starts within keep_clear {sc.randomisation.keep_clear:g} m of the {where}'
    if movers and shapely.distance(start_shape, [m[0] for m in movers]).min() < gap:
        return 'overlaps another moving obstacle'
    return ''


def _draw_motion(sc, rng, m: dict, dx: float, dy: float) -> MotionSpec:
    """Return the concrete motion of a moving obstacle: ranges drawn, path shifted by (dx, dy)."""
    rz, kind = sc.randomisation, m['kind']
    speed = m.get('speed')
    if speed is None:
        speed = rz.dynamic_speed if rz.dynamic_speed is not None else DEFAULT_SPEED
    heading = m.get('heading_deg')
    if heading is None:
        heading = rz.dynamic_heading_deg if kind in ('bounce', 'random_walk') else 0.0
    fields = {'kind': kind, 'speed': 0.0 if kind == 'static' else _draw(rng, speed),
              'heading': math.radians(_draw(rng, heading))}
    if kind in ROUTE_KINDS:
        fields.update(waypoints=tuple((x + dx, y + dy) for x, y in m['waypoints']),
                      loop=m.get('loop', False), start_time=m.get('start_time', 0.0),
                      smooth=m.get('smooth', False))
    elif kind == 'keyframes':
        fields.update(keyframes=tuple((t, x + dx, y + dy) for t, x, y in m['keyframes']),
                      period=m['period'])
    elif kind == 'random_walk':
        fields.update(turn_rate=m['turn_rate'])
    return MotionSpec(**fields)


def _path_of(motion: MotionSpec) -> list[tuple[float, float]]:
    if motion.kind in ROUTE_KINDS:
        pts = list(motion.waypoints)
        return pts + pts[:1] if motion.loop and len(pts) > 2 else pts
    if motion.kind == 'keyframes':
        pts = [(x, y) for _, x, y in motion.keyframes]
        return pts + pts[:1]
    return []


def _place_mover(sc, rng, shape: Polygon, make, statics, movers, label: str,
                 gap: float = _TOUCH):
    """Try placements; `make(rng)` -> (x, y, MotionSpec). Returns the spec or raises _Reject."""
    reach = _reach(shape)
    why = ''
    for _ in range(PLACE_TRIES):
        x, y, motion = make(rng)
        start_shape = _moved(shape, 0.0, (0.0, 0.0), x, y)
        path = _path_of(motion) if motion.kind in ('patrol', 'keyframes') else []
        swept = start_shape if not path else LineString(path).buffer(reach, quad_segs=4)
        why = _footprint_ok(sc, swept, start_shape, statics, movers, gap,
                            inside=motion.kind != 'transit')
        if not why:
            if motion.kind in ROUTE_KINDS:  # the World's route is (x, y) -> waypoints -> ...
                motion = replace(motion, waypoints=motion.waypoints[1:])
            movers.append((start_shape, DynamicObstacleSpec(shape, x, y, motion, label)))
            return
    raise _Reject(f'{label}: {why} (in {PLACE_TRIES} tries)')


def _draw_dynamics(sc, rng, statics) -> list[DynamicObstacleSpec]:
    rz, movers = sc.randomisation, []
    for item in sc.dynamic:
        def make(g, item=item):
            dx, dy = (float(c) for c in g.uniform(-1.0, 1.0, 2) * rz.dynamic_xy)
            motion = _draw_motion(sc, g, item.motion, dx, dy)
            if item.position is not None:
                return item.position[0] + dx, item.position[1] + dy, motion
            x, y = _path_of(motion)[0]
            return x, y, motion
        _place_mover(sc, rng, item.shape, make, statics, movers, item.name)
    ex: ExtraObstacles | None = rz.extra_dynamic
    for k in range(_draw(rng, ex.count, integer=True) if ex else 0):
        shape = _draw_template(rng, ex.shapes,
                               Where(sc.source, 'randomisation.extra_dynamic.shapes'))

        def make_extra(g):
            x, y = (float(c) for c in g.uniform(ex.region[:2], ex.region[2:]))
            kind = ex.motions[int(g.integers(len(ex.motions)))]
            m = {'kind': kind, 'speed': ex.speed, 'heading_deg': rz.dynamic_heading_deg,
                 'turn_rate': ex.turn_rate}
            return x, y, _draw_motion(sc, g, m, 0.0, 0.0)
        _place_mover(sc, rng, shape, make_extra, statics, movers, f'extra_dynamic_{k}',
                     max(ex.gap, _TOUCH))
    return [spec for _, spec in movers]


def instantiate(sc, seed: int, dynamic: bool = True) -> WorldSpec:
    """Draw the concrete WorldSpec of scenario `sc` for `seed`; dynamic=False freezes movers."""
    if not isinstance(seed, numbers.Integral) or isinstance(seed, bool) or seed < 0:
        raise ScenarioError(f'{sc.source}: seed: must be an integer >= 0, got {seed!r}')
    rng = np.random.Generator(np.random.PCG64(int(seed)))
    why = ''
    for _ in range(sc.randomisation.max_attempts):
        try:
            statics = _draw_statics(sc, rng)
            movers = _draw_dynamics(sc, rng, statics)
        except _Reject as exc:
            why = str(exc)
            continue
        if not dynamic:
            movers = [replace(m, motion=replace(m.motion, kind='static')) for m in movers]
        return WorldSpec(
            name=sc.name, category=sc.category, bounds=sc.bounds, start=sc.start,
            goal=sc.goal, goal_tolerance=sc.goal_tolerance, time_limit=sc.time_limit,
            robot=sc.robot, lidar=sc.lidar, static_obstacles=tuple(statics),
            dynamic_obstacles=tuple(movers), seed=int(seed), wall_thickness=sc.wall_thickness,
            odometry=sc.odometry, control_rate=sc.control_rate)
    raise ScenarioError(f'{sc.source}: randomisation: no valid world for seed {seed} in '
                        f'{sc.randomisation.max_attempts} attempts; last: {why}')
