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
The robot's footprint: a square (the paper's), a circle, or a polygon with its offset.

Nav2's conventions: `robot_radius` is a circle centred on base_link; `footprint` is a polygon
"[[x, y], ...]" [m] in base_link, which may lie off centre (a robot whose base_link is its
rear axle). Planners see the footprint through `RobotLimits` (planner_base.py): `radius` is the
disc about base_link that holds the whole robot, whichever way it turns; `disc_centre` and
`disc_radius` are the smallest such disc about the footprint's own centre, which is what the
robot sweeps when it drives straight (the MLD planner's static checks use it).
"""

from __future__ import annotations

import math

import numpy as np
import yaml

__all__ = ['parse_footprint', 'check_polygon', 'enclosing_disc', 'outline',
           'polygon_distance', 'FootprintError']


class FootprintError(ValueError):
    """A footprint that cannot describe a robot; the message says why."""


def parse_footprint(text: str) -> tuple[tuple[float, float], ...]:
    """Return the vertices of a Nav2 footprint string "[[x, y], ...]" [m]; '' gives ()."""
    text = str(text).strip()
    if not text:
        return ()
    try:
        pts = tuple((float(p[0]), float(p[1])) for p in yaml.safe_load(text))
    except (yaml.YAMLError, TypeError, ValueError, IndexError, KeyError):
        raise FootprintError(f'footprint: cannot read {text!r} as "[[x, y], ...]"') from None
    check_polygon(pts)
    return pts


def check_polygon(pts) -> None:
    """Raise FootprintError unless `pts` is a polygon of >= 3 finite vertices with an area."""
    if len(pts) < 3:
        raise FootprintError(f'footprint: needs at least 3 points, got {len(pts)}')
    a = np.asarray(pts, dtype=float)
    if not np.all(np.isfinite(a)):
        raise FootprintError(f'footprint: non-finite vertex in {list(pts)}')
    area = 0.5 * float(np.sum(a[:, 0] * np.roll(a[:, 1], -1) - np.roll(a[:, 0], -1) * a[:, 1]))
    if not abs(area) > 1e-6:
        raise FootprintError(f'footprint: degenerate polygon {list(pts)} (no area)')


def enclosing_disc(pts) -> tuple[float, float, float]:
    """(cx, cy, r) [m]: a disc about the bounding box's centre that holds every vertex."""
    a = np.asarray(pts, dtype=float)
    cx = 0.5 * (float(a[:, 0].min()) + float(a[:, 0].max()))
    cy = 0.5 * (float(a[:, 1].min()) + float(a[:, 1].max()))
    return cx, cy, float(np.max(np.hypot(a[:, 0] - cx, a[:, 1] - cy)))


def outline(limits, n: int = 32) -> np.ndarray:
    """Return the footprint's outline in base_link (k, 2) [m]: a circle as an n-gon."""
    if limits.shape == 'circle':
        a = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
        return limits.robot_radius * np.column_stack((np.cos(a), np.sin(a)))
    return np.asarray(limits.polygon, dtype=float)


def polygon_distance(local: np.ndarray, pts) -> np.ndarray:
    """
    Return the signed distance [m] from points to the polygon `pts`.

    Points in base_link (..., 2); positive outside, minus the depth inside (the NumPy definition of
    the compiled kernel).
    """
    v = np.asarray(pts, dtype=float)
    p = np.asarray(local, dtype=float)[..., None, :]
    a, b = v, np.roll(v, -1, axis=0)
    ab = b - a
    t = np.clip(np.sum((p - a) * ab, axis=-1) / np.sum(ab * ab, axis=-1), 0.0, 1.0)
    d = np.min(np.hypot(*np.moveaxis(p - (a + t[..., None] * ab), -1, 0)), axis=-1)
    px, py = p[..., 0], p[..., 1]
    crosses = ((a[:, 1] > py) != (b[:, 1] > py)) & (
        px < (b[:, 0] - a[:, 0]) * (py - a[:, 1]) / np.where(ab[:, 1] == 0.0, 1.0, ab[:, 1])
        + a[:, 0])
    inside = np.count_nonzero(crosses, axis=-1) % 2 == 1
    return np.where(inside, -d, d)
