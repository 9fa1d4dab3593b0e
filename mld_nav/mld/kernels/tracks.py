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
The tracker's array bookkeeping: pruning, compaction, classification, priors.

numba kernels; see the package docstring for what they promise.
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

__all__ = ['prune_tracks', 'compact_tracks', 'classify_tracks', 'end_displacements',
           'association_costs']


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
