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

"""ObstacleTracker: velocities from hand-built scans and from the simulated world."""

import math

from mld_nav.mld.alignment import ANCHOR_NOISE, PRIOR_WEIGHT, shift_covariance
from mld_nav.mld.config import MLDConfig
from mld_nav.mld.tracking import ObstacleTracker
from mld_nav.types import Pose2D, Scan, Twist2D
import numpy as np
import pytest
from shapely.geometry import box, Point
from sim_world.geometry import polygon_segments
from sim_world.lidar import cast_rays
from sim_world.spec import DynamicObstacleSpec, LidarSpec, MotionSpec, RobotSpec, WorldSpec
from sim_world.world import World

N_BEAMS = 360
VIEW = 4.0  # [m] obstacles scored within this range of the robot (the planner's concern)


def circle_scan(pose: Pose2D, circles, noise=0.0, rng=None) -> Scan:
    """Ray-cast circles (cx, cy, r) from `pose` (360 beams, range 6 m)."""
    ang = -math.pi + 2 * math.pi / N_BEAMS * np.arange(N_BEAMS) + pose.theta
    d = np.stack((np.cos(ang), np.sin(ang)), axis=1)
    ranges = np.full(N_BEAMS, np.inf)
    for cx, cy, r in circles:
        rel = np.array([cx - pose.x, cy - pose.y])
        b = d @ rel
        disc = b * b - (rel @ rel - r * r)
        t = np.where(disc > 0, b - np.sqrt(np.maximum(disc, 0)), np.inf)
        ranges = np.minimum(ranges, np.where(t > 0, t, np.inf))
    if noise:
        ranges = ranges + rng.normal(0.0, noise, N_BEAMS)
    ranges[ranges > 6.0] = np.inf
    return Scan(ranges, -math.pi, 2 * math.pi / N_BEAMS, 0.05, 6.0)


def test_constant_velocity_circle_seen_from_a_turning_robot():
    tracker = ObstacleTracker(MLDConfig())
    rng = np.random.default_rng(1)
    pose = Pose2D(0.0, 0.0, 0.0)
    for k in range(4):
        t = 0.1 * k
        tracks = tracker.update(circle_scan(pose, [(3.0 - 1.2 * t, 1.0 + 0.5 * t, 0.3)],
                                            0.01, rng), pose, t)
        pose = Pose2D(pose.x + 0.1, pose.y + 0.02 * k, pose.theta + 0.15)
    (track,) = tracks
    assert (track.vx, track.vy) == pytest.approx((-1.2, 0.5), abs=0.08)
    assert track.dynamic
    assert len(track.predicted) == round(2.0 / 0.1)
    (t_first, x_first, y_first), (t_last, x_last, y_last) = track.predicted[0], track.predicted[-1]
    assert x_last - x_first == pytest.approx(track.vx * (t_last - t_first))
    assert y_last - y_first == pytest.approx(track.vy * (t_last - t_first))
    # from the disc's centre, behind the side seen (departure 23)
    assert math.hypot(x_first - track.vx * t_first - (3.0 - 0.36), y_first - track.vy * t_first
                      - 1.15) < 0.05


def test_a_static_circle_stays_static_while_the_robot_drives_and_turns():
    tracker = ObstacleTracker(MLDConfig())
    rng = np.random.default_rng(2)
    flagged = 0
    for k in range(40):
        pose = Pose2D(0.1 * k, 0.3 * math.sin(0.2 * k), 0.4 * math.sin(0.1 * k))
        tracks = tracker.update(circle_scan(pose, [(5.0, 0.5, 0.4)], 0.01, rng), pose, 0.1 * k)
        flagged += any(t.dynamic for t in tracks)
        assert all(math.hypot(t.vx, t.vy) < 0.2 for t in tracks)
        assert tracker.frame.dyn_centre.shape[0] == 0, k  # nor predicted (young_speed too)
    assert flagged == 0


