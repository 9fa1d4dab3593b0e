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
Building blocks of the families' movers and layouts: shapes, motions, placement with redraws.

Every mover is a disc (`disc`, a 16-gon inscribed in the circle). Scripted motions (transit,
patrol, keyframes) are built here so that their speeds are what the family drew: a keyframed
loop's times are scaled so that its fastest point moves at the drawn speed (the spline
through evenly timed keyframes would overshoot it).
"""

from __future__ import annotations

import math

from mld_nav.types import Pose2D
import numpy as np
import shapely
from shapely.geometry import Polygon
from sim_world.families.base import Context, Draft, Reject
from sim_world.families.check import mover_problem, placed_at_zero
from sim_world.geometry import circle
from sim_world.motion import KeyframeMotion
from sim_world.spec import DynamicObstacleSpec, MotionSpec

__all__ = ['disc', 'transit', 'patrol', 'social', 'keyframe_loop', 'free_mover', 'place',
           'start_pose', 'free_point', 'inside', 'scatter', 'MOVER_TRIES', 'DISC_SEGMENTS']

MOVER_TRIES = 30  # draws of one mover before the whole layout is redrawn
DISC_SEGMENTS = 16
_SPEED_SAMPLES = 400  # points per period where a keyframed loop's speed is measured


def disc(radius: float) -> Polygon:
    """Return a round mover of `radius` [m] about its origin."""
    return circle(0.0, 0.0, radius, DISC_SEGMENTS)


def _pts(points) -> tuple[tuple[float, float], ...]:
    return tuple((float(x), float(y)) for x, y in points)


def transit(name: str, radius: float, points, speed: float, start_time: float = 0.0,
            smooth: bool = True) -> DynamicObstacleSpec:
    """Once along `points` (a smooth curve through them) at `speed` from `start_time`."""
    pts = _pts(points)
    return DynamicObstacleSpec(disc(radius), pts[0][0], pts[0][1], MotionSpec(
        kind='transit', speed=float(speed), waypoints=pts[1:], loop=False,
        start_time=float(start_time), smooth=smooth), name)


def patrol(name: str, radius: float, points, speed: float,
           loop: bool = False) -> DynamicObstacleSpec:
    """Back and forth along `points` (round them when `loop`) at `speed`."""
    pts = _pts(points)
    return DynamicObstacleSpec(disc(radius), pts[0][0], pts[0][1], MotionSpec(
        kind='patrol', speed=float(speed), waypoints=pts[1:], loop=loop), name)


def social(name: str, radius: float, points, speed: float, start_time: float = 0.0,
           loop: bool = False) -> DynamicObstacleSpec:
    """Return a pedestrian from points[0] through the others at preferred `speed`."""
    pts = _pts(points)
    return DynamicObstacleSpec(disc(radius), pts[0][0], pts[0][1], MotionSpec(
        kind='social', speed=float(speed), waypoints=pts[1:], loop=loop,
        start_time=float(start_time)), name)


def free_mover(name: str, radius: float, xy, kind: str, speed: float, heading: float,
               turn_rate: float = 0.5) -> DynamicObstacleSpec:
    """Return a bouncing or random-walking mover."""
    return DynamicObstacleSpec(disc(radius), float(xy[0]), float(xy[1]), MotionSpec(
        kind=kind, speed=float(speed), heading=float(heading), turn_rate=float(turn_rate)), name)


def keyframe_loop(name: str, radius: float, points, speed: float) -> DynamicObstacleSpec:
    """Return a periodic spline through `points` whose fastest point moves at `speed` [m/s]."""
    pts = np.asarray(_pts(points))
    closed = np.vstack([pts, pts[:1]])
    chord = np.hypot(*np.diff(closed, axis=0).T)
    times = np.concatenate([[0.0], np.cumsum(chord)]) / speed  # [s] at about `speed`
    for _ in range(2):  # the second pass only corrects rounding
        ob = _loop_spec(name, radius, pts, times)
        motion = KeyframeMotion(ob)
        ts = np.linspace(0.0, times[-1], _SPEED_SAMPLES, endpoint=False)
        fastest = max(math.hypot(*motion.velocity(float(t))) for t in ts)
        times = times * (fastest / speed)
    return _loop_spec(name, radius, pts, times)


def _loop_spec(name: str, radius: float, pts: np.ndarray, times: np.ndarray):
    kf = tuple((float(t), float(x), float(y)) for t, (x, y) in zip(times[:-1], pts))
    return DynamicObstacleSpec(disc(radius), kf[0][1], kf[0][2], MotionSpec(
        kind='keyframes', speed=0.0, keyframes=kf, period=float(times[-1])), name)


def place(ctx: Context, draft: Draft, make, label: str) -> DynamicObstacleSpec:
    """
    Draw a mover with `make()` until it passes the mover rules, and add it to the draft.

    `make()` returns a DynamicObstacleSpec, or None when its own constraints failed (a draw
    too). Raises Reject (the layout is redrawn) after MOVER_TRIES draws.
    """
    placed = [p for p in (placed_at_zero(ob, draft.bounds) for ob in draft.movers)
              if p is not None]
    start = (draft.start.x, draft.start.y)
    why = ''
    for _ in range(MOVER_TRIES):
        ob = make()
        if ob is None:
            why = 'its own constraints failed'
            continue
        why = mover_problem(ob, start, draft.goal, draft.statics, ctx.keep_clear,
                            draft.bounds, placed)
        if not why:
            draft.movers.append(ob)
            return ob
    raise Reject(f'{label}: {why} ({MOVER_TRIES} tries)')


def start_pose(ctx: Context, xy, goal, spread: float = math.pi / 3.0) -> Pose2D:
    """Return the start at `xy`, heading towards the goal within +-spread [rad]."""
    heading = math.atan2(goal[1] - xy[1], goal[0] - xy[0]) + ctx.uniform(-spread, spread)
    return Pose2D(float(xy[0]), float(xy[1]), math.atan2(math.sin(heading), math.cos(heading)))


def inside(points, bounds, gap: float) -> bool:
    """Return True when every point (x, y) lies inside `bounds` by at least `gap` [m]."""
    p = np.asarray(points, dtype=float)
    x0, y0, x1, y1 = bounds
    return bool((p[:, 0] >= x0 + gap).all() and (p[:, 0] <= x1 - gap).all()
                and (p[:, 1] >= y0 + gap).all() and (p[:, 1] <= y1 - gap).all())


def free_point(ctx: Context, region, statics, clearance: float, avoid=(),
               avoid_gap: float = 0.0, tries: int = 50) -> tuple[float, float]:
    """
    Draw a uniform point of `region` (x0, y0, x1, y1) clear of the obstacles and of `avoid`.

    The point is at least `clearance` from every static obstacle and `avoid_gap` from every
    point of `avoid`; Reject after `tries` draws.
    """
    x0, y0, x1, y1 = region
    for _ in range(tries):
        x, y = ctx.uniform(x0, x1), ctx.uniform(y0, y1)
        p = shapely.points(x, y)
        if statics and shapely.distance(p, list(statics)).min() < clearance:
            continue
        if len(avoid) and np.hypot(*(np.asarray(avoid) - (x, y)).T).min() < avoid_gap:
            continue
        return x, y
    raise Reject(f'no free point in {tuple(round(v, 2) for v in region)} ({tries} tries)')


def scatter(ctx: Context, draft: Draft, n: int, make, region, gap: float,
            end_gap: float, tries: int = 50) -> None:
    """
    Add `n` static obstacles `make(x, y)` at uniform points of `region` (x0, y0, x1, y1).

    Each keeps `gap` [m] from the static obstacles already there and `end_gap` from the start
    and the goal, and lies inside the bounds; Reject after `tries` draws for one of them.
    """
    ends = shapely.points([(draft.start.x, draft.start.y), draft.goal])
    arena = shapely.box(*draft.bounds)
    for k in range(n):
        for _ in range(tries):
            poly = make(ctx.uniform(region[0], region[2]), ctx.uniform(region[1], region[3]))
            if not arena.contains(poly) or shapely.distance(poly, ends).min() < end_gap:
                continue
            if draft.statics and shapely.distance(poly, draft.statics).min() < gap:
                continue
            draft.statics.append(poly)
            break
        else:
            raise Reject(f'no room for static obstacle {k} ({tries} tries)')
