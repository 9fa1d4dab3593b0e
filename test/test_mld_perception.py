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

"""Perception on hand-built scans: points, bad beams, sensing circles (eqs. 11-13), segments."""

import math

from mld_nav.mld.perception import scan_problem, scan_to_points
from mld_nav.mld.segmentation import body_discs, segment_scan
from mld_nav.mld.sensing_circles import circle_counts, compare_counts
from mld_nav.types import Pose2D, Scan
import numpy as np
import pytest
from shapely import affinity
from shapely.geometry import box, Point
from sim_world.geometry import polygon_segments
from sim_world.lidar import cast_rays


def full_scan(ranges, **kw):
    n = len(ranges)
    return Scan(np.asarray(ranges, float), -math.pi, 2 * math.pi / n, 0.05, 6.0, **kw)


def test_points_use_pose_and_mount():
    ranges = np.full(360, np.inf)
    ranges[180] = 2.0  # beam at angle 0 in the sensor frame
    scan = full_scan(ranges, mount=Pose2D(0.1, 0.0, math.pi / 2))
    pts = scan_to_points(scan, Pose2D(1.0, 2.0, math.pi / 2), 0.0)
    # sensor at (1, 2.1) facing -x (pi/2 + pi/2); the point is 2 m further along -x
    assert pts.xy == pytest.approx(np.array([[-1.0, 2.1]]), abs=1e-9)
    assert pts.origin == pytest.approx((1.0, 2.1))


def test_bad_beams_are_ignored():
    ranges = np.full(8, 1.0)
    ranges[[0, 1, 2, 3, 4]] = [np.nan, -1.0, 0.0, np.inf, 7.0]  # 7 > range_max
    pts = scan_to_points(full_scan(ranges), Pose2D(), 0.0)
    assert list(pts.beam) == [5, 6, 7]
    assert np.all(np.isfinite(pts.xy))


@pytest.mark.parametrize('scan, why', [
    (Scan(np.zeros(0), 0.0, 0.1, 0.0, 5.0), 'empty scan'),
    (Scan(np.ones(10), 0.0, 0.0, 0.0, 5.0), 'bad angle metadata'),
    (Scan(np.ones(10), 0.0, float('nan'), 0.0, 5.0), 'bad angle metadata'),
    (Scan(np.ones(360), -math.pi, 0.1, 0.0, 5.0), 'does not match 360 ranges'),
    (Scan(np.ones(10), 0.0, 0.1, 0.0, float('inf')), 'bad range_max'),
    (Scan(np.ones(10), 0.0, 0.1, 6.0, 5.0), 'bad range_min'),
])
def test_scan_problems_are_named(scan, why):
    assert why in scan_problem(scan)


def test_a_good_scan_has_no_problem():
    assert scan_problem(full_scan(np.ones(360))) == ''


def test_circle_counts_for_a_wall_ahead():
    # a wall x = 1.0 in front of the robot at the origin, facing +x
    angles = -math.pi + 2 * math.pi / 720 * np.arange(720)
    with np.errstate(divide='ignore'):
        r = np.where(np.cos(angles) > 1e-6, 1.0 / np.cos(angles), np.inf)
    pts = scan_to_points(full_scan(np.where(r < 6.0, r, np.inf)), Pose2D(), 0.0)
    counts = circle_counts(pts.xy, (0.0, 0.0), (0.5, 1.0, 1.5, 2.0), 72)
    # R1 = 0.5 and R2 = 1.0 (up to noise at the touching point) see nothing or little
    assert counts[0].sum() == 0
    # R3 = 1.5: the wall is inside the circle for |bearing| <= acos(1/1.5) = 48.2 deg,
    # i.e. 9 or 10 samples of 5 deg in each of areas 1 and 4, none in areas 2, 3
    assert counts[2, 1] == counts[2, 2] == 0
    assert 9 <= counts[2, 0] <= 10 and 9 <= counts[2, 3] <= 10
    # R4 = 2.0: acos(1/2) = 60 deg -> 12 samples per area
    assert counts[3, 0] == pytest.approx(12, abs=1) and counts[3, 3] == pytest.approx(12, abs=1)


