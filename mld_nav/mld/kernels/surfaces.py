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
The surface memory's update (prediction.SurfaceMemory), compiled.

numba kernel; it is the definition (as the filter's kernels are): the memory's behaviour is
tested in test_mld_tracking.py.
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

__all__ = ['surface_memory_update']

_TWO_PI = 2.0 * math.pi


@njit(cache=True)
def _angle_gap(a, b):
    """Return |a - b| wrapped to [0, pi] [rad]."""
    d = (a - b) % _TWO_PI
    return min(d, _TWO_PI - d)


@njit(cache=True)
def _bearings_in_order(angles, ranges):
    """
    Return the beams' `angles` wrapped to [0, 2 pi) and sorted, with their `ranges`.

    A scan's angles rise over at most a turn, so wrapped they are sorted but for one step
    down (a rotation, undone in one pass); any other order (a scan turning the other way,
    negative angle_increment) is sorted outright.
    """
    n = angles.size
    a = np.empty(n)
    for k in range(n):
        a[k] = angles[k] % _TWO_PI
    start, downs = 0, 0
    for k in range(1, n):
        if a[k] < a[k - 1]:
            start, downs = k, downs + 1
    if downs == 0:
        return a, ranges.copy()
    if downs == 1 and a[n - 1] <= a[0]:
        order = np.concatenate((np.arange(start, n), np.arange(0, start)))
    else:
        order = np.argsort(a)
    return a[order], ranges[order]


@njit(cache=True)
def surface_memory_update(memory, new_xy, t, scan, limits):
    """
    Return the surface memory after a scan.

    The memory (cell keys `key` sorted, points `xy`, times seen `seen`) after a scan at `t`:
    the points older than `max_age` go, and so do those a beam passes by more than `through`
    (within 1.5 `increment` of a beam, odometry-frame `angles` [rad] in any order with their
    free `ranges`, from (ox, oy), that runs that far past them); then every point of
    `new_xy` takes its cell (of side `cell`; the last of a cell seen now wins, and it
    replaces the one remembered there), and if more than `max_points` remain the oldest go.
    Returns the new (key, xy, seen), sorted by key. Grouped: `memory` is (key, xy, seen),
    `scan` (ox, oy, angles, ranges, increment), `limits` (max_age, cell, through, max_points).
    """
    key, xy, seen = memory
    ox, oy, angles, ranges, increment = scan
    max_age, cell, through, max_points = limits
    m, n_a = key.size, angles.size
    angles, ranges = _bearings_in_order(angles, ranges)
    keep = np.empty(m, dtype=np.bool_)
    for i in range(m):
        keep[i] = seen[i] >= t - max_age
        if not keep[i] or n_a == 0:
            continue
        dx, dy = xy[i, 0] - ox, xy[i, 1] - oy
        d = math.sqrt(dx * dx + dy * dy)
        bearing = math.atan2(dy, dx) % _TWO_PI
        above = np.searchsorted(angles, bearing) % n_a
        below = (above - 1) % n_a
        ga, gb = _angle_gap(angles[above], bearing), _angle_gap(angles[below], bearing)
        beam = above if ga < gb else below
        if min(ga, gb) < 1.5 * increment and ranges[beam] > d + through:
            keep[i] = False
    # this scan's points: their cells, the last point of each
    n = new_xy.shape[0]
    new_key = np.empty(n, dtype=np.int64)
    for j in range(n):
        cx = min(max(math.floor(new_xy[j, 0] / cell), -2.0 ** 30), 2.0 ** 30)
        cy = min(max(math.floor(new_xy[j, 1] / cell), -2.0 ** 30), 2.0 ** 30)
        new_key[j] = (np.int64(cx) << 32) + np.int64(cy)
    order = np.argsort(new_key, kind='mergesort')  # stable: equal keys in scan order
    last = np.empty(n, dtype=np.int64)
    u = 0
    for r in range(n):
        j = order[r]
        if u > 0 and new_key[last[u - 1]] == new_key[j]:
            last[u - 1] = j  # a later point of the same cell
        else:
            last[u] = j
            u += 1
    # merge the kept memory and the new cells, both sorted by key
    out_key = np.empty(m + u, dtype=np.int64)
    out_xy = np.empty((m + u, 2))
    out_seen = np.empty(m + u)
    i, r, k = 0, 0, 0
    while i < m or r < u:
        if i < m and not keep[i]:
            i += 1
            continue
        if r < u and (i >= m or new_key[last[r]] <= key[i]):
            j = last[r]
            if i < m and new_key[j] == key[i]:
                i += 1  # the cell seen again: the new point replaces the remembered one
            out_key[k], out_xy[k, 0], out_xy[k, 1], out_seen[k] = (new_key[j], new_xy[j, 0],
                                                                   new_xy[j, 1], t)
            r += 1
        else:
            out_key[k], out_xy[k, 0], out_xy[k, 1], out_seen[k] = key[i], xy[i, 0], xy[i, 1], \
                seen[i]
            i += 1
        k += 1
    if k > max_points:  # the oldest go (stable: of equal times, the first in key order)
        old = np.argsort(out_seen[:k], kind='mergesort')[:k - max_points]
        drop = np.zeros(k, dtype=np.bool_)
        drop[old] = True
        w = 0
        for q in range(k):
            if not drop[q]:
                out_key[w], out_xy[w], out_seen[w] = out_key[q], out_xy[q], out_seen[q]
                w += 1
        k = w
    return out_key[:k].copy(), out_xy[:k].copy(), out_seen[:k].copy()
