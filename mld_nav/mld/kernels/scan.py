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
Scan processing: points, alignment, surface chords and sensing circles.

numba kernels; see the package docstring for what they promise.
"""

from __future__ import annotations

import math

from mld_nav.mld.kernels.grid import _grid, _nearest
from numba import njit
import numpy as np

__all__ = ['scan_points', 'align_icp', 'still_residuals', 'surface_chords', 'circle_counts',
           'dropout_marks', 'second_difference_median']


@njit(cache=True)
def scan_points(r, angle_min, increment, theta, sx, sy, range_min, range_max):
    """
    Return a scan's returns as points, and its free beams.

    A scan's returns as points: per beam k its angle (angle_min + increment k) + theta; the
    beams with a finite range in [range_min, range_max) are points (xy [m] (n, 2) at
    (sx, sy) + range (cos, sin), their ranges and beam indices); those with a finite range
    >= range_min or +inf are free space (their angles, and free ranges up to range_max).
    Mirrors `perception.scan_to_points`.
    """
    n = r.size
    points = free = 0
    for k in range(n):
        if math.isfinite(r[k]) and r[k] >= range_min:
            free += 1
            points += r[k] < range_max
        elif r[k] == np.inf:
            free += 1
    xy, ranges, beam = np.empty((points, 2)), np.empty(points), np.empty(points, dtype=np.int64)
    free_angles, free_ranges = np.empty(free), np.empty(free)
    p = q = 0
    for k in range(n):
        finite = math.isfinite(r[k])
        if not ((finite and r[k] >= range_min) or r[k] == np.inf):
            continue
        angle = (angle_min + increment * float(k)) + theta
        free_angles[q] = angle
        free_ranges[q] = min(r[k], range_max)  # (+inf: range_max)
        q += 1
        if finite and r[k] < range_max:
            xy[p, 0] = sx + r[k] * math.cos(angle)
            xy[p, 1] = sy + r[k] * math.sin(angle)
            ranges[p], beam[p] = r[k], k
            p += 1
    return xy, ranges, beam, free_angles, free_ranges


@njit(cache=True)
def align_icp(prev, cur, shift, anchor, iterations, gate, min_gate, prior):
    """
    Align every track between two scans (symmetric point-to-line ICP).

    Symmetric point-to-line ICP of every track at once; `prev`, `cur`: (points, point rows,
    chord midpoints, chord normals, chord rows, chords used) of the two scans. Returns shift
    (m, 2) [m] (updated in place), the sums [n0^2, n0 n1, n1^2] (m, 3) of the last iteration's
    matches (before the prior) and their counts (m,); the displacement between two scans of
    paper section III.2. Mirrors `alignment.align_tracks`:
    nearest chord within the gate as its KD-tree query, sums in the order of its bincounts.
    """
    m = shift.shape[0]
    grid_prev = _grid(prev[2], prev[5], max(gate, min_gate) / 3.0)
    grid_cur = _grid(cur[2], cur[5], max(gate, min_gate) / 3.0)
    sums = np.zeros((m, 6))
    for it in range(iterations):
        g = max(gate * 0.5 ** it, min_gate)
        sums[:] = 0.0
        _match_sums(cur[0], cur[1], prev, grid_prev, shift, True, g, sums)
        _match_sums(prev[0], prev[1], cur, grid_cur, shift, False, g, sums)
        for r in range(m):
            a00, a01, a11 = sums[r, 0] + prior, sums[r, 1], sums[r, 2] + prior
            b0 = sums[r, 3] + prior * (anchor[r, 0] - shift[r, 0])
            b1 = sums[r, 4] + prior * (anchor[r, 1] - shift[r, 1])
            det = a00 * a11 - a01 * a01  # closed-form solve of the 2 x 2 system
            shift[r, 0] += (a11 * b0 - a01 * b1) / det
            shift[r, 1] += (a00 * b1 - a01 * b0) / det
    return shift, sums[:, :3].copy(), sums[:, 5].astype(np.int64)


@njit(cache=True)
def _match_sums(xy, row, target, grid, shift, forward, gate, sums):
    """
    Add each matched point's terms to its track's sums.

    Add each matched point's n n^T, n e and count to its track's `sums` (m, 6): a point of
    track r matches when the nearest chord of `target` to it, moved by -shift (forward: the
    current scan to the previous chords) or +shift, is within `gate` and of track r;
    e = n . (p_current - p_previous - shift).
    """
    mid, normal, chord_row = target[2], target[3], target[4]
    for p in range(xy.shape[0]):
        r = row[p]
        if r < 0:
            continue
        sx, sy = (-shift[r, 0], -shift[r, 1]) if forward else (shift[r, 0], shift[r, 1])
        j = _nearest(grid, mid, xy[p, 0] + sx, xy[p, 1] + sy, gate)
        if j < 0 or chord_row[j] != r:
            continue
        dx, dy = xy[p, 0] - mid[j, 0], xy[p, 1] - mid[j, 1]
        if not forward:
            dx, dy = -dx, -dy
        dx, dy = dx - shift[r, 0], dy - shift[r, 1]
        n0, n1 = normal[j, 0], normal[j, 1]
        e = n0 * dx + n1 * dy
        sums[r, 0] += n0 * n0
        sums[r, 1] += n0 * n1
        sums[r, 2] += n1 * n1
        sums[r, 3] += n0 * e
        sums[r, 4] += n1 * e
        sums[r, 5] += 1.0


@njit(cache=True)
def still_residuals(prev, cur, m, gate, shift):
    """
    Count the matches and residuals per track, unshifted and shifted.

    Per track: its current points (m,), how many find a previous chord of their track within
    `gate` without any shift (m,), and the sum of their squared residuals along the normals
    (m,): eq. 13's "counts unchanged", per obstacle; then the same two (found, squares) for
    the current points moved back by their track's `shift` (m, 2). Mirrors the matching of
    `alignment.static_consistency` (both of its passes).
    """
    total, found, sq = np.zeros(m, dtype=np.int64), np.zeros(m, dtype=np.int64), np.zeros(m)
    found_moved, sq_moved = np.zeros(m, dtype=np.int64), np.zeros(m)
    grid = _grid(prev[2], prev[5], gate)
    xy, row, mid, normal, chord_row = cur[0], cur[1], prev[2], prev[3], prev[4]
    for p in range(xy.shape[0]):
        r = row[p]
        if r < 0:
            continue
        total[r] += 1
        for moved in range(2):
            x, y = xy[p, 0], xy[p, 1]
            if moved:
                x, y = x - shift[r, 0], y - shift[r, 1]
            j = _nearest(grid, mid, x, y, gate)
            if j < 0 or chord_row[j] != r:
                continue
            e = normal[j, 0] * (x - mid[j, 0]) + normal[j, 1] * (y - mid[j, 1])
            if moved:
                found_moved[r] += 1
                sq_moved[r] += e * e
            else:
                found[r] += 1
                sq[r] += e * e
    return total, found, sq, found_moved, sq_moved


@njit(cache=True)
def surface_chords(xy, label, ox, oy):
    """
    Return the chords of a scan's segments.

    Chord midpoints, unit normals toward the sensor (ox, oy) and labels of consecutive
    points of one segment. Mirrors `segmentation.surface_chords`.
    """
    n = xy.shape[0]
    mid, normal = np.empty((max(n - 1, 0), 2)), np.empty((max(n - 1, 0), 2))
    chord_label = np.empty(max(n - 1, 0), dtype=np.int64)
    m = 0
    for k in range(n - 1):
        if label[k + 1] != label[k] or label[k + 1] < 0:
            continue
        mx, my = 0.5 * (xy[k, 0] + xy[k + 1, 0]), 0.5 * (xy[k, 1] + xy[k + 1, 1])
        nx, ny = -(xy[k + 1, 1] - xy[k, 1]), xy[k + 1, 0] - xy[k, 0]  # the tangent turned
        norm = max(math.hypot(nx, ny), 1e-12)
        nx, ny = nx / norm, ny / norm
        if nx * (ox - mx) + ny * (oy - my) < 0.0:
            nx, ny = -nx, -ny
        mid[m, 0], mid[m, 1], normal[m, 0], normal[m, 1] = mx, my, nx, ny
        chord_label[m] = label[k + 1]
        m += 1
    return mid[:m].copy(), normal[:m].copy(), chord_label[:m].copy()


@njit(cache=True)
def circle_counts(xy, bearing, cx, cy, radii, samples, area):
    """
    Count the sensing circles' samples inside obstacles (eqs. 12-13).

    Eqs. 12-13: N(i, q) (4, 4) of the points xy (their bearings from the centre given, NumPy's
    arctan2): sample k of every circle is inside an obstacle when the nearest point in its
    bearing bin is within R_i; `area` (samples, 4) assigns the samples to the areas. Mirrors
    `sensing_circles.circle_counts`.
    """
    width = 2.0 * math.pi / samples
    nearest = np.full(samples, np.inf)
    for p in range(xy.shape[0]):
        dist = math.hypot(xy[p, 0] - cx, xy[p, 1] - cy)
        if dist <= radii[3]:
            k = int((bearing[p] + math.pi) // width) % samples
            nearest[k] = min(nearest[k], dist)
    counts = np.zeros((4, 4), dtype=np.int64)
    for i in range(4):
        for k in range(samples):
            if nearest[k] <= radii[i]:
                for q in range(4):
                    counts[i, q] += area[k, q]
    return counts


@njit(cache=True)
def dropout_marks(r, range_min, range_max, increment, gap, gap_ratio, full_circle, max_run):
    """
    Return which beams are short dropout runs inside one surface (n,) bool, and how many.

    The beams `reference.scan.mark_dropouts` (conditioning.mark_dropouts) sets to NaN: a run
    of 1 to `max_run` no-return beams (+inf, or a finite range at or beyond `range_max`)
    between two returns (finite, in [range_min, range_max)) whose chord is within the
    segmentation's gap for that many beams.
    """
    n = r.shape[0]
    first = last = -1
    any_free = False
    for k in range(n):
        if r[k] >= range_max:
            any_free = True
        elif math.isfinite(r[k]) and r[k] >= range_min:
            if first < 0:
                first = k
            last = k
    marks = np.zeros(n, np.bool_)
    marked = 0
    if not any_free or first < 0:
        return marks, marked
    a = first
    while True:
        b = a + 1
        while b < n and not (math.isfinite(r[b]) and range_min <= r[b] < range_max):
            b += 1
        if b >= n:
            if not full_circle:
                break
            b = first + n  # the last return and the first are neighbours round the back
        run = b - a - 1
        if 1 <= run <= max_run:
            ra, rb = r[a], r[b % n]
            angle = increment * (b - a)
            chord = math.sqrt(max(ra * ra + rb * rb - 2.0 * ra * rb * math.cos(angle), 0.0))
            if chord <= gap + gap_ratio * min(ra, rb) * increment * (b - a):
                for j in range(a + 1, b):
                    kk = j % n
                    if r[kk] >= range_max:
                        marks[kk] = True
                        marked += 1
        if b >= n or a == last:
            break
        a = b
    return marks, marked


@njit(cache=True)
def second_difference_median(r, range_min, range_max, min_triples):
    """
    Return the median of |r[k-1] - 2 r[k] + r[k+1]| over triples of returns, NaN if too few.

    `reference.scan.second_difference_median` (conditioning.range_noise_of before its scale):
    a return is finite and in [range_min, range_max); fewer than `min_triples` triples: NaN.
    """
    n = r.shape[0]
    d = np.empty(max(n - 2, 0))
    m = 0
    for k in range(1, n - 1):
        ok = True
        for j in (k - 1, k, k + 1):
            if not (math.isfinite(r[j]) and range_min <= r[j] < range_max):
                ok = False
        if ok:
            d[m] = abs(r[k - 1] - 2.0 * r[k] + r[k + 1])
            m += 1
    if m < min_triples:
        return np.nan
    s = np.sort(d[:m])
    h = m // 2
    return s[h] if m % 2 else (s[h - 1] + s[h]) / 2.0