@pytest.mark.parametrize('young_speed', [0.3, 0.0])
def test_a_fast_ball_is_predicted_from_its_second_scan(young_speed):
    """
    A track seen twice, faster than `young_speed` and than 3 sigma, is predicted at once.

    The decision layers read the predicted tracks, so this is a scan before it can be called
    moving (three scans): on mix_4 a third of the moving obstacles in view near the robot
    that the tracker did not predict were such tracks (0.89 of 2.78 %). With the rule off it
    waits for the third.
    """
    tracker = ObstacleTracker(MLDConfig(young_speed=young_speed))
    rng = np.random.default_rng(4)
    pose = Pose2D(0.0, 0.0, 0.0)
    ids = set()
    for k in range(3):
        t = 0.1 * k
        tracker.update(circle_scan(pose, [(2.5 - 1.2 * t, 0.4, 0.25)], 0.01, rng), pose, t)
        frame = tracker.frame
        if k == 0 or (k == 1 and young_speed == 0.0):
            assert frame.dyn_centre.shape[0] == 0, k
            continue
        assert frame.dyn_centre.shape[0] == 1, k
        assert frame.dyn_age.tolist() == [k + 1], k  # its age in scans, public on the frame
        ids.update(frame.dyn_id.tolist())  # and its id, the same from scan to scan
        assert frame.dyn_velocity[0] == pytest.approx((-1.2, 0.0), abs=0.25), k
        assert frame.dyn_future[0, 9] - frame.dyn_centre[0] == pytest.approx(
            frame.dyn_velocity[0] * 1.0)
    assert len(ids) == 1


def test_a_disc_sliding_past_across_the_line_of_sight_keeps_its_velocity():
    # a disc moving +x at 0.47 m/s, 1.2 m beside a robot driving -x at 0.9 m/s: its visible
    # centroid barely moves and unmoved scans stay within tolerance of each other, yet it moves
    tracker = ObstacleTracker(MLDConfig())
    rng = np.random.default_rng(3)
    for k in range(30):
        t = 0.1 * k
        pose = Pose2D(2.0 - 0.9 * t, 0.0, math.pi)
        (track,) = tracker.update(circle_scan(pose, [(0.47 * t, 1.2, 0.39)], 0.01, rng), pose, t)
        if k >= 5:
            assert math.hypot(track.vx - 0.47, track.vy) < 0.1, (k, track)
            assert track.dynamic


def test_a_ball_coming_at_the_robot_is_predicted_as_a_disc_about_its_own_centre():
    # the scan sees the near side only: the visible points' centroid is about pi R / 4 in
    # front of the ball's centre, and a disc about it holding them reached some 2 R toward
    # the robot (maze_3 seed 14: every evasive move read as a contact 0.2 m too soon)
    tracker = ObstacleTracker(MLDConfig())
    rng = np.random.default_rng(5)
    pose = Pose2D(0.0, 0.0, 0.3)
    for k in range(8):
        t = 0.1 * k
        tracker.update(circle_scan(pose, [(2.5 - 0.66 * t, 0.3, 0.25)], 0.01, rng), pose, t)
    frame = tracker.frame
    (centre,), (radius,) = frame.dyn_centre, frame.dyn_radius
    truth = np.array([2.5 - 0.66 * t, 0.3])
    assert np.hypot(*(centre - truth)) < 0.05
    assert radius == pytest.approx(0.25, abs=0.03)
    assert np.hypot(*(frame.dyn_future[0, 0] - (truth + [-0.066, 0.0]))) < 0.05
    # the track itself (its record, the filter's state) stays the visible side's centroid
    (track,) = frame.tracks
    assert math.hypot(track.x - truth[0], track.y - truth[1]) > 0.15


def test_a_disc_coming_out_from_behind_a_nearer_one_is_measured_by_its_free_end():
    # the robot stands still; a disc crosses 3.5 m away behind a static one 1.5 m away. While
    # it comes into view its centroid slides at about half its speed; its far end does not
    errors = []
    for vy in (1.0, -1.0, 0.5, -0.5, 1.5, -1.5):
        for seed in range(3):
            tracker = ObstacleTracker(MLDConfig())
            rng = np.random.default_rng(seed)
            age = {}
            for k in range(30):
                t = 0.1 * k
                scan = circle_scan(Pose2D(), [(1.5, 0.0, 0.3), (3.5, vy * (t - 0.2), 0.3)],
                                   0.01, rng)
                for trk in tracker.update(scan, Pose2D(), t):
                    if trk.x > 2.5:
                        age[trk.id] = age.get(trk.id, 0) + 1
                        if 3 <= age[trk.id] <= 8:
                            errors.append(math.hypot(trk.vx, trk.vy - vy))
    assert len(errors) == 108
    assert math.sqrt(np.mean(np.square(errors))) < 0.11  # 0.136 from the centroid


