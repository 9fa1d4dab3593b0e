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
The paper's predictive layer on sensing circles (eqs. 11-13, Figs. 4-5).

Four concentric circles R1 < R2 < R3 < R4 around the robot centre (eq. 11), each split into the
four world-axis areas [0, 90), [90, 180), [-180, -90), [-90, 0) deg. A circle sample at bearing
psi is "inside an obstacle" when the scan sees an obstacle point at that bearing no farther than
R_i (eq. 12: the laser equivalent of the paper's point-in-polygon test). The counts
N(i, q) = sum of inside samples of circle i in area q (eq. 13) are compared between t and t + T,
the earlier scan being brought into the current frame first (its points are kept in the
odometry frame, so only the new robot centre is needed).
"""

from __future__ import annotations

from dataclasses import dataclass
import functools
import math

from mld_nav.mld import kernels
import numpy as np

__all__ = ['CircleReading', 'area_of', 'circle_counts', 'compare_counts']


@dataclass(frozen=True, eq=False)
class CircleReading:
    """Verdict of comparing the counts at t and t + T (paper section III.2)."""

    counts: np.ndarray  # (4, 4) N(i, q) at t + T; rows circles R1..R4, columns areas 1..4
    previous: np.ndarray  # (4, 4) N(i, q) at t, the earlier scan in the current frame
    verdict: str  # 'free' | 'static' | 'approaching' | 'receding' | 'dynamic'
    changed_areas: tuple[int, ...]  # areas (1..4) whose counts changed
    inside_r1: bool  # something is closer than R1, the minimum safe threshold


def circle_counts(xy: np.ndarray, centre: tuple[float, float], radii, samples: int) -> np.ndarray:
    """
    Eqs. 12-13: N(i, q) for points `xy` (odometry frame) around `centre`.

    Sample k of every circle sits at world bearing psi_k = -pi + (k + 0.5) * 2 pi / samples; it
    is inside an obstacle when the nearest point seen in its bearing bin is within R_i.
    """
    if xy.shape[0] == 0:
        return np.zeros((4, 4), dtype=np.int64)
    xy = np.ascontiguousarray(xy, dtype=float)
    bearing = np.arctan2(xy[:, 1] - centre[1], xy[:, 0] - centre[0])
    return kernels.circle_counts(xy, bearing, float(centre[0]), float(centre[1]),
                                 np.asarray(radii, dtype=float), int(samples),
                                 _area_of_sample(samples))


def area_of(bearing) -> np.ndarray:
    """
    Return the area index 0..3 (the paper's areas 1..4, Fig. 5) of world bearings [rad].

    Area 1 = [0, 90), 2 = [90, 180), 3 = [-180, -90), 4 = [-90, 0) deg.
    """
    b = np.asarray(bearing, dtype=float)
    return np.select([b >= 0.5 * math.pi, b >= 0.0, b >= -0.5 * math.pi], [1, 0, 3], 2)


@functools.lru_cache(maxsize=8)
def _area_of_sample(samples: int) -> np.ndarray:
    """Return (samples, 4) 0/1: sample k lies in area q (its bearing psi_k, paper Fig. 5)."""
    width = 2.0 * math.pi / samples
    psi = -math.pi + (np.arange(samples) + 0.5) * width
    out = (area_of(psi)[:, None] == np.arange(4)[None, :]).astype(np.int64)
    out.flags.writeable = False
    return out


def compare_counts(previous: np.ndarray, counts: np.ndarray, tolerance: int) -> CircleReading:
    """Paper section III.2: unchanged -> static, growing -> approaching, shrinking -> receding."""
    delta = counts - previous
    changed = np.abs(delta) > tolerance
    areas = tuple(int(q) + 1 for q in np.flatnonzero(changed.any(axis=0)))
    if not counts.any() and not previous.any():
        verdict = 'free'
    elif not changed.any():
        verdict = 'static'
    else:
        net = int(delta[changed].sum())
        verdict = 'approaching' if net > 0 else 'receding' if net < 0 else 'dynamic'
    return CircleReading(counts, previous, verdict, areas, bool(counts[0].any()))
