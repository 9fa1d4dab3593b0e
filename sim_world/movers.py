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
Contact horizons of the bouncing and random-walking obstacles (conservative advancement).

A bouncing obstacle that the grid broad phase cannot call free (it is near a wall or a static
obstacle) runs the exact contact test of `contact.py` in every step, although it usually meets
nothing. Its enclosing circle tells more: an obstacle whose circle (radius `reach` about its
origin) is at distance g from every fixed polygon cannot touch one before g / speed, whatever
it does (bounces keep the speed, random-walk turns too). `Horizon.safe` keeps that time per
obstacle and recomputes it, for all stale obstacles at once (one STRtree `query_nearest`), only
when it has run out. Until then the obstacle moves straight without tests; the contact test
would have found nothing there (a 1 um margin keeps it clear of the test's own tolerances), so
the result is bit-for-bit unchanged. An obstacle too close for a horizon gets no new one for
HORIZON_RETRY (the exact tests run meanwhile), so hugging a wall does not cost a query a step.
"""

from __future__ import annotations

import numpy as np
import shapely

__all__ = ['Horizon', 'HORIZON_MARGIN', 'HORIZON_MIN', 'HORIZON_RETRY']

HORIZON_MARGIN = 1e-6  # [m] kept between an obstacle and the fixed ones within its horizon
HORIZON_RETRY = 0.5  # [s] wait before a new horizon for an obstacle that had none
HORIZON_MIN = 4  # obstacles needing contact tests in a step before horizons are worth a query


class Horizon:
    """Per obstacle: the time [s] before which it cannot meet a fixed polygon."""

    def __init__(self, fixed: shapely.STRtree, reach: np.ndarray, speed: np.ndarray) -> None:
        self._fixed = fixed  # STRtree of the fixed polygons (walls and static obstacles)
        self._reach = np.asarray(reach, dtype=np.float64)  # [m] enclosing circle radii
        self._speed = np.asarray(speed, dtype=np.float64)  # [m/s] speed bounds
        self._until = np.full(self._reach.size, -np.inf)  # [s]
        self._retry = np.full(self._reach.size, -np.inf)  # [s] no new horizon before then

    def safe(self, pos: np.ndarray, check: np.ndarray, t0: float, t1: float) -> np.ndarray:
        """Mask of the obstacles of `check` (origins `pos` (k, 2) at t0) clear until t1 [s]."""
        stale = np.flatnonzero(check & (self._until < t1) & (self._retry <= t0))
        if stale.size:
            pts = shapely.points(pos[stale])
            (owner, _), dist = self._fixed.query_nearest(pts, return_distance=True)
            d = np.full(stale.size, np.inf)
            np.minimum.at(d, owner, dist)
            gap = d - self._reach[stale] - HORIZON_MARGIN  # [m] circle to the nearest polygon
            with np.errstate(divide='ignore'):
                until = t0 + gap / self._speed[stale]
            self._until[stale] = np.where(gap > 0.0, until, -np.inf)
            # too close for a horizon (hugging a wall): the contact tests decide for a while
            self._retry[stale] = np.where(gap > 0.0, -np.inf, t0 + HORIZON_RETRY)
        return check & (t1 <= self._until)
