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

from mld_nav.mld import kernels

__all__ = ['prediction_times', 'predict_positions', 'predict_with_bounces']


def prediction_times(horizon: float, dt: float) -> np.ndarray:
    """Times [s] from now of the predicted positions: dt, 2 dt, ..., horizon."""
    k = max(1, int(round(horizon / dt)))
    return dt * np.arange(1, k + 1)


def predict_positions(centre: np.ndarray, velocity: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Constant-velocity future centres [m], shape (m, len(times), 2)."""
    return centre[:, None, :] + velocity[:, None, :] * times[None, :, None]


def predict_with_bounces(centre: np.ndarray, velocity: np.ndarray, radius: np.ndarray,
                         times: np.ndarray, surface_xy: np.ndarray,
                         surface_normal: np.ndarray) -> np.ndarray:
    """
    Constant-velocity centres [m] (m, K, 2) that reflect off static surfaces.

    `surface_xy` are chord midpoints of static segments with unit normals `surface_normal`;
    when a predicted centre comes within its radius (+ 5 cm) of a surface (the nearest chord)
    while moving toward it, its velocity is mirrored about the surface normal. A track whose
    straight prediction touches no surface keeps it (`predict_positions`); the others are
    stepped time by time, positions accumulated from the centre (kernels.bounce_predictions).
    """
    if centre.shape[0] == 0 or surface_xy.shape[0] == 0:
        return predict_positions(centre, velocity, times)
    f = np.ascontiguousarray
    return kernels.bounce_predictions(f(centre, dtype=float), f(velocity, dtype=float),
                                      f(radius, dtype=float), f(times, dtype=float),
                                      f(surface_xy, dtype=float), f(surface_normal, dtype=float))
