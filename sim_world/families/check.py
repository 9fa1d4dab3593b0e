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
When a generated world counts as solvable, and what its movers become when frozen.

`world_problem(spec, keep_clear, margin)` returns '' for a world a family may return, else the
first reason it may not:
- `sim_world.validate.validate_spec` passes;
- start and goal are free: at least circumradius + margin from the walls and every static
  obstacle;
- every mover appears (at t = 0, or where a transit or pedestrian enters) at least
  `keep_clear` from the start and the goal (the distance from its enclosing circle), and keeps
  that far from the start for the first `START_CLEAR` seconds: a scripted mover (patrol,
  keyframes, transit) along its path, sampled every `CHECK_STEP`; a free one (bounce, random
  walk) by starting `keep_clear + speed * START_CLEAR` away; pedestrians avoid the robot;
- no mover in the arena at t = 0 overlaps a static obstacle or another mover there, and no
  scripted path (grown by the mover's enclosing circle) runs through a static obstacle;
- the goal is reachable from the start through the static obstacles and the movers frozen at
  t = 0 (`sim_world.optimal.reachable`, the fine inflation: a gap 1 cm wider than the robot's
  diameter is open), so the frozen world of `freeze` is solvable too; reachable with more
  obstacles implies reachable with fewer.
The family then requires a finite optimal length (`sim_world.optimal.optimal_lengths`).

`freeze(spec)`: the static comparison's world. A mover that is in the arena at t = 0 becomes a
'static' mover where it is then (a keyframed one at its spline's t = 0 point, a transit that
starts at once inside the bounds at its first point, a pedestrian with start_time 0 where it
stands); a transit or pedestrian that enters later, or starts outside the bounds, is left out
(it is nowhere in the arena at t = 0).
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import shapely
from shapely.geometry import LineString
from sim_world.motion import KeyframeMotion, PatrolMotion, route_points, TransitMotion
from sim_world.optimal import reachable
from sim_world.spec import DynamicObstacleSpec, MotionSpec, WorldSpec
from sim_world.validate import validate_spec

__all__ = ['world_problem', 'mover_problem', 'freeze', 'frozen_at_start', 'placed_at_zero',
           'reach', 'scripted_path', 'START_CLEAR', 'CHECK_STEP']

START_CLEAR = 3.0  # [s] movers keep off the start this long: the robot has barely moved
CHECK_STEP = 0.05  # [s] sampling step of a scripted mover's path near the start


def reach(shape) -> float:
    """Radius [m] of the circle about the shape's local origin that holds it."""
    return float(np.hypot(*shapely.get_coordinates(shape).T).max())


def _motion(ob: DynamicObstacleSpec):
    kind = ob.motion.kind
    if kind == 'transit':
        return TransitMotion(ob)
    if kind == 'keyframes':
        return KeyframeMotion(ob)
    if kind == 'patrol':
        return PatrolMotion(ob)
    return None


def _position_at_zero(ob: DynamicObstacleSpec) -> tuple[float, float] | None:
    """Where the mover is at t = 0, or None when it has not entered yet."""
    m = ob.motion
    if m.kind in ('transit', 'social') and m.start_time > 0.0:
        return None
    if m.kind == 'keyframes':
        return KeyframeMotion(ob).position(0.0)
    return float(ob.x), float(ob.y)


def frozen_at_start(spec: WorldSpec) -> list[tuple[DynamicObstacleSpec, float, float]]:
    """Return the movers in the arena at t = 0, with where they are then: (mover, x, y)."""
    out = []
    for ob in spec.dynamic_obstacles:
        if placed_at_zero(ob, spec.bounds) is not None:
            out.append((ob, *_position_at_zero(ob)))
    return out


def freeze(spec: WorldSpec) -> WorldSpec:
    """Return the world with its movers frozen as they are at t = 0 (see the module docstring)."""
    still = MotionSpec(kind='static', speed=0.0)
    movers = tuple(replace(ob, x=float(x), y=float(y), motion=still)
                   for ob, x, y in frozen_at_start(spec))
    return replace(spec, dynamic_obstacles=movers)


def scripted_path(ob: DynamicObstacleSpec) -> list[tuple[float, float]] | None:
    """Return the polyline a scripted mover's origin follows, or None for free movers."""
    m = ob.motion
    if m.kind == 'transit':
        return route_points(ob)
    if m.kind == 'patrol':
        pts = [(float(ob.x), float(ob.y))] + [tuple(map(float, w)) for w in m.waypoints]
        return pts + pts[:1] if m.loop and len(pts) > 2 else pts
    if m.kind == 'keyframes':
        motion = KeyframeMotion(ob)
        period = m.period if m.period > 0.0 else m.keyframes[-1][0] - m.keyframes[0][0]
        ts = np.linspace(0.0, period, max(int(period / CHECK_STEP), 8) + 1)
        return [motion.position(float(t)) for t in ts]
    return None


def _point_problem(spec: WorldSpec, key: str, xy, margin: float) -> str:
    x, y = xy
    r = spec.robot.circumradius
    xmin, ymin, xmax, ymax = spec.bounds
    if min(x - xmin, xmax - x, y - ymin, ymax - y) < r + margin:
        return f'{key}: ({x:.3f}, {y:.3f}) within circumradius + margin of the walls'
    if spec.static_obstacles:
        d = float(shapely.distance(shapely.points(x, y), list(spec.static_obstacles)).min())
        if d < r + margin:
            return f'{key}: ({x:.3f}, {y:.3f}) {d:.3f} m from a static obstacle'
    return ''


def _clear_of_start(ob: DynamicObstacleSpec, start, goal, keep_clear: float) -> str:
    """Why `ob` comes too near the start (or appears too near start or goal), or ''."""
    rad = reach(ob.shape)
    ends = np.array([start, goal], dtype=float)
    where = _position_at_zero(ob) or (float(ob.x), float(ob.y))
    gap = np.hypot(*(ends - where).T) - rad
    if gap.min() < keep_clear:
        return f'appears {gap.min():.2f} m from the {("start", "goal")[int(gap.argmin())]}'
    motion = _motion(ob)
    if motion is not None:
        ts = np.arange(0.0, START_CLEAR + 1e-9, CHECK_STEP)
        pos = np.array([motion.position(float(t)) for t in ts])
        near = np.hypot(pos[:, 0] - start[0], pos[:, 1] - start[1]) - rad
        if near.min() < keep_clear:
            return f'passes {near.min():.2f} m from the start within {START_CLEAR:g} s'
    elif ob.motion.kind in ('bounce', 'random_walk'):
        if gap[0] < keep_clear + ob.motion.speed * START_CLEAR:
            return f'starts {gap[0]:.2f} m from the start at {ob.motion.speed:.2f} m/s'
    return ''


def placed_at_zero(ob: DynamicObstacleSpec, bounds):
    """Return the mover's polygon at t = 0 when it is in the arena then, else None."""
    xy = _position_at_zero(ob)
    if xy is None:
        return None
    poly = shapely.transform(ob.shape, lambda p: p + xy)
    return poly if shapely.box(*bounds).intersects(poly) else None


def mover_problem(ob: DynamicObstacleSpec, start, goal, statics, keep_clear: float,
                  bounds, placed=()) -> str:
    """
    Why one mover may not be in the world, or '' (the mover rules of the module docstring).

    `placed`: the polygons at t = 0 of the movers already in the arena then.
    """
    why = _clear_of_start(ob, start, goal, keep_clear)
    path = scripted_path(ob)
    if not why and len(statics) and path is not None and len(path) > 1:
        lane = LineString(path).buffer(reach(ob.shape), quad_segs=4)
        if shapely.intersects(lane, list(statics)).any():
            why = 'its path runs through a static obstacle'
    poly = placed_at_zero(ob, bounds)
    if not why and poly is not None:
        if len(statics) and shapely.intersects(poly, list(statics)).any():
            why = 'starts on a static obstacle'
        elif len(placed) and shapely.intersects(poly, list(placed)).any():
            why = 'starts on another mover'
    return f'mover {ob.name}: {why}' if why else ''


def _movers_problem(spec: WorldSpec, keep_clear: float) -> str:
    start, placed = (spec.start.x, spec.start.y), []
    for ob in spec.dynamic_obstacles:
        why = mover_problem(ob, start, spec.goal, spec.static_obstacles, keep_clear,
                            spec.bounds, placed)
        if why:
            return why
        poly = placed_at_zero(ob, spec.bounds)
        if poly is not None:
            placed.append(poly)
    return ''


def world_problem(spec: WorldSpec, keep_clear: float, margin: float) -> str:
    """'' when the world is solvable by the rules of the module docstring, else why not."""
    try:
        validate_spec(spec)
    except ValueError as exc:
        return f'invalid: {exc}'
    for key, xy in (('start', (spec.start.x, spec.start.y)), ('goal', spec.goal)):
        why = _point_problem(spec, key, xy, margin)
        if why:
            return why
    why = _movers_problem(spec, keep_clear)
    if why:
        return why
    r = spec.robot.circumradius
    ends = ((spec.start.x, spec.start.y), spec.goal)
    frozen = [p for p in (placed_at_zero(ob, spec.bounds) for ob in spec.dynamic_obstacles)
              if p is not None]
    if reachable(spec.bounds, list(spec.static_obstacles) + frozen, r, *ends):
        return ''
    if frozen and reachable(spec.bounds, list(spec.static_obstacles), r, *ends):
        return 'goal: unreachable with the movers frozen at t = 0'
    return 'goal: unreachable through the static obstacles'
