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

"""Scan points, segments, chords, alignment, silhouettes and carving, in NumPy."""

import math

from mld_nav.mld import segmentation as sg
from mld_nav.mld.alignment import PRIOR_WEIGHT
import numpy as np
from scipy.spatial import cKDTree


def scan_to_points(scan, pose):
    """Return the points, ranges, beams, free angles and free ranges of a scan."""
    r = scan.ranges
    rmin = max(scan.range_min, 1e-6)
    sensor = pose.compose(scan.mount)
    angles = scan.angles + sensor.theta
    finite = np.isfinite(r)
    valid = finite & (r >= rmin) & (r < scan.range_max)
    usable = (finite & (r >= rmin)) | np.isposinf(r)
    free_r = np.minimum(np.where(np.isposinf(r), scan.range_max, r), scan.range_max)[usable]
    idx = np.flatnonzero(valid)
    xy = np.c_[sensor.x + r[idx] * np.cos(angles[idx]), sensor.y + r[idx] * np.sin(angles[idx])]
    return xy, r[idx], idx, angles[usable], free_r


def chords(xy, label, origin):
    """Return the chord midpoints, normals toward the sensor and labels."""
    same = (label[1:] == label[:-1]) & (label[1:] >= 0)
    a, b = xy[:-1][same], xy[1:][same]
    mid, t = 0.5 * (a + b), b - a
    nx, ny = -t[:, 1], t[:, 0]
    norm = np.maximum(np.hypot(nx, ny), 1e-12)
    normal = np.stack((nx / norm, ny / norm), 1)
    flip = normal[:, 0] * (origin[0] - mid[:, 0]) + normal[:, 1] * (origin[1] - mid[:, 1]) < 0.0
    normal[flip] *= -1.0
    return mid, normal, label[1:][same]


def segments(points, gap, ratio, min_points):
    """Return the segmented points, labels, reduceat centroids and radii."""
    xy, beam, r = points.xy, points.beam, points.ranges
    n = xy.shape[0]
    step = np.minimum(np.diff(beam), 3)
    limit = gap + ratio * np.minimum(r[1:], r[:-1]) * points.increment * step
    breaks = np.flatnonzero(np.hypot(*np.diff(xy, axis=0).T) > limit) + 1
    if points.full_circle and breaks.size:
        skipped = min(beam[0] + round(2 * np.pi / points.increment) - beam[-1], 3)
        if np.hypot(*(xy[0] - xy[-1])) <= gap + ratio * min(r[0], r[-1]) * (
                points.increment * skipped):
            shift = breaks[0]
            xy = np.roll(xy, -shift, axis=0)
            breaks = breaks[1:] - shift
    start = np.concatenate(([0], breaks)).astype(np.int64)
    count = np.diff(np.append(start, n))
    keep = count >= min_points
    seg = np.repeat(np.arange(start.size), count)
    label = np.where(keep[seg], (np.cumsum(keep) - 1)[seg], -1)
    start, count = start[keep], count[keep]
    sums = np.add.reduceat(np.where((label >= 0)[:, None], xy, 0.0), start, axis=0)
    centroid = sums / count[:, None]
    d = np.where(label >= 0, np.hypot(*(xy - centroid[np.maximum(label, 0)]).T), 0.0)
    return xy, label, centroid, np.maximum.reduceat(d, start)


def body_discs(seg, which, origin):
    """Return the body discs of the segments `which` (segmentation.body_discs)."""
    centres, radii = [], []
    for g in which:
        xy = seg.xy[seg.start[g]:seg.start[g] + seg.count[g]] - origin
        u = seg.centroid[g] - origin
        u = u / np.hypot(*u) if np.hypot(*u) > 1e-9 else np.array([1.0, 0.0])
        across = np.array([-u[1], u[0]])
        depth, lateral = xy @ u, xy @ across
        h = 0.5 * (lateral.max() - lateral.min())
        mid = 0.5 * (lateral.max() + lateral.min())
        c = origin + u * (depth.min() + h) + across * mid
        centres.append(c)
        radii.append(max(h, np.hypot(*(xy + origin - c).T).max()))
    return np.array(centres).reshape(-1, 2), np.array(radii)


