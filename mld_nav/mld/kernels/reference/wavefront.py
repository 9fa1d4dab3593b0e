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

"""The scan memory's occupancy updates, wall costs and wavefront, in NumPy."""

import math

from mld_nav.mld.escape import BLOCKED_COST
import numpy as np
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra


def memory_update(hits, origin, cell, wall_xy, sensor, angles, ranges, needed):
    """Update the scan memory with fancy indexing (each touched cell written once)."""
    hits = hits.copy()
    h, w = hits.shape
    back = max(3.0 * cell, 0.3)
    samples = np.arange(cell, ranges.max(initial=0.0) - back, cell)
    ij = np.floor((wall_xy - origin) / cell).astype(np.int64)
    ok = (ij[:, 0] >= 0) & (ij[:, 1] >= 0) & (ij[:, 0] < w) & (ij[:, 1] < h)
    wi, wj = ij[ok, 1], ij[ok, 0]
    before = hits >= needed
    beam, k = np.nonzero(samples[None, :] < (ranges[:, None] - back))
    cx = np.floor((sensor[0] + samples[k] * np.cos(angles)[beam] - origin[0]) / cell)
    cy = np.floor((sensor[1] + samples[k] * np.sin(angles)[beam] - origin[1]) / cell)
    ok = (cx >= 0) & (cy >= 0) & (cx < w) & (cy < h)
    cells = cy[ok].astype(np.int64) * w + cx[ok].astype(np.int64)
    flat = hits.reshape(-1)
    flat[cells] = np.maximum(flat[cells] - 1, 0)
    hits[wi, wj] = np.minimum(hits[wi, wj] + 2, 8)
    return hits, bool(np.any(before != (hits >= needed)))


def line_blocked(hits, needed, origin, cell, a, b, clearance):
    """Tell whether an occupied cell's centre is within `clearance` of a-b (every cell)."""
    occ = np.argwhere(hits >= needed)
    if occ.shape[0] == 0:
        return False
    xy = origin + (occ[:, ::-1] + 0.5) * cell
    ab = b - a
    t = np.clip(((xy - a) @ ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    return bool(np.any(np.hypot(*(a + t[:, None] * ab - xy).T) < clearance))


def field(memory, hits, inflation, soft):
    """Return the wavefront: undirected Dijkstra over each grid edge once."""
    h, w = memory.shape
    occ = memory.hits >= hits
    dist = ndimage.distance_transform_edt(~occ) * memory.cell
    cost = 1.0 + memory.penalty + np.where(
        dist <= inflation, BLOCKED_COST, np.clip((soft - dist) / soft, 0.0, 1.0) * 4.0)
    blocked = dist <= inflation
    rows, cols, weights = [], [], []
    for i in range(h):
        for j in range(w):
            for di, dj, length in ((0, 1, 1.0), (1, 0, 1.0), (1, 1, math.sqrt(2)),
                                   (1, -1, math.sqrt(2))):
                a, b = (i, j), (i + di, j + dj)
                if not (b[0] < h and 0 <= b[1] < w):
                    continue
                sides = ((i, j + dj), (i + di, j)) if di and dj else (a, b)
                wt = length * 0.5 * (cost[a] + cost[b])
                if blocked[sides[0]] and blocked[sides[1]]:
                    wt *= BLOCKED_COST
                rows.append(a[0] * w + a[1])
                cols.append(b[0] * w + b[1])
                weights.append(wt)
    g = csr_matrix((weights, (rows, cols)), shape=(h * w, h * w))
    gi, gj, _ = memory.cells(memory.goal[None, :])
    return dijkstra(g, directed=False, indices=int(gi[0] * w + gj[0])).reshape(h, w) * memory.cell


def wall_costs(hits, needed, penalty, cell, inflation, soft):
    """Return the wavefront's (cost, blocked) from the exact distance transform of the walls."""
    occupied = hits >= needed
    dist = (ndimage.distance_transform_edt(~occupied) * cell if occupied.any()
            else np.full(hits.shape, np.inf))
    blocked = dist <= inflation
    near_wall = np.clip((soft - dist) / soft, 0.0, 1.0) * 4.0
    return 1.0 + penalty + np.where(blocked, BLOCKED_COST, near_wall), blocked


def surface_samples(xy, label, spacing, max_gap):
    """Return the points, then the samples along each chord of a segment up to `max_gap`."""
    same = (label[1:] == label[:-1]) & (label[1:] >= 0)
    a, b = xy[:-1], xy[1:]
    length = np.hypot(*(b - a).T)
    n = np.where(same & (length <= max_gap), np.ceil(length / spacing).astype(np.int64), 0)
    k = np.repeat(np.arange(n.size), n)
    f = (np.arange(k.size) - np.repeat(np.cumsum(n) - n, n)) / np.maximum(n[k], 1)
    return np.vstack((xy, a[k] + f[:, None] * (b[k] - a[k])))
