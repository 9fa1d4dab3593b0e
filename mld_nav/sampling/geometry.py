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

"""Small geometric helpers: scan to world points, point-to-path distance, stepping off a wall."""

from __future__ import annotations

import math

from mld_nav.sampling.collision import InflatedMap
from mld_nav.types import Pose2D, Scan, StaticMap
import numpy as np
import shapely

__all__ = ['scan_points_world', 'points_near_polyline', 'escape_point', 'KnownRegions']

_ESCAPE_RADII = (0.02, 0.04, 0.06, 0.09, 0.12, 0.16, 0.2, 0.25, 0.3)  # [m]
_ESCAPE_DIRECTIONS = 32


def scan_points_world(scan: Scan, pose: Pose2D) -> np.ndarray:
    """
    Return the scan's valid returns as (n, 2) world points [m].

    The sensor sits at scan.mount.
    """
    ranges = np.asarray(scan.ranges, float)
    valid = np.isfinite(ranges) & (ranges >= scan.range_min) & (ranges <= scan.range_max)
    if not valid.any():
        return np.zeros((0, 2))
    sensor = pose.compose(scan.mount)
    ang = sensor.theta + scan.angles[valid]
    r = ranges[valid]
    return np.stack([sensor.x + r * np.cos(ang), sensor.y + r * np.sin(ang)], axis=1)


def points_near_polyline(pts: np.ndarray, line: np.ndarray, reach: float) -> np.ndarray:
    """Mask of points (n, 2) within `reach` [m] of the polyline (m, 2)."""
    pts = np.asarray(pts, float).reshape(-1, 2)
    line = np.asarray(line, float).reshape(-1, 2)
    if len(line) == 1:
        return np.hypot(*(pts - line[0]).T) <= reach
    a, b = line[:-1], line[1:]
    ab = b - a  # (m-1, 2)
    ap = pts[:, None, :] - a[None, :, :]  # (n, m-1, 2)
    denom = np.maximum((ab * ab).sum(axis=1), 1e-12)
    t = np.clip((ap * ab[None]).sum(axis=2) / denom[None], 0.0, 1.0)
    closest = a[None] + t[..., None] * ab[None]
    d = np.hypot(*(pts[:, None, :] - closest).transpose(2, 0, 1))
    return (d <= reach).any(axis=1)


def escape_point(point: np.ndarray, cmap: InflatedMap, bare: InflatedMap) -> np.ndarray | None:
    """
    Return a planning-free point for `point`.

    Itself if free in `cmap`, else the nearest point free in `cmap` reachable by a straight move
    that is free for the bare robot (`bare`), tried on rings of growing radius; None when `point`
    collides with the bare robot or none is found.
    """
    point = np.asarray(point, float)
    if cmap.point_free(*point):
        return point
    if not bare.point_free(*point):
        return None
    ang = np.arange(_ESCAPE_DIRECTIONS) * (2.0 * math.pi / _ESCAPE_DIRECTIONS)
    for r in _ESCAPE_RADII:
        cand = point + r * np.stack([np.cos(ang), np.sin(ang)], axis=1)
        ok = cmap.points_free(cand)
        if ok.any():
            ok[ok] = bare.segments_free(np.repeat(point[None], ok.sum(), axis=0), cand[ok])
        if ok.any():
            return cand[np.flatnonzero(ok)[0]]
    return None


class KnownRegions:
    """Where a scan return is explained by the static map: near an obstacle or a wall."""

    def __init__(self, static_map: StaticMap, tolerance: float) -> None:
        obstacles = np.array(static_map.obstacles, dtype=object)
        self.near_obstacles = (shapely.union_all(shapely.buffer(obstacles, tolerance))
                               if len(obstacles) else shapely.Polygon())
        xmin, ymin, xmax, ymax = (float(v) for v in static_map.bounds)
        self.inside_walls = shapely.box(xmin + tolerance, ymin + tolerance,
                                        xmax - tolerance, ymax - tolerance)
        shapely.prepare(self.near_obstacles)
        shapely.prepare(self.inside_walls)

    def explains(self, pts: np.ndarray) -> np.ndarray:
        """Mask of points (n, 2) [m] within `tolerance` of a known obstacle or of the walls."""
        near = shapely.intersects_xy(self.near_obstacles, pts[:, 0], pts[:, 1])
        inside = shapely.intersects_xy(self.inside_walls, pts[:, 0], pts[:, 1])
        return near | ~inside
