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
`cluttered_room`: a furnished room (tables, shelves, desks, sofas, round tables) and a few movers.

The room is 10 x 8 m (scaled, `profiles.ARENA_SCALE`). The start is near one corner (1-1.5 m
in from both walls, scaled), the goal near the opposite one. On the medium and hard levels
the room is split (probability PARTITION) by a wall across it with a door of 2 circumradii +
0.3-0.6 m (scaled). Furniture (sizes in metres at scale 1):
- table: a 0.8-1.6 x 0.6-1.0 rectangle; sofa: 1.6-2.2 x 0.8-0.9; round table: a disc of
  0.2-0.5 radius; desk: an L with 1.0-1.6 arms 0.5-0.7 thick; all turned by a multiple of
  90 deg (+-10 deg on the medium and hard levels); shelf: 1.0-2.0 x 0.3-0.45, its back
  against a wall.
A piece keeps `gap` (the level's) from the others and from the walls, or stands against a wall
(a piece drawn nearer than `gap` to a wall is pushed onto it); it keeps clear of the start,
the goal and the door. Movers are discs of radius 0.12-0.25 m (scaled): random walkers
(turn rate 0.3-1 rad/s) and patrols round 2-3 free points.
"""

from __future__ import annotations

import math

import shapely
from shapely import affinity
from shapely.geometry import Polygon
from sim_world.families.base import Context, Draft, Family, Reject
from sim_world.families.traffic import free_mover, free_point, patrol, place, start_pose

__all__ = ['FAMILY', 'PIECES', 'GAP', 'MOVERS', 'SPEED', 'PARTITION']

PIECES = {'easy': (5, 8), 'medium': (9, 13), 'hard': (14, 18)}
GAP = {'easy': 0.4, 'medium': 0.15, 'hard': -1.0}  # [m] at scale 1, beyond 2 circumradii;
# hard: any gap of at least HARD_GAP (some close, the solvability check keeps a way open)
HARD_GAP = 0.05  # [m]
MOVERS = {'easy': (1, 1), 'medium': (1, 2), 'hard': (2, 4)}
SPEED = {'easy': (0.2, 0.5), 'medium': (0.3, 0.8), 'hard': (0.5, 1.2)}  # x max_v
PARTITION = 0.5
_TRIES = 60


def _piece(ctx: Context, x: float, y: float) -> tuple[Polygon, bool]:
    """Return a piece of furniture about (x, y), and whether it goes against a wall (a shelf)."""
    s, u = ctx.scale, ctx.uniform
    kind = int(ctx.rng.integers(5))
    turn = 90.0 * int(ctx.rng.integers(4)) + (u(-10.0, 10.0) if ctx.level != 'easy' else 0.0)
    if kind == 0:
        poly = shapely.box(-0.5, -0.5, 0.5, 0.5)
        poly = affinity.scale(poly, u(0.8, 1.6) * s, u(0.6, 1.0) * s, origin=(0, 0))
    elif kind == 1:
        poly = affinity.scale(shapely.box(-0.5, -0.5, 0.5, 0.5), u(1.6, 2.2) * s,
                              u(0.8, 0.9) * s, origin=(0, 0))
    elif kind == 2:
        return shapely.Point(x, y).buffer(u(0.2, 0.5) * s, quad_segs=4), False
    elif kind == 3:
        a, b, t = u(1.0, 1.6) * s, u(1.0, 1.6) * s, u(0.5, 0.7) * s
        poly = Polygon([(0, 0), (a, 0), (a, t), (t, t), (t, b), (0, b)])
    else:
        poly = affinity.scale(shapely.box(-0.5, -0.5, 0.5, 0.5), u(1.0, 2.0) * s,
                              u(0.3, 0.45) * s, origin=(0, 0))
        turn = 90.0 * int(ctx.rng.integers(4))
    poly = affinity.translate(affinity.rotate(poly, turn, origin=(0, 0)), x, y)
    return poly, kind == 4


def _onto_wall(poly: Polygon, bounds, gap: float, always: bool) -> Polygon:
    """Push a piece onto the nearest wall when nearer than `gap` (or `always`)."""
    x0, y0, x1, y1 = bounds
    px0, py0, px1, py1 = poly.bounds
    gaps = {(-(px0 - x0), 0.0): px0 - x0, (x1 - px1, 0.0): x1 - px1,
            (0.0, -(py0 - y0)): py0 - y0, (0.0, y1 - py1): y1 - py1}
    (dx, dy), g = min(gaps.items(), key=lambda kv: kv[1])
    return affinity.translate(poly, dx, dy) if always or g < gap else poly


def _furnish(ctx: Context, draft: Draft, keep_off) -> None:
    """Place the level's furniture (see the module docstring)."""
    s = ctx.scale
    extra = GAP[ctx.level]
    gap = 2.0 * ctx.r + extra * s if extra >= 0.0 else HARD_GAP
    arena = shapely.box(*draft.bounds)
    walls = list(draft.statics)  # a partition, if any: furniture keeps `gap` from it too
    x0, y0, x1, y1 = draft.bounds
    for k in range(ctx.count(PIECES)):
        for _ in range(_TRIES):
            poly, shelf = _piece(ctx, ctx.uniform(x0, x1), ctx.uniform(y0, y1))
            poly = _onto_wall(poly, draft.bounds, gap, shelf)
            if not arena.contains(poly) or shapely.intersects(poly, keep_off).any():
                continue
            others = draft.statics[len(walls):] + walls
            if others and shapely.distance(poly, others).min() < gap:
                continue
            draft.statics.append(poly)
            break
        else:
            raise Reject(f'no room for piece {k} ({_TRIES} tries)')


def _partition(ctx: Context, draft: Draft) -> list:
    """Return a wall across the room with a door (medium and hard, probability PARTITION)."""
    if ctx.level == 'easy' or ctx.rng.random() >= PARTITION:
        return []
    s, (x0, y0, x1, y1) = ctx.scale, draft.bounds
    x = 0.5 * (x0 + x1) + ctx.uniform(-1.0, 1.0) * s
    width = 2.0 * ctx.r + ctx.uniform(0.3, 0.6) * s
    yd = ctx.uniform(y0 + 0.8 * s + 0.5 * width, y1 - 0.8 * s - 0.5 * width)
    t = 0.15 * s
    draft.statics += [shapely.box(x - t / 2, y0, x + t / 2, yd - width / 2),
                      shapely.box(x - t / 2, yd + width / 2, x + t / 2, y1)]
    return [shapely.Point(x, yd).buffer(2.0 * ctx.r + 0.5 * s, quad_segs=4)]


def _mover(ctx: Context, draft: Draft, name: str):
    s = ctx.scale
    rad = ctx.uniform(0.12, 0.25) * s
    speed = ctx.by_level(SPEED) * ctx.v
    clear = rad + 0.1 * s
    try:
        pts = [free_point(ctx, draft.bounds, draft.statics, clear, tries=20)
               for _ in range(int(ctx.rng.integers(2, 4)))]
    except Reject:
        return None
    if ctx.rng.random() < 0.5:
        return free_mover(name, rad, pts[0], 'random_walk', speed,
                          ctx.uniform(-math.pi, math.pi), ctx.uniform(0.3, 1.0))
    return patrol(name, rad, pts, speed, loop=len(pts) > 2)


def _build(ctx: Context) -> Draft:
    s = ctx.scale
    length, width = 10.0 * s, 8.0 * s
    cx, cy = int(ctx.rng.integers(2)), int(ctx.rng.integers(2))
    inset = lambda: ctx.uniform(1.0, 1.5) * s  # noqa: E731 - one draw per coordinate
    corner = lambda i, j: (inset() if i == 0 else length - inset(),  # noqa: E731
                           inset() if j == 0 else width - inset())
    start, goal = corner(cx, cy), corner(1 - cx, 1 - cy)
    draft = Draft((0.0, 0.0, length, width), start_pose(ctx, start, goal), goal)
    doors = _partition(ctx, draft)
    ends = [shapely.Point(p).buffer(ctx.r + 0.1 + 0.15 * s, quad_segs=4) for p in (start, goal)]
    _furnish(ctx, draft, ends + doors)
    for k in range(ctx.count(MOVERS)):
        name = f'mover_{k}'
        place(ctx, draft, lambda name=name: _mover(ctx, draft, name), name)
    return draft


FAMILY = Family(
    name='cluttered_room',
    description='a furnished room (tables, shelves, L-shaped desks, sofas, round tables), '
                'sometimes split by a wall with a door, with a few random walkers and patrols',
    levels='pieces (easy 5-8, medium 9-13, hard 14-18), the gap between them (2 circumradii '
           '+ 0.4 m / + 0.15 m, scaled / any >= 0.05 m), movers (1 / 1-2 / 2-4) and their '
           'speed (0.2-0.5 / 0.3-0.8 / 0.5-1.2 x max_v); a partition on medium and hard '
           '(half the seeds)',
    build=_build)
