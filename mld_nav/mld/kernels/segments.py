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
Scan segments: breaks, centroids and radii, body discs and silhouette ends.

numba kernels; see the package docstring for what they promise.
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

__all__ = ['segment_breaks', 'segment_stats', 'body_discs', 'silhouette_flags']


@njit(cache=True)
def segment_breaks(xy, beam, r, increment, full_beams, gap, gap_ratio):
    """
    Return where the scan splits into segments.

    Where the scan splits: (first points of the segments after the first, rotation). A gap
    between consecutive returns splits when longer than gap + gap_ratio r dtheta (beams
    skipped, at most 3); on a full circle (full_beams > 0 beams) whose last and first returns
    join, the points are rotated so the wrap-around segment is contiguous. Mirrors the
    breaks of `segmentation.segment_scan`.
    """
    n = xy.shape[0]
    breaks = np.empty(n, dtype=np.int64)
    m = 0
    for k in range(n - 1):
        jump = math.hypot(xy[k + 1, 0] - xy[k, 0], xy[k + 1, 1] - xy[k, 1])
        step = min(beam[k + 1] - beam[k], 3)
        if jump > gap + gap_ratio * min(r[k + 1], r[k]) * increment * step:
            breaks[m] = k + 1
            m += 1
    if full_beams > 0 and n > 1 and m > 0:
        wrap = math.hypot(xy[0, 0] - xy[-1, 0], xy[0, 1] - xy[-1, 1])
        skipped = min(beam[0] + full_beams - beam[-1], 3)
        if wrap <= gap + gap_ratio * min(r[0], r[-1]) * increment * skipped:
            return breaks[1:m] - breaks[0], breaks[0]
    return breaks[:m].copy(), 0


@njit(cache=True)
def segment_stats(xy, start, count, keep):
    """
    Return the kept segments' labels, centroids and radii.

    Labels (n,) of the kept segments (-1: dropped), their centroids and radii. A centroid is
    NumPy's reduceat over the kept starts of the points with the dropped ones zeroed: the
    first point plus the pairwise sum of the rest of the slice. Mirrors
    `segmentation.segment_scan`.
    """
    n = xy.shape[0]
    label = np.full(n, -1, dtype=np.int64)
    firsts = np.empty(start.size, dtype=np.int64)
    m = 0
    for s in range(start.size):
        if keep[s]:
            firsts[m] = start[s]
            for p in range(start[s], start[s] + count[s]):
                label[p] = m
            m += 1
    masked = np.where(label[:, None] >= 0, xy, 0.0)
    centroid, radius, sizes = np.empty((m, 2)), np.zeros(m), count[keep]
    for g in range(m):
        lo, hi = firsts[g], firsts[g + 1] if g + 1 < m else n
        for c in range(2):
            total = masked[lo, c] if hi - lo == 1 else masked[lo, c] + _pairwise(
                masked, lo + 1, hi - lo - 1, c)
            centroid[g, c] = total / sizes[g]
    for p in range(n):
        if label[p] >= 0:
            g = label[p]
            radius[g] = max(radius[g], math.hypot(xy[p, 0] - centroid[g, 0],
                                                  xy[p, 1] - centroid[g, 1]))
    return label, centroid, radius


@njit(cache=True)
def _pairwise(a, lo, n, col):
    """Sum a[lo:lo + n, col] pairwise as NumPy does (8 accumulators, blocks of 128)."""
    if n < 8:
        res = 0.0
        for i in range(n):
            res += a[lo + i, col]
        return res
    if n <= 128:
        acc = a[lo:lo + 8, col].copy()
        i = 8
        while i < n - n % 8:
            for j in range(8):
                acc[j] += a[lo + i + j, col]
            i += 8
        res = ((acc[0] + acc[1]) + (acc[2] + acc[3])) + ((acc[4] + acc[5]) + (acc[6] + acc[7]))
        for j in range(i, n):
            res += a[lo + j, col]
        return res
    half = n // 2
    half -= half % 8
    return _pairwise(a, lo, half, col) + _pairwise(a, lo + half, n - half, col)


@njit(cache=True)
def body_discs(xy, start, count, centroid, ox, oy):
    """
    Return the disc each slice's obstacle most likely fills.

    Per slice (start, count) of `xy` seen from (ox, oy): the centre (m, 2) and radius (m,) of
    the disc its obstacle most likely fills. In the frame of the line of sight u to the
    slice's `centroid` (m, 2), with l the lateral coordinate: half-width h = (max l - min l)
    / 2, the centre h behind the nearest point (depth along u) at the middle of the lateral
    span, the radius the largest distance from it to a point, and at least h. Mirrors
    `reference.scan.body_discs` (segmentation.body_discs).
    """
    m = start.size
    centre, radius = np.empty((m, 2)), np.zeros(m)
    for g in range(m):
        lo_p, hi_p = start[g], start[g] + count[g]
        ux, uy = centroid[g, 0] - ox, centroid[g, 1] - oy
        n = math.hypot(ux, uy)
        if n > 1e-9:
            ux, uy = ux / n, uy / n
        else:
            ux, uy = 1.0, 0.0
        near, lo, hi = math.inf, math.inf, -math.inf
        for p in range(lo_p, hi_p):
            rx, ry = xy[p, 0] - ox, xy[p, 1] - oy
            depth, lateral = rx * ux + ry * uy, ry * ux - rx * uy
            near, lo, hi = min(near, depth), min(lo, lateral), max(hi, lateral)
        h = 0.5 * (hi - lo)
        mid = 0.5 * (hi + lo)
        bx = ox + ux * (near + h) - uy * mid
        by = oy + uy * (near + h) + ux * mid
        r = h
        for p in range(lo_p, hi_p):
            r = max(r, math.hypot(xy[p, 0] - bx, xy[p, 1] - by))
        centre[g, 0], centre[g, 1], radius[g] = bx, by, r
    return centre, radius


@njit(cache=True)
def silhouette_flags(beam, r, start, count, full_beams, beams, margin):
    """
    Flag the segment ends that are the obstacle's own silhouette.

    (m, 2) bool per segment (start, count): its first / last point is the obstacle's own
    silhouette. Mirrors `reference.scan.silhouette_ends`.
    """
    n, m = r.size, start.size
    out = np.empty((m, 2), np.bool_)
    for s in range(m):
        for e in range(2):
            end = start[s] if e == 0 else start[s] + count[s] - 1
            other = end - 1 if e == 0 else end + 1
            if full_beams:
                other %= n
                gap = abs(beam[end] - beam[other]) % full_beams
                gap = min(gap, full_beams - gap)
                outside = False
            else:
                outside = beam[end] == 0 or beam[end] == beams - 1
                none = other < 0 or other >= n
                other = min(max(other, 0), n - 1)
                gap = 0 if none else abs(beam[end] - beam[other])
            hidden = 1 <= gap <= 2 and r[other] < r[end] - margin
            out[s, e] = not (hidden or outside)
    return out