def align(prev, cur, guess, anchor, iterations, gate, min_gate):
    """Align symmetrically point to line with KD-trees (unused chords moved far away)."""
    trees = [cKDTree(np.where(s[2][:, None], s[3], 1e9)) for s in (prev, cur)]
    m, shift = guess.shape[0], guess.astype(float).copy()
    for k in range(iterations):
        g, parts = max(gate * 0.5 ** k, min_gate), []
        for src, dst, tree, sign in ((cur, prev, trees[0], 1.0), (prev, cur, trees[1], -1.0)):
            p, r = src[0][src[1] >= 0], src[1][src[1] >= 0]
            j = tree.query(p - sign * shift[r], distance_upper_bound=g)[1]
            ok = j < tree.n
            ok[ok] = dst[5][j[ok]] == r[ok]
            nrm, diff = dst[4][j[ok]], (p[ok] - dst[3][j[ok]]) * sign - shift[r[ok]]
            parts.append((nrm, nrm[:, 0] * diff[:, 0] + nrm[:, 1] * diff[:, 1], r[ok]))
        nrm, e, r = (np.concatenate(x) for x in zip(*parts))
        a00, a01, a11 = (np.bincount(r, weights=w, minlength=m) for w in (
            nrm[:, 0] ** 2, nrm[:, 0] * nrm[:, 1], nrm[:, 1] ** 2))
        a00, a11 = a00 + PRIOR_WEIGHT, a11 + PRIOR_WEIGHT
        b0 = np.bincount(r, weights=nrm[:, 0] * e, minlength=m) + PRIOR_WEIGHT * (
            anchor[:, 0] - shift[:, 0])
        b1 = np.bincount(r, weights=nrm[:, 1] * e, minlength=m) + PRIOR_WEIGHT * (
            anchor[:, 1] - shift[:, 1])
        det = a00 * a11 - a01 * a01
        shift[:, 0] += (a11 * b0 - a01 * b1) / det
        shift[:, 1] += (a00 * b1 - a01 * b0) / det
    info = np.stack((np.stack((a00, a01), 1), np.stack((a01, a11), 1)), 1)
    return shift, info, np.bincount(r, minlength=m)


def residuals(prev, cur, m, gate, shift):
    """Count per track the points, the matched ones and their squared residuals."""
    tree = cKDTree(np.where(prev[2][:, None], prev[3], 1e9))
    p, r = cur[0][cur[1] >= 0], cur[1][cur[1] >= 0]
    p = p - shift[r]
    j = tree.query(p, distance_upper_bound=gate)[1]
    ok = j < tree.n
    ok[ok] = prev[5][j[ok]] == r[ok]
    e = np.sum(prev[4][j[ok]] * (p[ok] - prev[3][j[ok]]), axis=1)
    return (np.bincount(r, minlength=m), np.bincount(r[ok], minlength=m),
            np.bincount(r[ok], weights=e * e, minlength=m))


def silhouette_ends(beam, r, start, count, full_beams, beams, margin=0.1):
    """Flag the segment ends that are the obstacle's own silhouette."""
    n = r.size
    ends = np.stack((start, start + count - 1), axis=1)
    other = ends + np.array([-1, 1])
    if full_beams:
        other %= n
        gap = np.abs(beam[ends] - beam[other]) % full_beams
        gap = np.minimum(gap, full_beams - gap)
        outside = np.zeros(ends.shape, dtype=bool)
    else:
        outside = (beam[ends] == 0) | (beam[ends] == beams - 1)
        none = (other < 0) | (other >= n)
        other = np.clip(other, 0, n - 1)
        gap = np.where(none, 0, np.abs(beam[ends] - beam[other]))
    hidden = (gap >= 1) & (gap <= 2) & (r[other] < r[ends] - margin)
    return ~(hidden | outside)


def carve_starts(xy, start, count, centroid, radius, centres, radii, min_points, starts):
    """Return the segment starts with the cuts that carve the discs out (carve_starts)."""
    d = np.hypot(centroid[None, :, 0] - centres[:, None, 0],
                 centroid[None, :, 1] - centres[:, None, 1])
    near = d <= radius[None, :] + radii[:, None] + sg.CARVE_MARGIN
    merged = near & (radius[None, :] - radii[:, None] > np.maximum(0.15, 0.5 * radius[None, :]))
    cuts = []
    for s in np.flatnonzero(merged.any(axis=0) | (near.sum(axis=0) >= 2)).tolist():
        a, n = int(start[s]), int(count[s])
        p = xy[a:a + n]
        discs = np.flatnonzero(near[:, s])
        inside = np.hypot(p[None, :, 0] - centres[discs, 0, None],
                          p[None, :, 1] - centres[discs, 1, None]) \
            <= (radii[discs] + sg.CARVE_MARGIN)[:, None]  # (discs, points)
        own = (inside & (inside.sum(axis=0) == 1)).sum(axis=1) >= min_points
        step = np.hypot(*np.diff(p, axis=0).T)  # step[j]: from point j to j + 1
        if own.sum() >= 2 and inside[own].any(axis=0).all():
            cuts += [a + j for j in between_tracks(inside[own], step, min_points)]
            continue
        for k in np.flatnonzero(merged[discs, s]).tolist():
            cuts += [a + j for j in around_track(inside[k], step, min_points)]
    if not cuts:
        return starts
    return np.union1d(starts, np.asarray(cuts, dtype=np.int64))


