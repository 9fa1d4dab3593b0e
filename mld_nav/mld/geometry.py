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

"""Small vectorised geometry helpers of the planner."""

from __future__ import annotations

import math

import numpy as np

__all__ = ['wrap_angles', 'segment_distance', 'points_to_segment', 'clearance']


def wrap_angles(a: np.ndarray) -> np.ndarray:
    """Wrap angles [rad] to [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def segment_distance(a: np.ndarray, ends: np.ndarray, p: np.ndarray) -> np.ndarray:
    """Distance [m] from point p to each segment a -> ends[i]."""
    ab = ends - a
    t = np.clip(((p - a) @ ab.T) / np.maximum(np.sum(ab * ab, axis=1), 1e-12), 0.0, 1.0)
    return np.hypot(*(a + t[:, None] * ab - p).T)


def points_to_segment(pts: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance [m] from each point to the segment a -> b."""
    ab = b - a
    t = np.clip(((pts - a) @ ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    return np.hypot(*(a + t[:, None] * ab[None, :] - pts).T)


def clearance(points: np.ndarray, centre: np.ndarray) -> float:
    """Distance [m] from `centre` to the nearest point (inf when there is none)."""
    if points.shape[0] == 0:
        return math.inf
    return float(np.min(np.hypot(*(points - centre).T)))
