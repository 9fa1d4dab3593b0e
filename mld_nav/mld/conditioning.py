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
Scan conditioning before tracking: range noise measured from the scan, and beam dropouts.

The tracker's measurement model assumes the range noise `range_noise` the lidar is configured
with. A scan much noisier than that (dust, rain, a worn or different lidar) breaks walls into
pieces wherever two neighbouring ranges differ by more than the segmentation's gap, and hands
every piece a velocity the model thinks precise: a static room becomes dozens of "moving"
obstacles. And a beam that returns nothing reads as free space to `range_max`, so a lidar
that drops beams clears the walls it sees from the scan memory.

`ScanConditioner.condition` measures the noise of each scan (`range_noise_of`: the median
absolute second difference of the ranges of neighbouring returns, which a smooth surface
leaves to the noise; robust to edges), followed across scans. While it stays within NOISY
times the configured noise, the scan goes on as it is (the configured model fits it). Noisier,
each return becomes the mean of the returns within `half` beams either side that lie within
GATE noise sigmas of it (edges, and whatever stands in front of or behind it, are left out),
with `half` chosen to bring the noise down to the configured one (at most MAX_HALF), and the
tracker's model takes the noise that is left. Whatever the noise: a run of at most
DROPOUT_RUN beams with no return between two returns the segmentation would join (one
surface) is marked unknown (NaN), not free.
"""

from __future__ import annotations

import math

from mld_nav.mld import kernels
from mld_nav.types import Scan
import numpy as np

__all__ = ['ScanConditioner', 'range_noise_of', 'mark_dropouts', 'smooth_ranges', 'NOISY',
           'MAX_HALF', 'GATE', 'DROPOUT_RUN']

NOISY = 3.0  # a scan this many times noisier than the configured noise is smoothed (the
# estimate reads up to about twice the true noise on small round obstacles)
MAX_HALF = 4  # beams either side a smoothed return averages at most
GATE = 3.0  # [noise sigmas of a difference] a neighbour this far off in range is not averaged
DROPOUT_RUN = 3  # beams: a run of dropouts at most this long inside one surface is unknown
MIN_TRIPLES = 30  # triples of neighbouring returns a scan's noise estimate needs
FOLLOW = 0.2  # weight of a scan's estimate in the followed noise (exponential average)
MODEL_POWER = 0.5
_MAD = 1.4826 / math.sqrt(6.0)  # median |second difference| -> sigma of one range


def range_noise_of(ranges: np.ndarray, range_min: float, range_max: float) -> float:
    """
    Return the range noise sigma [m] a scan shows.

    NaN when the scan has fewer than MIN_TRIPLES triples of neighbouring returns. A second
    difference r[k-1] - 2 r[k] + r[k+1] has variance 6 sigma^2 on a surface smooth at the beam
    spacing; the median ignores the edges. Compiled: kernels.second_difference_median.
    """
    r = np.ascontiguousarray(ranges, dtype=float)
    return float(_MAD * kernels.second_difference_median(r, float(range_min), float(range_max),
                                                         MIN_TRIPLES))


def _returns(r: np.ndarray, range_min: float, range_max: float) -> np.ndarray:
    with np.errstate(invalid='ignore'):
        return np.isfinite(r) & (r >= range_min) & (r < range_max)


def mark_dropouts(r: np.ndarray, range_min: float, range_max: float, increment: float,
                  gap: float, gap_ratio: float, full_circle: bool) -> np.ndarray:
    """
    Mark the short runs of dropped beams inside one surface as unknown.

    Return the ranges with every run of at most DROPOUT_RUN no-return beams between two
    returns closer than the segmentation's gap for that many beams (gap + gap_ratio r
    dtheta beams) set to NaN: a surface the beams missed, not free space. A no-return beam
    is one the tracker reads as free: +inf, or a finite range at or beyond `range_max` (what
    many drivers report for no echo). `r` itself when nothing is marked. Compiled:
    kernels.dropout_marks; the NumPy definition is `kernels.reference.scan.mark_dropouts`.
    """
    marks, marked = kernels.dropout_marks(np.ascontiguousarray(r, dtype=float), float(range_min),
                                          float(range_max), float(increment), float(gap),
                                          float(gap_ratio), bool(full_circle), DROPOUT_RUN)
    if not marked:
        return r
    out = r.copy()
    out[marks] = np.nan
    return out


def smooth_ranges(r: np.ndarray, ok: np.ndarray, half: int, gate: float,
                  full_circle: bool) -> tuple[np.ndarray, np.ndarray]:
    """
    Average each return with its neighbours on the same surface.

    Return the ranges with each return (`ok`) replaced by the mean of the returns within
    `half` beams (either side) whose range is within `gate` [m] of its own; and how many were
    averaged, per beam.
    """
    n = r.size
    total = np.where(ok, r, 0.0)
    count = ok.astype(float)
    for k in range(1, half + 1):
        for shift in (k, -k):
            rs, oks = np.roll(r, shift), np.roll(ok, shift)
            if not full_circle:  # no neighbour past either end
                if shift > 0:
                    oks[:shift] = False
                else:
                    oks[n + shift:] = False
            with np.errstate(invalid='ignore'):
                use = ok & oks & (np.abs(rs - r) <= gate)
            total += np.where(use, rs, 0.0)
            count += use
    out = np.where(ok, total / np.maximum(count, 1.0), r)
    return out, count


class ScanConditioner:
    """The noise followed across scans, and each scan conditioned (module docstring)."""

    def __init__(self, range_noise: float, gap: float, gap_ratio: float):
        self.range_noise = float(range_noise)  # [m] the configured lidar noise
        self.gap, self.gap_ratio = float(gap), float(gap_ratio)
        self.measured = math.nan  # [m] the noise followed across scans
        self.noise = self.range_noise  # [m] what the tracker's model takes for the last scan

    def reset(self) -> None:
        """Forget the noise followed."""
        self.measured = math.nan
        self.noise = self.range_noise

    def condition(self, scan: Scan) -> Scan:
        """Return the scan the tracker reads (module docstring); set `noise` for it."""
        r = scan.ranges
        inc = abs(scan.angle_increment)
        full = inc * r.size >= 2.0 * math.pi - 1e-6
        lo = max(scan.range_min, 1e-6)
        out = mark_dropouts(r, lo, scan.range_max, inc, self.gap, self.gap_ratio, full)
        self._follow(range_noise_of(r, lo, scan.range_max))
        self.noise = self.range_noise
        floor = max(self.range_noise, 1e-4)
        if math.isfinite(self.measured) and self.measured > NOISY * floor:
            half = min(MAX_HALF, math.ceil(0.5 * ((self.measured / floor) ** 2 - 1.0)))
            ok = _returns(out, lo, scan.range_max)
            out, _ = smooth_ranges(out, ok, half, GATE * math.sqrt(2.0) * self.measured, full)
            self.noise = max(self.range_noise, self.measured / (2 * half + 1) ** MODEL_POWER)
        if out is r:
            return scan
        return Scan(out, scan.angle_min, scan.angle_increment, scan.range_min, scan.range_max,
                    scan.stamp, scan.mount)

    def _follow(self, estimate: float) -> None:
        if not math.isfinite(estimate):
            return
        if not math.isfinite(self.measured):
            self.measured = estimate
        else:
            self.measured += FOLLOW * (estimate - self.measured)
