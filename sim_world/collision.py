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
Continuous collision checking of the robot over one step (conservative advancement).

Over a step the robot follows an exact arc and every obstacle a known path. If the footprint is
at distance d from everything at time tau, nothing can touch it before tau + d / bound, where
bound = |v| + |omega| * circumradius + the fastest obstacle's speed bounds the relative speed of
any two points. The checker jumps by that safe time, but never by less than CONTACT_STEP of
relative motion, so a grazing pass costs a bounded number of checks; a contact found between
two checks is narrowed by bisection to CONTACT_TOLERANCE.
"""

from __future__ import annotations

from collections.abc import Callable

__all__ = ['first_collision', 'CONTACT_STEP', 'CONTACT_TOLERANCE']

CONTACT_STEP = 0.01  # [m] smallest relative displacement between two checks
CONTACT_TOLERANCE = 1e-4  # [m] relative displacement to which a contact time is narrowed


def _bisect(distance: Callable[[float], float], lo: float, hi: float, bound: float) -> float:
    """Earliest checked time in (lo, hi] with distance 0, to CONTACT_TOLERANCE."""
    while (hi - lo) * bound > CONTACT_TOLERANCE:
        mid = 0.5 * (lo + hi)
        if distance(mid) <= 0.0:
            hi = mid
        else:
            lo = mid
    return hi


def first_collision(distance: Callable[[float], float], duration: float,
                    bound: float) -> float | None:
    """
    First time tau in [0, duration] [s] at which distance(tau) <= 0, or None.

    `distance(tau)` is the footprint's distance to everything at time tau [m] (0 in contact);
    `bound` [m/s] bounds how fast that distance can shrink.
    """
    d = distance(0.0)
    if d <= 0.0:
        return 0.0
    if bound <= 0.0:
        return None
    h_min = CONTACT_STEP / bound
    tau = 0.0
    while tau < duration:
        nxt = min(duration, tau + max(d / bound, h_min))
        d = distance(nxt)
        if d <= 0.0:
            return _bisect(distance, tau, nxt, bound)
        tau = nxt
    return None
