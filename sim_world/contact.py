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
Time of first contact of a translating polygon with fixed segments, for bouncing obstacles.

A polygon moved by a displacement D first touches a fixed oriented boundary either where one of
its vertices, sliding along D, meets a fixed segment, or where a fixed vertex, sliding along -D,
meets one of its segments. Both are rays against segments; only faces being approached count
(an outward normal facing the motion), so a polygon leaving a surface it touches is free.
"""

from __future__ import annotations

import numpy as np
import shapely

__all__ = ['Environment', 'first_contact', 'reflect', 'swept_box']

_EPS_S = 1e-12  # tolerance on the segment parameter of a hit
GRID_CELL = 0.1  # [m] cell of the grid that says where fixed segments are
MAX_GRID = 2000  # cells along the longer side at most (larger worlds get larger cells)


class Environment:
    """
    Fixed oriented segments (m, 4) (interior on the left), with two broad phases.

    A grid of GRID_CELL cells marks every cell a segment passes through (and its neighbours);
    its integral image answers "is this box free of segments?" in a few scalar look-ups. Boxes
    that are not free go to an STRtree of the segments' bounding boxes.
    """

    def __init__(self, segs: np.ndarray) -> None:
        self.segs = np.ascontiguousarray(segs, dtype=np.float64).reshape(-1, 4)
        x, y = self.segs[:, 0::2], self.segs[:, 1::2]
        lox, loy, hix, hiy = x.min(axis=1), y.min(axis=1), x.max(axis=1), y.max(axis=1)
        self._tree = shapely.STRtree(shapely.box(lox, loy, hix, hiy))
        if not len(lox):
            self._origin, self._cell, self._sat = (0.0, 0.0), 1.0, [[0, 0], [0, 0]]
            self._sat_array = np.zeros((2, 2), dtype=np.int64)
            self._top, self._origin_array = np.array([1, 1]), np.zeros(2)
            self._sat_flat = self._sat_array.ravel()
            return
        extent = max(hix.max() - lox.min(), hiy.max() - loy.min())
        self._cell = max(GRID_CELL, extent / MAX_GRID)  # [m]
        self._origin = (float(lox.min()) - self._cell, float(loy.min()) - self._cell)
        grid = self._rasterise()
        sat = np.zeros((grid.shape[0] + 1, grid.shape[1] + 1), dtype=np.int64)
        sat[1:, 1:] = grid.cumsum(axis=0).cumsum(axis=1)
        self._sat_array = sat
        self._top, self._origin_array = np.array(sat.shape) - 1, np.array(self._origin)
        self._sat_flat = sat.ravel()
        self._sat = sat.tolist()  # plain lists: scalar look-ups are what the broad phase needs

    def _rasterise(self) -> np.ndarray:
        """Cells within one cell of a point sampled every half cell along each segment."""
        cell, (ox, oy) = self._cell, self._origin
        x0, y0, x1, y1 = self.segs.T
        n = np.ceil(np.hypot(x1 - x0, y1 - y0) / (0.5 * cell)).astype(np.int64) + 1
        owner = np.repeat(np.arange(n.size), n)
        f = (np.arange(owner.size) - np.repeat(np.cumsum(n) - n, n)) / np.repeat(n - 1, n)
        i = ((x0[owner] + f * (x1 - x0)[owner] - ox) // cell).astype(np.int64)
        j = ((y0[owner] + f * (y1 - y0)[owner] - oy) // cell).astype(np.int64)
        grid = np.zeros((int(i.max()) + 3, int(j.max()) + 3), dtype=bool)
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                grid[i + di, j + dj] = True
        return grid

    def box_is_free(self, lo, hi) -> bool:
        """Return True when no segment reaches the box [lo, hi] (corners (x, y)) [m]."""
        cell, (ox, oy), sat = self._cell, self._origin, self._sat
        nx, ny = len(sat) - 1, len(sat[0]) - 1
        i0 = min(max(int((lo[0] - ox) // cell), 0), nx)
        j0 = min(max(int((lo[1] - oy) // cell), 0), ny)
        i1 = min(max(int((hi[0] - ox) // cell) + 1, 0), nx)
        j1 = min(max(int((hi[1] - oy) // cell) + 1, 0), ny)
        return sat[i1][j1] - sat[i0][j1] - sat[i1][j0] + sat[i0][j0] == 0

    def boxes_are_free(self, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
        """Vectorised `box_is_free` for boxes with corners lo (k, 2), hi (k, 2) [m]."""
        top, origin, cell = self._top, self._origin_array, self._cell
        a = np.minimum(np.maximum((lo - origin) // cell, 0.0), top).astype(np.int64)
        b = np.minimum(np.maximum((hi - origin) // cell + 1.0, 0.0), top).astype(np.int64)
        sat, n = self._sat_flat, self._sat_array.shape[1]  # flat indices i * n + j
        i0, j0, i1, j1 = a[:, 0] * n, a[:, 1], b[:, 0] * n, b[:, 1]
        return sat[i1 + j1] - sat[i0 + j1] - sat[i1 + j0] + sat[i0 + j0] == 0

    def near(self, lo, hi) -> np.ndarray:
        """Segments whose bounding boxes overlap the box [lo, hi] (corners (x, y)) [m]."""
        if self.box_is_free(lo, hi):
            return self.segs[:0]
        idx = self._tree.query(shapely.box(lo[0], lo[1], hi[0], hi[1]))
        return self.segs[np.sort(idx)]


def _min_hit(points: np.ndarray, dx: float, dy: float, segs: np.ndarray):
    """Smallest ray parameter r in [0, 1] of points + r * (dx, dy) on approached segs."""
    ex, ey = segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1]
    denom = dx * ey - dy * ex  # < 0: the ray enters the segment's outward face
    facing = denom < 0.0
    if not facing.any() or points.shape[0] == 0:
        return np.inf, -1
    idx = np.flatnonzero(facing)
    segs, ex, ey, denom = segs[idx], ex[idx], ey[idx], denom[idx]
    ax = segs[None, :, 0] - points[:, None, 0]
    ay = segs[None, :, 1] - points[:, None, 1]
    r = (ax * ey - ay * ex) / denom
    s = (ax * dy - ay * dx) / denom
    ok = (r >= 0.0) & (r <= 1.0) & (s >= -_EPS_S) & (s <= 1.0 + _EPS_S)
    if not ok.any():
        return np.inf, -1
    r = np.where(ok, r, np.inf)
    flat = int(np.argmin(r))
    j = flat % r.shape[1]
    return float(r.flat[flat]), int(idx[j])


def _unit_normal(seg: np.ndarray) -> np.ndarray:
    ex, ey = seg[2] - seg[0], seg[3] - seg[1]
    n = np.array([ey, -ex])
    return n / np.hypot(ey, ex)


def swept_box(box: tuple[float, float, float, float], x: float, y: float, dx: float,
              dy: float) -> tuple[tuple[float, float], tuple[float, float]]:
    """Corners (lo, hi) of the box holding local `box` at (x, y) moved by (dx, dy) [m]."""
    lo = (x + box[0] + min(dx, 0.0) - 1e-9, y + box[1] + min(dy, 0.0) - 1e-9)
    hi = (x + box[2] + max(dx, 0.0) + 1e-9, y + box[3] + max(dy, 0.0) + 1e-9)
    return lo, hi


def first_contact(verts: np.ndarray, segs: np.ndarray, fixed: np.ndarray, dx: float,
                  dy: float):
    """
    First contact of polygon (verts (k, 2), oriented segs (k, 4)) moved by (dx, dy) [m].

    `fixed` are the oriented fixed segments whose boxes meet the box swept by the polygon.
    Returns (fraction of the displacement in [0, 1], unit contact normal) or (None, None)
    when the move is free.
    """
    r1, j1 = _min_hit(verts, dx, dy, fixed)
    # every fixed vertex in the swept box starts a segment whose box meets it, so the starts
    # of `fixed` are all the fixed vertices that can be met (farther ones simply never hit)
    r2, j2 = _min_hit(fixed[:, :2], -dx, -dy, segs)
    if not (r1 <= 1.0 or r2 <= 1.0):
        return None, None
    if r1 <= r2:
        return r1, _unit_normal(fixed[j1])
    return r2, _unit_normal(segs[j2])


def reflect(vx: float, vy: float, normal: np.ndarray) -> tuple[float, float]:
    """Velocity (vx, vy) mirrored about a surface of unit `normal`: v - 2 (v . n) n."""
    dot = vx * normal[0] + vy * normal[1]
    return vx - 2.0 * dot * normal[0], vy - 2.0 * dot * normal[1]
