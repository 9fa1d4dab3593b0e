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
`corridor`: a straight corridor with head-on and overtaking traffic, and alcoves to step into.

The corridor runs west to east over the arena's 14 m (scaled, `profiles.ARENA_SCALE`); the
start is 1 m (scaled) from its west end, the goal 1.5 m from its east end. Its width admits
the robot beside the widest mover with `gap` to spare (the level's range, scaled): width =
2 circumradii + 2 mover radii + gap + 2 * EDGE, so a mover that keeps to its lane (EDGE from
a wall) always leaves the robot room to pass, barely on the hard level. Alcoves (1-4, on
either side) are rectangles cut into the walls, 2 circumradii + 0.1-0.3 m deep and 2
circumradii + 0.3-0.8 m long (scaled). Movers are discs of radius 0.15-0.25 m (scaled),
transits along one lane (a side drawn per mover), with a slight wobble:
- head-on: from beyond the east end to beyond the west end, starting in [0, 1.2 T] (T the
  straight-line time of the robot);
- overtaken: slower than the robot (0.3-0.6 max_v), already in the corridor at t = 0 ahead
  of the robot, leaving through the east end;
- overtaking: faster than the robot (1.2-2 max_v), entering through the west end after
  START_CLEAR seconds and leaving through the east end.
"""

from __future__ import annotations

import shapely
from sim_world.families.base import Context, Draft, Family
from sim_world.families.check import START_CLEAR
from sim_world.families.traffic import place, start_pose, transit

__all__ = ['FAMILY', 'GAP', 'SPEED', 'HEAD_ON', 'OVERTAKEN', 'OVERTAKING', 'ALCOVES', 'EDGE']

GAP = {'easy': (0.5, 0.8), 'medium': (0.25, 0.5), 'hard': (0.1, 0.25)}  # [m] at scale 1
SPEED = {'easy': (0.3, 0.7), 'medium': (0.5, 1.2), 'hard': (0.8, 2.0)}  # x max_v, head-on
HEAD_ON = {'easy': (1, 2), 'medium': (2, 4), 'hard': (3, 6)}
OVERTAKEN = {'easy': (0, 1), 'medium': (1, 1), 'hard': (1, 2)}
OVERTAKING = {'easy': (0, 0), 'medium': (0, 1), 'hard': (1, 2)}
ALCOVES = {'easy': (1, 2), 'medium': (2, 3), 'hard': (3, 4)}
EDGE = 0.05  # [m] at scale 1: a mover's lane keeps this off the wall
MOVER_RADIUS = (0.15, 0.25)  # [m] at scale 1
_BLOCK = 0.2  # [m] wall behind the deepest alcove


def _lane_points(ctx: Context, draft: Draft, y_mid: float, width: float, rad: float,
                 xs: tuple[float, float]) -> list[tuple[float, float]]:
    """Return a lane along the corridor, on a side drawn now, from xs[0] to xs[1] with a wobble."""
    side = 1.0 if ctx.rng.random() < 0.5 else -1.0
    edge = EDGE * ctx.scale
    y = y_mid + side * (0.5 * width - edge - rad)
    wobble = 0.5 * edge
    n = 4
    return [(xs[0] + (xs[1] - xs[0]) * k / n,
             y + (0.0 if k in (0, n) else ctx.uniform(-wobble, wobble) - side * wobble))
            for k in range(n + 1)]


def _alcoves(ctx: Context, length: float, y_lo: float, y_hi: float, depth: float):
    """Rectangles cut into the walls: (lower side, upper side) lists."""
    s = ctx.scale
    lower, upper, taken = [], [], []
    for _ in range(ctx.count(ALCOVES)):
        long = 2.0 * ctx.r + ctx.uniform(0.3, 0.8) * s
        for _ in range(20):
            x = ctx.uniform(2.5 * s, length - 2.5 * s - long)
            if all(x + long + 0.5 * s < a or b + 0.5 * s < x for a, b in taken):
                break
        else:
            continue  # no room left: fewer alcoves
        taken.append((x, x + long))
        d = ctx.uniform(0.1, 0.3) * s + 2.0 * ctx.r
        if ctx.rng.random() < 0.5:
            lower.append(shapely.box(x, y_lo - min(d, depth), x + long, y_lo + 1e-6))
        else:
            upper.append(shapely.box(x, y_hi - 1e-6, x + long, y_hi + min(d, depth)))
    return lower, upper


def _build(ctx: Context) -> Draft:
    s, r = ctx.scale, ctx.r
    length = 14.0 * s
    m_max = MOVER_RADIUS[1] * s
    width = 2.0 * r + 2.0 * m_max + max(ctx.by_level(GAP) * s, 0.06) + 2.0 * EDGE * s
    depth = 2.0 * r + 0.3 * s
    height = width + 2.0 * (depth + _BLOCK)
    y_mid, y_lo, y_hi = 0.5 * height, 0.5 * height - 0.5 * width, 0.5 * height + 0.5 * width
    cut_lo, cut_hi = _alcoves(ctx, length, y_lo, y_hi, depth)
    walls = [shapely.box(0.0, 0.0, length, y_lo).difference(shapely.union_all(cut_lo)),
             shapely.box(0.0, y_hi, length, height).difference(shapely.union_all(cut_hi))]
    spread = 0.5 * width - r - 0.12
    start = (1.0 * s, y_mid + ctx.uniform(-spread, spread))
    goal = (length - 1.5 * s, y_mid + ctx.uniform(-spread, spread))
    draft = Draft((0.0, 0.0, length, height), start_pose(ctx, start, goal, 0.3), goal,
                  [shapely.normalize(w) for w in walls])
    t_straight = (goal[0] - start[0]) / ctx.v
    rad = lambda: ctx.uniform(*MOVER_RADIUS) * s  # noqa: E731 - one draw per mover
    outside = lambda rd: (length + rd + 0.1, -rd - 0.1)  # noqa: E731 - east, west ends

    def head_on(name):
        rd = rad()
        return transit(name, rd, _lane_points(ctx, draft, y_mid, width, rd, outside(rd)),
                       ctx.by_level(SPEED) * ctx.v, ctx.uniform(0.0, 1.2 * t_straight))

    def overtaken(name):
        rd = rad()
        x0 = ctx.uniform(start[0] + ctx.keep_clear + 1.0 * s, 0.6 * length)
        return transit(name, rd, _lane_points(ctx, draft, y_mid, width, rd,
                                              (x0, outside(rd)[0])),
                       ctx.uniform(0.3, 0.6) * ctx.v, 0.0)

    def overtaking(name):
        rd = rad()
        east, west = outside(rd)
        return transit(name, rd, _lane_points(ctx, draft, y_mid, width, rd, (west, east)),
                       ctx.uniform(1.2, 2.0) * ctx.v,
                       ctx.uniform(START_CLEAR, max(START_CLEAR, t_straight)))

    for kind, make in (('head_on', head_on), ('overtaken', overtaken),
                       ('overtaking', overtaking)):
        table = {'head_on': HEAD_ON, 'overtaken': OVERTAKEN, 'overtaking': OVERTAKING}[kind]
        for k in range(ctx.count(table)):
            name = f'{kind}_{k}'
            place(ctx, draft, lambda name=name, make=make: make(name), name)
    return draft


FAMILY = Family(
    name='corridor',
    description='a corridor with head-on and overtaking traffic and alcoves in its walls',
    levels='the room beside a mover (easy 0.5-0.8, medium 0.25-0.5, hard 0.1-0.25 m, '
           'scaled), head-on speed (0.3-0.7 / 0.5-1.2 / 0.8-2.0 x max_v), 1-2 / 2-4 / 3-6 '
           'head-on, 0-1 / 1 / 1-2 overtaken, 0 / 0-1 / 1-2 overtaking movers, 1-2 / 2-3 / '
           '3-4 alcoves',
    build=_build)
