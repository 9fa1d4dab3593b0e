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
Carving the tracks' discs out of the segments they merged into.

numba kernels; see the package docstring for what they promise.
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

__all__ = ['carve_cuts']


@njit(cache=True)
def carve_cuts(segments, discs, min_points, constants):
    """
    Return the cuts that carve the track discs out of the segments.

    `segments`: (xy, start, count, centroid, radius); `discs`: (centres, radii);
    `constants`: (margin, depth, seam, reach). The cuts (first points of new segments,
    unsorted, with repeats) that carve the discs (`centres`, `radii`) out of the segments
    (`start`, `count`, `centroid`, `radius`) they are merged into, with the constants of
    `segmentation.carve_starts` (margin CARVE_MARGIN, depth CARVE_DEPTH, seam CARVE_SEAM,
    reach CARVE_REACH). Mirrors `reference.scan.carve_starts` (same comparisons, medians and
    first maxima).
    """
    xy, start, count, centroid, radius = segments
    centres, radii = discs
    margin, depth, seam, reach = constants
    k, m = centres.shape[0], start.shape[0]
    cuts = np.empty(16, dtype=np.int64)  # grown by _push
    nc = 0
    near = np.zeros((k, m), dtype=np.bool_)
    merged = np.zeros((k, m), dtype=np.bool_)
    for i in range(k):
        for s in range(m):
            d = math.hypot(centroid[s, 0] - centres[i, 0], centroid[s, 1] - centres[i, 1])
            if d <= radius[s] + radii[i] + margin:
                near[i, s] = True
                merged[i, s] = radius[s] - radii[i] > max(0.15, 0.5 * radius[s])
    for s in range(m):
        nn, any_merged = 0, False
        for i in range(k):
            nn += near[i, s]
            any_merged = any_merged or merged[i, s]
        if not (any_merged or nn >= 2):
            continue
        a, n = start[s], count[s]
        discs = np.empty(nn, dtype=np.int64)
        q = 0
        for i in range(k):
            if near[i, s]:
                discs[q] = i
                q += 1
        inside = np.zeros((nn, n), dtype=np.bool_)
        held = np.zeros(n, dtype=np.int64)  # discs holding each point
        for q in range(nn):
            i = discs[q]
            for p in range(n):
                if math.hypot(xy[a + p, 0] - centres[i, 0],
                              xy[a + p, 1] - centres[i, 1]) <= radii[i] + margin:
                    inside[q, p] = True
                    held[p] += 1
        step = np.empty(max(n - 1, 0))
        for j in range(n - 1):
            step[j] = math.hypot(xy[a + j + 1, 0] - xy[a + j, 0], xy[a + j + 1, 1] - xy[a + j, 1])
        owners = np.empty(nn, dtype=np.int64)
        no = 0
        covered = np.zeros(n, dtype=np.bool_)
        for q in range(nn):
            own = 0
            for p in range(n):
                own += inside[q, p] and held[p] == 1
            if own >= min_points:
                owners[no] = q
                no += 1
                for p in range(n):
                    covered[p] = covered[p] or inside[q, p]
        if no >= 2 and covered.all():
            cuts, nc = _cuts_between(inside, owners[:no], step, min_points, seam, a, cuts, nc)
            continue
        for q in range(nn):
            if merged[discs[q], s]:
                cuts, nc = _cuts_around(inside[q], step, min_points, depth, reach, a, cuts, nc)
    return cuts[:nc]


@njit(cache=True)
def _push(cuts, nc, value):
    if nc == cuts.size:
        grown = np.empty(2 * cuts.size, dtype=np.int64)
        grown[:nc] = cuts
        cuts = grown
    cuts[nc] = value
    return cuts, nc + 1


@njit(cache=True)
def _widest_step(step, lo, hi):
    """Return the first widest of step[lo..hi] (clipped to the steps there are), -1 if none."""
    lo, hi = max(lo, 0), min(hi, step.size - 1)
    if hi < lo:
        return -1
    best = lo
    for j in range(lo + 1, hi + 1):
        if step[j] > step[best]:
            best = j
    return best


@njit(cache=True)
def _cuts_between(inside, owners, step, min_points, seam, a, cuts, nc):
    """
    Add the seam cuts between the discs `owners` (rows of `inside`).

    Those discs hold a segment wholly (`reference.scan.between_tracks` defines it).
    """
    no = owners.size
    firsts, lasts = np.empty(no, dtype=np.int64), np.empty(no, dtype=np.int64)
    for q in range(no):
        row = inside[owners[q]]
        f, last = -1, -1
        for p in range(row.size):
            if row[p]:
                if f < 0:
                    f = p
                last = p
        firsts[q], lasts[q] = f, last
    order = np.argsort(firsts * (inside.shape[1] + 1) + lasts)  # spans sorted as tuples
    median = np.median(step)
    done = 0
    for q in range(no - 1):
        last, first = lasts[order[q]], firsts[order[q + 1]]
        lo, hi = max(first - 1, done + min_points - 1), min(last, step.size - min_points)
        j = _widest_step(step, lo, hi)
        if j >= 0 and step[j] > seam * median:
            cuts, nc = _push(cuts, nc, a + j + 1)
            done = j + 1
    return cuts, nc


@njit(cache=True)
def _cuts_around(inside, step, min_points, depth, reach, a, cuts, nc):
    """
    Add the cuts around each run of the points `inside` one disc.

    A run is cut where the outline jumps (`reference.scan.around_track` defines it).
    """
    n = inside.size
    if inside.all():
        return cuts, nc
    p = 0
    while p < n:
        if not inside[p]:
            p += 1
            continue
        lo = p
        while p < n and inside[p]:
            p += 1
        hi = p  # a run: points [lo, hi)
        if hi - lo < min_points:
            continue
        spacing = np.median(step[lo:hi - 1]) if hi - lo > 1 else 0.0
        jump = max(depth, 2.0 * spacing)
        first, last = 0, n
        if lo > 0:
            j = _widest_step(step, lo - 1 - reach, lo - 1 + reach)
            if j < 0 or step[j] <= jump:
                continue
            first = j + 1
        if hi < n:
            j = _widest_step(step, max(first, hi - 1 - reach), hi - 1 + reach)
            if j < 0 or step[j] <= jump:
                continue
            last = j + 1
        if last - first >= min_points:
            if first:
                cuts, nc = _push(cuts, nc, a + first)
            if last < n:
                cuts, nc = _push(cuts, nc, a + last)
    return cuts, nc
