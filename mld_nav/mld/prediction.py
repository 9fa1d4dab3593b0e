"""
Predicting obstacle motion over a horizon (paper section III.2, extended).

The paper extrapolates the velocity vector ((x_T - x0) / T, (y_T - y0) / T) of an obstacle into
its future trajectory. We do the same with the filtered velocity (constant-velocity model) and
carry each obstacle's extent with it, sampled every `dt` up to `horizon`. Our addition: an
obstacle cannot pass through a static surface the robot sees, so a predicted path that reaches
one is reflected off it (`predict_with_bounces`).
"""

from __future__ import annotations

import numpy as np

__all__ = ['prediction_times', 'predict_positions', 'predict_with_bounces']


def prediction_times(horizon: float, dt: float) -> np.ndarray:
    """Times [s] from now of the predicted positions: dt, 2 dt, ..., horizon."""
    k = max(1, int(round(horizon / dt)))
    return dt * np.arange(1, k + 1)


def predict_positions(centre: np.ndarray, velocity: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Constant-velocity future centres [m], shape (m, len(times), 2)."""
    return centre[:, None, :] + velocity[:, None, :] * times[None, :, None]


def predict_with_bounces(centre: np.ndarray, velocity: np.ndarray, radius: np.ndarray,
                         times: np.ndarray, tree, surface_xy: np.ndarray,
                         surface_normal: np.ndarray) -> np.ndarray:
    """
    Constant-velocity centres [m] (m, K, 2) that reflect off static surfaces.

    `tree` is a KD-tree over `surface_xy` (chord midpoints of static segments) with unit
    normals `surface_normal`; when a predicted centre comes within its radius of a surface
    while moving toward it, its velocity is mirrored about the surface normal.
    """
    m = centre.shape[0]
    straight = predict_positions(centre, velocity, times)
    if m == 0 or tree is None or surface_xy.shape[0] == 0:
        return straight
    reach = radius[:, None] + 0.05
    dist, _ = tree.query(straight.reshape(-1, 2), k=1,
                         distance_upper_bound=float(reach.max()))
    touching = (dist.reshape(straight.shape[:2]) <= reach).any(axis=1)
    rows = np.flatnonzero(touching)  # only these need the step-by-step reflection
    if rows.size:
        straight[rows] = _reflecting(centre[rows], velocity[rows], radius[rows], times, tree,
                                     surface_xy, surface_normal)
    return straight


def _reflecting(centre, velocity, radius, times, tree, surface_xy, surface_normal):
    """
    Step-by-step prediction, mirroring the velocity at surfaces it moves toward.

    Done in rounds, not time step by time step: each round extrapolates every track from its
    last reflection (positions accumulated step by step), finds each track's first contact
    with one KD-tree query over all its remaining times, and mirrors the velocity there; a
    track without a further contact is done. Same positions as stepping through the times.
    """
    m, k = centre.shape[0], times.size
    out = np.empty((m, k, 2))
    dts = np.diff(times, prepend=0.0)  # [s] (K,) t_i - t_(i-1)
    bound = float(radius.max()) + 0.05
    rows = np.arange(m)
    base = centre.astype(float)  # [m] position at the start of the round
    vel = velocity.astype(float).copy()
    start = np.zeros(m, dtype=np.int64)  # first time index of the round
    while rows.size:
        later = np.arange(k)[None, :] >= start[:, None]  # (a, K)
        steps = np.where(later[:, :, None], vel[:, None, :] * dts[None, :, None], 0.0)
        steps[:, 0] += base  # base + 0 + ... + step: the sum step by step from the base
        pos = np.cumsum(steps, axis=1)  # (a, K, 2)
        a, i = np.nonzero(later)
        q = pos[a, i]
        out[rows[a], i] = q
        a, i, n, vn = _first_contacts(a, i, q, vel, radius[rows], tree, bound, surface_xy,
                                      surface_normal)
        vel[a] = vel[a] - (2.0 * vn)[:, None] * n
        base[a] = pos[a, i]
        start[a] = i + 1
        go = a[i + 1 < k]
        rows, base, vel, start = rows[go], base[go], vel[go], start[go]
    return out


def _first_contacts(a, i, q, vel, radius, tree, bound, surface_xy, surface_normal):
    """
    Per track, its first time within its radius of a surface while moving toward it, among
    the positions `q` of tracks `a` (sorted) at times `i`: (track, time index, unit normal
    toward the track, normal speed < 0).
    """
    dist, j = tree.query(q, k=1, distance_upper_bound=bound)
    near = np.isfinite(dist)
    near[near] &= dist[near] <= radius[a[near]] + 0.05
    a, i, q, jn = a[near], i[near], q[near], j[near]
    n = surface_normal[jn]
    gap = q - surface_xy[jn]
    side = np.sign(gap[:, 0] * n[:, 0] + gap[:, 1] * n[:, 1])
    n = n * np.where(side == 0.0, 1.0, side)[:, None]  # normal toward the obstacle
    v = vel[a]
    vn = v[:, 0] * n[:, 0] + v[:, 1] * n[:, 1]
    hit = vn < 0.0
    a, i, n, vn = a[hit], i[hit], n[hit], vn[hit]
    first = np.ones(a.size, dtype=bool)  # a is sorted: the first entry of each track
    first[1:] = a[1:] != a[:-1]
    return a[first], i[first], n[first], vn[first]
