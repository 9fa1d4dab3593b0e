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
The scan memory (escape.py): occupancy updates, the wavefront's cell costs, blocked lines.

numba kernels; see the package docstring for what they promise.
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

__all__ = ['wavefront_costs', 'wall_costs', 'memory_update', 'line_blocked', 'surface_samples']


@njit(cache=True)
def wavefront_costs(dist, penalty, inflation, soft, blocked_cost):
    """
    Return the wavefront's cost and blocked flag per cell.

    Per cell (h, w): the cost 1 + penalty + (blocked_cost where the wall distance `dist` [m]
    is within `inflation`, else 4 min(max((soft - dist) / soft, 0), 1)) and whether it is
    blocked. Mirrors the costs of `ScanMemory.refresh`.
    """
    h, w = dist.shape
    cost, blocked = np.empty((h, w)), np.empty((h, w), dtype=np.bool_)
    for i in range(h):
        for j in range(w):
            cost[i, j], blocked[i, j] = _cell_cost(dist[i, j], penalty[i, j], inflation, soft,
                                                   blocked_cost)
    return cost, blocked


@njit(cache=True, inline='always')
def _cell_cost(dist, penalty, inflation, soft, blocked_cost):
    """One cell's (cost, blocked) of `wavefront_costs`, at wall distance `dist` [m]."""
    blocked = dist <= inflation
    near_wall = min(max((soft - dist) / max(soft, 1e-9), 0.0), 1.0) * 4.0
    return 1.0 + penalty + (blocked_cost if blocked else near_wall), blocked


@njit(cache=True)
def memory_update(grid, beams, samples, back, wall_xy, scratch):
    """
    Add one scan to the occupancy counts, in place.

    `grid` is (hits, origin, cell, needed), `beams` (sensor, cos_a, sin_a, ranges), `scratch`
    (mark, touched, before).

    One scan into the occupancy counts `hits` (h, w), in place: every cell the beams cross at
    `samples` [m] short of their range minus `back` loses one hit (once per scan), then every
    cell in the grid holding a wall point of `wall_xy` (k, 2) [m] gains two (at most 8).
    Returns whether a touched cell changed sides of `needed` (occupied or not). `mark`
    (h * w,) int: scratch, 0 outside a call; `touched` (h * w,) int and `before` (h * w,)
    bool: scratch. Mirrors `ScanMemory.update` (its fancy-indexed writes touch each cell once,
    its wall cells `ScanMemory.cells`).
    """
    hits, origin, cell, needed = grid
    sensor, cos_a, sin_a, ranges = beams
    mark, touched, before = scratch
    h, w = hits.shape
    flat = hits.ravel()
    n = 0
    for b in range(ranges.size):
        for k in range(samples.size):
            if not samples[k] < ranges[b] - back:
                break
            cx = math.floor((sensor[0] + samples[k] * cos_a[b] - origin[0]) / cell)
            cy = math.floor((sensor[1] + samples[k] * sin_a[b] - origin[1]) / cell)
            if cx < 0 or cy < 0 or cx >= w or cy >= h or mark[cy * w + cx]:
                continue
            c = cy * w + cx
            mark[c], touched[n], before[n] = 1, c, flat[c] >= needed
            n += 1
            flat[c] = max(flat[c] - 1, 0)
    for q in range(wall_xy.shape[0]):
        wj = math.floor((wall_xy[q, 0] - origin[0]) / cell)
        wi = math.floor((wall_xy[q, 1] - origin[1]) / cell)
        if wj < 0 or wi < 0 or wj >= w or wi >= h:
            continue
        c = wi * w + wj
        if mark[c] == 2:
            continue
        if mark[c] == 0:
            touched[n], before[n] = c, flat[c] >= needed
            n += 1
        mark[c] = 2
        flat[c] = min(flat[c] + 2, 8)
    changed = False
    for q in range(n):
        changed |= before[q] != (flat[touched[q]] >= needed)
        mark[touched[q]] = 0
    return changed


