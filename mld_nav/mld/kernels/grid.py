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
Nearest points on a grid of cells, and the square footprint's clearance to them.

numba kernels; see the package docstring for what they promise.
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

__all__ = ['footprint_clearance', 'shape_clearance', 'polygon_signed_distance']


@njit(cache=True)
def _grid(points, use, cell):
    """
    Bin the selected points into square cells.

    The points `use` selects binned into square cells of side `cell` or more (a counting
    sort; cells are doubled until there are not many more than points): (order, first, x0, y0,
    nx, ny, cell); the points of cell (i, j) are order[first[c]:first[c + 1]], c = j * nx + i.
    """
    n = points.shape[0]
    x0, y0, x1, y1, used = np.inf, np.inf, -np.inf, -np.inf, 0
    for k in range(n):
        if use[k]:
            x0, y0 = min(x0, points[k, 0]), min(y0, points[k, 1])
            x1, y1 = max(x1, points[k, 0]), max(y1, points[k, 1])
            used += 1
    if used == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(2, dtype=np.int64), 0.0, 0.0, 1, 1, cell
    nx, ny = int((x1 - x0) / cell) + 1, int((y1 - y0) / cell) + 1
    while nx * ny > 4 * used + 64:
        cell *= 2.0
        nx, ny = int((x1 - x0) / cell) + 1, int((y1 - y0) / cell) + 1
    owner = np.full(n, -1, dtype=np.int64)
    first = np.zeros(nx * ny + 1, dtype=np.int64)
    for k in range(n):
        if use[k]:
            owner[k] = int((points[k, 1] - y0) / cell) * nx + int((points[k, 0] - x0) / cell)
            first[owner[k] + 1] += 1
    for c in range(nx * ny):
        first[c + 1] += first[c]
    fill = first[:-1].copy()
    order = np.empty(first[-1], dtype=np.int64)
    for k in range(n):
        if owner[k] >= 0:
            order[fill[owner[k]]] = k
            fill[owner[k]] += 1
    return order, first, x0, y0, nx, ny, cell


@njit(cache=True)
def _nearest(grid, points, qx, qy, gate):
    """Index of the point of `grid` nearest to (qx, qy) closer than `gate` (-1 if none)."""
    order, first, x0, y0, nx, ny, cell = grid
    reach = gate * 1.001 + 1e-9  # cells that may hold a point within the gate
    i0, i1 = max(math.floor((qx - reach - x0) / cell), 0), min(
        math.floor((qx + reach - x0) / cell), nx - 1)
    j0, j1 = max(math.floor((qy - reach - y0) / cell), 0), min(
        math.floor((qy + reach - y0) / cell), ny - 1)
    best, arg = gate * gate, -1  # squared distances, as the KD-tree compares them
    for j in range(j0, j1 + 1):
        for i in range(i0, i1 + 1):
            for q in range(first[j * nx + i], first[j * nx + i + 1]):
                k = order[q]
                dx, dy = points[k, 0] - qx, points[k, 1] - qy
                d2 = dx * dx + dy * dy
                if d2 < best:
                    best, arg = d2, k
    return arg


@njit(cache=True)
def footprint_clearance(points, poses, half, circ, cap):
    """
    Return each pose's nearest-point distance and square clearance.

    Per pose (n, 3): the distance [m] to the nearest point within circ + cap (inf if none)
    and the square footprint's clearance, capped at `cap`.

    Mirrors `StaticContact.clearance` with the KD-tree's nearest distance (sqrt of the summed
    squares) and the exact square (`square_distance`) where the disc bound does not decide.
    """
    n = poses.shape[0]
    nearest = np.full(n, np.inf)
    out = np.full(n, cap)
    if points.shape[0] == 0:
        return nearest, out
    bound = circ + cap
    cell = bound * 1.001 + 1e-9  # every point within `bound` is in the 3 x 3 cells around
    order, first, x0, y0, nx, ny, cell = _grid(points, np.ones(points.shape[0], np.bool_),
                                               cell)
    for p in range(n):
        px, py = poses[p, 0], poses[p, 1]
        fi, fj = (px - x0) / cell, (py - y0) / cell
        if fi < -1.0 or fj < -1.0 or fi > nx + 1.0 or fj > ny + 1.0:
            continue
        i, j = int(math.floor(fi)), int(math.floor(fj))
        best = np.inf
        for jj in range(max(j - 1, 0), min(j + 2, ny)):
            for ii in range(max(i - 1, 0), min(i + 2, nx)):
                c = jj * nx + ii
                for q in range(first[c], first[c + 1]):
                    k = order[q]
                    dx, dy = points[k, 0] - px, points[k, 1] - py
                    best = min(best, dx * dx + dy * dy)
        if not best < bound * bound:
            continue
        d = math.sqrt(best)
        nearest[p] = d
        out[p] = min(d - half, cap)
        if d - circ < cap:
            out[p] = _square_clearance(points, (order, first, nx, ny), (i, j), poses[p], half,
                                       bound, cap)
    return nearest, out


