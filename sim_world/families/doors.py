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
`doors`: rooms in a row, joined by doors and funnel-shaped bottlenecks, with passers-by.

A 12 x 7 m arena (scaled, `profiles.ARENA_SCALE`) is cut north to south by 1-3 walls
(0.1-0.2 m thick, scaled), each with one door of 2 circumradii + `spare` (the level's range,
scaled). A wall is straight, or (probability FUNNEL) a funnel: two slanted walls that meet the
door's jambs and open 1-2 m (scaled) wide into one room. The start is 1 m (scaled) from the
west wall, the goal as far from the east wall. Passers-by are discs small enough for the door
(radius 0.15-0.25 m scaled, at most half the door less 3 cm):
- transits from beyond the south or north wall of one room, through a door, to beyond the
  north or south wall of the next room, on a smooth curve; on the hard level each is timed
  to reach its door about when a robot at 50-90 % of its speed would (+-2 s), otherwise it
  starts at a uniform time in [0, 1.2 T], T the straight-line time;
- patrols walking back and forth along a wall (0.3-1 m off it, scaled), past its door.
"""

from __future__ import annotations

import math

import shapely
from shapely.geometry import Polygon
from sim_world.families.base import Context, Draft, Family
from sim_world.families.traffic import patrol, place, start_pose, transit

__all__ = ['FAMILY', 'SPARE', 'WALLS', 'SPEED', 'THROUGH', 'ALONG', 'FUNNEL']

SPARE = {'easy': (0.4, 0.7), 'medium': (0.2, 0.4), 'hard': (0.08, 0.2)}  # [m] at scale 1
WALLS = {'easy': (1, 1), 'medium': (1, 2), 'hard': (2, 3)}
SPEED = {'easy': (0.3, 0.8), 'medium': (0.5, 1.2), 'hard': (0.8, 1.6)}  # x max_v
THROUGH = {'easy': (1, 2), 'medium': (2, 3), 'hard': (3, 5)}
ALONG = {'easy': (0, 1), 'medium': (1, 1), 'hard': (1, 2)}
FUNNEL = 0.4  # probability that a wall is a funnel
AIM_JITTER = 2.0  # [s] hard level


def _wall(ctx: Context, x: float, y_lo: float, y_hi: float, length: float,
          height: float) -> list[Polygon]:
    """Return a wall at x from the south to the north wall with a door from y_lo to y_hi."""
    t = ctx.uniform(0.1, 0.2) * ctx.scale
    if ctx.rng.random() >= FUNNEL:
        return [shapely.box(x - 0.5 * t, 0.0, x + 0.5 * t, y_lo),
                shapely.box(x - 0.5 * t, y_hi, x + 0.5 * t, height)]
    f = ctx.uniform(1.0, 2.0) * ctx.scale * (1.0 if ctx.rng.random() < 0.5 else -1.0)
    # horizontal width of a slanted wall whose thickness across is about t
    ws = t / max(math.sin(math.atan2(min(y_lo, height - y_hi), abs(f))), 0.3)
    arena = shapely.box(0.0, 0.0, length, height)
    return [shapely.normalize(arena.intersection(p)) for p in (
        Polygon([(x - f - 0.5 * ws, 0.0), (x - f + 0.5 * ws, 0.0), (x + 0.5 * t, y_lo),
                 (x - 0.5 * t, y_lo)]),
        Polygon([(x - 0.5 * t, y_hi), (x + 0.5 * t, y_hi), (x - f + 0.5 * ws, height),
                 (x - f - 0.5 * ws, height)]))]


def _through(ctx: Context, draft: Draft, door, rooms, t_straight: float, name: str):
    """Return a transit from outside one room through `door` (x, y, width) to outside the next."""
    s, (_, _, _, height) = ctx.scale, draft.bounds
    (xd, yd, width), (west, east) = door, rooms
    rad = min(ctx.uniform(0.15, 0.25) * s, 0.5 * width - 0.03)
    speed = ctx.by_level(SPEED) * ctx.v
    off = 0.3 * s + rad
    edge = (lambda: -rad - 0.2) if ctx.rng.random() < 0.5 else (lambda: height + rad + 0.2)
    pts = [(ctx.uniform(*west), edge()), (xd - off, yd), (xd + off, yd),
           (ctx.uniform(*east), -rad - 0.2 if ctx.rng.random() < 0.5 else height + rad + 0.2)]
    if ctx.rng.random() < 0.5:
        pts = pts[::-1]
    if ctx.level == 'hard':
        meet = (xd - draft.start.x) / (ctx.uniform(0.5, 0.9) * ctx.v)
        to_door = math.dist(pts[0], pts[1])
        t0 = max(0.0, meet - to_door / speed + ctx.uniform(-AIM_JITTER, AIM_JITTER))
    else:
        t0 = ctx.uniform(0.0, 1.2 * t_straight)
    return transit(name, rad, pts, speed, t0)


def _along(ctx: Context, draft: Draft, door, name: str):
    """Return a patrol along the wall of `door`, 0.3-1 m off it, on a side drawn now."""
    s, (_, _, _, height) = ctx.scale, draft.bounds
    rad = ctx.uniform(0.15, 0.25) * s
    x = door[0] + (1.0 if ctx.rng.random() < 0.5 else -1.0) * (
        0.1 * s + rad + ctx.uniform(0.3, 1.0) * s)
    pts = [(x, rad + 0.2), (x, height - rad - 0.2)]
    if ctx.rng.random() < 0.5:
        pts = pts[::-1]
    return patrol(name, rad, pts, ctx.by_level(SPEED) * ctx.v)


def _build(ctx: Context) -> Draft:
    s = ctx.scale
    length, height = 12.0 * s, 7.0 * s
    start = (1.0 * s, ctx.uniform(0.2, 0.8) * height)
    goal = (length - 1.0 * s, ctx.uniform(0.2, 0.8) * height)
    draft = Draft((0.0, 0.0, length, height), start_pose(ctx, start, goal), goal)
    n = ctx.count(WALLS)
    step = (length - 5.0 * s) / n
    xs = [2.5 * s + (k + 0.5) * step + ctx.uniform(-0.25, 0.25) * step for k in range(n)]
    doors = []
    for x in xs:
        width = 2.0 * ctx.r + ctx.by_level(SPARE) * s
        yd = ctx.uniform(0.15 * height + 0.5 * width, 0.85 * height - 0.5 * width)
        draft.statics.extend(_wall(ctx, x, yd - 0.5 * width, yd + 0.5 * width, length, height))
        doors.append((x, yd, width))
    edges = [0.0] + xs + [length]
    t_straight = math.dist(start, goal) / ctx.v
    for k in range(ctx.count(THROUGH)):
        i = int(ctx.rng.integers(n))
        rooms = ((edges[i] + 0.5 * s, edges[i + 1] - 0.5 * s),
                 (edges[i + 1] + 0.5 * s, edges[i + 2] - 0.5 * s))
        name = f'through_{k}'
        place(ctx, draft, lambda i=i, rooms=rooms, name=name: _through(
            ctx, draft, doors[i], rooms, t_straight, name), name)
    for k in range(ctx.count(ALONG)):
        door = doors[int(ctx.rng.integers(n))]
        name = f'along_{k}'
        place(ctx, draft, lambda door=door, name=name: _along(ctx, draft, door, name), name)
    return draft


FAMILY = Family(
    name='doors',
    description='rooms joined by doors and funnel-shaped bottlenecks, with passers-by '
                'through the doors and along the walls',
    levels="the door's room to spare beyond the robot's diameter (easy 0.4-0.7, medium "
           '0.2-0.4, hard 0.08-0.2 m, scaled), 1 / 1-2 / 2-3 walls, passer speed (0.3-0.8 / '
           '0.5-1.2 / 0.8-1.6 x max_v), 1-2 / 2-3 / 3-5 through the doors (timed to meet the '
           'robot on hard), 0-1 / 1 / 1-2 along the walls',
    build=_build)
