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
Escaping local minima (our addition; the paper claims it without giving a mechanism).

A greedy "nearer to the goal" rule (eq. 15) is trapped by concave obstacles and mazes. We give
the robot a memory built only from its own scans: a coarse occupancy grid around the start and
the goal (hits from static points, cleared along free beams), and a wavefront from the goal
through it (Dijkstra on the 8-connected grid, unknown cells counted as free, walls inflated and
their surroundings made costly). Priority 1 then ranks candidates by this distance-to-goal
instead of the straight-line distance; in open space the two agree (the field is only used when
the remembered walls cut the straight line from the robot to the goal), so the paper's
behaviour is unchanged where it works and the robot leaves traps and solves mazes where it
would not.
"""

from __future__ import annotations

import math

from mld_nav.mld import kernels
import numpy as np
from scipy import ndimage

__all__ = ['ScanMemory', 'surface_samples']

BLOCKED_COST = 1000.0  # multiplier on cells inside the (inflated) walls (finite: never trapped)


class ScanMemory:
    """Occupancy memory and distance-to-goal field of one run (reset with the goal)."""

    def __init__(self, start: tuple[float, float], goal: tuple[float, float], cell: float,
                 padding: float, max_cells: int):
        centre = 0.5 * (np.asarray(start, float) + np.asarray(goal, float))
        half = 0.5 * float(np.max(np.abs(np.subtract(goal, start)))) + padding  # a square
        lo, hi = centre - half, centre + half
        size = hi - lo
        cell = max(cell, math.sqrt(size[0] * size[1] / max_cells))
        self.cell = cell
        self.origin = lo
        self.shape = (int(math.ceil(size[1] / cell)) + 1, int(math.ceil(size[0] / cell)) + 1)
        self.hits = np.zeros(self.shape, dtype=np.int16)
        self.goal = np.asarray(goal, dtype=float)
        self.field_time = -math.inf
        self._wave: list | None = None  # the wavefront: its costs and the search's state
        self._aimed = False  # whether the search has its heuristic (the first `_settle`)
        self.dirty = False
        self.penalty = np.zeros(self.shape)  # extra cost where the robot got stuck
        self.stalls = 0  # places marked (mark_stall)
        # scratch of `update`: cells marked, the cells touched and whether each was occupied
        self._mark = np.zeros(self.hits.size, dtype=np.int64)
        self._touched = np.empty(self.hits.size, dtype=np.int64)
        self._before = np.empty(self.hits.size, dtype=bool)

    def cells(self, xy: np.ndarray):
        """Row, column and in-grid mask of points [m]."""
        ij = np.floor((xy - self.origin) / self.cell).astype(np.int64)
        ok = (ij[:, 0] >= 0) & (ij[:, 1] >= 0) & (ij[:, 0] < self.shape[1]) & (
            ij[:, 1] < self.shape[0])
        return ij[:, 1], ij[:, 0], ok

    def update(self, wall_xy: np.ndarray, sensor: tuple[float, float], angles: np.ndarray,
               ranges: np.ndarray, hits_needed: int) -> None:
        """Add hits along static surfaces; clear cells along beams, well short of the hit."""
        step = self.cell
        back = max(3.0 * step, 0.3)  # [m] grazing beams must not erode the wall they skim
        samples = np.arange(step, ranges.max(initial=0.0) - back, step)
        self.hits = np.ascontiguousarray(self.hits)
        angles = np.ascontiguousarray(angles, dtype=float)
        changed = kernels.memory_update(
            (self.hits, self.origin, float(self.cell), int(hits_needed)),
            (np.asarray(sensor, dtype=float), np.cos(angles), np.sin(angles),
             np.ascontiguousarray(ranges, dtype=float)),
            samples.astype(float), float(back), np.ascontiguousarray(wall_xy, dtype=float),
            (self._mark, self._touched, self._before))
        if changed:  # the occupancy can only have changed in the cells touched
            self.dirty = True

    def blocked_line(self, a: np.ndarray, b: np.ndarray, hits_needed: int,
                     clearance: float) -> bool:
        """
        Tell whether a remembered wall lies within `clearance` of the segment a-b [m].

        A wall: the centre of a cell with `hits_needed` hits. Compiled: kernels.line_blocked.
        """
        return bool(kernels.line_blocked(self.hits, int(hits_needed), self.origin,
                                         float(self.cell), np.asarray(a, dtype=float),
                                         np.asarray(b, dtype=float), float(clearance)))

    def refresh(self, t: float, period: float, hits_needed: int, inflation: float,
                soft: float) -> None:
        """Recompute the wavefront when the memory changed (at most once per `period`)."""
        if self._wave is not None and (not self.dirty or t - self.field_time < period):
            return
        # 1 + penalty + (BLOCKED_COST within the inflated walls, else up to 4 near them)
        cost, blocked = _wall_costs(self.hits, hits_needed, self.penalty, self.cell, inflation,
                                    soft)
        gi, gj, ok = self.cells(self.goal[None, :])
        src = int(gi[0] * self.shape[1] + gj[0]) if ok[0] else 0
        # Dijkstra from the goal, run only as far as the cells asked for (_settle)
        reuse = self._wave[2:] if self._wave is not None else None
        self._wave = [cost, blocked] + kernels.wavefront_state(cost, src, reuse)
        self._aimed = False
        self.field_time = t
        self.dirty = False

    def _settle(self, flat: np.ndarray) -> np.ndarray:
        """
        Return the wavefront labels [cells] of the cells `flat`.

        The search is resumed as far as needed. The first call after a refresh aims the search (A*,
        kernels.settle) at the cells it asks for (the robot and its candidates'): toward the disc
        around their mean that holds them all, with 0.99 x the least cell cost per cell of
        distance. The labels are those of Dijkstra's search all the same; it only settles fewer
        cells (about a third where the robot is far from the goal).
        """
        if not self._aimed and flat.size:
            self._aimed = True
            i, j = np.divmod(flat, self.shape[1])
            fi, fj = float(np.mean(i)), float(np.mean(j))
            reach = float(np.max(np.hypot(i - fi, j - fj)))
            kernels.wavefront_aim(self._wave[2], self.shape[1], fi, fj, reach,
                                  0.99 * float(self._wave[0].min()))
        kernels.settle(tuple(self._wave[:2]), tuple(self._wave[2:]), flat, 0.5 * math.sqrt(2),
                       BLOCKED_COST)
        return self._wave[3][flat]

    @property
    def field(self) -> np.ndarray | None:
        """
        Return the whole distance-to-goal field [m] (h, w); None before refresh.

        Per edge, length x mean cost of its two cells (x BLOCKED_COST between wall cells), Dijkstra
        from the goal.
        """
        if self._wave is None:
            return None
        return self._settle(np.arange(self.hits.size)).reshape(self.shape) * self.cell

    def mark_stall(self, xy: tuple[float, float], radius: float, amount: float) -> None:
        """Progress memory: make the place where the robot stalled costlier (forces a refresh)."""
        h, w = self.shape
        yy, xx = np.mgrid[0:h, 0:w]
        cx = (xy[0] - self.origin[0]) / self.cell - 0.5
        cy = (xy[1] - self.origin[1]) / self.cell - 0.5
        near = (xx - cx) ** 2 + (yy - cy) ** 2 <= (radius / self.cell) ** 2
        self.penalty[near] += amount
        self.stalls += 1
        self.dirty = True
        self.field_time = -math.inf

    def distance_to_goal(self, xy: np.ndarray, wanted: np.ndarray | None = None) -> np.ndarray:
        """
        Return the field value at points [m].

        Outside the grid: Euclidean distance plus a penalty. `wanted` (bool per point) may name
        the points whose values are used: the others get the outside value, and the search does
        not go on for them.
        """
        euclid = np.hypot(*(xy - self.goal).T)
        if self._wave is None:
            return euclid
        i, j, ok = self.cells(xy)
        out = euclid + 10.0
        ok = ok if wanted is None else ok & wanted
        out[ok] = self._settle(i[ok] * self.shape[1] + j[ok]) * self.cell
        return np.where(np.isfinite(out), out, euclid + 100.0)


def _wall_costs(hits: np.ndarray, hits_needed: int, penalty: np.ndarray, cell: float,
                inflation: float, soft: float) -> tuple[np.ndarray, np.ndarray]:
    """
    Return the wavefront's cell costs and blocked cells (kernels.wavefront_costs).

    From the distance [m] of each cell to the nearest occupied one (`hits_needed` hits). Only
    distances up to reach = max(soft, inflation) enter the costs, and near sparse walls spreading
    each occupied cell over the disc of offsets within reach (kernels.wall_costs, one pass, the
    values sqrt(di^2 + dj^2) x cell of the Euclidean distance transform) is cheaper than the full
    transform, which far reach or dense walls use.
    """
    reach = max(soft, inflation)
    limit2 = (reach / cell) ** 2
    occupied = hits >= hits_needed
    count = int(np.count_nonzero(occupied))
    if count and (limit2 > 16.0 or count * limit2 > 20000.0):  # far reach or dense walls
        dist = ndimage.distance_transform_edt(~occupied) * cell
        return kernels.wavefront_costs(dist, penalty, float(inflation), float(soft),
                                       BLOCKED_COST)
    rmax = int(math.floor(limit2 * (1.0 + 1e-9))) + 1  # every square offset length needed
    return kernels.wall_costs(hits, int(hits_needed), penalty, float(cell), math.isqrt(rmax),
                              rmax, float(inflation), float(soft), BLOCKED_COST)


def surface_samples(xy: np.ndarray, label: np.ndarray, spacing: float,
                    max_gap: float) -> np.ndarray:
    """Points along the chords between consecutive points of one segment (solid walls)."""
    if xy.shape[0] < 2:
        return xy
    return kernels.surface_samples(np.ascontiguousarray(xy, dtype=float),
                                   label.astype(np.int64), float(spacing), float(max_gap))
