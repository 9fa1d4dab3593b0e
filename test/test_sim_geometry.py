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

"""Shape helpers: exact shapes, pose transforms and oriented segments."""

import math

from mld_nav.types import Pose2D
import numpy as np
import pytest
import shapely
from shapely.geometry import MultiPolygon, Polygon
from sim_world.geometry import (check_polygon, circle, oriented, polygon_segments, rectangle,
                                regular_polygon, transform, translate, wall_polygons)


def test_circle_vertices_lie_on_the_circle():
    c = circle(1.0, 2.0, 0.5, 12)
    xy = shapely.get_coordinates(c)[:-1]
    assert len(xy) == 12
    assert np.hypot(xy[:, 0] - 1.0, xy[:, 1] - 2.0) == pytest.approx(np.full(12, 0.5))
    assert c.area == pytest.approx(0.5 * 12 * 0.25 * math.sin(2 * math.pi / 12))


def test_rotated_rectangle_has_its_size_and_centre():
    r = rectangle(3.0, 4.0, 2.0, 1.0, math.pi / 2.0)
    assert r.area == pytest.approx(2.0)
    assert r.centroid.coords[0] == pytest.approx((3.0, 4.0))
    assert r.bounds == pytest.approx((2.5, 3.0, 3.5, 5.0))


def test_transform_rotates_then_translates():
    moved = transform(Polygon([(1, 0), (2, 0), (2, 1)]), Pose2D(5.0, 5.0, math.pi / 2.0))
    assert shapely.get_coordinates(moved)[:3] == pytest.approx(
        np.array([(5.0, 6.0), (5.0, 7.0), (4.0, 7.0)]))
    assert translate(circle(0, 0, 1.0), 2.0, -1.0).centroid.coords[0] == pytest.approx((2, -1))


def test_segments_are_oriented_with_the_interior_on_the_left():
    ring_with_hole = Polygon([(0, 0), (0, 4), (4, 4), (4, 0)], [[(1, 1), (3, 1), (3, 3), (1, 3)]])
    segs = polygon_segments(ring_with_hole)
    assert segs.shape == (8, 4)
    for x0, y0, x1, y1 in segs:
        mid = np.array([(x0 + x1) / 2.0, (y0 + y1) / 2.0])
        outward = np.array([y1 - y0, -(x1 - x0)]) / math.hypot(x1 - x0, y1 - y0)
        assert ring_with_hole.contains(shapely.Point(mid - 0.01 * outward))
        assert not ring_with_hole.contains(shapely.Point(mid + 0.01 * outward))


def test_oriented_turns_exteriors_counter_clockwise_and_holes_clockwise():
    # clockwise exterior, counter-clockwise hole: both the wrong way round
    wrong = Polygon([(0, 0), (0, 4), (4, 4), (4, 0)], [[(1, 1), (3, 1), (3, 3), (1, 3)]])
    for geom in (wrong, MultiPolygon([wrong, translate(wrong, 10.0, 0.0)])):
        parts = geom.geoms if isinstance(geom, MultiPolygon) else [geom]
        fixed = oriented(geom)
        assert fixed.equals(geom)
        for part in (fixed.geoms if isinstance(fixed, MultiPolygon) else [fixed]):
            assert part.exterior.is_ccw
            assert all(not ring.is_ccw for ring in part.interiors)
        assert len(parts) == len(getattr(fixed, 'geoms', [fixed]))
    with pytest.raises(ValueError, match='Polygon or MultiPolygon'):
        oriented(shapely.Point(0, 0))


def test_walls_frame_the_bounds_from_outside():
    walls = wall_polygons((0.0, 0.0, 10.0, 5.0), 0.1)
    frame = shapely.union_all(walls)
    assert frame.area == pytest.approx(10.2 * 5.2 - 50.0)
    assert not frame.intersects(shapely.box(0.001, 0.001, 9.999, 4.999))


@pytest.mark.parametrize('bad, match', [
    (Polygon(), 'empty'), (Polygon([(0, 0), (1, 0), (2, 0)]), 'area 0|invalid'),
    (shapely.Point(0, 0), 'must be a shapely Polygon'),
])
def test_bad_polygons_are_rejected_with_the_field_name(bad, match):
    with pytest.raises(ValueError, match=f'my_field: .*({match})'):
        check_polygon(bad, 'my_field')


def test_bad_shape_parameters_raise():
    with pytest.raises(ValueError, match='radius'):
        regular_polygon(5, 0.0)
    with pytest.raises(ValueError, match='width and height'):
        rectangle(0.0, 0.0, -1.0, 1.0)
