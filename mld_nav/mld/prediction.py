"""
Predicting obstacle motion over a horizon (paper section III.2, extended).

The paper extrapolates the velocity vector ((x_T - x0) / T, (y_T - y0) / T) of an obstacle into
its future trajectory. We do the same with the filtered velocity (constant-velocity model) and
carry each obstacle's extent with it, sampled every `dt` up to `horizon`.
"""

from __future__ import annotations

import numpy as np

__all__ = ['prediction_times', 'predict_positions']


def prediction_times(horizon: float, dt: float) -> np.ndarray:
    """Times [s] from now of the predicted positions: dt, 2 dt, ..., horizon."""
    k = max(1, int(round(horizon / dt)))
    return dt * np.arange(1, k + 1)


def predict_positions(centre: np.ndarray, velocity: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Constant-velocity future centres [m], shape (m, len(times), 2)."""
    return centre[:, None, :] + velocity[:, None, :] * times[None, :, None]