def between_tracks(held: np.ndarray, step: np.ndarray, min_points: int) -> list[int]:
    """Return the cuts that part a segment wholly held by the discs `held` between them."""
    idx = [np.flatnonzero(h) for h in held]
    spans = sorted((int(i[0]), int(i[-1])) for i in idx)  # first and last point in each
    cuts, done = [], 0  # `done`: the first point of the piece being cut
    for (_, last), (first, _) in zip(spans, spans[1:]):
        lo, hi = max(first - 1, done + min_points - 1), min(last, step.size - min_points)
        j = widest(step, lo, hi)  # a cut after point j leaves both pieces min_points
        if j >= 0 and step[j] > sg.CARVE_SEAM * np.median(step):
            cuts.append(j + 1)
            done = j + 1
    return cuts


def around_track(inside: np.ndarray, step: np.ndarray, min_points: int) -> list[int]:
    """Return the cuts around each run of the points `inside` one disc of a segment."""
    n = inside.size
    if inside.all():
        return []
    cuts = []
    edges = np.flatnonzero(np.diff(np.concatenate(([0], inside.view(np.int8), [0]))))
    for lo, hi in edges.reshape(-1, 2).tolist():  # a run: points [lo, hi) of the segment
        if hi - lo < min_points:
            continue
        spacing = float(np.median(step[lo:hi - 1])) if hi - lo > 1 else 0.0
        jump = max(sg.CARVE_DEPTH, 2.0 * spacing)
        first, last = 0, n  # the carved points [first, last)
        if lo > 0:
            j = widest(step, lo - 1 - sg.CARVE_REACH, lo - 1 + sg.CARVE_REACH)
            if j < 0 or step[j] <= jump:
                continue
            first = j + 1
        if hi < n:
            j = widest(step, max(first, hi - 1 - sg.CARVE_REACH), hi - 1 + sg.CARVE_REACH)
            if j < 0 or step[j] <= jump:
                continue
            last = j + 1
        if last - first >= min_points:  # (a remainder under min_points is dropped as noise)
            cuts += [first] if first else []
            cuts += [last] if last < n else []
    return cuts


def widest(step: np.ndarray, lo: int, hi: int) -> int:
    """Return the widest of `step[lo..hi]` (clipped to the steps there are), -1 if none."""
    lo, hi = max(lo, 0), min(hi, step.size - 1)
    return lo + int(np.argmax(step[lo:hi + 1])) if hi >= lo else -1


def _returns(r: np.ndarray, range_min: float, range_max: float) -> np.ndarray:
    with np.errstate(invalid='ignore'):
        return np.isfinite(r) & (r >= range_min) & (r < range_max)


def second_difference_median(ranges, range_min, range_max, min_triples):
    """Return the median |second difference| of returns (`kernels.second_difference_median`)."""
    r = np.asarray(ranges, dtype=float)
    ok = _returns(r, range_min, range_max)
    both = ok[:-2] & ok[1:-1] & ok[2:]
    if int(both.sum()) < min_triples:
        return math.nan
    d2 = r[:-2][both] - 2.0 * r[1:-1][both] + r[2:][both]
    return float(np.median(np.abs(d2)))


def mark_dropouts(r, range_min, range_max, increment, gap, gap_ratio, full_circle, max_run):
    """Return the ranges with the short dropout runs marked NaN (`kernels.dropout_marks`)."""
    ret = _returns(r, range_min, range_max)
    with np.errstate(invalid='ignore'):
        free = r >= range_max  # (+inf included, NaN not)
    if not free.any() or not ret.any():
        return r
    idx = np.flatnonzero(ret)
    if full_circle:  # the last return and the first are neighbours round the back
        nxt = np.append(idx[1:], idx[0] + r.size)
    else:
        nxt = idx[1:]
        idx = idx[:-1]
    run = nxt - idx - 1  # beams between two consecutive returns
    cand = (run >= 1) & (run <= max_run)
    if not cand.any():
        return r
    a, b = idx[cand], nxt[cand]
    ra, rb = r[a], r[b % r.size]
    angle = increment * (b - a)
    chord = np.sqrt(np.maximum(ra * ra + rb * rb - 2.0 * ra * rb * np.cos(angle), 0.0))
    join = chord <= gap + gap_ratio * np.minimum(ra, rb) * increment * (b - a)
    first, length = a[join] + 1, b[join] - a[join] - 1  # the runs' beams (round the back: mod)
    k = (np.repeat(first - np.cumsum(length) + length, length) + np.arange(length.sum())) \
        % r.size
    out = r.copy()
    out[k[free[k]]] = np.nan
    return out
