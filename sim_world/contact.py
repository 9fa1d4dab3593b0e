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
from scipy.ndimage import distance_transform_cdt

__all__ = ['Environment', 'first_contact', 'reflect', 'swept_box']

_EPS_S = 1e-12  # tolerance on the segment parameter of a hit
GRID_CELL = 0.25  # [m] cell of the coarse grid that says where fixed segments can be


class Environment:
    """Fixed oriented segments (m, 4) (interior on the left) with their bounding boxes."""

    def __init__(self, segs: np.ndarray) -> None:
        self.segs = np.ascontiguousarray(segs, dtype=np.float64).reshape(-1, 4)
        x, y = self.segs[:, 0::2], self.segs[:, 1::2]
        lox, loy, hix, hiy = x.min(axis=1), y.min(axis=1), x.max(axis=1), y.max(axis=1)
        self._tree = shapely.STRtree(shapely.box(lox, loy, hix, hiy))
        self._origin = (float(lox.min()), float(loy.min())) if len(lox) else (0.0, 0.0)
        shape = (1, 1) if not len(lox) else (
            int((hix.max() - self._origin[0]) / GRID_CELL) + 1,
            int((hiy.max() - self._origin[1]) / GRID_CELL) + 1)
        self._grid = np.zeros(shape, dtype=bool)  # True: some segment's box reaches the cell
        for box in zip(lox, loy, hix, hiy):
            i0, j0, i1, j1 = self._cells(*box)
            self._grid[i0:i1, j0:j1] = True
        # chessboard distance [cells] from each cell to the nearest marked one (a list of lists:
        # scalar look-ups in plain Python are what the per-obstacle broad phase needs)
        self._free = distance_transform_cdt(~self._grid, metric='chessboard').tolist()

    def _cells(self, x0: float, y0: float, x1: float, y1: float) -> tuple[int, int, int, int]:
        """Grid index ranges [i0, i1) x [j0, j1) covering the box, clipped to the grid."""
        ox, oy = self._origin
        nx, ny = self._grid.shape
        return (min(max(int((x0 - ox) // GRID_CELL), 0), nx),
                min(max(int((y0 - oy) // GRID_CELL), 0), ny),
                min(max(int((x1 - ox) // GRID_CELL) + 1, 0), nx),
                min(max(int((y1 - oy) // GRID_CELL) + 1, 0), ny))

    def box_is_free(self, cx: float, cy: float, hx: float, hy: float) -> bool:
        """True when no fixed segment can reach the box of centre (cx, cy), half sizes hx, hy."""
        i = int((cx - self._origin[0]) // GRID_CELL)
        j = int((cy - self._origin[1]) // GRID_CELL)
        free = self._free
        if not (0 <= i < len(free) and 0 <= j < len(free[0])):
            return False
        return free[i][j] > max(hx, hy) / GRID_CELL + 1.0

    def near(self, lo, hi) -> np.ndarray:
        """Segments whose bounding boxes overlap the box [lo, hi] (corners (x, y)) [m]."""
        i0, j0, i1, j1 = self._cells(lo[0], lo[1], hi[0], hi[1])
        if i0 >= i1 or j0 >= j1 or not self.segs.shape[0]:
            return self.segs[:0]
        ic, jc = (i0 + i1 - 1) // 2, (j0 + j1 - 1) // 2
        if self._free[ic][jc] > max(ic - i0, i1 - 1 - ic, jc - j0, j1 - 1 - jc):
            return self.segs[:0]  # every cell of the box is unmarked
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
                  dy: float, lo, hi):
    """
    First contact of polygon (verts (k, 2), oriented segs (k, 4)) moved by (dx, dy) [m].

    `fixed` are the oriented fixed segments near the swept box [lo, hi]. Returns (fraction of
    the displacement in [0, 1], unit contact normal) or (None, None) when the move is free.
    """
    r1, j1 = _min_hit(verts, dx, dy, fixed)
    pts = np.vstack([fixed[:, :2], fixed[:, 2:]])
    inside = ((pts[:, 0] >= lo[0]) & (pts[:, 0] <= hi[0]) & (pts[:, 1] >= lo[1])
              & (pts[:, 1] <= hi[1]))
    r2, j2 = _min_hit(pts[inside], -dx, -dy, segs)
    if not (r1 <= 1.0 or r2 <= 1.0):
        return None, None
    if r1 <= r2:
        return r1, _unit_normal(fixed[j1])
    return r2, _unit_normal(segs[j2])


def reflect(vx: float, vy: float, normal: np.ndarray) -> tuple[float, float]:
    """Velocity (vx, vy) mirrored about a surface of unit `normal`: v - 2 (v . n) n."""
    dot = vx * normal[0] + vy * normal[1]
    return vx - 2.0 * dot * normal[0], vy - 2.0 * dot * normal[1]