def _converged_track():
    """
    Return a tracker with one track of a disc at 1 m/s seen for 8 scans.

    Returns (tracker, its row, the `ok` mask selecting it, a good alignment's measurement
    covariance [m^2/s^2]).
    """
    tracker = ObstacleTracker(MLDConfig())
    rng = np.random.default_rng(6)
    for k in range(8):
        tracker.update(circle_scan(Pose2D(), [(2.0 + 0.1 * k, 1.0, 0.3)], 0.01, rng),
                       Pose2D(), 0.1 * k)
    (row,) = np.flatnonzero(tracker._age >= 8)
    ok = np.zeros(tracker._ids.size, dtype=bool)
    ok[row] = True
    return tracker, row, ok, np.array([0.001 * np.eye(2)])


def test_a_suspect_measurement_restarts_the_filter_only_when_the_next_favours_it():
    tracker, row, ok, meas_cov = _converged_track()
    none = np.full((ok.size, 3), np.nan)
    before = tracker._vel[row].copy()
    assert before == pytest.approx([1.0, 0.0], abs=0.1)

    def update(z, pending):
        tracker._suspect = np.full((ok.size, 3), np.nan)
        tracker._kalman_update(ok, np.array([z]), meas_cov, 0.1, pending)
        return tracker._vel[row].copy(), tracker._suspect[row].copy()

    # (a measurement that changes the speed: one that keeps it is a turn, taken at once)
    vel, suspect = update([-0.4, 0.0], none)  # odd: skipped, kept (with its variance)
    assert vel == pytest.approx(before) and suspect == pytest.approx([-0.4, 0.0, 1e-3])
    pending = none.copy()
    pending[row] = [3.0, 3.0, 1e-3]
    vel, suspect = update([-0.4, 0.0], pending)  # odd again, and further from the last one
    assert vel == pytest.approx(before) and suspect[:2] == pytest.approx([-0.4, 0.0])
    pending[row] = [-0.42, 0.03, 1e-3]
    vel, suspect = update([-0.4, 0.0], pending)  # the same manoeuvre twice: accepted
    assert vel == pytest.approx([-0.4, 0.0], abs=0.02) and np.isnan(suspect).all()


def test_a_bounce_between_two_scans_is_taken_at_the_next_scan():
    """
    A bounce between two scans is taken at the next scan that is wholly after it.

    A disc at 1 m/s reverses at t = 0.85 s, between the scans at 0.8 and 0.9: the measurement
    of 0.9 straddles the bounce (about zero) and is odd; the one of 1.0, the first wholly
    after it, is odd too and disagrees with it, but is far nearer it than the track: the
    velocity points the new way from the scan at 1.0 (not at 1.1, as when the two odd ones
    had to agree).
    """
    tracker = ObstacleTracker(MLDConfig())
    rng = np.random.default_rng(8)

    def x(t):
        return 2.0 + min(t, 0.85) - max(t - 0.85, 0.0)

    for k in range(11):
        (track,) = tracker.update(circle_scan(Pose2D(), [(x(0.1 * k), 1.0, 0.3)], 0.01, rng),
                                  Pose2D(), 0.1 * k)
        if k == 8:
            assert track.vx == pytest.approx(1.0, abs=0.1)
    assert track.vx == pytest.approx(-1.0, abs=0.15), track


def test_a_turn_at_the_same_speed_is_taken_at_the_first_scan_after_it():
    """
    A turn at the same speed is taken at the first scan after it.

    A disc at 1 m/s turns by 90 degrees at t = 0.8 s, at a scan, keeping its speed (a bounce
    off a surface the robot does not see): the measurement of 0.9, wholly after the turn, is
    odd and turns the velocity at about its speed, so the filter restarts from it at once
    (the turn rule; without it, the next scan has to confirm it and the velocity points the
    new way only from the scan at 1.0).
    """
    tracker = ObstacleTracker(MLDConfig())
    rng = np.random.default_rng(8)

    def centre(t):
        return 2.0 + min(t, 0.8), 1.0 + max(t - 0.8, 0.0)

    for k in range(10):
        (track,) = tracker.update(circle_scan(Pose2D(), [(*centre(0.1 * k), 0.3)], 0.01, rng),
                                  Pose2D(), 0.1 * k)
        if k == 8:
            assert (track.vx, track.vy) == pytest.approx((1.0, 0.0), abs=0.1)
    assert (track.vx, track.vy) == pytest.approx((0.0, 1.0), abs=0.15), track
    assert track.predicted[9][1:] == pytest.approx((centre(0.9)[0], centre(1.9)[1]),
                                                   abs=0.15)  # its 1 s prediction