def test_counts_growing_mean_approaching_and_unchanged_mean_static():
    before = np.zeros((4, 4), int)
    before[3, 0] = 4
    now = before.copy()
    now[3, 0], now[2, 0] = 8, 3
    reading = compare_counts(before, now, tolerance=1)
    assert reading.verdict == 'approaching' and reading.changed_areas == (1,)
    assert compare_counts(now, before, tolerance=1).verdict == 'receding'
    assert compare_counts(now, now, tolerance=1).verdict == 'static'
    assert compare_counts(before * 0, now * 0, tolerance=1).verdict == 'free'


def test_segments_split_at_gaps_and_join_across_the_wrap():
    ranges = np.full(360, np.inf)
    ranges[0:5] = 2.0  # around -180 deg
    ranges[355:360] = 2.0  # continues across the wrap-around
    ranges[100:110] = 3.0
    ranges[110:120] = 1.0  # a nearer object right next to it in bearing
    seg = segment_scan(scan_to_points(full_scan(ranges), Pose2D(), 0.0), 0.12, 3.0, 2)
    assert sorted(seg.count.tolist()) == [10, 10, 10]
    centroids = {tuple(np.round(c, 1)) for c in seg.centroid}
    assert (-2.0, 0.0) in centroids


def test_an_end_hidden_by_a_nearer_object_is_not_the_obstacles_own():
    ranges = np.full(360, np.inf)
    ranges[100:110] = 3.0  # far object, its beams 110.. hidden by the near one
    ranges[110:120] = 1.0  # near object: both its ends are its own silhouette
    ranges[200:210] = 2.0  # alone: both ends free
    ranges[210:213] = 2.05  # touches it without being nearer: still one free end each
    seg = segment_scan(scan_to_points(full_scan(ranges), Pose2D(), 0.0), 0.12, 3.0, 2)
    free = {round(float(np.hypot(*c)), 1): tuple(f) for c, f in zip(seg.centroid, seg.end_free)}
    assert set(free) == {1.0, 2.0, 3.0}  # the 2.0 and 2.05 m returns are one segment
    assert free[3.0] == (True, False)
    assert free[1.0] == (True, True)
    assert free[2.0] == (True, True)


def test_on_a_partial_scan_the_ends_at_the_field_of_view_are_hidden():
    ranges = np.full(181, np.inf)
    ranges[0:6] = 2.0  # cut by the first beam
    ranges[90:96] = 2.0
    scan = Scan(ranges, -math.pi / 2, math.pi / 180, 0.05, 6.0)
    seg = segment_scan(scan_to_points(scan, Pose2D(), 0.0), 0.12, 3.0, 2)
    by_start = dict(zip(seg.start.tolist(), seg.end_free.tolist()))
    assert by_start == {0: [False, True], 6: [True, True]}


def polygon_scan(shape, beams=720):
    """
    Return a noise-free 360-degree scan (to 6 m) of a shapely polygon from the origin.

    The scan comes from the simulator's ray caster.
    """
    ranges = cast_rays(0.0, 0.0, 0.0, polygon_segments([shape]), beams, -math.pi,
                       2 * math.pi / beams, 6.0, True)
    return Scan(ranges, -math.pi, 2 * math.pi / beams, 0.05, 6.0)


@pytest.mark.parametrize('shape, centre, radius', [
    (Point(2.0, 1.0).buffer(0.3, 64), (2.0, 1.0), 0.3),  # a disc: its own centre and radius
    (affinity.rotate(box(2.3, -0.2, 2.7, 0.2), 45), (2.5, 0.0), 0.2 * math.sqrt(2)),  # corner-on
    (box(2.3, -0.2, 2.7, 0.2), (2.5, 0.0), 0.2 * math.sqrt(2)),  # face-on: through the corners
])
def test_a_body_disc_is_centred_behind_the_side_the_scan_sees(shape, centre, radius):
    seg = segment_scan(scan_to_points(polygon_scan(shape), Pose2D(), 0.0), 0.12, 3.0, 2)
    assert len(seg) == 1
    (got,), (r,) = body_discs(seg, np.array([0]), (0.0, 0.0))
    assert np.hypot(*(got - centre)) < 0.03 and r == pytest.approx(radius, abs=0.03)
    points = seg.xy[seg.label == 0]
    assert np.all(np.hypot(*(points - got).T) <= r + 1e-12)  # it holds every point seen
    # the visible side's centroid, and the disc about it the tracker had used, lie nearer
    assert np.hypot(*seg.centroid[0]) < np.hypot(*centre) - 0.1


