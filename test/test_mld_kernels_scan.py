"""
The compiled scan-side kernels (segmentation, alignment, scan memory) give the same numbers, bit
for bit, as the NumPy and KD-tree definitions they replaced; each `plain_*` is one.
"""

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree
from shapely.geometry import Point, box

from mld_nav.mld.alignment import PRIOR_WEIGHT, align_tracks, static_consistency
from mld_nav.mld.escape import ScanMemory, surface_samples
from mld_nav.mld.perception import scan_to_points
from mld_nav.mld import segmentation as sg
from mld_nav.mld.segmentation import body_discs, segment_scan, surface_chords
from mld_nav.types import Pose2D, Scan
from sim_world.geometry import polygon_segments
from sim_world.lidar import cast_rays


def plain_scan_to_points(scan, pose):
    """Points, ranges, beams, free angles and free ranges of a scan, with NumPy."""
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
        want = plain_scan_to_points(scan, pose)
        for got, exp in zip((points.xy, points.ranges, points.beam, points.free_angles,
                             points.free_ranges), want):
            assert got.dtype == exp.dtype and np.array_equal(got, exp)
        assert 0 < points.xy.shape[0] < points.free_angles.size < beams  # (cases not trivial)
        assert np.any(points.free_ranges == 6.0) and points.beams == beams


def plain_chords(xy, label, origin):
    """Chord midpoints, normals toward the sensor and labels, with NumPy."""
    same = (label[1:] == label[:-1]) & (label[1:] >= 0)
    a, b = xy[:-1][same], xy[1:][same]
    mid, t = 0.5 * (a + b), b - a
    nx, ny = -t[:, 1], t[:, 0]
    norm = np.maximum(np.hypot(nx, ny), 1e-12)
    normal = np.stack((nx / norm, ny / norm), 1)
    flip = normal[:, 0] * (origin[0] - mid[:, 0]) + normal[:, 1] * (origin[1] - mid[:, 1]) < 0.0
    normal[flip] *= -1.0
    return mid, normal, label[1:][same]


def plain_segments(points, gap, ratio, min_points):
    """Breaks, wrap-around rotation, reduceat centroids and radii (the NumPy definition)."""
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


def plain_bodies(seg, which, origin):
    """Body discs of the segments `which`, with NumPy (segmentation.body_discs)."""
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
        xy, label, centroid, radius = plain_segments(points, 0.12, 3.0, 2 + k % 2)
        for got, want in ((seg.xy, xy), (seg.label, label), (seg.centroid, centroid),
                          (seg.radius, radius)):
            assert np.array_equal(got, want)
        mid, normal, chord_label = plain_chords(xy, label, points.origin)
        assert np.array_equal(seg.chord_mid, mid) and np.array_equal(seg.chord_normal, normal)
        assert np.array_equal(seg.chord_label, chord_label)
        which = np.arange(len(seg))[::2]
        for got, want in zip(body_discs(seg, which, points.origin),
                             plain_bodies(seg, which, np.array(points.origin))):
            np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)


def test_surface_chords_and_samples_equal_their_definitions():
    rng = np.random.default_rng(3)
    xy = np.cumsum(rng.normal(0.0, 0.05, (200, 2)), axis=0)
    label = np.repeat(np.arange(20), 10)
    label[rng.random(200) < 0.1] = -1
    for got, want in zip(surface_chords(xy, label, (0.5, -0.5)),
                         plain_chords(xy, label, (0.5, -0.5))):
        assert np.array_equal(got, want)
    same = (label[1:] == label[:-1]) & (label[1:] >= 0)
    a, b = xy[:-1], xy[1:]
    length = np.hypot(*(b - a).T)
    n = np.where(same & (length <= 0.08), np.ceil(length / 0.02).astype(np.int64), 0)
    k = np.repeat(np.arange(n.size), n)
    f = (np.arange(k.size) - np.repeat(np.cumsum(n) - n, n)) / np.maximum(n[k], 1)
    want = np.vstack((xy, a[k] + f[:, None] * (b[k] - a[k])))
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
        mid, normal, chord_rows = plain_chords(xy, rows, (0.0, 0.0))
        use = chord_rows < movers
        rows = np.where(rows < movers, rows, -1)
        chord_rows = np.where(chord_rows < movers, chord_rows, -1)
        scans.append((xy, rows, use, mid, normal, chord_rows))
    return scans, truth


