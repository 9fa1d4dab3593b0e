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
Collision checking against the robot's inflated footprint.

The robot is a square; any orientation of it fits in its circumscribed circle, so the
configuration space of a path that ignores heading is the plane minus the static obstacles
grown by the circumradius (plus a planning margin) and minus a band of that width along the
walls. Points and straight segments are checked exactly with shapely 2 (one prepared union of
the grown obstacles, vectorised predicates); no rasterisation, so a segment declared free is
free of the inflated polygons up to the buffer's chord error (< 1 mm for 16 segments per
quarter circle at 0.25 m).
"""

from __future__ import annotations

from mld_nav.types import StaticMap
import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

__all__ = ['InflatedMap', 'MapError']

_QUAD_SEGS = 16  # buffer segments per quarter circle


class MapError(ValueError):
    """The static map cannot be used for planning."""


class InflatedMap:
    """
    The free configuration space of a disc robot of `clearance` radius in a static map.

    Parameters
    ----------
    static_map : bounds (xmin, ymin, xmax, ymax) [m] and obstacle polygons
    clearance : circumradius + planning margin [m]
    extra : further geometries (e.g. temporary obstacles) grown by the same clearance

    """

    def __init__(self, static_map: StaticMap, clearance: float,
                 extra: tuple[BaseGeometry, ...] = ()) -> None:
        xmin, ymin, xmax, ymax = _check_bounds(static_map.bounds)
        if not clearance >= 0.0:
            raise MapError(f'clearance {clearance!r} must be >= 0')
        self.static_map = static_map
        self.clearance = float(clearance)
        # the free box for the robot's centre: walls grown by the clearance
        self.free_box = (xmin + clearance, ymin + clearance, xmax - clearance, ymax - clearance)
        if self.free_box[0] >= self.free_box[2] or self.free_box[1] >= self.free_box[3]:
            raise MapError(f'bounds {static_map.bounds} leave no room for clearance {clearance}')
        geoms = [g for g in tuple(static_map.obstacles) + tuple(extra) if g is not None]
        for g in geoms:
            if not isinstance(g, BaseGeometry):
                raise MapError(f'static map obstacle {g!r} is not a shapely geometry')
        grown = shapely.buffer(np.array(geoms, dtype=object), clearance, quad_segs=_QUAD_SEGS) \
            if geoms else np.array([], dtype=object)
        self.grown = shapely.union_all(grown) if len(grown) else shapely.Polygon()
        shapely.prepare(self.grown)
        self._segment_buffer = np.zeros((2, 2))  # reused by segment_free

    def with_extra(self, extra: tuple[BaseGeometry, ...]) -> InflatedMap:
        """Return the same map with `extra` geometries added as obstacles."""
        return InflatedMap(self.static_map, self.clearance, extra)

    @property
    def sample_box(self) -> tuple[float, float, float, float]:
        """Where the robot's centre may be: (xmin, ymin, xmax, ymax) [m]."""
        return self.free_box

    def points_free(self, xy: np.ndarray) -> np.ndarray:
        """For points (n, 2) [m], True where the robot's centre there is collision-free."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        x0, y0, x1, y1 = self.free_box
        inside = (xy[:, 0] >= x0) & (xy[:, 0] <= x1) & (xy[:, 1] >= y0) & (xy[:, 1] <= y1)
        inside &= np.isfinite(xy).all(axis=1)
        out = np.zeros(len(xy), dtype=bool)
        if inside.any():
            pts = xy[inside]
            out[inside] = ~shapely.intersects_xy(self.grown, pts[:, 0], pts[:, 1])
        return out

    def point_free(self, x: float, y: float) -> bool:
        """Return True when the robot's centre at (x, y) is collision-free."""
        return bool(self.points_free(np.array([[x, y]]))[0])

    def segments_free(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """
        Check straight segments a[i] -> b[i] (both (n, 2) [m]).

        The free box is convex, so a segment whose ends are inside it is inside it; the grown
        obstacles are tested exactly with one vectorised `intersects`.
        """
        a = np.asarray(a, dtype=float).reshape(-1, 2)
        b = np.asarray(b, dtype=float).reshape(-1, 2)
        ok = self.points_free(a) & self.points_free(b)
        if ok.any():
            idx = np.flatnonzero(ok)
            lines = shapely.linestrings(np.stack([a[idx], b[idx]], axis=1))
            ok[idx] = ~shapely.intersects(self.grown, lines)
        return ok

    def segment_free(self, a, b) -> bool:
        """Return True when the straight segment a -> b is collision-free (fast single check)."""
        ax, ay, bx, by = float(a[0]), float(a[1]), float(b[0]), float(b[1])
        x0, y0, x1, y1 = self.free_box
        if not (x0 <= min(ax, bx) and max(ax, bx) <= x1 and y0 <= min(ay, by)
                and max(ay, by) <= y1):
            return False  # also False for NaN ends
        if ax == bx and ay == by:
            return not bool(shapely.intersects_xy(self.grown, ax, ay))
        seg = self._segment_buffer
        seg[0, 0], seg[0, 1], seg[1, 0], seg[1, 1] = ax, ay, bx, by
        return not bool(shapely.intersects(self.grown, shapely.linestrings(seg)))

    def path_free(self, path: np.ndarray) -> bool:
        """Return True when every segment of the polyline `path` (m, 2) is collision-free."""
        path = np.asarray(path, dtype=float).reshape(-1, 2)
        if len(path) == 1:
            return self.point_free(path[0, 0], path[0, 1])
        return bool(self.segments_free(path[:-1], path[1:]).all())


def _check_bounds(bounds) -> tuple[float, float, float, float]:
    """Validate (xmin, ymin, xmax, ymax)."""
    try:
        xmin, ymin, xmax, ymax = (float(v) for v in bounds)
    except (TypeError, ValueError) as exc:
        raise MapError(f'static map bounds {bounds!r} must be (xmin, ymin, xmax, ymax)') from exc
    if not (np.isfinite([xmin, ymin, xmax, ymax]).all() and xmin < xmax and ymin < ymax):
        raise MapError(f'static map bounds {bounds!r} must be finite with xmin < xmax, '
                       f'ymin < ymax')
    return xmin, ymin, xmax, ymax
