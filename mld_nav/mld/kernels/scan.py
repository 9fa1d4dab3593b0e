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
Scan processing: alignment, segmentation, surface chords, sensing circles, track arrays.

numba kernels; see the package docstring for what they promise.
"""

from __future__ import annotations

import math

from mld_nav.mld.kernels.grid import _grid, _nearest
from numba import njit
import numpy as np

__all__ = ['scan_points', 'align_icp', 'still_residuals', 'segment_breaks', 'segment_stats',
           'surface_chords', 'circle_counts', 'prune_tracks', 'compact_tracks',
           'classify_tracks', 'body_discs', 'end_displacements', 'silhouette_flags',
           'association_costs', 'carve_cuts']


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
def prune_tracks(rows, segments, tracks, t, limits):
    """
    Update the matched tracks and flag the ones to drop, in place.

    `segments` and `tracks` are the SEGMENTS and TRACKS tuples (records.py); `limits` is
    (max_missed, max_coast).

    The bookkeeping of `ObstacleTracker._spawn_and_prune` before the arrays are compacted, in
    place: a track matched to segment s (rows[s] >= 0) takes its centroid and radius, grows
    a scan older, is unmissed and last seen at `t`; the others miss one more scan. A moving
    track that vanished while points of `xy` lie within 1.5 radii + 0.1 m of its predicted
    centre is hiding in clutter and kept (at most `max_coast` scans: `coast` counts them);
    otherwise a track is kept while missed <= `max_missed` (moving) or 0 (static). Returns
    the kept flags (m,) and the segments that start tracks; `rows` is remapped in place to
    the compacted rows (new tracks after the kept ones, in segment order).
    """
    xy, _, _, centroid, seg_radius, _ = segments
    _, centre, _, _, radius, age, missed, dynamic, _, _, _, _, coast, seen = tracks
    max_missed, max_coast = limits
    m, n_seg = centre.shape[0], rows.shape[0]
    is_seen = np.zeros(m, np.bool_)
    for s in range(n_seg):
        r = rows[s]
        if r >= 0:
            is_seen[r] = True
            centre[r, 0], centre[r, 1], radius[r] = centroid[s, 0], centroid[s, 1], \
                seg_radius[s]
    keep = np.zeros(m, np.bool_)
    for r in range(m):
        if is_seen[r]:
            age[r] += 1
            missed[r] = 0
            seen[r] = t
        else:
            missed[r] += 1
        hidden = False
        if not is_seen[r] and dynamic[r] and xy.shape[0] > 0:
            reach = 1.5 * radius[r] + 0.1
            for p in range(xy.shape[0]):
                if math.hypot(xy[p, 0] - centre[r, 0], xy[p, 1] - centre[r, 1]) <= reach:
                    hidden = coast[r] < max_coast
                    break
            coast[r] += 1
        keep[r] = hidden or missed[r] <= (max_missed if dynamic[r] else 0)
    new_row = np.cumsum(keep) - 1
    kept = new_row[m - 1] + 1 if m else 0
    fresh = np.flatnonzero(rows < 0)
    for s in range(n_seg):
        if rows[s] >= 0:
            rows[s] = new_row[rows[s]]
    for q in range(fresh.size):
        rows[fresh[q]] = kept + q
    return keep, fresh


@njit(cache=True)
def compact_tracks(keep, next_id, new, p0, tracks, t):
    """
    Return the track arrays with the kept rows and the new tracks.

    `tracks` is a TRACKS tuple (records.py), `new` the new tracks' (centroid, radius); the
    result is a TRACKS tuple.

    The track arrays with the rows `keep` kept, then one new track per segment (centroid,
    radius) with the ids from `next_id`, covariance p0 and everything else zero (age 1); a
    kept track's run of unmoved scans grows by one where it was still, else restarts; a new
    track has no suspect measurement (NaN) and was last seen (`seen`, [s]) at `t`.
    Mirrors the concatenations of `ObstacleTracker._spawn_and_prune`.
    """
    centroid, radius_new = new
    (ids, centre, vel, cov, radius, age, missed, dynamic, still, still_run, anchor, suspect,
     coast, seen) = tracks
    rows = np.flatnonzero(keep)
    n, k = rows.size, centroid.shape[0]
    out = (np.empty(n + k, np.int64), np.empty((n + k, 2)), np.zeros((n + k, 2)),
           np.empty((n + k, 2, 2)), np.empty(n + k), np.ones(n + k, np.int64),
           np.zeros(n + k, np.int64), np.zeros(n + k, np.bool_), np.zeros(n + k, np.bool_),
           np.zeros(n + k, np.int64), np.zeros((n + k, 3)), np.full((n + k, 3), np.nan),
           np.zeros(n + k, np.int64), np.full(n + k, t))
    for q in range(n):
        r = rows[q]
        out[0][q], out[1][q], out[2][q], out[3][q], out[4][q] = (ids[r], centre[r], vel[r],
                                                                 cov[r], radius[r])
        out[5][q], out[6][q], out[7][q], out[8][q] = age[r], missed[r], dynamic[r], still[r]
        out[9][q] = still_run[r] + 1 if still[r] else 0
        out[10][q], out[11][q], out[12][q], out[13][q] = anchor[r], suspect[r], coast[r], seen[r]
    for q in range(k):
        out[0][n + q], out[1][n + q], out[3][n + q] = next_id + q, centroid[q], p0
        out[4][n + q] = radius_new[q]
    return out


@njit(cache=True)
def classify_tracks(tracks, t, still_scans, small_radius, speeds):
    """
    Return the moving and predicted flags per track (`tracks`: a TRACKS tuple, records.py).

    Moving and predicted flags per track; settled tracks' velocities zeroed and the anchors of
    runs of unmoved scans that start now set (centre, t), in place. speeds = (dynamic speed,
    dynamic confidence, static speed, young speed: > 0, a small track seen in its second scan
    now, faster than this and than 3 sigma, is predicted). Mirrors `ObstacleTracker._classify`
    (its NumPy definition: test_mld_kernels.test_track_bookkeeping_equals_its_numpy_definition).
    """
    _, centre, vel, cov, radius, age, missed, dynamic, still, still_run, anchor, _, _, _ = tracks
    dynamic_speed, confidence, static_speed, young_speed = speeds
    m = centre.shape[0]
    moving_out, predicted = np.zeros(m, np.bool_), np.zeros(m, np.bool_)
    for r in range(m):
        speed = math.hypot(vel[r, 0], vel[r, 1])
        if still_run[r] == 1:
            anchor[r, 0], anchor[r, 1], anchor[r, 2] = centre[r, 0], centre[r, 1], t
        moved = math.hypot(centre[r, 0] - anchor[r, 0], centre[r, 1] - anchor[r, 1])
        settled = still_run[r] >= still_scans and moved < 0.5 * speed * (t - anchor[r, 2])
        sigma = math.sqrt(max(cov[r, 0, 0], cov[r, 1, 1]))
        small = radius[r] <= small_radius
        moving = (speed > dynamic_speed and sigma < confidence and speed > 3.0 * sigma
                  and age[r] >= 3)
        stay = dynamic[r] and speed >= static_speed
        if settled:
            vel[r, 0], vel[r, 1] = 0.0, 0.0
        moving_out[r] = small and not settled and ((moving and not still[r]) or stay)
        young = (young_speed > 0.0 and age[r] == 2 and missed[r] == 0 and not still[r]
                 and speed > young_speed and speed > 3.0 * sigma)
        predicted[r] = moving_out[r] or (small and (moving or young) and not settled)
    return moving_out, predicted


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
def end_displacements(segments, matched, before, previous, tracks):
    """
    Return the alignment's prior displacement per matched segment.

    `segments`: a SEGMENTS tuple (records.py); `matched`: (segs, rows); `previous`: the
    previous scan's segments (prev_row, prev_end, prev_free); `tracks`: the number of tracks.

    The alignment's prior per matched segment `segs` (track rows `rows`, previous centroids
    `before` per track row): the displacement of its centroid, or, where exactly one of its
    ends is free in both scans, of that end (the previous scan's segments: track rows
    `prev_row`, -1 for none, end points `prev_end` (p, 2, 2), free ends `prev_free`).
    Mirrors `reference.tracks.end_displacements` (mean over the ends free in both,
    (s0 u0 + s1 u1) / (u0 + u1), of the segments with one such end and not two).
    """
    xy, start, count, centroid, _, end_free = segments
    segs, rows = matched
    prev_row, prev_end, prev_free = previous
    k = segs.size
    out = np.empty((k, 2))
    at = np.full(tracks, -1, np.int64)
    for q in range(prev_row.size):
        if prev_row[q] >= 0:
            at[prev_row[q]] = q
    for q in range(k):
        s, r = segs[q], rows[q]
        out[q, 0] = centroid[s, 0] - before[r, 0]
        out[q, 1] = centroid[s, 1] - before[r, 1]
        p = at[r]
        if p < 0:
            continue
        f0, f1 = end_free[s, 0] and prev_free[p, 0], end_free[s, 1] and prev_free[p, 1]
        if f0 == f1:
            continue
        u0, u1 = (1.0 if f0 else 0.0), (1.0 if f1 else 0.0)
        e0, e1 = start[s], start[s] + count[s] - 1
        for d in range(2):
            s0, s1 = xy[e0, d] - prev_end[p, 0, d], xy[e1, d] - prev_end[p, 1, d]
            out[q, d] = (s0 * u0 + s1 * u1) / (u0 + u1)
    return out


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


@njit(cache=True)
def association_costs(seg_centroid, seg_radius, centre, radius, gate):
    """
    Return the cost of pairing each segment with each track.

    (segments, tracks) cost of pairing each segment with each track: the distance [m]
    between centroid and predicted centre (hypot), or 1e6 beyond the gate
    `gate` + 0.3 x the smaller of the two radii. Mirrors `ObstacleTracker._associate`'s
    NumPy matrix.
    """
    n, m = seg_centroid.shape[0], centre.shape[0]
    cost = np.empty((n, m))
    for i in range(n):
        for j in range(m):
            d = math.hypot(seg_centroid[i, 0] - centre[j, 0], seg_centroid[i, 1] - centre[j, 1])
            g = gate + 0.3 * min(seg_radius[i], radius[j])
            cost[i, j] = d if d <= g else 1e6
    return cost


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
