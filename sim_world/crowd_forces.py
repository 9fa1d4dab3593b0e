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
The forces and contact rules of the crowd's social force model (`sim_world.crowd`).

Pure functions on arrays. A 2D vector is a complex number x + iy (positions [m], velocities
[m/s], accelerations [m/s^2], i.e. forces per unit mass): a sum, a scaling or a length is one
NumPy operation instead of two, and NumPy's per-call cost is what a crowd of tens pays most.
The equations and their sources are in `sim_world.crowd`'s docstring; names follow it.
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ['Segments', 'near_pairs', 'agent_forces', 'wall_forces', 'slide_or_stop',
           'revert_overlaps', 'first_per_key']

_EPS = 1e-9  # [m] a distance below this has no direction
_EPS_B = 1e-6  # [m] floor of the ellipse's semi-minor axis (its gradient divides by it)


class Segments:
    """
    Segments as x + iy arrays (start, edge, ...), optionally paired with pedestrians.

    `Segments.of(segs, groups)` holds every fixed segment; `pairs(rows, which)` the candidate
    (pedestrian, segment) pairs, `rows[i]` the pedestrian of pair i and its segment `which[i]`.
    """

    _FIELDS = ('start', 'edge', 'edge_conj', 'inv_len2', 'groups')
    rows = np.zeros(0, dtype=np.int64)  # the pedestrian of each pair
    keys = np.zeros(0, dtype=np.int64)  # pedestrian and ring of each pair, as one number
    ring_count = 1  # rings numbered 0 .. ring_count - 1

    @classmethod
    def of(cls, segs: np.ndarray, groups: np.ndarray) -> Segments:
        """All the segments (m, 4) (x0, y0, x1, y1) [m] with their boundary ring numbers."""
        out = cls()
        out.rows = np.zeros(segs.shape[0], dtype=np.int64)
        out.start = segs[:, 0] + 1j * segs[:, 1]
        out.edge = (segs[:, 2] - segs[:, 0]) + 1j * (segs[:, 3] - segs[:, 1])
        out.edge_conj = out.edge.conj()
        out.inv_len2 = 1.0 / np.maximum(np.abs(out.edge) ** 2, _EPS * _EPS)
        out.groups, out.keys = groups, groups
        out.ring_count = int(groups.max()) + 1 if groups.size else 1
        return out

    def pairs(self, rows: np.ndarray, which: np.ndarray) -> Segments:
        """Return the segments `which` (bool or indices), paired with the pedestrians `rows`."""
        out = Segments()
        out.rows, out.ring_count = rows, self.ring_count
        for name in self._FIELDS:
            setattr(out, name, getattr(self, name)[which])
        out.keys = rows * self.ring_count + out.groups
        return out

    def offsets(self, z: np.ndarray) -> np.ndarray:
        """(k,) vectors [m] from each pair's segment's nearest point to the point z (k,)."""
        rel = z - self.start
        t = np.minimum(np.maximum((rel * self.edge_conj).real * self.inv_len2, 0.0), 1.0)
        return rel - t * self.edge


def first_per_key(key: np.ndarray, value: np.ndarray) -> np.ndarray:
    """Return the indices of the smallest value of each key (the first index on ties), by key."""
    if key.size == 0:
        return np.zeros(0, dtype=np.int64)
    order = np.lexsort((value, key))  # stable: ties keep index order
    ks = key[order]
    return order[np.concatenate([[True], ks[1:] != ks[:-1]])]


def _min_per_row(rows: np.ndarray, values: np.ndarray, n: int) -> np.ndarray:
    """(n,) the smallest value of each row index (+inf where a row has none)."""
    out = np.full(n, np.inf)
    np.minimum.at(out, rows, values)
    return out


def _per_row(rows: np.ndarray, f: np.ndarray, n: int) -> np.ndarray:
    """(n,) complex sums of f over each row index (added in index order)."""
    out = np.zeros(n, dtype=complex)
    np.add.at(out, rows, f)
    return out


def near_pairs(z: np.ndarray, sz: np.ndarray, sw: np.ndarray, reach: np.ndarray,
               cutoff: float, anticipation: float) -> tuple:
    """
    Return the (target, source) pairs whose repulsion is worth computing, with their offsets.

    The ellipse's semi-minor axis is at least |d| - |v_b dt|, so a pair with
    |d| - |v_b dt| - r_ab > cutoff is pushed about V0 / sigma exp(-cutoff / sigma) or less. Source
    k < a is target k itself, never paired. Returns (i, j, d = z_i - sz_j, |d| - r_ab) for
    the pairs kept.
    """
    a = z.shape[0]
    dz = z[:, None] - sz[None, :]
    gap = np.abs(dz) - reach
    gap.ravel()[:a * (sz.shape[0] + 1):sz.shape[0] + 1] = np.inf  # the diagonal
    flat = np.flatnonzero(gap < cutoff + anticipation * np.abs(sw)[None, :])
    i, j = np.divmod(flat, sz.shape[0])
    return i, j, dz.ravel()[flat], gap.ravel()[flat]


