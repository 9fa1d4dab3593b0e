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

"""The tracker's array bookkeeping (ObstacleTracker), in NumPy."""

import numpy as np


def prune_tracks(rows, segments, tracks, t, limits):
    """Return the tracker's bookkeeping before compaction, on copies (`kernels.prune_tracks`)."""
    xy, _, _, centroid, seg_radius, _ = segments
    _, centre, _, _, radius, age, missed, dynamic, _, _, _, _, coast, seen = tracks
    max_missed, max_coast = limits
    rows, centre, radius, age, missed, seen, coast = (
        a.copy() for a in (rows, centre, radius, age, missed, seen, coast))
    matched = rows >= 0
    is_seen = np.zeros(centre.shape[0], dtype=bool)
    is_seen[rows[matched]] = True
    centre[rows[matched]], radius[rows[matched]] = centroid[matched], seg_radius[matched]
    age[is_seen] += 1
    missed[is_seen], missed[~is_seen] = 0, missed[~is_seen] + 1
    seen[is_seen] = t
    hiding = np.flatnonzero(~is_seen & dynamic & (xy.shape[0] > 0))  # (none in no points)
    d = np.hypot(xy[None, :, 0] - centre[hiding, 0, None],
                 xy[None, :, 1] - centre[hiding, 1, None])
    supported = (d <= (1.5 * radius[hiding] + 0.1)[:, None]).any(axis=1)
    supported &= coast[hiding] < max_coast
    coast[hiding] += 1
    hidden = np.zeros(centre.shape[0], dtype=bool)
    hidden[hiding[supported]] = True
    keep = hidden | (missed <= np.where(dynamic, max_missed, 0))
    new = np.flatnonzero(~matched)
    rows[matched] = np.cumsum(keep)[rows[matched]] - 1
    rows[new] = keep.sum() + np.arange(new.size)
    return keep, new, rows, centre, radius, age, missed, seen, coast


def classify_tracks(tracks, t, still_scans, small_radius, speeds):
    """
    Return the moving and predicted flags, the velocities and the anchors (on copies).

    `ObstacleTracker._classify` and its settling test; arguments as `kernels.classify_tracks`.
    """
    _, centre, vel, cov, radius, age, missed, dynamic, still, still_run, anchor, _, _, _ = tracks
    dynamic_speed, confidence, static_speed, young_speed = speeds
    vel, anchor = vel.copy(), anchor.copy()
    speed = np.hypot(vel[:, 0], vel[:, 1])
    start = still_run == 1
    anchor[start, :2], anchor[start, 2] = centre[start], t
    moved = np.hypot(*(centre - anchor[:, :2]).T)
    settled = (still_run >= still_scans) & (moved < 0.5 * speed * (t - anchor[:, 2]))
    sigma = np.sqrt(np.maximum(cov[:, 0, 0], cov[:, 1, 1]))
    small = radius <= small_radius
    moving = (speed > dynamic_speed) & (sigma < confidence) & (speed > 3.0 * sigma) & (age >= 3)
    stay = dynamic & (speed >= static_speed)
    vel[settled] = 0.0
    moving_out = small & ~settled & ((moving & ~still) | stay)
    young = ((young_speed > 0.0) & (age == 2) & (missed == 0) & ~still & (speed > young_speed)
             & (speed > 3.0 * sigma))
    predicted = moving_out | (small & (moving | young) & ~settled)
    return moving_out, predicted, vel, anchor


def compact_tracks(keep, next_id, new, p0, tracks, t):
    """Return the kept rows of the track arrays followed by one new track per segment."""
    centroid, radius_new = new
    (ids, centre, vel, cov, radius, age, missed, dynamic, still, still_run, anchor, suspect,
     coast, seen) = tracks
    k = centroid.shape[0]
    kept = (ids, centre, vel, cov, radius, age, missed, dynamic, still,
            np.where(still, still_run + 1, 0), anchor, suspect, coast, seen)
    added = (next_id + np.arange(k), centroid, np.zeros((k, 2)), np.repeat(p0[None], k, axis=0),
             radius_new, np.ones(k), np.zeros(k), np.zeros(k), np.zeros(k), np.zeros(k),
             np.zeros((k, 3)), np.full((k, 3), np.nan), np.zeros(k), np.full(k, t))
    return tuple(np.concatenate((a[keep], b)) for a, b in zip(kept, added))


def end_displacements(segments, matched, before, previous, tracks):
    """
    Return the alignment's prior displacement per matched segment.

    `ObstacleTracker._displacement`: the mean over the ends free in both scans of the
    segments with one such end and not two, else the centroid's displacement. Arguments as
    `kernels.end_displacements`.
    """
    xy, start, count, centroid, _, end_free = segments
    segs, rows = matched
    prev_row, prev_end, prev_free = previous
    out = centroid[segs] - before[rows]
    at = np.full(tracks, -1, dtype=np.int64)
    at[prev_row[prev_row >= 0]] = np.flatnonzero(prev_row >= 0)
    prev = at[rows]
    ends = np.stack((start[segs], start[segs] + count[segs] - 1), axis=1)
    free = end_free[segs] & (prev >= 0)[:, None]
    free &= np.where((prev >= 0)[:, None], prev_free[np.maximum(prev, 0)], False)
    partial = free.any(axis=1) & ~free.all(axis=1)
    step = xy[ends[partial]] - prev_end[prev[partial]]
    use = free[partial][:, :, None]
    out[partial] = (step * use).sum(axis=1) / use.sum(axis=1)
    return out


def association_costs(centroid, seg_radius, centre, radius, gate):
    """Return the (segments, tracks) pairing costs: hypot distance, 1e6 beyond the gate."""
    d = np.hypot(*(centroid[:, None, :] - centre[None, :, :]).transpose(2, 0, 1))
    reach = gate + 0.3 * np.minimum(seg_radius[:, None], radius[None, :])
    return np.where(d <= reach, d, 1e6)
