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
`obstacle_field`: cellular-automaton fields of 0.15 m cylinders between start and goal (BARN).

The arena is 12 x 6 m at scale 1 (`profiles.ARENA_SCALE`, at most 1 here: the paper robot's
field is the jackal's, as every cylinder costs ray casting and optimal-path time); the start
is 1 m (scaled) from its west wall, the goal as far from the east wall, and the field fills
the band between them (x from 2 to 10 m at scale 1) over the whole width, on a grid of
CELL = 0.15 m. Each cell is filled with probability `fill` (the level's range, per robot),
then the grid is smoothed `SMOOTH_STEPS` times: a cell fills when at least BORN of its 8
neighbours are filled, and a filled cell stays with at least SURVIVE (beyond the grid counts
as empty). A filled cell is a cylinder of 0.15 m diameter (an octagon whose sides touch the
circle: neighbours touch, nothing passes between them). Cylinders whose four neighbours are
all filled are left out: nothing can reach or see them. No movers: the family measures
driving through clutter.
"""

from __future__ import annotations

import numpy as np
from sim_world.families.base import Context, Draft, Family
from sim_world.families.traffic import start_pose
from sim_world.geometry import regular_polygon

__all__ = ['FAMILY', 'CELL', 'FILL', 'cellular_field']

CELL = 0.15  # [m] grid step and cylinder diameter
SMOOTH_STEPS = (2, 3)  # smoothing passes, drawn uniformly (inclusive)
BORN, SURVIVE = 4, 3  # a cell fills with >= 4 of its 8 neighbours filled, stays with >= 3
# initial fill probability per level and robot: the TurtleBot3 squeezes through 2 free cells,
# the paper robot needs 3 and the jackal 5, so the same fill means very different worlds
FILL = {
    'turtlebot3': {'easy': (0.20, 0.25), 'medium': (0.25, 0.29), 'hard': (0.29, 0.33)},
    'paper': {'easy': (0.18, 0.23), 'medium': (0.23, 0.27), 'hard': (0.27, 0.31)},
    'jackal': {'easy': (0.16, 0.20), 'medium': (0.20, 0.23), 'hard': (0.23, 0.27)},
}
_OCTAGON_R = 0.5 * CELL / np.cos(np.pi / 8.0)  # [m] circumradius of the touching octagon


def cellular_field(rng: np.random.Generator, shape: tuple[int, int], fill: float,
                   steps: int) -> np.ndarray:
    """Return a boolean grid (rows, cols): random fill, then `steps` passes of BORN / SURVIVE."""
    grid = rng.random(shape) < fill
    for _ in range(steps):
        padded = np.pad(grid, 1).astype(np.int8)
        rows, cols = shape
        around = sum(padded[i:i + rows, j:j + cols] for i in range(3) for j in range(3)) - grid
        grid = (around >= BORN) | (grid & (around >= SURVIVE))
    return grid


def _visible(grid: np.ndarray) -> np.ndarray:
    """Return the filled cells with at least one empty 4-neighbour (or on the grid's edge)."""
    p = np.pad(grid, 1)
    inner = p[:-2, 1:-1] & p[2:, 1:-1] & p[1:-1, :-2] & p[1:-1, 2:]
    return grid & ~inner


def _build(ctx: Context) -> Draft:
    s = min(ctx.scale, 1.0)  # the paper robot's field is the jackal's: cylinders cost
    length, width = 12.0 * s, 6.0 * s
    x0, x1 = 2.0 * s, length - 2.0 * s
    cols, rows = int((x1 - x0) // CELL), int(width // CELL)
    fill = ctx.by_level(FILL[ctx.robot_name])
    steps = int(ctx.rng.integers(SMOOTH_STEPS[0], SMOOTH_STEPS[1] + 1))
    grid = cellular_field(ctx.rng, (rows, cols), fill, steps)
    pad_y = 0.5 * (width - rows * CELL)
    iy, ix = np.nonzero(_visible(grid))
    cylinders = [regular_polygon(8, _OCTAGON_R, x0 + (i + 0.5) * CELL,
                                 pad_y + (j + 0.5) * CELL, np.pi / 8.0)
                 for j, i in zip(iy.tolist(), ix.tolist())]
    start = (1.0 * s, ctx.uniform(0.25, 0.75) * width)
    goal = (length - 1.0 * s, ctx.uniform(0.25, 0.75) * width)
    return Draft((0.0, 0.0, length, width), start_pose(ctx, start, goal), goal, cylinders)


FAMILY = Family(
    name='obstacle_field',
    description='cellular-automaton fields of 0.15 m cylinders (BARN-like) between start and '
                'goal; no movers',
    levels='the initial fill probability (FILL, per robot: easy 16-25 %, medium 20-29 %, '
           'hard 23-33 %), then 2-3 smoothing passes',
    build=_build)
