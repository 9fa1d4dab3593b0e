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
A planar 2D lidar: vectorised ray casting against segments, with LaserScan conventions.

Conventions (sensor_msgs/LaserScan, REP-117):
- beam k points at angle_min + k * angle_increment in the sensor frame (counter-clockwise);
- a beam that hits nothing within range_max, or that drops out, reads +inf;
- a true range below range_min reads range_min (clipped, still a return: "something is at
  most this close"), so that a planner never sees a near obstacle as free space;
- Gaussian noise N(0, noise_std) is added to returns, then clipped to [range_min, range_max];
- a beam drops out (reads +inf) with probability `dropout`; a beam returns a false echo (dust,
  a glass reflection) with probability `spurious`: a range drawn uniformly between range_min
  and the true range (range_max for a beam with no return).

Ray casting is sparse: each segment is tested only against the beams inside the angle it
subtends from the sensor, so the work grows with (beams hitting a segment), not beams x segments.
"""

from __future__ import annotations

import math

import numpy as np
from sim_world.spec import LidarSpec

__all__ = ['Lidar', 'cast_rays']

_EPS_INDEX = 1e-9  # [beam index units] widening of a segment's angular interval
_EPS_PARAM = 1e-9  # tolerance on the segment parameter of a hit


def _beam_ranges(lo: np.ndarray, hi: np.ndarray, n: int):
    """Flatten index intervals [lo, hi] (clipped to 0..n-1) into (owner, beam index) pairs."""
    lo = np.maximum(lo, 0)
    counts = np.minimum(hi, n - 1) - lo + 1
    np.maximum(counts, 0, out=counts)
    owner = np.repeat(np.arange(lo.size), counts)
    # beam index = its interval's lo + its rank inside the interval
    k = np.arange(owner.size) + np.repeat(lo - (np.cumsum(counts) - counts), counts)
    return owner, k


def _cull(ax, ay, ex, ey, range_max: float):
    """Mask of segments (relative start a, direction e) within range_max of the origin."""
    t = np.minimum(np.maximum(-(ax * ex + ay * ey) / (ex * ex + ey * ey), 0.0), 1.0)
    cx, cy = ax + t * ex, ay + t * ey
    return cx * cx + cy * cy <= range_max * range_max


def _subtended_beams(ax, ay, ex, ey, base: float, increment: float, beams: int,
                     full_circle: bool):
    """(segment, beam) pairs: every beam inside the angle each segment subtends."""
    two_pi = 2.0 * math.pi
    a0 = np.arctan2(ay, ax) - base
    span = np.arctan2(ax * ey - ay * ex, ax * (ax + ex) + ay * (ay + ey))  # signed angle a->b
    start = np.where(span >= 0.0, a0, a0 + span)
    u0 = np.mod(start, two_pi) / increment  # [beam index units]
    u1 = u0 + np.abs(span) / increment
    period = float(beams) if full_circle else two_pi / increment  # beams per turn
    # every interval once as is and once a turn earlier (for the ones wrapping past 2 pi)
    u = np.concatenate([u0, u0 - period, u1, u1 - period]).reshape(2, -1)
    lo = np.ceil(u[0] - _EPS_INDEX).astype(np.int64)
    hi = np.floor(u[1] + _EPS_INDEX).astype(np.int64)
    owner, k = _beam_ranges(lo, hi, beams)
    return owner % ax.size, k


def cast_rays(ox: float, oy: float, heading: float, segs: np.ndarray, beams: int,
              angle_min: float, increment: float, range_max: float,
              full_circle: bool) -> np.ndarray:
    """
    Return true ranges [m] of `beams` rays from (ox, oy) against segments (m, 4); +inf: no hit.

    Ray k leaves at heading + angle_min + k * increment (world frame, increment > 0).
    """
    ranges = np.full(beams, np.inf)
    ax, ay = segs[:, 0] - ox, segs[:, 1] - oy
    ex, ey = segs[:, 2] - segs[:, 0], segs[:, 3] - segs[:, 1]
    near = _cull(ax, ay, ex, ey, range_max)
    ax, ay, ex, ey = ax[near], ay[near], ex[near], ey[near]
    if ax.size == 0:
        return ranges
    base = heading + angle_min
    owner, k = _subtended_beams(ax, ay, ex, ey, base, increment, beams, full_circle)
    beam = base + increment * np.arange(beams)  # one cos/sin per beam, gathered per pair
    dx, dy = np.cos(beam)[k], np.sin(beam)[k]
    sax, say, sex, sey = ax[owner], ay[owner], ex[owner], ey[owner]
    denom = dx * sey - dy * sex
    with np.errstate(divide='ignore', invalid='ignore'):
        r = (sax * sey - say * sex) / denom  # ray parameter = range [m]
        s = (sax * dy - say * dx) / denom  # segment parameter
    # a parallel pair gives nan or inf: every comparison below is False or harmless
    hit = (r >= 0.0) & (s >= -_EPS_PARAM) & (s <= 1.0 + _EPS_PARAM)
    np.minimum.at(ranges, k[hit], r[hit])
    return ranges


class Lidar:
    """A lidar of a `LidarSpec`, drawing noise and dropout from its own generators."""

    def __init__(self, spec: LidarSpec, noise_rng: np.random.Generator,
                 dropout_rng: np.random.Generator,
                 spurious_rng: np.random.Generator | None = None) -> None:
        self.spec = spec
        self.increment = spec.angle_increment
        self.full_circle = math.isclose(spec.fov, 2.0 * math.pi)
        self._noise_rng = noise_rng
        self._dropout_rng = dropout_rng
        self._spurious_rng = spurious_rng or np.random.default_rng(0)

    def measure(self, ox: float, oy: float, heading: float, segs: np.ndarray) -> np.ndarray:
        """Ranges [m] as the sensor at (ox, oy), facing `heading` [rad], reports them."""
        sp = self.spec
        true = cast_rays(ox, oy, heading, segs, sp.beams, sp.angle_min, self.increment,
                         sp.range_max, self.full_circle)
        return self.corrupt(true)

    def corrupt(self, true: np.ndarray) -> np.ndarray:
        """Turn true ranges into reported ones: noise, clipping, +inf beyond range and dropouts."""
        sp = self.spec
        far = ~(true <= sp.range_max)  # no return within range (also +inf)
        out = true + self._noise_rng.normal(0.0, sp.noise_std, true.size) if (
            sp.noise_std > 0.0) else true.copy()
        np.minimum(np.maximum(out, sp.range_min, out=out), sp.range_max, out=out)
        out[far] = np.inf
        if sp.dropout > 0.0:
            out[self._dropout_rng.random(out.size) < sp.dropout] = np.inf
        if sp.spurious > 0.0:
            echo = self._spurious_rng.random(out.size) < sp.spurious
            far_end = np.minimum(true[echo], sp.range_max)
            out[echo] = sp.range_min + self._spurious_rng.random(int(echo.sum())) * (
                far_end - sp.range_min)
        return out