@njit(cache=True)
def line_blocked(hits, needed, origin, cell, a, b, clearance):
    """
    Tell whether an occupied cell lies within `clearance` of a segment.

    Whether the centre of an occupied cell (hits >= needed) of the grid `hits` (h, w) lies
    within `clearance` [m] of the segment a-b [m]: only the cells of the segment's bounding
    box grown by `clearance` are looked at. Mirrors `reference.wavefront.line_blocked`
    (over every occupied cell's centre), up to the rounding of its products.
    """
    h, w = hits.shape
    abx, aby = b[0] - a[0], b[1] - a[1]
    den = max(abx * abx + aby * aby, 1e-12)
    j0 = max(int(math.floor((min(a[0], b[0]) - clearance - origin[0]) / cell)) - 1, 0)
    j1 = min(int(math.floor((max(a[0], b[0]) + clearance - origin[0]) / cell)) + 1, w - 1)
    i0 = max(int(math.floor((min(a[1], b[1]) - clearance - origin[1]) / cell)) - 1, 0)
    i1 = min(int(math.floor((max(a[1], b[1]) + clearance - origin[1]) / cell)) + 1, h - 1)
    for i in range(i0, i1 + 1):
        y = origin[1] + (i + 0.5) * cell
        for j in range(j0, j1 + 1):
            if hits[i, j] < needed:
                continue
            x = origin[0] + (j + 0.5) * cell
            t = min(max(((x - a[0]) * abx + (y - a[1]) * aby) / den, 0.0), 1.0)
            if math.hypot(a[0] + t * abx - x, a[1] + t * aby - y) < clearance:
                return True
    return False


@njit(cache=True)
def wall_costs(hits, needed, penalty, cell, k, rmax, inflation, soft, blocked_cost):
    """
    Return the wavefront's costs of the occupancy grid.

    The wavefront's costs and blocked cells (`wavefront_costs`) of the occupancy `hits` (h, w)
    (a cell is occupied with `needed` hits or more), from the wall distance within reach: per
    cell the least di^2 + dj^2 <= rmax over the occupied cells at offset (di, dj),
    |di|, |dj| <= k, as sqrt(.) x cell (inf beyond, where the costs do not depend on it). In
    one pass, without the grid-sized temporaries; bit for bit `wavefront_costs` of the
    distance transform within reach (test_mld_fast_paths.py). Mirrors `escape._wall_costs`.
    """
    h, w = hits.shape
    d2 = np.full(h * w, np.inf)
    for oi in range(h):
        for oj in range(w):
            if hits[oi, oj] < needed:
                continue
            for di in range(-k, k + 1):
                a = oi + di
                if a < 0 or a >= h:
                    continue
                for dj in range(-k, k + 1):
                    r2 = di * di + dj * dj
                    b = oj + dj
                    if r2 <= rmax and 0 <= b < w:
                        d2[a * w + b] = min(d2[a * w + b], float(r2))
    cost, blocked = np.empty((h, w)), np.empty((h, w), dtype=np.bool_)
    for i in range(h):
        for j in range(w):
            cost[i, j], blocked[i, j] = _cell_cost(math.sqrt(d2[i * w + j]) * cell,
                                                   penalty[i, j], inflation, soft, blocked_cost)
    return cost, blocked


@njit(cache=True)
def surface_samples(xy, label, spacing, max_gap):
    """
    Return the points and samples along the chords between them.

    The points, then samples a + (i / n) (b - a), i < n = ceil(|b - a| / spacing), along each
    chord a -> b between consecutive points of one segment no longer than `max_gap`.
    Mirrors `escape.surface_samples`.
    """
    n = xy.shape[0]
    count = np.zeros(n - 1, dtype=np.int64)
    for k in range(n - 1):
        length = math.hypot(xy[k + 1, 0] - xy[k, 0], xy[k + 1, 1] - xy[k, 1])
        if label[k + 1] == label[k] and label[k + 1] >= 0 and length <= max_gap:
            count[k] = math.ceil(length / spacing)
    out = np.empty((n + count.sum(), 2))
    out[:n] = xy
    q = n
    for k in range(n - 1):
        for i in range(count[k]):
            f = i / count[k]
            out[q, 0] = xy[k, 0] + f * (xy[k + 1, 0] - xy[k, 0])
            out[q, 1] = xy[k, 1] + f * (xy[k + 1, 1] - xy[k, 1])
            q += 1
    return out