def plain_align(prev, cur, guess, anchor, iterations, gate, min_gate):
    """Symmetric point-to-line ICP with KD-trees (unused chords moved far away)."""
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


@pytest.mark.parametrize('seed', range(3))
def test_alignment_equals_the_kd_tree_definition(seed):
    rng = np.random.default_rng(seed)
    (prev, cur), truth = two_scans(rng)
    guess = truth + rng.normal(0, 0.05, truth.shape)
    anchor = truth + rng.normal(0, 0.02, truth.shape)
    got = align_tracks(prev, cur, guess, anchor, 3, 0.3, 0.05)
    for a, b in zip(got, plain_align(prev, cur, guess, anchor, 3, 0.3, 0.05)):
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


def plain_memory_update(hits, origin, cell, wall_xy, sensor, angles, ranges, needed):
    """The scan memory's update with fancy indexing (each touched cell written once)."""
    hits = hits.copy()
    h, w = hits.shape
    back = max(3.0 * cell, 0.3)
    samples = np.arange(cell, ranges.max(initial=0.0) - back, cell)
    ij = np.floor((wall_xy - origin) / cell).astype(np.int64)
    ok = (ij[:, 0] >= 0) & (ij[:, 1] >= 0) & (ij[:, 0] < w) & (ij[:, 1] < h)
    wi, wj = ij[ok, 1], ij[ok, 0]
    before = hits >= needed
    beam, k = np.nonzero(samples[None, :] < (ranges[:, None] - back))
    cx = np.floor((sensor[0] + samples[k] * np.cos(angles)[beam] - origin[0]) / cell)
    cy = np.floor((sensor[1] + samples[k] * np.sin(angles)[beam] - origin[1]) / cell)
    ok = (cx >= 0) & (cy >= 0) & (cx < w) & (cy < h)
    cells = cy[ok].astype(np.int64) * w + cx[ok].astype(np.int64)
    flat = hits.reshape(-1)
    flat[cells] = np.maximum(flat[cells] - 1, 0)
    hits[wi, wj] = np.minimum(hits[wi, wj] + 2, 8)
    return hits, bool(np.any(before != (hits >= needed)))


def test_memory_update_equals_its_definition():
    rng = np.random.default_rng(4)
    memory = ScanMemory((0.0, 0.0), (6.0, 4.0), 0.25, 2.0, 40000)
    for _ in range(6):
        memory.hits = rng.integers(0, 5, memory.shape).astype(np.int16)
        memory.dirty = False
        walls = rng.uniform(-3, 9, (80, 2))
        angles, ranges = rng.uniform(-4, 4, 120), rng.uniform(0.1, 6.0, 120)
        want, changed = plain_memory_update(memory.hits, memory.origin, memory.cell, walls,
                                            (1.0, 0.5), angles, ranges, 2)
        memory.update(walls, (1.0, 0.5), angles, ranges, 2)
        assert np.array_equal(memory.hits, want) and memory.dirty == changed


def plain_silhouette_ends(beam, r, start, count, full_beams, beams, margin=0.1):
    """segmentation.silhouette_ends as it was in NumPy (the definition)."""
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
        want = plain_silhouette_ends(beam, r, start[keep], count[keep], beams if full else 0,
                                     beams)
        got = silhouette_ends(beam, r, start[keep], count[keep], beams if full else 0, beams)
        assert np.array_equal(got, want)
    assert not want.all()  # (some ends were hidden)


