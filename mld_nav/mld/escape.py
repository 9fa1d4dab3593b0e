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

import numpy as np
from scipy import ndimage
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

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
        self.field: np.ndarray | None = None
        self.field_time = -math.inf
        self.dirty = False
        self._graph = _grid_graph(self.shape)
        self._occupied_xy = np.zeros((0, 2))
        self.penalty = np.zeros(self.shape)  # extra cost where the robot got stuck

    def cells(self, xy: np.ndarray):
        """Row, column and in-grid mask of points [m]."""
        ij = np.floor((xy - self.origin) / self.cell).astype(np.int64)
        ok = (ij[:, 0] >= 0) & (ij[:, 1] >= 0) & (ij[:, 0] < self.shape[1]) & (
            ij[:, 1] < self.shape[0])
        return ij[:, 1], ij[:, 0], ok

    def update(self, wall_xy: np.ndarray, sensor: tuple[float, float], angles: np.ndarray,
               ranges: np.ndarray, hits_needed: int) -> None:
        """Add hits along static surfaces; clear cells along beams, well short of the hit."""
        before = self.hits >= hits_needed
        step = self.cell
        back = max(3.0 * step, 0.3)  # [m] grazing beams must not erode the wall they skim
        samples = np.arange(step, ranges.max(initial=0.0) - back, step)
        if samples.size:
            keep = samples[None, :] < (ranges[:, None] - back)
            r = np.broadcast_to(samples[None, :], keep.shape)[keep]
            a = np.broadcast_to(angles[:, None], keep.shape)[keep]
            pts = np.stack((sensor[0] + r * np.cos(a), sensor[1] + r * np.sin(a)), axis=1)
            i, j, ok = self.cells(pts)
            self.hits[i[ok], j[ok]] = np.maximum(self.hits[i[ok], j[ok]] - 1, 0)
        i, j, ok = self.cells(wall_xy)
        self.hits[i[ok], j[ok]] = np.minimum(self.hits[i[ok], j[ok]] + 2, 8)
        occupied = self.hits >= hits_needed
        if np.any(before != occupied):
            self.dirty = True
            occ = np.argwhere(occupied)
            self._occupied_xy = self.origin + (occ[:, ::-1] + 0.5) * self.cell

    def blocked_line(self, a: np.ndarray, b: np.ndarray, hits_needed: int,
                     clearance: float) -> bool:
        """True when a remembered wall lies within `clearance` of the segment a-b."""
        xy = self._occupied_xy
        if xy.shape[0] == 0:
            return False
        ab = b - a
        t = np.clip(((xy - a) @ ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0)
        d = np.hypot(*(a + t[:, None] * ab - xy).T)
        return bool(np.any(d < clearance))

    def refresh(self, t: float, period: float, hits_needed: int, inflation: float,
                soft: float) -> None:
        """Recompute the wavefront when the memory changed (at most once per `period`)."""
        if self.field is not None and (not self.dirty or t - self.field_time < period):
            return
        occ = self.hits >= hits_needed
        dist = ndimage.distance_transform_edt(~occ) * self.cell if occ.any() else np.full(
            self.shape, np.inf)
        near_wall = np.clip((soft - dist) / max(soft, 1e-9), 0.0, 1.0) * 4.0
        cost = 1.0 + self.penalty + np.where(dist <= inflation, BLOCKED_COST, near_wall)
        rows, cols, base, indices, indptr, side_a, side_b = self._graph
        flat = cost.ravel()
        blocked = (dist <= inflation).ravel()
        weight = base * 0.5 * (flat[rows] + flat[cols])
        weight = np.where(blocked[side_a] & blocked[side_b], weight * BLOCKED_COST, weight)
        g = csr_matrix((weight, indices, indptr), shape=(occ.size, occ.size))
        gi, gj, ok = self.cells(self.goal[None, :])
        src = int(gi[0] * self.shape[1] + gj[0]) if ok[0] else 0
        self.field = dijkstra(g, directed=False, indices=src).reshape(self.shape) * self.cell
        self.field_time = t
        self.dirty = False

    def mark_stall(self, xy: tuple[float, float], radius: float, amount: float) -> None:
        """Progress memory: make the place where the robot stalled costlier (forces a refresh)."""
        h, w = self.shape
        yy, xx = np.mgrid[0:h, 0:w]
        cx = (xy[0] - self.origin[0]) / self.cell - 0.5
        cy = (xy[1] - self.origin[1]) / self.cell - 0.5
        near = (xx - cx) ** 2 + (yy - cy) ** 2 <= (radius / self.cell) ** 2
        self.penalty[near] += amount
        self.dirty = True
        self.field_time = -math.inf

    def distance_to_goal(self, xy: np.ndarray) -> np.ndarray:
        """Field value at points [m]; outside the grid: Euclidean distance plus a penalty."""
        euclid = np.hypot(*(xy - self.goal).T)
        if self.field is None:
            return euclid
        i, j, ok = self.cells(xy)
        out = euclid + 10.0
        out[ok] = self.field[i[ok], j[ok]]
        return np.where(np.isfinite(out), out, euclid + 100.0)


def surface_samples(xy: np.ndarray, label: np.ndarray, spacing: float,
                    max_gap: float) -> np.ndarray:
    """Points along the chords between consecutive points of one segment (solid walls)."""
    if xy.shape[0] < 2:
        return xy
    same = (label[1:] == label[:-1]) & (label[1:] >= 0)
    a, b = xy[:-1], xy[1:]
    length = np.hypot(*(b - a).T)
    same &= length <= max_gap
    n = np.where(same, np.ceil(length / spacing).astype(np.int64), 0)
    k = np.repeat(np.arange(n.size), n)
    f = (np.arange(k.size) - np.repeat(np.cumsum(n) - n, n)) / np.maximum(n[k], 1)
    inner = a[k] + f[:, None] * (b[k] - a[k])
    return np.vstack((xy, inner))


def _grid_graph(shape: tuple[int, int]):
    """
    The 8-connected grid once, in CSR order: (rows, cols, lengths in cells, indices, indptr,
    side_a, side_b). `side_a`, `side_b` are the two cells a diagonal edge squeezes between (the
    edge's own ends for straight edges), so a diagonal step between two wall cells is blocked.

    Only the edge weights change between wavefronts, so the CSR structure is built here.
    """
    h, w = shape
    idx = np.arange(h * w).reshape(h, w)
    parts = []
    for di, dj, length in ((0, 1, 1.0), (1, 0, 1.0), (1, 1, math.sqrt(2)), (1, -1, math.sqrt(2))):
        j0, j1 = max(0, -dj), w - max(0, dj)
        a = idx[0:h - di, j0:j1]
        b = idx[di:h, j0 + dj:j1 + dj]
        sa = idx[0:h - di, j0 + dj:j1 + dj] if di and dj else a
        sb = idx[di:h, j0:j1] if di and dj else b
        parts.append((a.ravel(), b.ravel(), np.full(a.size, length), sa.ravel(), sb.ravel()))
    rows, cols, base, side_a, side_b = (np.concatenate(x) for x in zip(*parts))
    order = np.lexsort((cols, rows))
    rows, cols, base = rows[order], cols[order], base[order]
    side_a, side_b = side_a[order], side_b[order]
    indptr = np.searchsorted(rows, np.arange(h * w + 1)).astype(np.int32)
    return rows, cols, base, cols.astype(np.int32), indptr, side_a, side_b