def agent_forces(i: np.ndarray, j: np.ndarray, dz: np.ndarray, reach: np.ndarray,
                 w: np.ndarray, sw: np.ndarray, e: np.ndarray, p) -> np.ndarray:
    """
    Acceleration (a,) of the pedestrians from the agents near them (pedestrians, robot).

    Parameters
    ----------
    i, j, dz : np.ndarray
        Pairs from `near_pairs`: target i, source j, d = x_i - x_j [m].
    reach : np.ndarray
        (k,) [m] the pairs' sums of body radii.
    w : np.ndarray
        (a,) the targets' velocities [m/s].
    sw : np.ndarray
        (b,) the sources' velocities [m/s].
    e : np.ndarray
        (a,) the targets' desired directions (unit or zero).
    p : SocialForceParams
        The social force model's parameters.

    Returns
    -------
    np.ndarray
        The elliptical repulsion with its field-of-view weight, the sidestep, and the body and
        sliding-friction terms of bodies that overlap, summed per target.

    """
    a = w.shape[0]
    if i.size == 0:
        return np.zeros(a, dtype=complex)
    d = np.maximum(np.abs(dz), _EPS)
    step = sw[j] * p.anticipation  # v_b dt
    y = dz - step
    ny = np.maximum(np.abs(y), _EPS)
    u, s = d + ny, np.abs(step)
    b = np.maximum(0.5 * np.sqrt(np.maximum((u - s) * (u + s), 0.0)), _EPS_B)
    gap = b - reach  # [m] the ellipse's semi-minor axis beyond both bodies
    fall = np.exp(np.maximum(gap, 0.0) * (-1.0 / p.agent_range))  # V / V0, at most 1
    scale = p.agent_strength / p.agent_range
    # -grad V = V0 / sigma exp(-gap / sigma) (|d| + |y|) / (4 b) (d / |d| + y / |y|); 0 within
    f = ((0.25 * scale) * fall * (gap > 0.0) * u / b) * (dz / d + y / ny)
    # field of view: full weight for an agent within view_angle of the walking direction
    seen = -(f * e.conj()[i]).real >= math.cos(p.view_angle) * np.abs(f)
    f *= p.out_of_view + (1.0 - p.out_of_view) * seen
    # sidestep: an agent closing in pushes to the right of the line towards it, i d / |d|
    rel = sw[j] - w[i]  # v_b - v_a
    closing = (rel * dz.conj()).real / (np.maximum(np.abs(rel), _EPS) * d)
    f += 1j * ((p.side_bias * scale) * np.maximum(closing, 0.0) * fall / d) * dz
    # bodies in contact: compression along n and sliding friction along t (HFV 2000)
    g = np.maximum(reach - d, 0.0)
    if (g > 0.0).any():
        n = dz / d
        t = 1j * n
        f = f + g * (p.body_stiffness * n + p.friction * (rel * t.conj()).real * t)
    return _per_row(i, f, a)


def wall_forces(z: np.ndarray, w: np.ndarray, r: np.ndarray, segs: Segments,
                p) -> tuple[np.ndarray, np.ndarray]:
    """
    Acceleration (a,) of the pedestrians at z from the walls, and their clearances (a,) [m].

    Only the nearest point of each boundary ring pushes, so a polygon cut into many short
    edges pushes as hard as one edge would. A clearance is body to nearest segment (+inf far).
    """
    a = z.shape[0]
    rows = segs.rows
    if rows.size == 0:
        return np.zeros(a, dtype=complex), np.full(a, np.inf)
    off = segs.offsets(z[rows])
    dist = np.abs(off)
    sel = first_per_key(segs.keys, dist)  # the nearest segment of each ring
    i, d = rows[sel], np.maximum(dist[sel], _EPS)
    gap = d - r[i]
    clearance = _min_per_row(i, gap, a)  # the nearest of all is one of the rings' nearest
    n = off[sel] / d  # from the wall to the pedestrian
    push = p.wall_strength * np.exp(gap * (-1.0 / p.wall_range))
    wi = w[i]
    closing = -(wi * n.conj()).real / np.maximum(np.abs(wi), _EPS)
    side = p.side_bias * np.maximum(closing, 0.0) * np.minimum(push, p.wall_strength)
    f = (push + 1j * side) * n  # i n: the right of the way into the wall, -n
    g = np.maximum(-gap, 0.0)
    if (g > 0.0).any():  # pressed into it: compression and friction along t = i n (HFV 2000)
        t = 1j * n
        f = f + g * (p.body_stiffness * n - p.friction * (wi * t.conj()).real * t)
    return _per_row(i, f, a), clearance