def plain_prune(rows, centroid, seg_radius, xy, centre, radius, age, missed, seen, coast,
                dynamic, t, max_missed, max_coast):
    """The tracker's bookkeeping before compaction as it was in NumPy (on copies)."""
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
    want = plain_prune(rows, centroid, seg_radius, xy, *arrays, dynamic, 9.5, 3, 8)
    got_rows, got_arrays = rows.copy(), tuple(a.copy() for a in arrays)
    keep, new = kernels.prune_tracks(got_rows, centroid, seg_radius, xy, *got_arrays, dynamic,
                                     9.5, 3, 8)
    for got, exp in zip((keep, new, got_rows) + got_arrays, want):
        assert np.array_equal(got, exp)
    assert not keep.all() and keep[~np.isin(np.arange(m), picked)].any()  # both verdicts


def test_association_costs_equal_the_numpy_matrix():
    from mld_nav.mld import kernels
    rng = np.random.default_rng(7)
    centroid, seg_radius = rng.uniform(-3, 3, (12, 2)), rng.uniform(0.05, 1.0, 12)
    centre, radius = rng.uniform(-3, 3, (9, 2)), rng.uniform(0.05, 1.0, 9)
    # the NumPy definition (ObstacleTracker._associate as it was)
    d = np.hypot(*(centroid[:, None, :] - centre[None, :, :]).transpose(2, 0, 1))
    gate = 0.5 + 0.3 * np.minimum(seg_radius[:, None], radius[None, :])
    want = np.where(d <= gate, d, 1e6)
    assert (want < 1e6).any() and (want == 1e6).any()
    assert np.array_equal(kernels.association_costs(centroid, seg_radius, centre, radius, 0.5),
                          want)


def plain_residuals(prev, cur, m, gate, shift):
    """Per track: points, those finding their track's previous chord within `gate` once moved
    back by `shift` (KD-tree), and their squared residuals along the normals."""
    tree = cKDTree(np.where(prev[2][:, None], prev[3], 1e9))
    p, r = cur[0][cur[1] >= 0], cur[1][cur[1] >= 0]
    p = p - shift[r]
    j = tree.query(p, distance_upper_bound=gate)[1]
    ok = j < tree.n
    ok[ok] = prev[5][j[ok]] == r[ok]
    e = np.sum(prev[4][j[ok]] * (p[ok] - prev[3][j[ok]]), axis=1)
    return (np.bincount(r, minlength=m), np.bincount(r[ok], minlength=m),
            np.bincount(r[ok], weights=e * e, minlength=m))


def test_a_shift_vetoes_still_as_its_two_pass_definition():
    # static_consistency's second pass (the points moved back by the alignment's shift) in
    # the same compiled loop as the first: equal to two separate KD-tree passes
    vetoed = 0
    for seed in range(8):
        (prev, cur), truth = two_scans(np.random.default_rng(10 + seed))
        for shift in (truth, 0.5 * truth, np.zeros_like(truth)):
            total, found, sq = plain_residuals(prev, cur, 6, 0.06, np.zeros_like(truth))
            _, found_moved, sq_moved = plain_residuals(prev, cur, 6, 0.06, shift)
            rms = np.sqrt(sq / np.maximum(found, 1))
            rms_moved = np.sqrt(sq_moved / np.maximum(found_moved, 1))
            still = (found >= 0.7 * np.maximum(total, 1)) & (rms <= 0.03) & (found >= 3)
            fits = (found_moved >= 0.7 * np.maximum(total, 1)) & (found_moved >= 3)
            explained = fits & (rms > 0.015) & (rms_moved < 0.6 * rms)
            got = static_consistency(prev, cur, 6, 0.06, 0.03, shift, 0.015)
            assert np.array_equal(got, still & ~explained)
            vetoed += int(np.sum(still & explained))
    assert vetoed >= 2  # (the veto does happen)