def _scan_of(shapes, beams=360):
    ranges = cast_rays(0.0, 0.0, 0.0, polygon_segments(shapes), beams, -math.pi,
                       2 * math.pi / beams, 6.0, True)
    return scan_to_points(Scan(ranges, -math.pi, 2 * math.pi / beams, 0.05, 6.0), Pose2D(), 0.0)


BALL = Point(2.0, 0.0).buffer(0.1, 64)
WALL = box(2.11, -1.5, 2.31, 1.5)  # 1 cm behind the ball: within the segment gap


def test_a_ball_just_in_front_of_a_wall_is_carved_out_of_it_by_its_predicted_disc():
    points = _scan_of([BALL, WALL])
    on_ball = np.hypot(points.xy[:, 0] - 2.0, points.xy[:, 1]) < 0.1 + 1e-6
    assert on_ball.sum() >= 5
    merged = segment_scan(points, 0.12, 3.0, 2)
    assert len(merged) == 1  # without a disc, one wall with a bump
    # the track's predicted disc: the visible side's centroid, a few cm off, and its radius
    seg = segment_scan(points, 0.12, 3.0, 2, (np.array([[1.93, 0.02]]), np.array([0.1])))
    assert len(seg) == 3
    ball = [s for s in range(3) if np.hypot(*(seg.centroid[s] - (1.93, 0.0))) < 0.05]
    (b,) = ball
    rows = seg.xy[seg.start[b]:seg.start[b] + seg.count[b]]
    assert np.all(np.hypot(rows[:, 0] - 2.0, rows[:, 1]) < 0.1 + 1e-6)  # all ball
    assert seg.count[b] == on_ball.sum()  # and all of the ball
    assert seg.end_free[b].all()  # its ends are its own silhouette


def test_a_predicted_disc_on_a_bare_wall_does_not_cut_it():
    # the obstacle bounced off the wall, its prediction went on into it: the wall stays whole
    points = _scan_of([WALL])
    seg = segment_scan(points, 0.12, 3.0, 2, (np.array([[2.11, 0.3]]), np.array([0.1])))
    assert len(seg) == 1 and seg.count[0] == points.xy.shape[0]
    # nor is a segment no bigger than the disc's obstacle (the association takes it as is)
    points = _scan_of([BALL])
    seg = segment_scan(points, 0.12, 3.0, 2, (np.array([[1.95, 0.05]]), np.array([0.1])))
    assert len(seg) == 1


def test_two_tracked_boxes_side_by_side_are_parted_between_their_discs():
    # two movers crossing, face-on, side by side, one 5 cm behind the other: one segment
    # whose outline barely steps (not a jump to carve at), held wholly by their two predicted
    # discs, is parted at the seam between them
    left, right = box(2.05, 0.0, 2.35, 0.5), box(2.0, -0.5, 2.3, 0.0)
    points = _scan_of([left, right])
    assert len(segment_scan(points, 0.12, 3.0, 2)) == 1
    discs = (np.array([[2.05, 0.27], [2.0, -0.23]]), np.array([0.25, 0.25]))
    seg = segment_scan(points, 0.12, 3.0, 2, discs)
    assert len(seg) == 2
    for s in range(2):
        xs = seg.xy[seg.start[s]:seg.start[s] + seg.count[s], 0]  # each one box's face
        assert np.ptp(xs) < 1e-9
    assert seg.count.sum() == points.xy.shape[0]
    # and one disc alone does not cut there: the step is no jump
    assert len(segment_scan(points, 0.12, 3.0, 2, (discs[0][:1], discs[1][:1]))) == 1
