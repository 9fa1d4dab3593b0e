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
Shape helpers of the simulated world: build polygons, move them by a pose, cut them into segments.

Segments are numpy arrays of shape (m, 4) holding (x0, y0, x1, y1) [m] per row; the lidar and
the obstacle sweeps work on them. Everything here is pure: no state, no randomness.
"""

from __future__ import annotations

import math

from mld_nav.types import Pose2D
import numpy as np
import shapely
from shapely.geometry import box, MultiPolygon, Polygon
from shapely.geometry.polygon import orient

__all__ = ['circle', 'regular_polygon', 'rectangle', 'transform', 'translate',
           'oriented', 'polygon_segments', 'wall_polygons', 'check_polygon', 'square']


def regular_polygon(sides: int, radius: float, cx: float = 0.0, cy: float = 0.0,
                    rotation: float = 0.0) -> Polygon:
    """Return a regular polygon of `sides` vertices on a circle of `radius` [m] around (cx, cy)."""
    if sides < 3 or not radius > 0.0:
        raise ValueError(f'regular polygon needs sides >= 3 and radius > 0, got {sides}, '
                         f'{radius}')
    a = rotation + 2.0 * math.pi * np.arange(sides) / sides
    return Polygon(np.column_stack([cx + radius * np.cos(a), cy + radius * np.sin(a)]))


def circle(cx: float, cy: float, radius: float, segments: int = 24) -> Polygon:
    """Return a circle of `radius` [m] around (cx, cy), as a regular polygon inscribed in it."""
    return regular_polygon(segments, radius, cx, cy)


def rectangle(cx: float, cy: float, width: float, height: float, angle: float = 0.0) -> Polygon:
    """Return a `width` x `height` [m] rectangle centred on (cx, cy), rotated by `angle` [rad]."""
    if not (width > 0.0 and height > 0.0):
        raise ValueError(f'rectangle needs width and height > 0, got {width}, {height}')
    hw, hh = width / 2.0, height / 2.0
    local = np.array([(-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh)])
    c, s = math.cos(angle), math.sin(angle)
    pts = local @ np.array([[c, s], [-s, c]]) + (cx, cy)
    return Polygon(pts)


def square(side: float) -> np.ndarray:
    """Corners (4, 2) [m] of a square of `side` centred on the origin, counter-clockwise."""
    h = side / 2.0
    return np.array([(h, h), (-h, h), (-h, -h), (h, -h)])


def transform(geom, pose: Pose2D):
    """`geom` (given in a local frame) rotated by pose.theta and moved to (pose.x, pose.y)."""
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    rot = np.array([[c, s], [-s, c]])
    return shapely.transform(geom, lambda xy: xy @ rot + (pose.x, pose.y))


def translate(geom, dx: float, dy: float):
    """`geom` moved by (dx, dy) [m] (exact: only adds, no rotation)."""
    return shapely.transform(geom, lambda xy: xy + (dx, dy))


def _rings(geom):
    if isinstance(geom, Polygon):
        yield geom.exterior
        yield from geom.interiors
    elif isinstance(geom, MultiPolygon):
        for part in geom.geoms:
            yield from _rings(part)
    else:
        raise ValueError(f'expected a Polygon or MultiPolygon, got {geom.geom_type}')


def oriented(geom):
    """
    `geom` (Polygon or MultiPolygon) with counter-clockwise exteriors and clockwise holes.

    shapely.orient_polygons does this from shapely 2.1; Ubuntu 24.04 (ROS Jazzy from apt) has
    2.0, so each polygon goes through shapely.geometry.polygon.orient (the same rings, WKB for
    WKB, on every shape of our scenarios).
    """
    if isinstance(geom, Polygon):
        return orient(geom, 1.0)
    if isinstance(geom, MultiPolygon):
        return MultiPolygon([orient(part, 1.0) for part in geom.geoms])
    raise ValueError(f'expected a Polygon or MultiPolygon, got {geom.geom_type}')


def polygon_segments(geoms) -> np.ndarray:
    """
    Return the boundary segments of one polygon or a sequence of them, oriented.

    Returns an (m, 4) float64 array of (x0, y0, x1, y1) [m]; zero-length edges are dropped.
    Exteriors run counter-clockwise and holes clockwise, so the polygon's interior is always on
    the left of a segment and (ey, -ex) is its outward normal.
    """
    if isinstance(geoms, (Polygon, MultiPolygon)):
        geoms = [geoms]
    parts = []
    for geom in geoms:
        for ring in _rings(oriented(geom)):
            xy = np.asarray(ring.coords, dtype=np.float64)[:, :2]
            parts.append(np.hstack([xy[:-1], xy[1:]]))
    if not parts:
        return np.zeros((0, 4))
    segs = np.vstack(parts)
    keep = (segs[:, 0] != segs[:, 2]) | (segs[:, 1] != segs[:, 3])
    return np.ascontiguousarray(segs[keep])


def wall_polygons(bounds: tuple[float, float, float, float],
                  thickness: float) -> tuple[Polygon, ...]:
    """Four rectangles framing `bounds` from outside; their inner faces are the bounds [m]."""
    x0, y0, x1, y1 = bounds
    t = thickness
    return (box(x0 - t, y0 - t, x1 + t, y0),  # south
            box(x0 - t, y1, x1 + t, y1 + t),  # north
            box(x0 - t, y0, x0, y1),  # west
            box(x1, y0, x1 + t, y1))  # east


def check_polygon(geom, what: str) -> None:
    """Raise ValueError naming `what` unless `geom` is a valid, finite polygon of area > 0."""
    if not isinstance(geom, (Polygon, MultiPolygon)):
        raise ValueError(f'{what}: must be a shapely Polygon, got {type(geom).__name__}')
    if geom.is_empty:
        raise ValueError(f'{what}: empty polygon')
    coords = shapely.get_coordinates(geom)
    if not np.all(np.isfinite(coords)):
        raise ValueError(f'{what}: coordinates must be finite (NaN or inf found)')
    if not geom.is_valid:
        raise ValueError(f'{what}: invalid polygon ({shapely.is_valid_reason(geom)})')
    if not geom.area > 0.0:
        raise ValueError(f'{what}: degenerate polygon (area 0)')