def test_a_restart_on_coming_back_from_clutter_is_undone_when_the_next_measurement_disagrees():
    """
    A restart on coming back from clutter is undone when the next measurement disagrees.

    The first match of a segment coming out of clutter restarts the filter (it may have
    bounced there), but the old velocity stays the alternative: a bad first match costs one
    scan, not the two it takes two odd measurements to agree.
    """
    tracker, row, ok, meas_cov = _converged_track()
    before = tracker._vel[row].copy()
    tracker._coast[row] = 4  # it coasted merged into a wall for four scans
    tracker._kalman_update(ok, np.array([[0.1, -0.6]]), meas_cov, 0.1,
                           np.full((ok.size, 3), np.nan))
    assert tracker._vel[row] == pytest.approx([0.1, -0.6], abs=0.02)  # restarted from it
    assert tracker._suspect[row, :2] == pytest.approx(before)  # the old velocity kept
    pending, tracker._suspect = tracker._suspect, np.full((ok.size, 3), np.nan)
    tracker._kalman_update(ok, np.array([[1.0, 0.02]]), meas_cov, 0.1, pending)
    assert tracker._vel[row] == pytest.approx([1.0, 0.02], abs=0.02)  # back at once


def test_an_obstacle_that_reversed_while_unseen_is_measured_when_seen_again():
    """
    An obstacle that reversed while unseen is measured when seen again.

    A disc at 0.8 m/s unseen for three scans reverses meanwhile; its first scan back has
    nothing to align with, so its centroid's displacement since it was last seen is the
    measurement, and the next scan's alignment, agreeing with it, restarts the filter: the
    velocity points the new way one scan after it is back (without it, two).
    """
    tracker = ObstacleTracker(MLDConfig())
    rng = np.random.default_rng(3)

    def y(t):  # [m] along +y at 0.8 m/s, reversed at t = 0.95 s while unseen
        return -1.0 + 0.8 * min(t, 0.95) - 0.8 * max(t - 0.95, 0.0)

    for k in range(15):
        t = 0.1 * k
        circles = [] if k in (10, 11, 12) else [(3.0, y(t), 0.25)]
        tracks = tracker.update(circle_scan(Pose2D(), circles, 0.01, rng), Pose2D(), t)
        if k == 9:
            (track,) = tracks
            assert track.dynamic and track.vy == pytest.approx(0.8, abs=0.1)
        if k in (10, 11, 12):
            assert tracks == ()  # (an empty scan keeps a moving track, unseen)
    (track,) = tracks
    assert track.dynamic and track.vy == pytest.approx(-0.8, abs=0.1)


def _velocity_errors(seed: int, name: str, scans: range, near: float,
                     predicted: bool = False) -> list[float]:
    """
    Return the velocity errors [m/s] of the track nearest the mover `name`.

    On the `scans` of the velocity fixture's run `seed` (the track must lie within `near` [m]
    of it): of the tracks seen in the scan (their records), or with `predicted` of the tracks
    the decision layers predict (the frame's arrays, which hold tracks coasting unseen too).
    """
    world = World(_world(seed))
    tracker = ObstacleTracker(MLDConfig())
    errors = []
    for k in range(scans.stop):
        tracks = tracker.update(world.scan(), world.pose, world.t)
        if k in scans:
            (state,) = [s for s in world.obstacle_states() if s.name == name]
            if predicted:
                fr = tracker.frame
                tracks = [(x, y, vx, vy) for (x, y), (vx, vy)
                          in zip(fr.dyn_centre.tolist(), fr.dyn_velocity.tolist())]
            else:
                tracks = [(tr.x, tr.y, tr.vx, tr.vy) for tr in tracks]
            x, y, vx, vy = min(tracks, key=lambda tr: state.polygon.distance(Point(tr[:2])))
            assert state.polygon.distance(Point(x, y)) < near, k
            errors.append(math.hypot(vx - state.vx, vy - state.vy))
        world.step(Twist2D(1.0, 1.0 / 3.0 + 0.25 * math.sin(0.3 * k)), 0.1)
    return errors


def test_a_far_box_coming_out_from_behind_another_is_measured_by_its_free_end():
    """
    A far box coming out from behind another is measured by its free end.

    Seed 118 of the velocity fixture: a 0.6 x 0.4 m box at 1.9 m/s, 4 m away, comes out from
    behind another obstacle; the alignment matches too few of its points for three scans, so
    without the free-end measurement its track keeps its first velocity, zero, until the box
    is whole (1.87 m/s of error). Half-hidden, it is measured by its free end's displacement:
    on its second scan in view the estimate is within 0.3 m/s of the truth.
    """
    first, second = _velocity_errors(118, 'mover_1', range(27, 29), 0.05)
    assert first > 1.5  # its first scan: no velocity yet
    assert second < 0.3


