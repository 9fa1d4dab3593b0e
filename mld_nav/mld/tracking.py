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
ObstacleTracker: segment, associate and estimate each obstacle's velocity (our addition).

The paper records obstacle positions in two successive iterations and takes the difference
(section III.2). We generalise it: every scan is segmented into obstacles, segments are
associated with tracks (nearest predicted centroid, optimal assignment), each track's
displacement is measured by aligning its points (alignment.py), with the displacement seen (of
the centroid, or of a half-hidden obstacle's free end: segmentation.silhouette_ends) as the
prior for the directions its shape leaves open, and a constant-velocity Kalman filter over all
scans of the track gives the velocity and its uncertainty. The robot's own
motion is removed because all points live in the odometry frame (the earlier scan is, in
effect, transformed by the odometry delta). A track is *moving* once its speed is above
`dynamic_speed` with sigma below `dynamic_confidence`, and stays moving until its speed falls
below `static_speed` (hysteresis); clusters larger than `max_dynamic_extent` are walls.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
import functools

from mld_nav.mld import kernels
from mld_nav.mld.alignment import align_tracks, ANCHOR_NOISE, prior_term, static_consistency
from mld_nav.mld.conditioning import ScanConditioner
from mld_nav.mld.config import MLDConfig
from mld_nav.mld.debug import Deferred
from mld_nav.mld.perception import scan_problem, scan_to_points, ScanPoints
from mld_nav.mld.prediction import (predict_positions, predict_with_bounces, prediction_times,
                                    SurfaceMemory)
from mld_nav.mld.segmentation import body_discs, segment_scan, Segments
from mld_nav.types import Pose2D, Scan, TrackedObstacle
import numpy as np
from scipy.optimize import linear_sum_assignment

__all__ = ['ObstacleTracker', 'TrackFrame']

REALIGN_GAP = 0.1  # [m] the alignment starts from the seen displacement when the prediction
# is further than this from it (ICP keeps its start along the directions a shape leaves open)
EXTENT_CHANGE = 0.1  # [m] a change of a segment's radius between two scans that doubles the
# variance of its alignment (it compares different parts of a surface, or a merge)
CENTROID_NOISE = 0.05  # [m] standard deviation of a whole segment's centroid (where its ends
# fall between beams), for the velocity of a track seen again after scans unseen
REMEMBER_AGE = 10  # scans: a static track this old has its surfaces remembered (departure 28)
CARVE_YOUNG = 4  # scans: a track this young going faster than `dynamic_speed` is carved out
_EYE = np.eye(2)[None]  # (1, 2, 2) identity, made once (read-only)
_EYE.flags.writeable = False


@dataclass(frozen=True, eq=False)
class TrackFrame:
    """Everything the tracker knows after one scan (arrays over the tracks in view)."""

    points: ScanPoints
    segments: Segments
    point_dynamic: np.ndarray  # (n,) bool over segments.xy: point belongs to a moving track
    point_settled: np.ndarray  # (n,) bool: point of a static track seen >= 3 scans
    tracks: Sequence[TrackedObstacle]  # built when read (debug.Deferred)
    dyn_centre: np.ndarray  # [m] (d, 2) tracks whose motion is predicted (moving or slow)
    dyn_velocity: np.ndarray  # [m/s] (d, 2)
    dyn_radius: np.ndarray  # [m] (d,)
    dyn_future: np.ndarray  # [m] (d, K, 2) predicted centres at `times`
    times: np.ndarray  # [s] (K,)
    dyn_age: np.ndarray  # (d,) scans since each predicted track was started (its age)
    dyn_id: np.ndarray  # (d,) each predicted track's id (unique over the tracker's life)


class ObstacleTracker:
    """Multi-obstacle tracker over laser scans: `update(scan, pose, t)` once per scan."""

    def __init__(self, config: MLDConfig | None = None):
        self.config = config or MLDConfig()
        self.times = prediction_times(self.config.prediction_horizon, self.config.prediction_dt)
        self._times_list = self.times.tolist()
        self._p0 = (0.5 * self.config.max_obstacle_speed) ** 2 * np.eye(2)  # a new track's
        # velocity covariance [m^2/s^2]
        self.frame: TrackFrame | None = None
        self._next_id = 0  # ids stay unique across resets
        self.conditioner = ScanConditioner(self.config.range_noise, self.config.segment_gap,
                                           self.config.segment_gap_ratio)
        self.reset()

    def reset(self) -> None:
        """Forget every track (used on time jumps, pose jumps and at a new goal)."""
        self._ids = np.zeros(0, dtype=np.int64)
        self._centre = np.zeros((0, 2))
        self._vel = np.zeros((0, 2))
        self._cov = np.zeros((0, 2, 2))
        self._radius = np.zeros(0)
        self._age = np.zeros(0, dtype=np.int64)
        self._missed = np.zeros(0, dtype=np.int64)
        self._dynamic = np.zeros(0, dtype=bool)
        self._predicted = np.zeros(0, dtype=bool)  # moving, or slow but clearly not still
        self._still = np.zeros(0, dtype=bool)  # this scan agrees with the last, unmoved
        self._still_run = np.zeros(0, dtype=np.int64)  # consecutive scans it did so
        self._anchor = np.zeros((0, 3))  # centroid [m] and time [s] where that run began
        self._suspect = np.zeros((0, 3))  # the last scan's velocity measurement [m/s] when it
        # was rejected as an outlier and its variance [m^2/s^2], else NaN
        self._coast = np.zeros(0, dtype=np.int64)  # scans coasted hidden in clutter since the
        # track's last measurement
        self._seen = np.zeros(0)  # [s] when the track was last seen (matched to a segment)
        self._prev: tuple | None = None  # previous scan: points, ids, chords used, chords, ids
        self._prev_ends: tuple | None = None  # its segments' track ids, end points, free ends
        self._cur_use = None
        self._t: float | None = None
        self._memory = SurfaceMemory()  # static surfaces seen, for the reflections
        self.conditioner.reset()

    def update(self, scan: Scan, pose: Pose2D, t: float) -> Sequence[TrackedObstacle]:
        """Fold one scan into the tracks; returns the tracks in view with their predictions."""
        if scan_problem(scan):
            self.reset()
            points = scan_to_points(_EMPTY, pose, t)
        else:  # measured noise and dropouts handled first (conditioning.py)
            points = scan_to_points(self.conditioner.condition(scan), pose, t)
        if self._t is not None and not t > self._t:
            self.reset()  # time stood still or went backwards: velocities would be garbage
        cfg = self.config
        dt = t - self._t if self._t is not None else 0.0
        self._predict(dt)
        seg = segment_scan(points, cfg.segment_gap, cfg.segment_gap_ratio, cfg.min_cluster_points,
                           self._carving())
        rows = self._associate(seg)
        self._measure(seg, rows, dt, t)
        self._spawn_and_prune(seg, rows, t)
        self._classify(t)
        self._t = t
        point_row = _per_point(seg, rows)
        self.frame = self._make_frame(points, seg, rows, point_row)
        self._prev = (seg.xy, self._row_ids(point_row), self._cur_use, seg.chord_mid,
                      seg.chord_normal, self._chord_ids(seg, rows))
        self._prev_ends = (self._row_ids(rows), seg.xy[seg.ends()], seg.end_free)
        return self.frame.tracks

    # -- filter steps --
    def _predict(self, dt: float) -> None:
        """Constant-velocity prediction of centres and covariance growth."""
        self._centre = self._centre + self._vel * dt
        q = (self.config.accel_noise * dt) ** 2
        self._cov = self._cov + q * _EYE

    def _carving(self) -> tuple[np.ndarray, np.ndarray]:
        """
        Return the predicted discs (centroids, radii) of the tracks to carve out of segments.

        The segments they merge into (segmentation.carve_starts, departure 25): small tracks
        measured at least once that are moving, or young (CARVE_YOUNG scans at most: not yet
        judged) and going faster than `dynamic_speed` (not old static ones: the pieces of a wall a
        mover parts get velocities from the parting). Without it a ball first seen two scans before
        it passes beside a wall is one segment with the wall for five scans and is taken for
        moving 0.55 m from the robot (convex_4 seed 9), and a mover merged with a wall or with
        another mover coasts on its prediction (`_spawn_and_prune`) instead of being measured.
        """
        cfg = self.config
        fast = np.einsum('ij,ij->i', self._vel, self._vel) > cfg.dynamic_speed ** 2
        young = (self._age >= 2) & (self._age <= CARVE_YOUNG)
        rows = np.flatnonzero((self._dynamic | (fast & young))
                              & (self._radius <= 0.5 * cfg.max_dynamic_extent))
        return self._centre[rows], self._radius[rows]

    def _associate(self, seg: Segments) -> np.ndarray:
        """Track row per segment (-1: new) by optimal assignment on centroid distance."""
        rows = np.full(len(seg), -1, dtype=np.int64)
        if len(seg) == 0 or self._ids.size == 0:
            return rows
        cost = kernels.association_costs(seg.centroid, seg.radius, self._centre, self._radius,
                                         float(self.config.association_gate))
        si, ti = linear_sum_assignment(cost)
        ok = cost[si, ti] < 1e6
        # a segment whose extent jumps is a merge or a split, not the same obstacle: new track
        r_seg, r_trk = seg.radius[si], self._radius[ti]
        grew = r_seg - r_trk > np.maximum(0.15, 0.5 * r_seg)  # merged into something
        split = r_trk - r_seg > np.maximum(0.25, 0.6 * r_trk)  # came out of a merge
        ok &= ~grew & ~split
        rows[si[ok]] = ti[ok]
        return rows

    def _measure(self, seg: Segments, rows: np.ndarray, dt: float, t: float) -> None:
        """
        Align matched tracks to their previous points; Kalman-update their velocity.

        A track's velocity is measured by one of three (kernels.velocity_measurements):

        - The alignment (4 matched points or more), with its shift's covariance
          (`alignment.shift_covariance`); an alignment between two scans whose segments'
          radii differ counts for less, its covariance times 1 + (change / EXTENT_CHANGE)^2:
          the alignment assumes it sees the same surface twice, and a segment that grew or
          shrank saw another part of it, or merged with or came out of something else (at full
          weight, the velocity of a merged blob lives on in what comes out of it).
        - Seen again: a track unseen for one or more scans has no points in the previous
          scan to align; when its segment is whole now (both ends its own silhouette), the
          displacement of its centroid since it was last seen, over that time, variance
          2 CENTROID_NOISE^2 / gap^2. Without it, an obstacle that bounced while hidden came
          back with its old velocity, mirrored, until two scans in view had measured it.
        - Half-hidden: a track in view in both scans that the alignment could not measure
          (a small or far obstacle coming out from behind a nearer one) by the displacement
          seen (its free end's, `_displacement`), with the prior's noise
          (alignment.ANCHOR_NOISE). Without it such a track kept its first velocity, zero,
          for scans while its end moved at 1.9 m/s.
        """
        cfg = self.config
        small = seg.radius <= 0.5 * cfg.max_dynamic_extent
        self._cur_use = _chord_use(seg, small)
        m = self._ids.size
        self._still = np.zeros(m, dtype=bool)
        pending, self._suspect = self._suspect, np.full((m, 3), np.nan)
        if self._prev is None or dt <= 0.0 or m == 0 or len(seg) == 0:
            return
        seg_row = np.where(small, rows, -1)
        id_to_row = np.full(self._next_id + 1, -1, dtype=np.int64)
        id_to_row[self._ids] = np.arange(m)
        p_xy, p_id, p_use, p_mid, p_nrm, p_cid = self._prev
        prev = (p_xy, id_to_row[p_id], p_use, p_mid, p_nrm, id_to_row[p_cid])
        chord_row = seg_row[seg.chord_label] if seg.chord_label.size else seg.chord_label
        cur = (seg.xy, _per_point(seg, seg_row), self._cur_use, seg.chord_mid,
               seg.chord_normal, chord_row)
        guess = self._vel * dt
        anchor = guess.copy()
        matched = np.flatnonzero(seg_row >= 0)
        track = seg_row[matched]  # the track row of each matched segment
        before = self._centre - self._vel * dt  # centroids measured in the previous scan
        anchor[track] = self._displacement(seg, matched, track, before, id_to_row)
        young = track[self._age[track] == 1]
        guess[young] = anchor[young]
        far = np.hypot(*(anchor - guess).T) > REALIGN_GAP
        guess[far] = anchor[far]  # a manoeuvre or a bad state: align from what was seen
        noise = self.conditioner.noise  # [m] the range noise of this scan (conditioning.py)
        shift, info, matches = align_tracks(prev, cur, guess, anchor, cfg.icp_iterations,
                                            cfg.icp_gate, 3.0 * noise + 0.02)
        sigma = noise * 1.5 + 0.005
        self._still = static_consistency(prev, cur, m, 3.0 * sigma, 1.5 * sigma, shift,
                                         0.75 * sigma)
        ok = matches >= 4
        z = shift / dt
        sigma2 = 2.0 * noise ** 2 + 0.003 ** 2  # [m^2] two scans + model error
        meas_cov = kernels.velocity_measurements(
            (ok, z), info, (matched, track), kernels.segment_arrays(seg), self._tracks(),
            anchor / dt, float(t), (sigma2, prior_term(sigma2), 1.0 / dt ** 2, EXTENT_CHANGE,
                                    2.0 * CENTROID_NOISE ** 2, (ANCHOR_NOISE / dt) ** 2))
        if ok.any():
            self._kalman_update(ok, z, meas_cov, dt, pending)

    def _displacement(self, seg: Segments, segs: np.ndarray, rows: np.ndarray,
                      before: np.ndarray, id_to_row: np.ndarray) -> np.ndarray:
        """
        Return the displacement of the segments `segs` since the previous scan.

        Their centroid displacement (track rows `rows`, previous centroids `before`), or, where an
        end was hidden in either scan (segmentation.silhouette_ends) and at least one was not, the
        mean displacement of the ends free in both: the alignment's prior along the directions a
        shape leaves open. Compiled: kernels.end_displacements (an id of -1 in the previous scan
        maps to -1: the last entry of `id_to_row` is no track's).
        """
        p_row, p_end, p_free = self._prev_ends
        return kernels.end_displacements(kernels.segment_arrays(seg), (segs, rows), before,
                                         (id_to_row[p_row], p_end, p_free), self._ids.size)

    def _kalman_update(self, ok: np.ndarray, z: np.ndarray, meas_cov: np.ndarray, dt: float,
                       pending: np.ndarray):
        """
        Update the velocity of the track rows `ok` from the measurements `z` [m/s].

        `z` per track row, with covariances `meas_cov` [m^2/s^2] (the alignment's,
        `alignment.shift_covariance`, a centroid's or a free end's: `_measure`).

        A measurement the constant-velocity model cannot explain (NIS > 25) is skipped and kept
        as *suspect*, with its variance. A single odd one is an occlusion or a bad match; a
        manoeuvre (a bounce) shows in the next scan too (`pending`: the last scan's suspect
        velocity and variance per track, NaN for none; a scan without a measurement forgets
        it). The filter restarts from the pending velocity, with its variance plus
        MANOEUVRE_VARIANCE (the bounce happened somewhere in its interval, so it blends the
        old velocity and the new), and then takes this measurement, when this measurement is
        off the track (NIS > 9) and the manoeuvre explains it better by a likelihood ratio of
        100 to 1 (kernels.filter). The simpler rule "when this measurement agrees with the
        pending one" misses two cases: a measurement across the bounce is a blend, so the
        next one, the first wholly after it, disagrees with it and becomes the new suspect, a
        scan later (mix_4 seed 9: three scans on the old velocity); and a weak measurement (a
        sliver of the obstacle, sigma 0.9 m/s) that agrees with the pending one is not odd
        against the track either, so the track takes it with a gain of 1 % and forgets the
        suspect.

        A track that has just come back from hiding in clutter (`_spawn_and_prune`) restarts
        from an odd measurement at once: it merged with a surface, which is where obstacles
        bounce. So does a track whose odd measurement turns its velocity at about its speed
        (a fast track, the speed kept within 30 %, the heading turned by more than 30
        degrees, measured to 0.2 m/s: kernels.filter.TURN_*, departure 27): a bounce or a
        turn, which an occlusion's or a bad match's odd measurement looks like less often
        (on mix_4 about 3 in 10 of those it restarts on had not turned). Either
        restart keeps the old velocity as the suspect one: the first match of a
        segment coming out of clutter is often a bad one, and when the next measurement
        favours the old velocity the filter restarts from that. Every track's speed is capped
        at `max_obstacle_speed`. Compiled: kernels.kalman_update, with the 2x2 algebra written
        out.
        """
        cfg = self.config
        kernels.kalman_update((self._vel, self._cov, self._coast, self._suspect),
                              np.flatnonzero(ok), (z, meas_cov), pending,
                              float((cfg.accel_noise * dt) ** 2), float(cfg.max_obstacle_speed))

    def _spawn_and_prune(self, seg: Segments, rows: np.ndarray, t: float) -> None:
        """
        Update the tracks: matched ones take the new centroid, new segments start tracks.

        Stale ones go.

        Hiding in clutter: a moving track that vanished while scan points remain where it is
        predicted (within 1.5 radii + 0.1 m) has merged with another segment (a wall it
        passes): it keeps coasting on its prediction, for at most `track_max_coast` scans
        until it is measured again, instead of being dropped after `track_max_missed`.
        Compiled: kernels.prune_tracks (the bookkeeping, `rows` remapped in place to the
        compacted rows) and kernels.compact_tracks.
        """
        cfg = self.config
        keep, new = kernels.prune_tracks(
            rows, kernels.segment_arrays(seg), self._tracks(), float(t),
            (int(cfg.track_max_missed), int(cfg.track_max_coast)))
        still = self._still if self._still.size == keep.size else np.zeros(keep.size, bool)
        (self._ids, self._centre, self._vel, self._cov, self._radius, self._age, self._missed,
         self._dynamic, self._still, self._still_run, self._anchor, self._suspect,
         self._coast, self._seen) = kernels.compact_tracks(
            keep, self._next_id, (seg.centroid[new], seg.radius[new]), self._p0,
            self._tracks(still), float(t))
        self._next_id += new.size

    def _classify(self, t: float) -> None:
        """
        Classify tracks moving / static, with hysteresis.

        Walls and unconfirmed tracks are static. A moving track has speed > `dynamic_speed`, sigma
        < `dynamic_confidence` and < speed / 3, three scans or more, and its scans do not agree
        unmoved; it stays moving while its speed is at least `static_speed`. Slow movers whose
        scans still overlap are static obstacles, but predicted too. Settled tracks (`still_scans`
        unmoved scans in a row while their centroid stayed within half the way their velocity says
        they went) lose that velocity: one the filter cannot shed (a face seen along itself does
        not constrain it) is overruled (eq. 13's "unchanged"). Compiled: kernels.classify_tracks.
        """
        cfg = self.config
        self._dynamic, self._predicted = kernels.classify_tracks(
            self._tracks(), float(t), int(cfg.still_scans), float(0.5 * cfg.max_dynamic_extent),
            (float(cfg.dynamic_speed), float(cfg.dynamic_confidence), float(cfg.static_speed),
             float(cfg.young_speed)))

    def _tracks(self, still: np.ndarray | None = None) -> tuple:
        """Return the track arrays as kernels.TRACKS orders them (`still` for _still)."""
        return (self._ids, self._centre, self._vel, self._cov, self._radius, self._age,
                self._missed, self._dynamic, self._still if still is None else still,
                self._still_run, self._anchor, self._suspect, self._coast, self._seen)

    # -- outputs --
    def _chord_ids(self, seg: Segments, rows: np.ndarray) -> np.ndarray:
        """Track id of every chord of `seg`."""
        if seg.chord_label.size == 0:
            return np.zeros(0, dtype=np.int64)
        return self._row_ids(rows[seg.chord_label])

    def _row_ids(self, row: np.ndarray) -> np.ndarray:
        """Track id of each track row in `row` (-1 stays -1)."""
        return _take(self._ids, row, -1)

    def _make_frame(self, points: ScanPoints, seg: Segments, rows: np.ndarray,
                    row: np.ndarray) -> TrackFrame:
        """
        Assemble the public view: TrackedObstacle records and planner arrays.

        `row`: the track row of every point, -1 for dropped noise.
        """
        point_dynamic = _take(self._dynamic, row, False)
        point_settled = ~point_dynamic & (_take(self._age, row, 0) >= 3)  # (a dropped point's
        # age is 0)
        visible = self._missed == 0  # tracks observed in this scan (coasting ones are only
        # in the planner arrays below)
        dyn = np.flatnonzero(self._predicted)
        centre, radius = self._bodies(points, seg, rows, dyn)
        future = self._future(points, seg, rows, dyn, centre, radius)
        # the records are built when read (debug.Deferred), from copies of this scan's state
        state = (self._ids.copy(), self._centre.copy(), self._vel.copy(), self._radius.copy(),
                 self._dynamic.copy())
        tracks = Deferred(functools.partial(_records, np.flatnonzero(visible), future, dyn,
                                            state, self._times_list))
        return TrackFrame(points, seg, point_dynamic, point_settled, tracks, centre,
                          self._vel[dyn], radius, future, self.times, self._age[dyn],
                          self._ids[dyn])

    def _bodies(self, points: ScanPoints, seg: Segments, rows: np.ndarray, dyn: np.ndarray):
        """
        Return the centres [m] (d, 2) and radii [m] (d,) of the predicted tracks `dyn`.

        As the discs of their bodies (departure 23): a moving track in view is shifted by where its
        segment's body disc lies from its centroid (`segmentation.body_discs`, behind the visible
        side) and takes the disc's radius. A track coasting out of view keeps its centroid and the
        visible side's radius, and so does a slow one predicted though static (a static block whose
        velocity is noise is one: its body disc, seen from inside a 0.7 m gap beside it, would
        close the gap; mix_1 seeds 3 and 8 would stand there to the end).
        """
        centre, radius = self._centre[dyn], self._radius[dyn]  # (copies)
        if dyn.size == 0 or len(seg) == 0:
            return centre, radius
        seg_of = np.full(self._ids.size, -1, dtype=np.int64)
        matched = np.flatnonzero(rows >= 0)
        seg_of[rows[matched]] = matched
        s = seg_of[dyn]
        seen = (s >= 0) & (self._missed[dyn] == 0) & self._dynamic[dyn]
        if not seen.any():
            return centre, radius
        body, body_radius = body_discs(seg, s[seen], points.origin)
        centre[seen] += body - seg.centroid[s[seen]]
        radius[seen] = body_radius
        return centre, radius

    def _future(self, points: ScanPoints, seg: Segments, rows: np.ndarray, dyn: np.ndarray,
                centre: np.ndarray, radius: np.ndarray) -> np.ndarray:
        """
        Return the predicted centres of the tracks `dyn`, reflected off static surfaces.

        The tracks are at `centre`, of `radius` (`_bodies`); reflected off the static surfaces of
        this scan (the chords of segments that are no predicted track's) and off those remembered
        (`SurfaceMemory`, departure 28), this scan's included: the chords of walls (segments larger
        than `max_dynamic_extent`) and of static tracks REMEMBER_AGE scans old or more, never
        predicted. The memory is updated every scan, predicted tracks or not.
        """
        mid = seg.chord_mid
        if seg.chord_label.size:
            row = rows[seg.chord_label]
            r = np.maximum(row, 0)
            static = (row < 0) | ~self._predicted[r]
            wall = seg.radius[seg.chord_label] > 0.5 * self.config.max_dynamic_extent
            settled = ((row >= 0) & (self._age[r] >= REMEMBER_AGE) & ~self._predicted[r]
                       & ~self._dynamic[r])
            keep = static & (wall | settled)
            remember, now = mid[keep], mid[static & ~keep]
        else:
            remember = now = mid
        self._memory.update(remember, points.t, points.origin, points.free_angles,
                            points.free_ranges, points.increment)
        if dyn.size == 0:
            return predict_positions(centre, self._vel[dyn], self.times)
        return predict_with_bounces(centre, self._vel[dyn], radius, self.times,
                                    np.concatenate([now, self._memory.xy]))


def _records(show: np.ndarray, future: np.ndarray, dyn: np.ndarray, state: tuple,
             times: list[float]) -> tuple:
    """
    Return the TrackedObstacle records of the tracks `show`.

    With predicted centres when moving (`state`: the tracks' ids, centres, velocities, radii and
    moving flags).
    """
    ids, (cx, cy), (vx, vy), radius, moving = (
        state[0].tolist(), state[1].T.tolist(), state[2].T.tolist(), state[3].tolist(),
        state[4].tolist())
    fx, fy = future[..., 0].tolist(), future[..., 1].tolist()
    at = {k: tuple(zip(times, fx[i], fy[i]))  # predicted: ((t, x, y), ...)
          for i, k in enumerate(dyn.tolist())}
    return tuple(TrackedObstacle(ids[k], cx[k], cy[k], radius[k], vx[k], vy[k], moving[k],
                                 at.get(k, ())) for k in show.tolist())


def _chord_use(seg: Segments, small: np.ndarray):
    """Return the chords alignment may match (those of small segments; None without chords)."""
    if seg.chord_mid.shape[0] == 0:
        return None
    return small[seg.chord_label]


def _take(values: np.ndarray, rows: np.ndarray, missing):
    """
    Return values[rows] where rows >= 0, else `missing`.

    `missing` also when `values` is empty: a scan with only dropped noise points and no track, or a
    previous scan with no segment.
    """
    if values.shape[0] == 0:
        return np.full(rows.shape + values.shape[1:], missing, dtype=values.dtype)
    got = values[np.maximum(rows, 0)]
    return np.where((rows >= 0).reshape(rows.shape + (1,) * (values.ndim - 1)), got, missing)


def _per_point(seg: Segments, per_segment: np.ndarray) -> np.ndarray:
    """Spread a per-segment integer array over the points (-1 for dropped points)."""
    if per_segment.size == 0:
        return np.full(seg.label.size, -1, dtype=np.int64)
    return np.where(seg.label >= 0, per_segment[np.maximum(seg.label, 0)], -1)


_EMPTY = Scan(np.zeros(0), 0.0, 1.0, 0.0, 1.0)
