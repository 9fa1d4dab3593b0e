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
Obstacle shapes of scenario files: polygon, circle, rectangle, ngon, wall, u_trap, l_shape, bowl.

Each shape is a mapping with a `type` and its parameters (lengths [m], angles [deg]). Static
obstacles are given in the world frame; a moving obstacle's shape is given around its own
origin (its `position` places it). `make_shape` builds the shapely Polygon.
"""

from __future__ import annotations

from dataclasses import replace
import math

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import LineString, Polygon
from sim_world.scenario_schema import check_mapping, Field, MAX_INT, show, Where

__all__ = ['SHAPE_TYPES', 'shape_fields', 'read_shape', 'make_shape']

_POS = {'gt': 0.0}
_COMMON = {'type': Field('str', required=True), 'name': Field('str', default='')}

# type -> {parameter: Field}; every shape also has `type` and an optional `name`
SHAPE_TYPES: dict[str, dict[str, Field]] = {
    'polygon': {'points': Field('points', required=True, min_items=3)},
    'circle': {'center': Field('point', default=(0.0, 0.0)),
               'radius': Field('number', required=True, **_POS),
               'segments': Field('int', default=20, ge=6)},
    'rectangle': {'center': Field('point', default=(0.0, 0.0)),
                  'width': Field('number', required=True, **_POS),
                  'height': Field('number', required=True, **_POS),
                  'angle_deg': Field('number', default=0.0)},
    'ngon': {'center': Field('point', default=(0.0, 0.0)),
             'radius': Field('number', required=True, **_POS),
             'sides': Field('int', required=True, ge=3),
             'angle_deg': Field('number', default=0.0)},
    'wall': {'from': Field('point', required=True), 'to': Field('point', required=True),
             'thickness': Field('number', default=0.15, **_POS)},
    'u_trap': {'center': Field('point', default=(0.0, 0.0)),
               'width': Field('number', required=True, **_POS),
               'depth': Field('number', required=True, **_POS),
               'thickness': Field('number', default=0.2, **_POS),
               'angle_deg': Field('number', default=0.0)},
    'l_shape': {'corner': Field('point', default=(0.0, 0.0)),
                'length_a': Field('number', required=True, **_POS),
                'length_b': Field('number', required=True, **_POS),
                'thickness': Field('number', default=0.2, **_POS),
                'angle_deg': Field('number', default=0.0)},
    'bowl': {'center': Field('point', default=(0.0, 0.0)),
             'radius': Field('number', required=True, **_POS),
             'thickness': Field('number', default=0.2, **_POS),
             'span_deg': Field('number', default=180.0, gt=0.0, le=300.0),
             'angle_deg': Field('number', default=0.0),
             'segments': Field('int', default=16, ge=4)},
}


def shape_fields(kind: str, template: bool = False) -> dict[str, Field]:
    """Return the Fields of a shape type; in a template (extra obstacles) numbers may be ranges."""
    fields = dict(_COMMON, **SHAPE_TYPES[kind])
    if template:  # (an integer keeps its cap as a range)
        fields = {k: replace(f, kind='number_or_range', le=MAX_INT if f.kind == 'int' and
                             f.le is None else f.le) if f.kind in ('number', 'int') else f
                  for k, f in fields.items()}
    return fields


def read_shape(data, where: Where, template: bool = False, extra: dict | None = None) -> dict:
    """
    Check a shape mapping; return its parameters.

    A template's (extra random obstacles) numbers may be [lo, hi] ranges; `extra` are further
    allowed keys beside the shape's own (e.g. `fixed` of a static obstacle).
    """
    if not isinstance(data, dict):
        raise where.error(f'must be a shape mapping with a type, got {show(data)}')
    kind = data.get('type')
    if not isinstance(kind, str) or kind not in SHAPE_TYPES:
        raise where.key('type').error(
            f'must be one of {", ".join(SHAPE_TYPES)}; got {show(kind)}')
    params = check_mapping(data, where, dict(shape_fields(kind, template), **(extra or {})))
    if not template:
        make_shape(params, where)  # geometric checks now, with this place in the message
    return params


def _circle_points(cx: float, cy: float, r: float, a0: float, a1: float, n: int) -> list:
    angles = np.linspace(a0, a1, n)
    return list(zip(cx + r * np.cos(angles), cy + r * np.sin(angles)))


def _u_trap(p: dict, where: Where) -> Polygon:
    """Return a U whose opening faces `angle_deg`: back wall and two arms of `thickness`."""
    w, d, t = p['width'], p['depth'], p['thickness']
    if t >= w / 2.0 or t >= d:
        raise where.key('thickness').error(
            f'must be < width/2 and < depth for a U shape, got {t:g}')
    hw, hd = w / 2.0, d / 2.0
    pts = [(hd, hw), (-hd, hw), (-hd, -hw), (hd, -hw),
           (hd, -hw + t), (-hd + t, -hw + t), (-hd + t, hw - t), (hd, hw - t)]
    return Polygon(pts)


def _l_shape(p: dict, where: Where) -> Polygon:
    """Return an L: arm a along `angle_deg`, arm b 90 deg counter-clockwise of it, at `corner`."""
    a, b, t = p['length_a'], p['length_b'], p['thickness']
    if t >= a or t >= b:
        raise where.key('thickness').error(
            f'must be < length_a and < length_b for an L shape, got {t:g}')
    return Polygon([(0, 0), (a, 0), (a, t), (t, t), (t, b), (0, b)])


def _bowl(p: dict) -> Polygon:
    """Return an arc of a ring whose hollow side faces `angle_deg` (a bowl facing that way)."""
    r, t, n = p['radius'], p['thickness'], p['segments']
    half = math.radians(p['span_deg']) / 2.0
    outer = _circle_points(0.0, 0.0, r + t, math.pi - half, math.pi + half, n + 1)
    inner = _circle_points(0.0, 0.0, r, math.pi + half, math.pi - half, n + 1)
    return Polygon(outer + inner)


def _local_shape(p: dict, where: Where) -> Polygon:
    """Return the shape about its reference point, before rotation by angle_deg and translation."""
    kind = p['type']
    if kind == 'circle':
        n = p['segments']
        return Polygon(_circle_points(0.0, 0.0, p['radius'], 0.0, 2 * math.pi, n + 1)[:-1])
    if kind == 'rectangle':
        hw, hh = p['width'] / 2.0, p['height'] / 2.0
        return Polygon([(-hw, -hh), (hw, -hh), (hw, hh), (-hw, hh)])
    if kind == 'ngon':
        n = p['sides']
        return Polygon(_circle_points(0.0, 0.0, p['radius'], 0.0, 2 * math.pi, n + 1)[:-1])
    if kind == 'u_trap':
        return _u_trap(p, where)
    if kind == 'l_shape':
        return _l_shape(p, where)
    return _bowl(p)


def make_shape(p: dict, where: Where) -> Polygon:
    """Build the Polygon of checked shape parameters `p` (no ranges left in them)."""
    kind = p['type']
    if kind == 'polygon':
        poly = Polygon(p['points'])
        if not poly.is_valid or poly.area <= 0.0:
            reason = shapely.is_valid_reason(poly)
            raise where.key('points').error(
                f'must form a simple polygon (no self-intersection, area > 0): {reason}')
        return shapely.normalize(poly)
    if kind == 'wall':
        (x0, y0), (x1, y1) = p['from'], p['to']
        if math.hypot(x1 - x0, y1 - y0) <= 0.0:
            raise where.key('to').error('must differ from `from`')
        line = LineString([(x0, y0), (x1, y1)])
        return line.buffer(p['thickness'] / 2.0, cap_style='flat')
    poly = affinity.rotate(_local_shape(p, where), p.get('angle_deg', 0.0), origin=(0, 0))
    ox, oy = p['corner'] if kind == 'l_shape' else p['center']
    return affinity.translate(poly, ox, oy)