def test_a_mover_merging_with_another_obstacle_keeps_its_velocity():
    """
    A mover merging with another obstacle for two scans keeps its velocity.

    Seed 273 of the velocity fixture: a box at 1.95 m/s, back in view after hiding, merges
    with another obstacle for two scans (its segment's radius grows 0.34 -> 0.52 -> 0.72 m)
    and comes out of it. The alignments across the merge read it at 0.7 m/s, which would
    restart the filter there (1.2 m/s of error for four scans); an extent that changes
    between the scans makes the alignment that much less sure (`EXTENT_CHANGE`), so the
    filter keeps its speed. Carving parts the two in the scan (departure 25), and for a scan
    the blob they still make is a new, static track while the mover's coasts on its
    prediction: so the test reads what the decisions read, the predicted tracks.
    """
    errors = _velocity_errors(273, 'mover_5', range(35, 41), 0.1, predicted=True)
    assert max(errors) < 0.3, errors


def test_a_ball_seen_twice_before_it_passes_just_in_front_of_a_wall_is_tracked_along_it():
    """
    A ball passing just in front of a wall is carved out of it and tracked along it.

    convex_4 seed 9: a ball seen for two scans, then passing a wall less than the segment gap
    in front of it, would be one segment with the wall for five scans and be taken for moving
    0.55 m from the robot, which it hits. Carved out of the wall by its predicted disc
    (segmentation.carve_starts), it stays one track, moving, with its velocity.
    """
    wall = box(2.11, -0.35, 2.31, 2.0)
    for seed in range(3):
        rng = np.random.default_rng(seed)
        tracker = ObstacleTracker(MLDConfig())
        for k in range(14):  # at 1 m/s; in the third scan it merges with the wall's end
            t, y = 0.1 * k, -1.0 + 0.1 * k
            segs = polygon_segments([Point(2.0, y).buffer(0.1, 64), wall])
            ranges = cast_rays(0.0, 0.0, 0.0, segs, N_BEAMS, -math.pi, 2 * math.pi / N_BEAMS,
                               6.0, True) + rng.normal(0.0, 0.01, N_BEAMS)
            tracks = tracker.update(Scan(ranges, -math.pi, 2 * math.pi / N_BEAMS, 0.05, 6.0),
                                    Pose2D(), t)
            if k >= 2:  # (before carving: one static segment with the wall from here on)
                ball = [trk for trk in tracks if math.hypot(trk.x - 1.93, trk.y - y) < 0.1]
                assert len(ball) == 1 and ball[0].dynamic, (seed, k)
                assert (ball[0].vx, ball[0].vy) == pytest.approx((0.0, 1.0), abs=0.15)
        assert not any(trk.dynamic for trk in tracks if trk.x > 2.05)  # the wall is still


def test_a_scan_with_only_stray_points_and_no_track_gives_no_tracks():
    """
    A scan with only stray points and no track alive gives no tracks and no error.

    A single return is too few points for a segment; it must not raise (an IndexError there
    would turn into a braking stop in the planner).
    """
    tracker = ObstacleTracker(MLDConfig())
    ranges = np.full(360, np.inf)
    ranges[10] = 2.0
    for k in range(3):
        assert tracker.update(Scan(ranges, -math.pi, 2 * math.pi / 360, 0.05, 6.0), Pose2D(),
                              0.1 * k) == ()


def test_the_shift_covariance_along_an_open_direction_is_the_priors():
    """
    The shift covariance along an open direction is the prior displacement's.

    A flat face seen head-on (every normal along x) constrains the shift along x only; along
    y the shift is the prior displacement's, whose noise is ANCHOR_NOISE, not the range noise
    (range_var / PRIOR_WEIGHT would give about half this sigma).
    """
    n, var = 30, 2.0 * 0.01 ** 2
    info = np.array([[[n + PRIOR_WEIGHT, 0.0], [0.0, PRIOR_WEIGHT]]])
    (cov,) = shift_covariance(info, var)
    assert cov[1, 1] == pytest.approx(ANCHOR_NOISE ** 2)
    h = n + PRIOR_WEIGHT  # along x: var * n / h^2 from the points, the prior's w^2 var(a) / h^2
    assert cov[0, 0] == pytest.approx((var * n + PRIOR_WEIGHT ** 2 * ANCHOR_NOISE ** 2) / h ** 2)
    assert cov[0, 1] == 0.0


