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
Segmenting a scan into obstacles (our addition: the paper assumes obstacles are recognisable).

Consecutive returns (in beam order) belong to one obstacle unless the gap between them exceeds
`segment_gap + segment_gap_ratio * r * dtheta * beams_skipped`; on a 360-degree scan the last
and first beams are neighbours. Each segment is a contiguous slice of the (rotated) point array;
its centroid is the sum NumPy's `add.reduceat` gives over the slice (the loops are compiled,
kernels.segment_breaks / segment_stats / surface_chords).

Carving (ours): a small obstacle less than the gap in front of or beside
a wall, or another obstacle, is one segment with it. The tracker hands `segment_scan` the
predicted discs of the moving tracks it could lose that way (`carve`); a segment much bigger
than such a track (one the association would refuse as a merge) is cut around the disc's
points where the outline jumps, and one held wholly by two tracks' discs is parted at the seam
between them (`carve_starts`).
"""

from __future__ import annotations

from dataclasses import dataclass

from mld_nav.mld import kernels
from mld_nav.mld.perception import ScanPoints
import numpy as np

CARVE_MARGIN = 0.1  # [m] a disc's points lie within the track's radius plus this of its centre
CARVE_DEPTH = 0.05  # [m] a jump of the outline is wider than this (5 sigma of range noise)
CARVE_SEAM = 1.5  # and a seam between two tracks this many times the median point spacing
CARVE_REACH = 2  # points either side of a disc's edge where the cut is looked for

__all__ = ['Segments', 'segment_scan', 'carve_starts', 'CARVE_MARGIN', 'CARVE_DEPTH',
           'CARVE_SEAM', 'CARVE_REACH', 'segment_ends', 'silhouette_ends', 'surface_chords',
           'body_discs']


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
    end_free: np.ndarray  # (m, 2) bool: first / last point is the obstacle's own silhouette

    def __len__(self) -> int:
        return int(self.count.size)

    def ends(self, which=slice(None)) -> np.ndarray:
        """(m, 2) indices into `xy` of the first and last point of the segments `which`."""
        return segment_ends(self.start[which], self.count[which])


def segment_scan(points: ScanPoints, gap: float, gap_ratio: float, min_points: int,
                 carve: tuple[np.ndarray, np.ndarray] | None = None) -> Segments:
    """
    Split `points` into segments (see the module docstring; the loops are compiled).

    `carve`: discs (centres [m] (k, 2), radii [m] (k,)) of obstacles to cut out of bigger segments
    (`carve_starts`).
    """
    xy, beam, r = points.xy, points.beam, points.ranges
    n = xy.shape[0]
    if n == 0:
        return _empty()
    full_beams = round(2 * np.pi / points.increment) if points.full_circle else 0
    breaks, shift = kernels.segment_breaks(xy, beam.astype(np.int64), r,
                                           float(points.increment), int(full_beams), float(gap),
                                           float(gap_ratio))
    if shift:  # rotate so that the wrap-around segment is contiguous (as np.roll, cheaper)
        xy, beam, r = (np.concatenate((a[shift:], a[:shift])) for a in (xy, beam, r))
    start = np.concatenate(([0], breaks)).astype(np.int64)
    count = np.diff(np.append(start, n))
    keep = count >= min_points
    label, centroid, radius = kernels.segment_stats(np.ascontiguousarray(xy), start, count, keep)
    if carve is not None and carve[1].size and keep.any():
        cut = carve_starts(xy, start[keep], count[keep], centroid, radius, *carve, min_points,
                           start)
        if cut.size > start.size:  # (most scans cut nothing: their stats stand)
            start, count = cut, np.diff(np.append(cut, n))
            keep = count >= min_points
            label, centroid, radius = kernels.segment_stats(np.ascontiguousarray(xy), start,
                                                            count, keep)
    start, count = start[keep], count[keep]
    if start.size == 0:
        return _empty(xy, label)
    mid, normal, chord_label = surface_chords(xy, label, points.origin)
    end_free = silhouette_ends(beam, r, start, count, int(full_beams), points.beams)
    return Segments(xy, label, start, count, centroid, radius, mid, normal, chord_label,
                    end_free)


def carve_starts(xy: np.ndarray, start: np.ndarray, count: np.ndarray, centroid: np.ndarray,
                 radius: np.ndarray, centres: np.ndarray, radii: np.ndarray, min_points: int,
                 starts: np.ndarray) -> np.ndarray:
    """
    Return `starts` with the cuts that carve the discs out of the segments.

    `starts`: every slice's first point, sorted. The discs (`centres`, `radii`: tracks' predicted
    centroids and radii) are cut out of the segments (`start`, `count`, `centroid`, `radius`) that
    hold them merged with something else (ours). A disc's points are those of a segment within its
    radius + CARVE_MARGIN of its centre.

    - A segment whose points all lie in two discs or more, each with points of its own (in
      no other disc), is that many tracked obstacles side by side (two movers crossing): it
      is cut between each two, at the widest step between neighbouring points where their
      discs' points meet or overlap, if that step is a seam (CARVE_SEAM times the segment's
      median spacing).
    - Otherwise a segment much bigger than a disc's obstacle, one the association would refuse
      as a merge (radius more than max(0.15, half its own) over the disc's), is cut around
      each run of the disc's points where the outline jumps: at each end of the run that is
      not the segment's, at the widest step between neighbouring points within CARVE_REACH
      points of the disc's edge, if it is wider than CARVE_DEPTH and than twice the run's
      median spacing. A ball passing less than the gap in front of or beside a wall stays a
      ball; a wall where a disc predicted wrongly (the obstacle bounced off it) is not cut,
      its points evenly spaced.

    A carved piece keeps `min_points` points at least (a remainder with fewer is dropped as
    noise, as any). `xy`: the points in the segments' order. Compiled: kernels.carve_cuts
    (its NumPy definition is `kernels.reference.scan.carve_starts`).
    """
    f = np.ascontiguousarray
    cuts = kernels.carve_cuts((f(xy, dtype=float), f(start, dtype=np.int64),
                               f(count, dtype=np.int64), f(centroid, dtype=float),
                               f(radius, dtype=float)),
                              (f(centres, dtype=float), f(radii, dtype=float)), int(min_points),
                              (CARVE_MARGIN, CARVE_DEPTH, CARVE_SEAM, int(CARVE_REACH)))
    return np.union1d(starts, cuts) if cuts.size else starts


def silhouette_ends(beam: np.ndarray, r: np.ndarray, start: np.ndarray, count: np.ndarray,
                    full_beams: int, beams: int, margin: float = 0.1) -> np.ndarray:
    """
    Return (m, 2) bool: whether each end of each segment is where the obstacle ends.

    Whether the first / last point of each segment is where the obstacle itself ends, not where
    something nearer hides it. An end is hidden when the neighbouring return (the point before the
    first, after the last) is on an adjacent beam (at most two beams away) and more than `margin`
    [m] nearer; an end on the first or last of the `beams` of a scan that is not a full circle is
    hidden too (the obstacle may go on outside the field of view). `beam`, `r`: beam index and
    range of each point, in the segments' order. The tracker measures a half-hidden obstacle's
    motion by its free end, not by its centroid, which slides as the hidden part comes into view
    (ours). Compiled: kernels.silhouette_flags.
    """
    return kernels.silhouette_flags(beam, r, start, count, int(full_beams), int(beams),
                                    float(margin))


def segment_ends(start: np.ndarray, count: np.ndarray) -> np.ndarray:
    """(m, 2) indices of the first and last point of the slices (start, count)."""
    ends = np.empty((start.size, 2), dtype=np.result_type(start, count))
    ends[:, 0] = start
    ends[:, 1] = start + count - 1
    return ends


def surface_chords(xy: np.ndarray, label: np.ndarray, origin):
    """
    Return the scan as a polyline per segment: chord midpoints, unit chord normals, chord labels.

    A point's distance to the line of a chord is exact along that chord's normal, so these
    are the targets of point-to-line alignment (normals face the sensor).
    """
    ox, oy = (float(v) for v in origin)
    return kernels.surface_chords(np.ascontiguousarray(xy, dtype=float),
                                  label.astype(np.int64), ox, oy)


def body_discs(seg: Segments, which: np.ndarray, origin) -> tuple[np.ndarray, np.ndarray]:
    """
    Return the discs the obstacles of the segments `which` most likely fill.

    Seen from `origin`: centres [m] (k, 2) and radii [m] (k,) (ours). A scan sees an obstacle's
    near side only, so its centroid lies in front of the obstacle's centre: a disc of radius R seen
    from afar has its visible points' centroid about pi R / 4 nearer, and the smallest disc about
    that centroid holding them has radius about 1.27 R, so a disc drawn there reaches about 2 R
    toward the sensor past the obstacle's centre instead of R. The body is taken to be as deep as
    the visible side is wide: across the line of sight to the centroid, the centre is half the
    lateral span behind the nearest point, at the middle of the span; the radius is the largest
    distance from there to a point (never less than the half-span), so the disc still holds every
    point seen. A disc seen from any side, or a square seen corner-on, gets its own centre and
    radius; a square seen face-on a disc through its corners.
    """
    ox, oy = (float(v) for v in origin)
    which = np.asarray(which, dtype=np.int64)
    return kernels.body_discs(np.ascontiguousarray(seg.xy, dtype=float), seg.start[which],
                              seg.count[which], np.ascontiguousarray(seg.centroid[which]),
                              ox, oy)


def _empty(xy=None, label=None) -> Segments:
    z2 = np.zeros((0, 2))
    zi = np.zeros(0, dtype=np.int64)
    xy = z2 if xy is None else xy
    label = zi if label is None else label
    return Segments(xy, label, zi, zi, z2, np.zeros(0), z2, z2, zi, np.zeros((0, 2), bool))
