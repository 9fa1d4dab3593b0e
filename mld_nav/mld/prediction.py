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
    """Step-by-step prediction, mirroring the velocity at surfaces it moves toward."""
    out = np.empty((centre.shape[0], times.size, 2))
    pos, vel = centre.astype(float).copy(), velocity.astype(float).copy()
    prev_t = 0.0
    for i, t in enumerate(times):
        pos = pos + vel * (t - prev_t)
        prev_t = t
        dist, j = tree.query(pos, k=1, distance_upper_bound=float(radius.max()) + 0.05)
        near = np.isfinite(dist)
        near[near] &= dist[near] <= radius[near] + 0.05
        if np.any(near):
            jn = j[near]
            n = surface_normal[jn]
            side = np.sign(np.sum((pos[near] - surface_xy[jn]) * n, axis=1))
            n = n * np.where(side == 0.0, 1.0, side)[:, None]  # normal toward the obstacle
            vn = np.sum(vel[near] * n, axis=1)
            vel[near] = vel[near] - np.where(vn < 0.0, 2.0 * vn, 0.0)[:, None] * n
        out[:, i] = pos
    return out