def test_time_going_backwards_resets_the_tracks():
    tracker = ObstacleTracker(MLDConfig())
    pose = Pose2D()
    first = tracker.update(circle_scan(pose, [(2.0, 0.0, 0.3)]), pose, 1.0)
    again = tracker.update(circle_scan(pose, [(2.0, 0.0, 0.3)]), pose, 0.5)
    assert first[0].id != again[0].id


def test_an_empty_or_broken_scan_gives_no_tracks():
    tracker = ObstacleTracker(MLDConfig())
    assert tracker.update(Scan(np.zeros(0), 0.0, 0.1, 0.0, 5.0), Pose2D(), 0.0) == ()
    nan_scan = Scan(np.full(360, np.nan), -math.pi, 2 * math.pi / 360, 0.05, 6.0)
    assert tracker.update(nan_scan, Pose2D(), 0.1) == ()


# -- the acceptance figures, on the simulated world (1 cm range noise) --

def _world(seed: int) -> WorldSpec:
    """Six movers (circles and boxes, up to the robot's 2 m/s) and three static obstacles."""
    rng = np.random.default_rng(seed)
    movers = []
    for i in range(6):
        shape = (Point(0, 0).buffer(rng.uniform(0.15, 0.4), 16) if i % 2 == 0
                 else box(-0.3, -0.2, 0.3, 0.2))
        movers.append(DynamicObstacleSpec(
            shape, rng.uniform(2, 13), rng.uniform(2, 13),
            MotionSpec('bounce', speed=rng.uniform(0.2, 2.0), heading=rng.uniform(-3, 3)),
            name=f'mover_{i}'))
    static = (box(7, 7, 8, 8), Point(12.6, 7.5).buffer(0.4), box(2, 2, 3, 2.5))
    return WorldSpec('tracking', 'custom', (0, 0, 15, 15), Pose2D(7.5, 4.5, 0.0), (14, 14), 0.2,
                     60, RobotSpec(), LidarSpec(), static, tuple(movers), seed=seed)


def _clean(state, states, bounds=15.0, gap=0.4) -> bool:
    """Return True when `state` touches neither a wall nor another obstacle (no merged segment)."""
    x0, y0, x1, y1 = state.polygon.bounds
    if min(x0, y0, bounds - x1, bounds - y1) <= gap:
        return False
    return all(o.polygon.distance(state.polygon) > gap for o in states if o.name != state.name)


def _run_tracking(seeds=range(10), steps=100):
    errors, static_frames, static_ok = [], 0, 0
    for seed in seeds:
        world = World(_world(seed))
        tracker = ObstacleTracker(MLDConfig())
        first, history = {}, {}
        for k in range(steps):
            tracks = tracker.update(world.scan(), world.pose, world.t)
            states = world.obstacle_states()
            for s in states:
                history.setdefault(s.name, []).append((s.vx, s.vy))
            for trk in tracks:
                if trk.radius > 1.2 or math.hypot(trk.x - world.pose.x,
                                                  trk.y - world.pose.y) > VIEW:
                    continue
                d = [s.polygon.distance(Point(trk.x, trk.y)) for s in states]
                j = int(np.argmin(d))
                state = states[j]
                if d[j] > 0.2 or not _clean(state, states):
                    continue
                age = k - first.setdefault((seed, trk.id), k) + 1
                if state.dynamic:
                    recent = history[state.name][-4:]
                    steady = len(recent) == 4 and len(set(recent)) == 1  # no bounce lately
                    if age >= 3 and steady:
                        errors.append((trk.vx - state.vx, trk.vy - state.vy))
                else:
                    static_frames += 1
                    static_ok += not trk.dynamic
            # a loop of radius ~3 m around the centre, weaving +-0.25 rad/s
            if world.step(Twist2D(1.0, 1.0 / 3.0 + 0.25 * math.sin(0.3 * k)), 0.1):
                break
    return np.array(errors), static_frames, static_ok


@pytest.fixture(scope='module')
def tracking_run():
    return _run_tracking(range(100))


def test_velocity_rms_after_three_scans_while_the_robot_drives(tracking_run):
    errors, _, _ = tracking_run
    assert errors.shape[0] > 100
    rms = math.sqrt(np.mean(np.sum(errors ** 2, axis=1)))
    assert rms <= 0.05, rms