@njit(cache=True)
def _square_clearance(points, cells, at, pose, half, bound, cap):
    """
    Min of `cap` and the square's signed distance to the points within `bound` of `pose`.

    `cells` is (order, first, nx, ny) of `_grid`, `at` the cell (i, j) of the pose.
    """
    order, first, nx, ny = cells
    i, j = at
    px, py = pose[0], pose[1]
    c, s = math.cos(pose[2]), math.sin(pose[2])
    out = cap
    for jj in range(max(j - 1, 0), min(j + 2, ny)):
        for ii in range(max(i - 1, 0), min(i + 2, nx)):
            cell = jj * nx + ii
            for q in range(first[cell], first[cell + 1]):
                k = order[q]
                rx, ry = points[k, 0] - px, points[k, 1] - py
                if rx * rx + ry * ry > bound * bound:
                    continue
                ax = abs(rx * c + ry * s) - half
                ay = abs(ry * c - rx * s) - half
                if ax < 0.0 and ay < 0.0:
                    out = min(out, max(ax, ay))
                else:
                    out = min(out, math.hypot(max(ax, 0.0), max(ay, 0.0)))
    return out


@njit(cache=True)
def shape_clearance(points, poses, verts, half, circ, cap):
    """
    Return each pose's nearest-point distance and footprint clearance.

    `footprint_clearance` for a circle (no `verts`: radius `circ`) or a polygon (`verts`
    (k, 2) in the robot frame about the pose, which is the footprint's disc centre): the
    nearest distance within circ + cap and the footprint's clearance, capped at `cap`;
    `half` is the radius of a disc about the pose inside the footprint (d - circ <=
    clearance <= d - half). Mirrors `StaticContact.clearance` with
    `footprint.polygon_distance` as the exact measure.
    """
    n = poses.shape[0]
    nearest = np.full(n, np.inf)
    out = np.full(n, cap)
    if points.shape[0] == 0:
        return nearest, out
    bound = circ + cap
    cell = bound * 1.001 + 1e-9
    order, first, x0, y0, nx, ny, cell = _grid(points, np.ones(points.shape[0], np.bool_),
                                               cell)
    for p in range(n):
        px, py = poses[p, 0], poses[p, 1]
        fi, fj = (px - x0) / cell, (py - y0) / cell
        if fi < -1.0 or fj < -1.0 or fi > nx + 1.0 or fj > ny + 1.0:
            continue
        i, j = int(math.floor(fi)), int(math.floor(fj))
        best = np.inf
        for jj in range(max(j - 1, 0), min(j + 2, ny)):
            for ii in range(max(i - 1, 0), min(i + 2, nx)):
                c = jj * nx + ii
                for q in range(first[c], first[c + 1]):
                    k = order[q]
                    dx, dy = points[k, 0] - px, points[k, 1] - py
                    best = min(best, dx * dx + dy * dy)
        if not best < bound * bound:
            continue
        d = math.sqrt(best)
        nearest[p] = d
        if verts.shape[0] == 0:
            out[p] = min(d - circ, cap)
            continue
        out[p] = min(d - half, cap)
        if d - circ < cap:
            out[p] = _polygon_clearance(points, (order, first, nx, ny), (i, j), poses[p], verts,
                                        bound, cap)
    return nearest, out


@njit(cache=True)
def _polygon_clearance(points, cells, at, pose, verts, bound, cap):
    """
    Min of `cap` and the polygon's signed distance to the points within `bound` of `pose`.

    `cells` is (order, first, nx, ny) of `_grid`, `at` the cell (i, j) of the pose.
    """
    order, first, nx, ny = cells
    i, j = at
    px, py = pose[0], pose[1]
    c, s = math.cos(pose[2]), math.sin(pose[2])
    out = cap
    for jj in range(max(j - 1, 0), min(j + 2, ny)):
        for ii in range(max(i - 1, 0), min(i + 2, nx)):
            cell = jj * nx + ii
            for q in range(first[cell], first[cell + 1]):
                k = order[q]
                rx, ry = points[k, 0] - px, points[k, 1] - py
                if rx * rx + ry * ry > bound * bound:
                    continue
                out = min(out, polygon_signed_distance(rx * c + ry * s, ry * c - rx * s, verts))
    return out


@njit(cache=True)
def polygon_signed_distance(x, y, verts):
    """
    Return the signed distance [m] of (x, y) to the polygon `verts`.

    Positive outside, minus the depth inside. Mirrors `footprint.polygon_distance`.
    """
    k = verts.shape[0]
    d, inside = np.inf, False
    for e in range(k):
        ax, ay = verts[e, 0], verts[e, 1]
        bx, by = verts[(e + 1) % k, 0], verts[(e + 1) % k, 1]
        ex, ey = bx - ax, by - ay
        t = min(max(((x - ax) * ex + (y - ay) * ey) / (ex * ex + ey * ey), 0.0), 1.0)
        d = min(d, math.hypot(x - (ax + t * ex), y - (ay + t * ey)))
        if (ay > y) != (by > y):
            if x < (bx - ax) * (y - ay) / (by - ay) + ax:
                inside = not inside
    return -d if inside else d