def _limits(q: np.ndarray, r: np.ndarray, segs: Segments, robot: complex,
            robot_radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Wall clearances (a,) at q (+inf far from every segment) and robot gaps (a,) [m]."""
    a = q.shape[0]
    wall = np.full(a, np.inf)
    if segs.rows.size:
        wall = _min_per_row(segs.rows, np.abs(segs.offsets(q[segs.rows])) - r[segs.rows], a)
    return wall, np.abs(q - robot) - r - robot_radius


def slide_or_stop(z: np.ndarray, step: np.ndarray, r: np.ndarray, segs: Segments,
                  wall_now: np.ndarray, robot: complex, robot_radius: float) -> np.ndarray:
    """
    Return the steps (a,) [m] the walls and the robot allow: no pedestrian is pushed into either.

    A step is kept when it leaves the body's clearance to the walls, and its gap to the robot
    at the step's end, at least min(0, what they are without the step). Otherwise its part
    into the nearest offending surface is removed (the pedestrian slides along it); if that
    still fails it does not move. Not moving always passes, so the rule can always be met.
    A step shorter than both clearances cannot fail and is not tested.
    """
    stay_gap = np.abs(z - robot) - r - robot_radius
    cand = np.flatnonzero(np.abs(step) > np.minimum(wall_now, stay_gap))
    if cand.size == 0:
        return step
    mine = np.zeros(z.size, dtype=bool)
    mine[cand] = True
    pick = np.flatnonzero(mine[segs.rows])
    local = segs.pairs(np.searchsorted(cand, segs.rows[pick]), pick)
    zc, sc, rc = z[cand], step[cand], r[cand]
    floor_wall, floor_gap = np.minimum(wall_now[cand], 0.0), np.minimum(stay_gap[cand], 0.0)
    wall, gap = _limits(zc + sc, rc, local, robot, robot_radius)
    bad = (wall < floor_wall) | (gap < floor_gap)
    if not bad.any():
        return step
    normal = zc - robot  # away from the robot, unless the walls stop the step more
    if local.rows.size:  # there: away from the segment nearest to the step's end
        sel = first_per_key(local.rows,
                            np.abs(local.offsets((zc + sc)[local.rows])) - rc[local.rows])
        k = local.rows[sel]
        worse = wall[k] - floor_wall[k] <= gap[k] - floor_gap[k]
        sel, k = sel[worse], k[worse]
        normal[k] = local.pairs(k, sel).offsets(zc[k])
    normal /= np.maximum(np.abs(normal), _EPS)
    into = np.minimum(sc.real * normal.real + sc.imag * normal.imag, 0.0)
    slid = np.where(bad, sc - into * normal, sc)
    wall, gap = _limits(zc + slid, rc, local, robot, robot_radius)
    step = step.copy()
    step[cand] = np.where((wall >= floor_wall) & (gap >= floor_gap), slid, 0.0)
    return step


def revert_overlaps(z: np.ndarray, step: np.ndarray, radii: np.ndarray, i: np.ndarray,
                    j: np.ndarray, gap: np.ndarray) -> np.ndarray:
    """
    Return (a,) bool: the pedestrians that must stay at z so that no two bodies overlap more.

    A pair's gap after the steps must be at least min(0, its gap at z); both of a pair that
    fails stay where they were, and the test repeats until every pair passes (when all stay,
    every gap is what it was, so it ends). `i`, `j`, `gap` [m] are pairs at z that include
    every pair nearer than its two steps (the others cannot fail).
    """
    a = z.shape[0]
    stay = np.zeros(a, dtype=bool)
    length = np.abs(step)
    near = gap < length[i] + length[j]
    i, j = i[near], j[near]
    if i.size == 0:
        return stay
    rij = radii[i] + radii[j]
    floor = np.minimum(np.abs(z[i] - z[j]) - rij, 0.0)
    q = z + step
    for _ in range(a):
        bad = np.abs(q[i] - q[j]) - rij < floor
        if not bad.any():
            break
        new = np.zeros(a, dtype=bool)
        new[i[bad]] = True
        new[j[bad]] = True
        new &= ~stay
        if not new.any():
            break
        stay |= new
        q[new] = z[new]
    return stay