def test_static_obstacles_are_static_in_99_percent_of_frames(tracking_run):
    _, frames, ok = tracking_run
    assert frames > 100
    assert ok / frames >= 0.99, (ok, frames)


def test_prediction_reflects_off_a_wall_it_moves_into():
    from mld_nav.mld.prediction import predict_with_bounces, prediction_times

    # a wall x = 2 sampled every 5 cm; a ball at x = 1 moving +x at 1 m/s
    wall = np.stack((np.full(81, 2.0), np.linspace(-2, 2, 81)), axis=1)
    times = prediction_times(2.0, 0.1)
    future = predict_with_bounces(np.array([[1.0, 0.0]]), np.array([[1.0, 0.5]]),
                                  np.array([0.2]), times, wall)
    x = future[0, :, 0]
    assert x.max() <= 2.0 - 0.2 + 0.1 + 1e-9  # never through the wall
    assert x[-1] == pytest.approx(1.0 + 0.8 - 1.2, abs=0.11)  # back out after the bounce
    assert future[0, -1, 1] == pytest.approx(1.0)  # the parallel component is kept


def test_prediction_reflects_off_a_corner_about_the_line_to_the_centre():
    """
    Departure 28: the prediction reflects off a corner about the line to the disc's centre.

    The reflection's normal is the line from the surface point met to the disc's centre, so
    a disc that meets a corner off its axis glances off to that side, and one that meets it
    head-on comes straight back, at its speed either way.
    """
    from mld_nav.mld.prediction import predict_with_bounces, prediction_times

    corner = np.array([[2.0, 0.0]])
    times = prediction_times(2.0, 0.1)
    for y0, side in ((0.0, 0.0), (0.12, 1.0), (-0.12, -1.0)):
        future = predict_with_bounces(np.array([[1.0, y0]]), np.array([[1.0, 0.0]]),
                                      np.array([0.2]), times, corner)[0]
        assert np.all(np.hypot(*(future - corner).T) >= 0.2 - 1e-9)  # never into the corner
        step = future[-1] - future[-2]
        assert np.hypot(*step) == pytest.approx(0.1)  # the speed kept
        assert step[0] < 0.0  # away from it
        assert np.sign(round(step[1], 9)) == side  # to the side it met the corner on


def _memory_scan(*shapes):
    """
    Return origin, free angles, free ranges and beam spacing of a scan of `shapes`.

    A 360-beam scan from (0, 0); 6 m where a beam meets none.
    """
    inc = 2 * math.pi / N_BEAMS
    ranges = cast_rays(0.0, 0.0, 0.0, polygon_segments(list(shapes)), N_BEAMS, -math.pi, inc,
                       6.0, True)
    return (0.0, 0.0), -math.pi + inc * np.arange(N_BEAMS), np.minimum(ranges, 6.0), inc


def test_the_surface_memory_keeps_the_latest_point_per_cell_until_it_is_stale_or_seen_through():
    from mld_nav.mld.prediction import MEMORY_CELL, MEMORY_TIME, SurfaceMemory

    memory = SurfaceMemory()
    # points at the centres of 20 cells of a wall x = 2.05
    wall = np.stack((np.full(20, 2.05), (np.arange(-10, 10) + 0.5) * MEMORY_CELL), axis=1)
    face = box(2.0, -1.0, 2.1, 1.0)  # what the beams meet
    memory.update(wall, 0.0, *_memory_scan(face))
    assert len(memory) == 20
    moved = wall + [0.02, -0.03]  # the same cells seen again: the latest point kept
    memory.update(moved, 0.1, *_memory_scan(face))
    assert len(memory) == 20
    assert np.array_equal(memory.xy[np.argsort(memory.xy[:, 1])], moved)
    # nothing seen now, the beams stop where the wall is: kept until MEMORY_TIME
    memory.update(np.zeros((0, 2)), MEMORY_TIME - 1.0, *_memory_scan(face))
    assert len(memory) == 20
    memory.update(np.zeros((0, 2)), MEMORY_TIME + 1.0, *_memory_scan(face))
    assert len(memory) == 0
    # seen through: the beams toward the upper half now run on to 6 m
    memory.update(wall, 0.0, *_memory_scan(face))
    memory.update(np.zeros((0, 2)), 0.1, *_memory_scan(box(2.0, -1.0, 2.1, 0.0)))
    assert len(memory) == 10 and np.all(memory.xy[:, 1] < 0.0)
    memory.reset()
    assert len(memory) == 0


