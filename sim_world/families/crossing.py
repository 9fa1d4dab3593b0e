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
`crossing`: traffic crossing the robot's way on smooth curves at 0.3-2x the robot's speed.

A 12 x 8 m arena at scale 1 (`profiles.ARENA_SCALE`), the start 1 m (scaled) from the west
wall, the goal as far from the east wall. Movers are discs of radius 0.15-0.3 m (scaled):
- transits that enter through the south or north wall, cross the robot's line on a smooth
  curve through two inner points, and leave through the other side (or an end wall when
  their course is diagonal). On the medium and hard levels a transit is timed to reach the
  robot's line about when a robot at 50-90 % of its speed would (within +-3 s, +-1 s); on the
  easy level it starts at a uniform time in [0, 1.5 T], T the straight-line time;
- keyframed loops: closed splines through 5-7 points around an ellipse (radii 0.8-2 m,
  scaled), repeating all run long.
A few round pillars (radius 0.2-0.4 m, scaled) stand on the medium and hard levels.
"""

from __future__ import annotations

import math

import numpy as np
from sim_world.families.base import Context, Draft, Family
from sim_world.families.check import scripted_path
from sim_world.families.traffic import inside, keyframe_loop, place, scatter, start_pose, transit
from sim_world.geometry import circle

__all__ = ['FAMILY', 'SPEED', 'TRANSITS', 'LOOPS', 'PILLARS']

SPEED = {'easy': (0.3, 0.8), 'medium': (0.5, 1.4), 'hard': (0.8, 2.0)}  # x robot's max_v
TRANSITS = {'easy': (3, 5), 'medium': (6, 8), 'hard': (9, 12)}
LOOPS = {'easy': (0, 1), 'medium': (1, 2), 'hard': (2, 3)}
PILLARS = {'easy': (0, 0), 'medium': (0, 2), 'hard': (1, 3)}
AIM_JITTER = {'medium': 3.0, 'hard': 1.0}  # [s]


def _radius(ctx: Context) -> float:
    return ctx.uniform(0.15, 0.3) * ctx.scale


def _transit(ctx: Context, draft: Draft, name: str):
    s, (_, _, length, width) = ctx.scale, draft.bounds
    rad, speed = _radius(ctx), ctx.by_level(SPEED) * ctx.v
    xc = ctx.uniform(0.2, 0.85) * length
    lo, hi = -rad - 0.2, width + rad + 0.2
    pts = [(xc + ctx.uniform(-0.3, 0.3) * width, lo),
           (xc + ctx.uniform(-1.0, 1.0) * s, ctx.uniform(0.3, 0.45) * width),
           (xc + ctx.uniform(-1.0, 1.0) * s, ctx.uniform(0.55, 0.7) * width),
           (xc + ctx.uniform(-0.3, 0.3) * width, hi)]
    if ctx.rng.random() < 0.5:
        pts = pts[::-1]
    line_y = 0.5 * (draft.start.y + draft.goal[1])
    to_line = math.hypot(pts[1][0] - pts[0][0], line_y - pts[0][1])  # [m] about
    if ctx.level == 'easy':
        t0 = ctx.uniform(0.0, 1.5 * _straight_time(ctx, draft))
    else:
        meet = (xc - draft.start.x) / (ctx.uniform(0.5, 0.9) * ctx.v)
        jitter = AIM_JITTER[ctx.level]
        t0 = max(0.0, meet - to_line / speed + ctx.uniform(-jitter, jitter))
    return transit(name, rad, pts, speed, t0)


def _straight_time(ctx: Context, draft: Draft) -> float:
    return math.dist((draft.start.x, draft.start.y), draft.goal) / ctx.v


def _loop(ctx: Context, draft: Draft, name: str):
    s = ctx.scale
    rad, speed = _radius(ctx), ctx.by_level(SPEED) * ctx.v
    b = draft.bounds
    cx = ctx.uniform(b[0] + 3.0 * s, b[2] - 3.0 * s)
    cy = ctx.uniform(b[1] + 1.5 * s, b[3] - 1.5 * s)
    rx, ry = ctx.uniform(0.8, 2.0) * s, ctx.uniform(0.8, 2.0) * s
    n = int(ctx.rng.integers(5, 8))
    a = ctx.uniform(0.0, 2.0 * math.pi) + np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
    a = a + ctx.rng.uniform(-0.25, 0.25, n) * (2.0 * math.pi / n)
    k = ctx.rng.uniform(0.8, 1.2, n)
    pts = np.column_stack([cx + k * rx * np.cos(a), cy + k * ry * np.sin(a)])
    if ctx.rng.random() < 0.5:
        pts = pts[::-1]
    ob = keyframe_loop(name, rad, pts, speed)
    return ob if inside(scripted_path(ob), b, rad) else None


def _build(ctx: Context) -> Draft:
    s = ctx.scale
    length, width = 12.0 * s, 8.0 * s
    start = (1.0 * s, ctx.uniform(0.35, 0.65) * width)
    goal = (length - 1.0 * s, ctx.uniform(0.35, 0.65) * width)
    draft = Draft((0.0, 0.0, length, width), start_pose(ctx, start, goal), goal)
    scatter(ctx, draft, ctx.count(PILLARS),
            lambda x, y: circle(x, y, ctx.uniform(0.2, 0.4) * s, 16),
            (2.5 * s, 1.0 * s, length - 2.5 * s, width - 1.0 * s),
            gap=2.0 * ctx.r + 0.3 * s, end_gap=ctx.keep_clear + ctx.r)
    for k in range(ctx.count(TRANSITS)):
        place(ctx, draft, lambda k=k: _transit(ctx, draft, f'transit_{k}'), f'transit_{k}')
    for k in range(ctx.count(LOOPS)):
        place(ctx, draft, lambda k=k: _loop(ctx, draft, f'loop_{k}'), f'loop_{k}')
    return draft


FAMILY = Family(
    name='crossing',
    description="traffic crossing the robot's way on smooth curves (transits entering and "
                "leaving the arena, keyframed loops) at 0.3-2x the robot's speed",
    levels='mover speed (easy 0.3-0.8, medium 0.5-1.4, hard 0.8-2.0 x max_v), 3-5 / 6-8 / '
           '9-12 transits, 0-1 / 1-2 / 2-3 loops, 0 / 0-2 / 1-3 pillars; medium and hard '
           'transits timed to meet the robot',
    build=_build)
