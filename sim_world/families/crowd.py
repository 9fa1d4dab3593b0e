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
`crowd`: a hall with 10-40 pedestrians of a social-force crowd (motion kind 'social').

The hall is 12 x 8 m times max(scale, 0.75) (`profiles.ARENA_SCALE`: people keep their size,
so the TurtleBot3's hall is not halved), the start 1 m from its west wall, the goal as far
from the east wall. Pedestrians are discs of radius 0.2-0.28 m walking at a preferred speed
(the level's range, in m/s whatever the robot) and avoid each other, the robot, walls and
pillars (`sim_world.crowd`). About 60 % wander: they stand in the hall at t = 0 and walk round
2-3 points of it and back to where they stood, forever (loop). The others cross: they appear
at the south or north wall at a uniform time in [0, 1.2 T] (T the robot's straight-line time;
never on another crosser appearing within ENTRY_GAP), walk through a point of the hall to the
opposite wall and leave there. Waypoints keep 0.1 m beyond a pedestrian's radius from the
walls, and a walker's legs keep that far from the pillars.
"""

from __future__ import annotations

import math

import shapely
from shapely.geometry import LineString
from sim_world.families.base import Context, Draft, Family
from sim_world.families.check import reach
from sim_world.families.traffic import place, scatter, social, start_pose
from sim_world.geometry import circle

__all__ = ['FAMILY', 'PEDESTRIANS', 'SPEED', 'PILLARS', 'WANDER', 'RADIUS']

PEDESTRIANS = {'easy': (10, 19), 'medium': (20, 29), 'hard': (30, 40)}
SPEED = {'easy': (0.4, 0.9), 'medium': (0.6, 1.2), 'hard': (0.8, 1.5)}  # [m/s] preferred
PILLARS = {'easy': (0, 0), 'medium': (0, 2), 'hard': (2, 4)}
WANDER = 0.6  # share of pedestrians that wander (the others cross)
RADIUS = (0.2, 0.28)  # [m]
ENTRY_GAP = 3.0  # [s] crossers appearing at one place are this far apart in time


def _point(ctx: Context, draft: Draft, rad: float) -> tuple[float, float]:
    x0, y0, x1, y1 = draft.bounds
    g = rad + 0.1
    return ctx.uniform(x0 + g, x1 - g), ctx.uniform(y0 + g, y1 - g)


def _walker(ctx: Context, draft: Draft, t_straight: float, name: str):
    """One pedestrian (a wanderer or a crosser), or None when a leg meets a pillar."""
    rad = ctx.uniform(*RADIUS)
    speed = ctx.by_level(SPEED)
    x0, y0, x1, y1 = draft.bounds
    if ctx.rng.random() < WANDER:
        n = int(ctx.rng.integers(3, 5))
        pts = [_point(ctx, draft, rad) for _ in range(n)]
        ob = social(name, rad, pts, speed, 0.0, loop=True)
        legs = pts + pts[:1]
    else:
        south = ctx.rng.random() < 0.5
        ya, yb = (y0 + rad + 0.1, y1 - rad - 0.1)[::1 if south else -1]
        pts = [(ctx.uniform(x0 + 1.5, x1 - 1.5), ya), _point(ctx, draft, rad),
               (ctx.uniform(x0 + 1.5, x1 - 1.5), yb)]
        ob = social(name, rad, pts, speed, ctx.uniform(0.0, 1.2 * t_straight), loop=False)
        legs = pts
        if _crowded_entry(draft, ob):
            return None
    if draft.statics:
        lane = LineString(legs).buffer(rad + 0.1, quad_segs=4)
        if shapely.intersects(lane, draft.statics).any():
            return None
    return ob


def _crowded_entry(draft: Draft, ob) -> bool:
    """Return True when a crosser would appear on another one that appears within ENTRY_GAP s."""
    rad = reach(ob.shape)
    for other in draft.movers:
        m = other.motion
        if not m.loop and abs(m.start_time - ob.motion.start_time) < ENTRY_GAP and math.hypot(
                other.x - ob.x, other.y - ob.y) < rad + reach(other.shape) + 0.1:
            return True
    return False


def _build(ctx: Context) -> Draft:
    c = max(ctx.scale, 0.75)
    length, width = 12.0 * c, 8.0 * c
    start = (1.0 * c, ctx.uniform(0.3, 0.7) * width)
    goal = (length - 1.0 * c, ctx.uniform(0.3, 0.7) * width)
    draft = Draft((0.0, 0.0, length, width), start_pose(ctx, start, goal), goal)
    scatter(ctx, draft, ctx.count(PILLARS),
            lambda x, y: circle(x, y, ctx.uniform(0.2, 0.4) * c, 16),
            (2.5 * c, 1.5 * c, length - 2.5 * c, width - 1.5 * c),
            gap=2.0 * ctx.r + 1.0, end_gap=ctx.keep_clear + ctx.r)
    t_straight = math.dist(start, goal) / ctx.v
    for k in range(ctx.count(PEDESTRIANS)):
        name = f'pedestrian_{k}'
        place(ctx, draft, lambda name=name: _walker(ctx, draft, t_straight, name), name)
    return draft


FAMILY = Family(
    name='crowd',
    description='a hall with 10-40 pedestrians of a social-force crowd, wandering and '
                'crossing, avoiding each other and the robot',
    levels='pedestrians (easy 10-19, medium 20-29, hard 30-40), preferred speed (0.4-0.9 / '
           '0.6-1.2 / 0.8-1.5 m/s), pillars (0 / 0-2 / 2-4)',
    build=_build)