def test_the_surface_memory_drops_its_oldest_points_beyond_its_cap():
    from mld_nav.mld.kernels import surface_memory_update

    xy = np.stack((np.arange(5) + 0.05, np.full(5, 0.05)), axis=1)  # one per 0.1 m cell
    key, _, seen = surface_memory_update((np.zeros(0, dtype=np.int64), np.zeros((0, 2)),
                                          np.zeros(0)), xy, 0.0,
                                         (0.0, 0.0, np.zeros(0), np.zeros(0), 0.01),
                                         (30.0, 0.1, 0.3, 100))
    assert key.size == 5 and np.all(np.diff(key) > 0)
    seen = np.array([4.0, 0.0, 3.0, 1.0, 2.0])  # as if seen at these times
    # a scan at t = 5 that sees the second point again, with a cap of 3 points
    key, kept, seen = surface_memory_update((key, xy, seen), xy[1:2] + 0.01, 5.0,
                                            (0.0, 0.0, np.zeros(0), np.zeros(0), 0.01),
                                            (30.0, 0.1, 0.3, 3))
    assert np.array_equal(seen, [4.0, 5.0, 3.0])  # the two oldest (1 and 2) went
    assert np.array_equal(kept, [xy[0], xy[1] + 0.01, xy[2]])


def test_the_surface_memory_clears_the_same_points_whatever_the_order_of_the_beams():
    """
    The surface memory clears the same points whatever the order of the beams.

    A scan turning either way (negative angle_increment), or starting anywhere on the turn,
    clears what one in ascending order clears: the upper half of a wall the beams now pass.
    """
    from mld_nav.mld.prediction import MEMORY_CELL, SurfaceMemory

    wall = np.stack((np.full(20, 2.05), (np.arange(-10, 10) + 0.5) * MEMORY_CELL), axis=1)
    origin, angles, ranges, inc = _memory_scan(box(2.0, -1.0, 2.1, 0.0))
    orders = {'ascending': np.arange(N_BEAMS), 'descending': np.arange(N_BEAMS)[::-1],
              'from the back': np.roll(np.arange(N_BEAMS), N_BEAMS // 3),
              'shuffled': np.random.default_rng(3).permutation(N_BEAMS)}
    for name, order in orders.items():
        memory = SurfaceMemory()
        memory.update(wall, 0.0, *_memory_scan(box(2.0, -1.0, 2.1, 1.0)))
        memory.update(np.zeros((0, 2)), 0.1, origin, angles[order] + 4 * math.pi,
                      ranges[order], inc)
        assert np.array_equal(memory.xy, wall[:10]), name


def test_a_wall_that_stops_returning_still_reflects_a_ball_coming_at_it():
    """
    Departure 28: a wall that stops returning still reflects a ball coming at it.

    A ball heading for a wall the lidar saw but no longer gets returns from (NaN beams: no
    sign it has gone) is predicted to bounce off it; a wall the beams now pass through is
    forgotten and the prediction goes straight on.
    """
    wall = box(3.0, -2.0, 3.2, 2.0)
    inc = 2 * math.pi / N_BEAMS
    for gone in ('no returns', 'seen through'):
        tracker = ObstacleTracker(MLDConfig())
        rng = np.random.default_rng(1)
        for k in range(16):  # the ball at 1 m/s along y = 1, toward the wall
            t, x = 0.1 * k, 0.1 * k
            ball = Point(x, 1.0).buffer(0.15, 64)
            with_wall = cast_rays(0.0, 0.0, 0.0, polygon_segments([ball, wall]), N_BEAMS,
                                  -math.pi, inc, 6.0, True)
            ranges = with_wall
            if k >= 10:
                alone = cast_rays(0.0, 0.0, 0.0, polygon_segments([ball]), N_BEAMS, -math.pi,
                                  inc, 6.0, True)
                ranges = np.where(alone != with_wall,
                                  np.nan if gone == 'no returns' else alone, with_wall)
            ranges = ranges + rng.normal(0.0, 0.01, N_BEAMS)
            tracker.update(Scan(ranges, -math.pi, inc, 0.05, 6.0), Pose2D(), t)
        frame = tracker.frame
        (i,) = np.flatnonzero(np.hypot(*(frame.dyn_centre - [1.5, 1.0]).T) < 0.2)
        x_2s = frame.dyn_future[i, -1, 0]  # straight on: x = 3.5
        if gone == 'no returns':
            assert x_2s == pytest.approx(2.2, abs=0.15)  # back off the wall at 2.85
        else:
            assert x_2s == pytest.approx(3.5, abs=0.15)
