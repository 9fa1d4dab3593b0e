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

import functools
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
        self._csr = None  # the wavefront graph (its weights are replaced at each refresh)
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
        step = self.cell
        back = max(3.0 * step, 0.3)  # [m] grazing beams must not erode the wall they skim
        samples = np.arange(step, ranges.max(initial=0.0) - back, step)
        wi, wj, ok = self.cells(wall_xy)
        wi, wj = wi[ok], wj[ok]
        wall_was = self.hits[wi, wj] >= hits_needed
        cleared = None  # cells along the beams, when clearing flipped some to free
        self.hits = np.ascontiguousarray(self.hits)
        flat_hits = self.hits.reshape(-1)  # a view: writes go to self.hits
        if samples.size:
            beam, k = np.nonzero(samples[None, :] < (ranges[:, None] - back))
            r = samples[k]
            cx = np.floor((sensor[0] + r * np.cos(angles)[beam] - self.origin[0]) / self.cell)
            cy = np.floor((sensor[1] + r * np.sin(angles)[beam] - self.origin[1]) / self.cell)
            h, w = self.shape
            ok = (cx >= 0) & (cy >= 0) & (cx < w) & (cy < h)
            cells = cy[ok].astype(np.int64) * w + cx[ok].astype(np.int64)
            old = flat_hits[cells]
            flat_hits[cells] = np.maximum(old - 1, 0)
            if np.any(old == hits_needed):  # occupied before, one hit short now
                cleared = (cells, old >= hits_needed)
        self.hits[wi, wj] = np.minimum(self.hits[wi, wj] + 2, 8)
        # the occupancy can only have changed in the cells touched above
        changed = np.any(wall_was != (self.hits[wi, wj] >= hits_needed))
        if cleared is not None and not changed:
            changed = np.any(cleared[1] != (flat_hits[cleared[0]] >= hits_needed))
        if changed:
            self.dirty = True
            occ = np.argwhere(self.hits >= hits_needed)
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
        dist = _wall_distance(occ, self.cell, max(soft, inflation))
        near_wall = np.clip((soft - dist) / max(soft, 1e-9), 0.0, 1.0) * 4.0
        cost = 1.0 + self.penalty + np.where(dist <= inflation, BLOCKED_COST, near_wall)
        blocked = dist <= inflation
        # per edge: length x mean cost of its two cells (x BLOCKED_COST between wall cells)
        weight = np.concatenate([(half * (cost[a] + cost[b])).ravel() for a, b, _, half in
                                 _DIRECTIONS])
        wall = np.concatenate([(blocked[a] & blocked[b]).ravel() for _, _, (a, b), _ in
                               _DIRECTIONS])
        weight[wall] *= BLOCKED_COST
        indices, indptr, both = self._graph
        if self._csr is None:
            self._csr = csr_matrix((weight[both], indices, indptr), shape=(occ.size, occ.size))
        else:  # same structure, new weights
            self._csr.data = weight[both]
        gi, gj, ok = self.cells(self.goal[None, :])
        src = int(gi[0] * self.shape[1] + gj[0]) if ok[0] else 0
        field = dijkstra(self._csr, directed=True, indices=src)  # = undirected on the grid
        self.field = field.reshape(self.shape) * self.cell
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


def _wall_distance(occ: np.ndarray, cell: float, reach: float) -> np.ndarray:
    """
    Distance [m] from each cell to the nearest occupied one, where it is at most `reach`
    (+inf beyond): the values of the Euclidean distance transform, sqrt(di^2 + dj^2) * cell,
    found by spreading each occupied cell over the disc of offsets within `reach`. Only that
    range enters the costs, and near sparse walls this is cheaper than the full transform.
    """
    if not occ.any():
        return np.full(occ.shape, np.inf)
    limit2 = (reach / cell) ** 2
    oi, oj = np.nonzero(occ)
    if limit2 > 16.0 or oi.size * limit2 > 20000.0:  # far reach or dense walls
        return ndimage.distance_transform_edt(~occ) * cell
    rmax = int(math.floor(limit2 * (1.0 + 1e-9))) + 1  # every square offset length needed
    k = math.isqrt(rmax)
    di, dj = np.mgrid[-k:k + 1, -k:k + 1]
    r2 = di * di + dj * dj
    use = r2 <= rmax
    di, dj, r2 = di[use], dj[use], r2[use].astype(float)
    h, w = occ.shape
    ti, tj = oi[:, None] + di[None, :], oj[:, None] + dj[None, :]
    ok = (ti >= 0) & (ti < h) & (tj >= 0) & (tj < w)
    d2 = np.full(h * w, np.inf)
    np.minimum.at(d2, (ti * w + tj)[ok], np.broadcast_to(r2, ti.shape)[ok])
    return (np.sqrt(d2) * cell).reshape(occ.shape)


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


# The 8-connected grid as 4 edge directions from each cell to a later one (right, down and
# the two diagonals): slices of an (h, w) grid giving (the first cells, the second cells,
# (the two cells the edge squeezes between: its ends, or the other diagonal), half its
# length [cells]). A diagonal step between two wall cells is blocked like a wall.
_S, _HEAD, _TAIL = slice(None), slice(None, -1), slice(1, None)
_DIRECTIONS = (
    ((_S, _HEAD), (_S, _TAIL), ((_S, _HEAD), (_S, _TAIL)), 0.5),
    ((_HEAD, _S), (_TAIL, _S), ((_HEAD, _S), (_TAIL, _S)), 0.5),
    ((_HEAD, _HEAD), (_TAIL, _TAIL), ((_HEAD, _TAIL), (_TAIL, _HEAD)), 0.5 * math.sqrt(2)),
    ((_HEAD, _TAIL), (_TAIL, _HEAD), ((_HEAD, _HEAD), (_TAIL, _TAIL)), 0.5 * math.sqrt(2)),
)


@functools.lru_cache(maxsize=4)
def _grid_graph(shape: tuple[int, int]):
    """
    The symmetric CSR structure of the 8-connected grid: (indices, indptr, both), the
    weights of the edges being given per direction of `_DIRECTIONS` (concatenated; `both`
    picks each CSR entry's weight from that array).

    Each edge is stored both ways, so the directed Dijkstra gives the undirected field
    without transposing the matrix at every wavefront, bit for bit: a Dijkstra label is the
    least sum accumulated from the goal over the paths (float addition is monotone), whatever
    the order of relaxation (test_mld_fast_paths.py checks it against the one-way graph).
    Only the weights change between wavefronts; the arrays are shared (read-only) by every
    memory of this shape.
    """
    idx = np.arange(shape[0] * shape[1]).reshape(shape)
    first = np.concatenate([idx[a].ravel() for a, _, _, _ in _DIRECTIONS])
    second = np.concatenate([idx[b].ravel() for _, b, _, _ in _DIRECTIONS])
    edge = np.arange(first.size)
    node = np.concatenate((first, second))
    other = np.concatenate((second, first))
    later = np.concatenate((np.zeros(edge.size, np.int64), np.ones(edge.size, np.int64)))
    sym = np.lexsort((other, later, node))  # by node: edges up, then down, by neighbour
    indptr = np.searchsorted(node[sym], np.arange(idx.size + 1)).astype(np.int32)
    out = (other[sym].astype(np.int32), indptr, np.concatenate((edge, edge))[sym])
    for a in out:
        a.flags.writeable = False
    return out
