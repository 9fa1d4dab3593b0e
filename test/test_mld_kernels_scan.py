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
The compiled scan-side kernels give the same numbers, bit for bit, as their definitions.

Segmentation, alignment and the scan memory, against mld_nav.mld.kernels.reference.
"""

import math

from mld_nav.mld import segmentation as sg
from mld_nav.mld.alignment import align_tracks, static_consistency
from mld_nav.mld.escape import ScanMemory, surface_samples
from mld_nav.mld.kernels.reference import scan as ref_scan
from mld_nav.mld.kernels.reference import tracks as ref_tracks
from mld_nav.mld.kernels.reference import wavefront as ref_wavefront
from mld_nav.mld.perception import scan_to_points
from mld_nav.mld.segmentation import body_discs, segment_scan, surface_chords
from mld_nav.types import Pose2D, Scan
import numpy as np
import pytest
from scipy.spatial import cKDTree
from shapely.geometry import box, Point
from sim_world.geometry import polygon_segments
from sim_world.lidar import cast_rays


@pytest.mark.parametrize('beams, fov, increment_sign', [(360, 2 * math.pi, 1),
                                                        (1081, math.radians(270), 1),
                                                        (720, math.radians(180), -1)])
def test_scan_points_equal_their_numpy_definition(beams, fov, increment_sign):
    rng = np.random.default_rng(beams)
    for k in range(4):
        ranges = rng.uniform(0.0, 7.0, beams)  # some below range_min, some beyond range_max
        for value, share in ((np.nan, 0.05), (np.inf, 0.1), (-np.inf, 0.02), (-1.0, 0.02),
                             (0.0, 0.02), (6.0, 0.02)):
            ranges[rng.random(beams) < share] = value
        scan = Scan(ranges, increment_sign * fov / 2, -increment_sign * fov / beams,
                    0.05 * k, 6.0, mount=Pose2D(0.1 * k, -0.05, math.pi * (k == 3)))
        pose = Pose2D(*rng.uniform(-5, 5, 2), rng.uniform(-4, 4))
        points = scan_to_points(scan, pose, 1.0)
        want = ref_scan.scan_to_points(scan, pose)
        for got, exp in zip((points.xy, points.ranges, points.beam, points.free_angles,
                             points.free_ranges), want):
            assert got.dtype == exp.dtype and np.array_equal(got, exp)
        assert 0 < points.xy.shape[0] < points.free_angles.size < beams  # (cases not trivial)
        assert np.any(points.free_ranges == 6.0) and points.beams == beams


def random_scan(rng, beams, fov):
    """Boxes and walls at random ranges, some beams lost (inf, NaN, too near)."""
    ranges = np.repeat(rng.uniform(0.5, 5.5, beams // 8 + 1), 8)[:beams]
    ranges += rng.normal(0.0, 0.01, beams) + np.linspace(0, 0.3, beams)
    ranges[rng.random(beams) < 0.05] = np.inf
    ranges[rng.random(beams) < 0.01] = np.nan
    ranges[rng.random(beams) < 0.02] = 0.01
    ranges[:5] = ranges[-5:] = 2.0  # an obstacle across the seam of a full circle
    return Scan(ranges, -fov / 2, fov / beams, 0.05, 6.0)


@pytest.mark.parametrize('beams, fov', [(360, 2 * math.pi), (1081, math.radians(270))])
def test_segments_equal_their_numpy_definition(beams, fov):
    rng = np.random.default_rng(beams)
    for k in range(5):
        points = scan_to_points(random_scan(rng, beams, fov), Pose2D(0.3, -1.0, 0.2 * k), 0.0)
        seg = segment_scan(points, 0.12, 3.0, 2 + k % 2)
        xy, label, centroid, radius = ref_scan.segments(points, 0.12, 3.0, 2 + k % 2)
        for got, want in ((seg.xy, xy), (seg.label, label), (seg.centroid, centroid),
                          (seg.radius, radius)):
            assert np.array_equal(got, want)
        mid, normal, chord_label = ref_scan.chords(xy, label, points.origin)
        assert np.array_equal(seg.chord_mid, mid) and np.array_equal(seg.chord_normal, normal)
        assert np.array_equal(seg.chord_label, chord_label)
        which = np.arange(len(seg))[::2]
        for got, want in zip(body_discs(seg, which, points.origin),
                             ref_scan.body_discs(seg, which, np.array(points.origin))):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


def test_surface_chords_and_samples_equal_their_definitions():
    rng = np.random.default_rng(3)
    xy = np.cumsum(rng.normal(0.0, 0.05, (200, 2)), axis=0)
    label = np.repeat(np.arange(20), 10)
    label[rng.random(200) < 0.1] = -1
    for got, want in zip(surface_chords(xy, label, (0.5, -0.5)),
                         ref_scan.chords(xy, label, (0.5, -0.5))):
        assert np.array_equal(got, want)
    want = ref_wavefront.surface_samples(xy, label, 0.02, 0.08)
    assert want.shape[0] > xy.shape[0]  # (some chords are sampled)
    assert np.array_equal(surface_samples(xy, label, 0.02, 0.08), want)


def two_scans(rng, movers=6):
    """Arcs of movers seen twice (moved, resampled), a wall whose chords are not used."""
    scans, truth = [], rng.uniform(-0.1, 0.1, (movers, 2))
    centres, radius = rng.uniform(-3, 3, (movers, 2)), rng.uniform(0.15, 0.4, movers)
    for shift in (np.zeros((movers, 2)), truth):
        xy, rows = [], []
        for o in range(movers):
            facing = math.atan2(-centres[o, 1], -centres[o, 0])
            a = facing + np.sort(rng.uniform(-1.2, 1.2, 14))
            xy.append(centres[o] + shift[o] + radius[o] * np.c_[np.cos(a), np.sin(a)])
            rows.append(np.full(14, o))
        xy.append(np.c_[np.linspace(-4, 4, 60), np.full(60, 3.5)])  # the wall
        rows.append(np.full(60, movers))
        xy = np.vstack(xy) + rng.normal(0, 0.005, (14 * movers + 60, 2))
        rows = np.concatenate(rows)
        mid, normal, chord_rows = ref_scan.chords(xy, rows, (0.0, 0.0))
        use = chord_rows < movers
        rows = np.where(rows < movers, rows, -1)
        chord_rows = np.where(chord_rows < movers, chord_rows, -1)
        scans.append((xy, rows, use, mid, normal, chord_rows))
    return scans, truth


@pytest.mark.parametrize('seed', range(3))
def test_alignment_equals_the_kd_tree_definition(seed):
    rng = np.random.default_rng(seed)
    (prev, cur), truth = two_scans(rng)
    guess = truth + rng.normal(0, 0.05, truth.shape)
    anchor = truth + rng.normal(0, 0.02, truth.shape)
    got = align_tracks(prev, cur, guess, anchor, 3, 0.3, 0.05)
    for a, b in zip(got, ref_scan.align(prev, cur, guess, anchor, 3, 0.3, 0.05)):
        assert np.array_equal(a, b)
    assert np.all(got[2] > 10)  # (they do match)
    # the static test: no shift, current points against the previous chords
    tree = cKDTree(np.where(prev[2][:, None], prev[3], 1e9))
    p, r = cur[0][cur[1] >= 0], cur[1][cur[1] >= 0]
    j = tree.query(p, distance_upper_bound=0.06)[1]
    ok = j < tree.n
    ok[ok] = prev[5][j[ok]] == r[ok]
    e = np.sum(prev[4][j[ok]] * (p[ok] - prev[3][j[ok]]), axis=1)
    found, total = np.bincount(r[ok], minlength=6), np.bincount(r, minlength=6)
    rms = np.sqrt(np.bincount(r[ok], weights=e * e, minlength=6) / np.maximum(found, 1))
    want = (found >= 0.7 * np.maximum(total, 1)) & (rms <= 0.03) & (found >= 3)
    assert np.array_equal(static_consistency(prev, cur, 6, 0.06, 0.03), want)
    assert np.array_equal(static_consistency(prev, prev, 6, 0.06, 0.03), np.ones(6, bool))
    # with the alignment's shifts: a zero shift explains nothing, so nothing changes
    assert np.array_equal(static_consistency(prev, cur, 6, 0.06, 0.03, np.zeros((6, 2)), 0.015),
                          want)


def test_a_shift_that_explains_the_scans_vetoes_still():
    # an arc of a 0.4 m disc seen from below, then moved 4 cm along x (across the line of
    # sight): unmoved, the residual RMS is within a 3 cm tolerance; the 4 cm shift removes it
    def disc(cx):
        a = np.linspace(-2.4, -0.7, 40)
        xy = np.stack((cx + 0.4 * np.cos(a), 1.2 + 0.4 * np.sin(a)), axis=1)
        label = np.zeros(40, dtype=np.int64)
        mid, normal, chord_label = surface_chords(xy, label, (0.0, 0.0))
        return (xy, label, np.ones(mid.shape[0], bool), mid, normal, chord_label)

    prev, cur = disc(0.0), disc(0.04)
    assert static_consistency(prev, cur, 1, 0.06, 0.03)[0]  # the count-style test is fooled
    moved = np.array([[0.04, 0.0]])
    assert not static_consistency(prev, cur, 1, 0.06, 0.03, moved, 0.015)[0]
    # the same disc unmoved, with a shift the alignment might report by mistake: still
    assert static_consistency(prev, prev, 1, 0.06, 0.03, moved, 0.015)[0]


def test_memory_update_equals_its_definition():
    rng = np.random.default_rng(4)
    memory = ScanMemory((0.0, 0.0), (6.0, 4.0), 0.25, 2.0, 40000)
    for _ in range(6):
        memory.hits = rng.integers(0, 5, memory.shape).astype(np.int16)
        memory.dirty = False
        walls = rng.uniform(-3, 9, (80, 2))
        angles, ranges = rng.uniform(-4, 4, 120), rng.uniform(0.1, 6.0, 120)
        want, changed = ref_wavefront.memory_update(memory.hits, memory.origin, memory.cell,
                                                    walls, (1.0, 0.5), angles, ranges, 2)
        memory.update(walls, (1.0, 0.5), angles, ranges, 2)
        assert np.array_equal(memory.hits, want) and memory.dirty == changed


@pytest.mark.parametrize('full', [True, False])
def test_silhouette_ends_equal_their_numpy_definition(full):
    from mld_nav.mld.segmentation import silhouette_ends
    rng = np.random.default_rng(5)
    beams = 360
    for _ in range(20):
        beam = np.sort(rng.choice(beams, rng.integers(2, 120), replace=False))
        r = rng.uniform(0.2, 6.0, beam.size)
        cut = np.sort(rng.choice(np.arange(1, beam.size), min(8, beam.size - 1), replace=False))
        start = np.concatenate(([0], cut)).astype(np.int64)
        count = np.diff(np.append(start, beam.size))
        keep = rng.random(start.size) < 0.8
        want = ref_scan.silhouette_ends(beam, r, start[keep], count[keep],
                                        beams if full else 0, beams)
        got = silhouette_ends(beam, r, start[keep], count[keep], beams if full else 0, beams)
        assert np.array_equal(got, want)
    assert not want.all()  # (some ends were hidden)


@pytest.mark.parametrize('seed', range(4))
def test_prune_tracks_equals_its_numpy_definition(seed):
    from mld_nav.mld import kernels
    rng = np.random.default_rng(20 + seed)
    m, k = 40, 30
    rows = np.full(k, -1, dtype=np.int64)
    picked = rng.choice(m, 20, replace=False)
    rows[rng.choice(k, 20, replace=False)] = picked  # 20 matched segments, 10 new ones
    centroid, seg_radius = rng.uniform(-4, 4, (k, 2)), rng.uniform(0.1, 0.5, k)
    xy = rng.uniform(-4, 4, (60 if seed else 0, 2))  # (seed 0: a scan with no points)
    arrays = (rng.uniform(-4, 4, (m, 2)), rng.uniform(0.1, 0.5, m),
              rng.integers(1, 9, m), rng.integers(0, 6, m), rng.uniform(0, 9, m),
              rng.integers(0, 10, m))
    dynamic = rng.random(m) < 0.6
    names = ('centre', 'radius', 'age', 'missed', 'seen', 'coast')
    tracks = kernels.new_tracks(m, dynamic=dynamic, **dict(zip(names, arrays)))
    segments = (xy, np.zeros(k, np.int64), np.ones(k, np.int64), centroid, seg_radius,
                np.ones((k, 2), bool))
    want = ref_tracks.prune_tracks(rows, segments, tracks, 9.5, (3, 8))
    got_rows = rows.copy()
    keep, new = kernels.prune_tracks(got_rows, segments, tracks, 9.5, (3, 8))
    got_arrays = tuple(tracks[i] for i in (1, 4, 5, 6, 13, 12))  # as `names`
    for got, exp in zip((keep, new, got_rows) + got_arrays, want):
        assert np.array_equal(got, exp)
    assert not keep.all() and keep[~np.isin(np.arange(m), picked)].any()  # both verdicts


def test_association_costs_equal_the_numpy_matrix():
    from mld_nav.mld import kernels
    rng = np.random.default_rng(7)
    centroid, seg_radius = rng.uniform(-3, 3, (12, 2)), rng.uniform(0.05, 1.0, 12)
    centre, radius = rng.uniform(-3, 3, (9, 2)), rng.uniform(0.05, 1.0, 9)
    want = ref_tracks.association_costs(centroid, seg_radius, centre, radius, 0.5)
    assert (want < 1e6).any() and (want == 1e6).any()
    assert np.array_equal(kernels.association_costs(centroid, seg_radius, centre, radius, 0.5),
                          want)


def test_a_shift_vetoes_still_as_its_two_pass_definition():
    # static_consistency's second pass (the points moved back by the alignment's shift) in
    # the same compiled loop as the first: equal to two separate KD-tree passes
    vetoed = 0
    for seed in range(8):
        (prev, cur), truth = two_scans(np.random.default_rng(10 + seed))
        for shift in (truth, 0.5 * truth, np.zeros_like(truth)):
            total, found, sq = ref_scan.residuals(prev, cur, 6, 0.06, np.zeros_like(truth))
            _, found_moved, sq_moved = ref_scan.residuals(prev, cur, 6, 0.06, shift)
            rms = np.sqrt(sq / np.maximum(found, 1))
            rms_moved = np.sqrt(sq_moved / np.maximum(found_moved, 1))
            still = (found >= 0.7 * np.maximum(total, 1)) & (rms <= 0.03) & (found >= 3)
            fits = (found_moved >= 0.7 * np.maximum(total, 1)) & (found_moved >= 3)
            explained = fits & (rms > 0.015) & (rms_moved < 0.6 * rms)
            got = static_consistency(prev, cur, 6, 0.06, 0.03, shift, 0.015)
            assert np.array_equal(got, still & ~explained)
            vetoed += int(np.sum(still & explained))
    assert vetoed >= 2  # (the veto does happen)


def test_blocked_line_equals_its_definition_over_every_cell():
    # the compiled test looks only at the cells near the segment's bounding box; the
    # definition at all of them: the same verdicts (segments in, across and outside the grid,
    # of zero length, with large and small clearances)
    rng = np.random.default_rng(5)
    memory = ScanMemory((0.0, 0.0), (6.0, 4.0), 0.25, 2.0, 40000)
    verdicts = []
    for _ in range(400):
        memory.hits = (rng.random(memory.shape) < rng.uniform(0.0, 0.02)).astype(np.int16) * 3
        a = rng.uniform(-4, 10, 2)
        b = a if rng.random() < 0.1 else rng.uniform(-4, 10, 2)
        clearance = rng.uniform(0.05, 1.0)
        want = ref_wavefront.line_blocked(memory.hits, 2, memory.origin, memory.cell, a, b,
                                          clearance)
        assert memory.blocked_line(a, b, 2, clearance) == want
        verdicts.append(want)
    assert 0.2 < np.mean(verdicts) < 0.8  # both verdicts are tested


def _carve_cases():
    """
    Yield (segments, centres, radii, min_points) of scans of discs and boxes.

    A few discs and boxes side by side and in front of a wall, seen from the origin, with
    predicted discs near them (and some anywhere).
    """
    rng = np.random.default_rng(11)
    for _ in range(150):
        shapes = [box(2.6 + rng.uniform(-0.1, 0.4), -1.5, 2.9 + rng.uniform(0, 0.4), 1.5)]
        for _ in range(rng.integers(1, 4)):
            x, y, r = rng.uniform(1.5, 2.6), rng.uniform(-1.2, 1.2), rng.uniform(0.08, 0.3)
            shapes.append(Point(x, y).buffer(r, 32) if rng.random() < 0.6 else
                          box(x - r, y - r, x + r, y + r))
        beams = int(rng.choice([360, 720]))
        ranges = cast_rays(0.0, 0.0, 0.0, polygon_segments(shapes), beams, -math.pi,
                           2 * math.pi / beams, 6.0, True) + rng.normal(0, 0.01, beams)
        points = scan_to_points(Scan(ranges, -math.pi, 2 * math.pi / beams, 0.05, 6.0),
                                Pose2D(), 0.0)
        seg = segment_scan(points, 0.12, 3.0, 2)
        # a disc on each small shape's visible side, a little off, and one anywhere
        centres, radii = [], []
        for shape in shapes[1:]:
            c = np.asarray(shape.centroid.coords[0])
            centres.append(c - [0.8 * shape.length / (2 * math.pi), 0.0]
                           + rng.normal(0, 0.05, 2))
            radii.append(shape.length / (2 * math.pi) * rng.uniform(0.7, 1.2))
        centres.append(rng.uniform([1.5, -1.5], [3.0, 1.5]))
        radii.append(rng.uniform(0.05, 0.4))
        yield seg, np.array(centres), np.array(radii), 2 + int(rng.integers(0, 2))


def test_carve_cuts_equal_the_numpy_definition():
    from mld_nav.mld import kernels
    cut, both = 0, 0
    for seg, centres, radii, min_points in _carve_cases():
        args = (seg.xy, seg.start, seg.count, seg.centroid, seg.radius, centres, radii,
                min_points, seg.start)
        want = ref_scan.carve_starts(*args)
        got = sg.carve_starts(*args)
        assert np.array_equal(got, want)
        cut += want.size > seg.start.size
        got_raw = kernels.carve_cuts(
            (seg.xy, seg.start, seg.count, seg.centroid, seg.radius), (centres, radii),
            min_points, (sg.CARVE_MARGIN, sg.CARVE_DEPTH, sg.CARVE_SEAM, sg.CARVE_REACH))
        both += got_raw.size >= 2
    assert cut >= 20 and both >= 3  # the cases carve, some on both sides
    # and the seam between two tracks side by side (test_mld_perception's case)
    beams = 360
    ranges = cast_rays(0.0, 0.0, 0.0, polygon_segments([box(2.05, 0.0, 2.35, 0.5),
                                                        box(2.0, -0.5, 2.3, 0.0)]),
                       beams, -math.pi, 2 * math.pi / beams, 6.0, True)
    seg = segment_scan(scan_to_points(Scan(ranges, -math.pi, 2 * math.pi / beams, 0.05, 6.0),
                                      Pose2D(), 0.0), 0.12, 3.0, 2)
    args = (seg.xy, seg.start, seg.count, seg.centroid, seg.radius,
            np.array([[2.05, 0.27], [2.0, -0.23]]), np.array([0.25, 0.25]), 2, seg.start)
    want = ref_scan.carve_starts(*args)
    assert want.size == 2 and np.array_equal(sg.carve_starts(*args), want)


@pytest.mark.parametrize('seed', range(6))
def test_dropout_marks_and_the_noise_median_equal_their_numpy_definitions(seed):
    from mld_nav.mld.conditioning import DROPOUT_RUN, mark_dropouts, MIN_TRIPLES, range_noise_of
    rng = np.random.default_rng(60 + seed)
    n, full = (360, 1081)[seed % 2], seed % 3 != 0
    inc = (2.0 * math.pi if full else 1.5 * math.pi) / n
    r = 2.0 + 1.5 * np.sin(np.arange(n) / 40.0) + 0.02 * rng.standard_normal(n)
    r[rng.random(n) < 0.25] = np.inf  # dropouts, runs of every length
    r[rng.random(n) < 0.05] = 6.0 if seed < 3 else 7.5  # no echo as range_max, or beyond
    r[rng.random(n) < 0.02] = np.nan
    r[[0, 1, -1]] = np.inf  # a run round the back
    r.flags.writeable = False  # as a Scan's
    want = ref_scan.mark_dropouts(r, 0.05, 6.0, inc, 0.12, 3.0, full, DROPOUT_RUN)
    got = mark_dropouts(r, 0.05, 6.0, inc, 0.12, 3.0, full)
    assert np.array_equal(got, want, equal_nan=True)
    assert np.isnan(got).sum() > np.isnan(r).sum()  # (some runs were marked)
    median = ref_scan.second_difference_median(r, 0.05, 6.0, MIN_TRIPLES)
    assert range_noise_of(r, 0.05, 6.0) == pytest.approx(median * 1.4826 / math.sqrt(6.0),
                                                         rel=1e-15)
    few = np.full(n, np.inf)
    few[:MIN_TRIPLES + 1] = 2.0  # MIN_TRIPLES - 1 triples
    assert math.isnan(range_noise_of(few, 0.05, 6.0))
    assert math.isnan(ref_scan.second_difference_median(few, 0.05, 6.0, MIN_TRIPLES))
