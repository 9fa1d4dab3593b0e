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
How far a polygon footprint can drive straight before it touches a point.

For a footprint off base_link, or far from round, whose enclosing disc would refuse what the
robot fits through.

numba kernels; see the package docstring for what they promise.
"""

from __future__ import annotations

import math

from mld_nav.mld.kernels.grid import polygon_signed_distance
from numba import njit
import numpy as np

__all__ = ['polygon_stops']


@njit(cache=True)
def polygon_stops(rel, c, s, verts, margins, reach):
    """
    Return the polygon footprint's free distance per margin and heading.

    Free distance [m] per margin (r,) and heading (cosines c and sines s, (h,)) of the
    polygon `verts` (k, 2), in the frame of the robot facing the heading and grown by the
    margin, driving along the heading among the points `rel` (n, 2) relative to base_link:
    the least distance at which it first covers a point, 0 for a point it covers already,
    capped at `reach`. Mirrors `priority.polygon_free_distances` (shapely's buffer and
    intersection).
    """
    out = np.full((margins.size, c.size), reach)
    bound = 0.0
    for e in range(verts.shape[0]):
        bound = max(bound, math.hypot(verts[e, 0], verts[e, 1]))
    for j in range(rel.shape[0]):
        x, y = rel[j, 0], rel[j, 1]
        dist = math.hypot(x, y)
        for d in range(margins.size):
            m = margins[d]
            if not dist <= reach + bound + m:
                continue
            for h in range(c.size):
                along, left = x * c[h] + y * s[h], y * c[h] - x * s[h]
                out[d, h] = min(out[d, h], _ray_entry(along, left, verts, m))
    for d in range(margins.size):
        for h in range(c.size):
            out[d, h] = min(max(out[d, h], 0.0), reach)
    return out


@njit(cache=True)
def _ray_entry(px, py, verts, m):
    """
    Return how far the grown polygon moves along +x before it covers a point.

    [m] How far the polygon grown by `m` moves along +x before it covers (px, py): 0 if it
    does already, inf if never. The grown polygon is the union of the discs of radius m at
    the vertices and the edges moved out by m: the ray from the point toward -x enters it
    through one of those.
    """
    if polygon_signed_distance(px, py, verts) < m:
        return 0.0
    k = verts.shape[0]
    t = np.inf
    for e in range(k):
        ax, ay = verts[e, 0], verts[e, 1]
        bx, by = verts[(e + 1) % k, 0], verts[(e + 1) % k, 1]
        qx, qy = px - ax, py - ay
        if qx > 0.0 and qy * qy < m * m:
            t = min(t, qx - math.sqrt(m * m - qy * qy))
        ex, ey = bx - ax, by - ay
        if ey == 0.0:
            continue  # parallel to the motion: entered through its ends
        norm = math.hypot(ex, ey)
        for side in (-1.0, 1.0):
            sx, sy = ax - side * m * ey / norm, ay + side * m * ex / norm
            u = (py - sy) / ey
            if 0.0 <= u <= 1.0:
                run = px - (sx + u * ex)
                if run >= 0.0:
                    t = min(t, run)
    return t