def plain_line_blocked(hits, needed, origin, cell, a, b, clearance):
    """Whether any occupied cell's centre is within `clearance` of a-b (every cell, NumPy)."""
    occ = np.argwhere(hits >= needed)
    if occ.shape[0] == 0:
        return False
    xy = origin + (occ[:, ::-1] + 0.5) * cell
    ab = b - a
    t = np.clip(((xy - a) @ ab) / max(float(ab @ ab), 1e-12), 0.0, 1.0)
    return bool(np.any(np.hypot(*(a + t[:, None] * ab - xy).T) < clearance))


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
        want = plain_line_blocked(memory.hits, 2, memory.origin, memory.cell, a, b, clearance)
        assert memory.blocked_line(a, b, 2, clearance) == want
        verdicts.append(want)
    assert 0.2 < np.mean(verdicts) < 0.8  # both verdicts are tested


def plain_carve_starts(xy, start, count, centroid, radius, centres, radii, min_points, starts):
    """The NumPy definition of segmentation.carve_starts (kernels.carve_cuts)."""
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
            cuts += [a + j for j in plain_between_tracks(inside[own], step, min_points)]
            continue
        for k in np.flatnonzero(merged[discs, s]).tolist():
            cuts += [a + j for j in plain_around_track(inside[k], step, min_points)]
    if not cuts:
        return starts
    return np.union1d(starts, np.asarray(cuts, dtype=np.int64))


def plain_between_tracks(held: np.ndarray, step: np.ndarray, min_points: int) -> list[int]:
    """The cuts (first points of the pieces after the first) that part a segment wholly held
    by the discs `held` (discs, points) between each two discs, ordered along it."""
    idx = [np.flatnonzero(h) for h in held]
    spans = sorted((int(i[0]), int(i[-1])) for i in idx)  # first and last point in each
    cuts, done = [], 0  # `done`: the first point of the piece being cut
    for (_, last), (first, _) in zip(spans, spans[1:]):
        lo, hi = max(first - 1, done + min_points - 1), min(last, step.size - min_points)
        j = plain_widest(step, lo, hi)  # a cut after point j leaves both pieces min_points
        if j >= 0 and step[j] > sg.CARVE_SEAM * np.median(step):
            cuts.append(j + 1)
            done = j + 1
    return cuts


def plain_around_track(inside: np.ndarray, step: np.ndarray, min_points: int) -> list[int]:
    """The cuts around each run of the points `inside` one disc of a segment, where the outline
    jumps (see segmentation.carve_starts)."""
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
            j = plain_widest(step, lo - 1 - sg.CARVE_REACH, lo - 1 + sg.CARVE_REACH)
            if j < 0 or step[j] <= jump:
                continue
            first = j + 1
        if hi < n:
            j = plain_widest(step, max(first, hi - 1 - sg.CARVE_REACH),
                             hi - 1 + sg.CARVE_REACH)
            if j < 0 or step[j] <= jump:
                continue
            last = j + 1
        if last - first >= min_points:  # (a remainder under min_points is dropped as noise)
            cuts += [first] if first else []
            cuts += [last] if last < n else []
    return cuts


def plain_widest(step: np.ndarray, lo: int, hi: int) -> int:
    """Index of the widest of `step[lo..hi]` (clipped to the steps there are), -1 if none."""
    lo, hi = max(lo, 0), min(hi, step.size - 1)
    return lo + int(np.argmax(step[lo:hi + 1])) if hi >= lo else -1


def _carve_cases():
    """Scans of a few discs and boxes side by side and in front of a wall, seen from the
    origin, with predicted discs near them (and some anywhere): (segments, centres, radii)."""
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
        want = plain_carve_starts(*args)
        got = sg.carve_starts(*args)
        assert np.array_equal(got, want)
        cut += want.size > seg.start.size
        got_raw = kernels.carve_cuts(seg.xy, seg.start, seg.count, seg.centroid, seg.radius,
                                     centres, radii, min_points, sg.CARVE_MARGIN,
                                     sg.CARVE_DEPTH, sg.CARVE_SEAM, sg.CARVE_REACH)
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
    want = plain_carve_starts(*args)
    assert want.size == 2 and np.array_equal(sg.carve_starts(*args), want)
