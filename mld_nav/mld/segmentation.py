"""
Segmenting a scan into obstacles (our addition: the paper assumes obstacles are recognisable).

Consecutive returns (in beam order) belong to one obstacle unless the gap between them exceeds
`segment_gap + segment_gap_ratio * r * dtheta * beams_skipped`; on a 360-degree scan the last
and first beams are neighbours. Each segment is a contiguous slice of the (rotated) point array,
so all statistics are vectorised with `reduceat`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from mld_nav.mld.perception import ScanPoints

__all__ = ['Segments', 'segment_scan', 'surface_chords']


@dataclass(frozen=True, eq=False)
class Segments:
    """The obstacles of one scan: points regrouped into contiguous slices."""

    xy: np.ndarray  # [m] (n, 2) points, rotated so every segment is contiguous
    label: np.ndarray  # (n,) segment index per point, -1 for dropped noise
    start: np.ndarray  # (m,) first point of each segment
    count: np.ndarray  # (m,) points per segment
    centroid: np.ndarray  # [m] (m, 2)
    radius: np.ndarray  # [m] (m,) max distance of a point from the centroid
    chord_mid: np.ndarray  # [m] (c, 2) midpoints of consecutive points of one segment
    chord_normal: np.ndarray  # (c, 2) unit normals of those chords (towards the sensor)
    chord_label: np.ndarray  # (c,) segment of each chord

    def __len__(self) -> int:
        return int(self.count.size)


def segment_scan(points: ScanPoints, gap: float, gap_ratio: float, min_points: int) -> Segments:
    """Split `points` into segments (see the module docstring)."""
    xy, beam, r = points.xy, points.beam, points.ranges
    n = xy.shape[0]
    if n == 0:
        return _empty()
    step = np.minimum(np.diff(beam), 3)  # a few dropped beams may sit inside an obstacle
    jump = np.hypot(*np.diff(xy, axis=0).T)
    limit = gap + gap_ratio * np.minimum(r[1:], r[:-1]) * points.increment * step
    breaks = np.flatnonzero(jump > limit) + 1  # index of the first point of a new segment
    if points.full_circle and n > 1:
        wrap = np.hypot(*(xy[0] - xy[-1]))
        skipped = min(beam[0] + round(2 * np.pi / points.increment) - beam[-1], 3)
        joined = wrap <= gap + gap_ratio * min(r[0], r[-1]) * points.increment * skipped
        if joined and breaks.size:
            shift = breaks[0]  # rotate so that the wrap-around segment is contiguous
            xy, beam, r = (np.roll(a, -shift, axis=0) for a in (xy, beam, r))
            breaks = np.append(breaks[1:] - shift, 0) if breaks.size > 1 else np.array([], int)
            breaks = np.sort(breaks[breaks > 0])
    start = np.concatenate(([0], breaks)).astype(np.int64)
    count = np.diff(np.append(start, n))
    seg = np.repeat(np.arange(start.size), count)
    keep = count >= min_points
    new_index = np.cumsum(keep) - 1
    label = np.where(keep[seg], new_index[seg], -1)
    start, count = start[keep], count[keep]
    if start.size == 0:
        return _empty(xy, label)
    # reduceat over kept starts only: dropped points sit between kept slices, so mask them out
    xy_kept = np.where((label >= 0)[:, None], xy, 0.0)
    sums = np.add.reduceat(xy_kept, start, axis=0)
    centroid = sums / count[:, None]
    d = np.hypot(*(xy - centroid[np.maximum(label, 0)]).T)
    d = np.where(label >= 0, d, 0.0)
    radius = np.maximum.reduceat(d, start)
    mid, normal, chord_label = surface_chords(xy, label, points.origin)
    return Segments(xy, label, start, count, centroid, radius, mid, normal, chord_label)


def surface_chords(xy: np.ndarray, label: np.ndarray, origin):
    """
    The scan as a polyline per segment: chord midpoints, unit chord normals, chord labels.

    A point's distance to the line of a chord is exact along that chord's normal, so these
    are the targets of point-to-line alignment (normals face the sensor).
    """
    if xy.shape[0] < 2:
        return np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0, dtype=np.int64)
    same = (label[1:] == label[:-1]) & (label[1:] >= 0)
    a, b = xy[:-1][same], xy[1:][same]
    mid = 0.5 * (a + b)
    tangent = b - a
    nx, ny = -tangent[:, 1], tangent[:, 0]  # the tangent turned by +90 deg
    norm = np.maximum(np.hypot(nx, ny), 1e-12)
    normal = np.empty_like(tangent)
    np.divide(nx, norm, out=normal[:, 0])
    np.divide(ny, norm, out=normal[:, 1])
    ox, oy = (float(v) for v in origin)
    flip = normal[:, 0] * (ox - mid[:, 0]) + normal[:, 1] * (oy - mid[:, 1]) < 0.0
    normal[flip] *= -1.0
    return mid, normal, label[1:][same]


def _empty(xy=None, label=None) -> Segments:
    z2 = np.zeros((0, 2))
    zi = np.zeros(0, dtype=np.int64)
    xy = z2 if xy is None else xy
    label = zi if label is None else label
    return Segments(xy, label, zi, zi, z2, np.zeros(0), z2, z2, zi)
