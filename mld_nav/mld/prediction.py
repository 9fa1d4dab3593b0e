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
Predicting obstacle motion over a horizon (paper section III.2, extended).

The paper extrapolates the velocity vector ((x_T - x0) / T, (y_T - y0) / T) of an obstacle into
its future trajectory. We do the same with the filtered velocity (constant-velocity model) and
carry each obstacle's extent with it, sampled every `dt` up to `horizon`. Our addition: an
obstacle cannot pass through a static surface the robot sees or has seen, so a predicted path
that reaches one is reflected off it (`predict_with_bounces`, `SurfaceMemory`).
"""

from __future__ import annotations

from mld_nav.mld import kernels
import numpy as np

__all__ = ['prediction_times', 'predict_positions', 'predict_with_bounces', 'SurfaceMemory',
           'MEMORY_TIME', 'MEMORY_CELL', 'SEEN_THROUGH']

MEMORY_TIME = 30.0  # [s] a remembered surface not seen again for this long is forgotten
MEMORY_CELL = 0.1  # [m] one remembered surface point per cell of this side (the latest)
SEEN_THROUGH = 0.3  # [m] a beam that reaches this far past a remembered point clears it
MEMORY_MAX = 20000  # remembered points at most (the oldest go first)


def prediction_times(horizon: float, dt: float) -> np.ndarray:
    """Return the times [s] from now of the predicted positions: dt, 2 dt, ..., horizon."""
    k = max(1, int(round(horizon / dt)))
    return dt * np.arange(1, k + 1)


def predict_positions(centre: np.ndarray, velocity: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Constant-velocity future centres [m], shape (m, len(times), 2)."""
    return centre[:, None, :] + velocity[:, None, :] * times[None, :, None]


def predict_with_bounces(centre: np.ndarray, velocity: np.ndarray, radius: np.ndarray,
                         times: np.ndarray, surface_xy: np.ndarray) -> np.ndarray:
    """
    Constant-velocity centres [m] (m, K, 2) that reflect off static surfaces.

    `surface_xy` are points on static surfaces (chord midpoints, every few centimetres); when
    a predicted centre comes within its radius (+ 5 cm) of one (the nearest) while moving
    toward it, its velocity is mirrored about the line from that point to the centre, the
    contact normal of a disc (departure 28; a chord's own normal, from two neighbouring scan
    points 1 cm noisy each, turned the reflection by tens of degrees). A track whose straight
    prediction touches no surface keeps it (`predict_positions`); the others are stepped time
    by time, positions accumulated from the centre (kernels.bounce_predictions).
    """
    if centre.shape[0] == 0 or surface_xy.shape[0] == 0:
        return predict_positions(centre, velocity, times)
    f = np.ascontiguousarray
    return kernels.bounce_predictions(f(centre, dtype=float), f(velocity, dtype=float),
                                      f(radius, dtype=float), f(times, dtype=float),
                                      f(surface_xy, dtype=float))


class SurfaceMemory:
    """
    Static surfaces seen in the last MEMORY_TIME seconds.

    For the reflections of `predict_with_bounces` (our addition, departure 28): obstacles bounce
    off surfaces the robot no longer sees (behind it, hidden by other obstacles), and reflecting
    only off this scan's surfaces missed those bounces.

    One point per MEMORY_CELL cell of the odometry frame, the latest seen there. A point is
    forgotten when it has not been seen for MEMORY_TIME, or when a beam of this scan passes it
    by more than SEEN_THROUGH (what was there has gone: a mover taken for static, a door).
    Only the surfaces of walls and of long-settled static tracks are remembered
    (`ObstacleTracker._future`), so a mover not yet judged moving leaves no trail.
    """

    def __init__(self) -> None:
        self.reset()

    def reset(self) -> None:
        """Forget everything (the tracker's reset: the odometry frame may have jumped)."""
        self.xy = np.zeros((0, 2))
        self._t = np.zeros(0)
        self._key = np.zeros(0, dtype=np.int64)

    def __len__(self) -> int:
        return int(self._t.size)

    def update(self, xy: np.ndarray, t: float, origin, free_angles: np.ndarray,
               free_ranges: np.ndarray, increment: float) -> None:
        """
        Remember the surface points `xy` [m] seen at `t` [s]; forget the stale ones.

        Also forget those the beams (odometry-frame angles `free_angles`, free distances
        `free_ranges`, spacing `increment` [rad], from `origin`) pass by more than SEEN_THROUGH:
        within 1.5 beam spacings of one whose free distance reaches that far past them
        (kernels.surface_memory_update).
        """
        f = np.ascontiguousarray
        self._key, self.xy, self._t = kernels.surface_memory_update(
            (self._key, self.xy, self._t), f(xy, dtype=float), float(t),
            (float(origin[0]), float(origin[1]), f(free_angles, dtype=float),
             f(free_ranges, dtype=float), float(increment)),
            (MEMORY_TIME, MEMORY_CELL, SEEN_THROUGH, MEMORY_MAX))
