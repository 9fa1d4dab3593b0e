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

"""The true footprint in the MLD planner: a circle, an offset polygon, against the square."""

import math

from mld_nav.footprint import FootprintError, parse_footprint, polygon_distance
from mld_nav.harness import run_episode
from mld_nav.mld.evasion import StaticContact
from mld_nav.mld.kernels.grid import polygon_signed_distance
from mld_nav.mld.planner import MLDPlanner
from mld_nav.mld.priority import polygon_free_distances
from mld_nav.planner_base import RobotLimits
from mld_nav.types import Pose2D
import numpy as np
import pytest
from shapely import affinity
from shapely.geometry import box, LineString, Point, Polygon
from sim_world.spec import LidarSpec, RobotSpec, WorldSpec

RECT = ((0.5, 0.2), (0.5, -0.2), (-0.1, -0.2), (-0.1, 0.2))  # the offset rectangle
ROUND = 0.105  # [m] a TurtleBot3 Burger's robot_radius


def wall(a, b, thickness=0.1):
    return LineString([a, b]).buffer(thickness / 2, cap_style='flat')


def test_limits_of_each_shape():
    square = RobotLimits()
    assert square.shape == 'square' and square.radius == 0.3 * math.sqrt(0.5)
    rect = RobotLimits(footprint=RECT)
    assert rect.shape == 'polygon'
    assert rect.radius == pytest.approx(math.hypot(0.5, 0.2))  # what turning in place sweeps
    assert rect.disc_centre == pytest.approx((0.2, 0.0))
    assert rect.disc_radius == pytest.approx(math.hypot(0.3, 0.2))
    disc = RobotLimits(robot_radius=ROUND)
    assert disc.shape == 'circle' and disc.radius == ROUND and disc.polygon == ()


@pytest.mark.parametrize('text, why', [('[[0, 0], [1, 0]]', 'at least 3'),
                                       ('[[0, 0], [1, 0], [2, 0]]', 'degenerate'),
                                       ('[[0, 0], [1, x]]', 'cannot read'),
                                       ('[[0, 0], [1, 0], [.nan, 1]]', 'non-finite')])
def test_a_bad_footprint_is_refused_with_the_reason(text, why):
    with pytest.raises(FootprintError, match=why):
        parse_footprint(text)


def test_polygon_distance_is_shapely_s_and_the_kernel_equals_it():
    rng = np.random.default_rng(3)
    poly = Polygon(RECT)
    pts = rng.uniform(-0.6, 0.9, size=(300, 2))
    got = polygon_distance(pts, RECT)
    for (x, y), d in zip(pts, got):
        exact = poly.exterior.distance(Point(x, y)) * (-1 if poly.contains(Point(x, y)) else 1)
        assert d == pytest.approx(exact, abs=1e-12)
        assert polygon_signed_distance(x, y, np.array(RECT)) == d


def test_polygon_sweep_is_the_exact_free_distance():
    """The grown polygon driving straight first covers each point where shapely says."""
    rng = np.random.default_rng(5)
    pts = rng.uniform(-1.5, 1.5, size=(60, 2))
    headings = np.linspace(-math.pi, math.pi, 12, endpoint=False)
    margin, reach = 0.05, 1.2
    got = polygon_free_distances(pts, np.zeros(2), headings, np.array(RECT), (margin,),
                                 reach)[0][0]
    grown = Polygon(RECT).buffer(margin, 64)
    for h, free in zip(headings, got):
        want = reach
        for x, y in pts:  # the point in the robot's frame, the robot facing h
            along, left = x * math.cos(h) + y * math.sin(h), y * math.cos(h) - x * math.sin(h)
            if grown.contains(Point(along, left)):
                want = 0.0
                continue
            hit = LineString([(along, left), (along - reach, left)]).intersection(grown)
            if not hit.is_empty:
                want = min(want, along - max(c[0] for c in _coords(hit)))
        assert free == pytest.approx(want, abs=2e-3)  # the buffer's arcs are polygons


def _coords(geom):
    if hasattr(geom, 'geoms'):
        return [c for g in geom.geoms for c in g.coords]
    return list(geom.coords)


def test_contact_measures_the_offset_polygon_and_the_circle():
    wall_pts = np.column_stack((np.full(51, 0.6), np.linspace(-1.0, 1.0, 51)))
    pose = np.array([[0.0, 0.0, 0.0]])
    rect = StaticContact(wall_pts, RobotLimits(footprint=RECT)).clearance(pose, 1.0)[0]
    square = StaticContact(wall_pts, RobotLimits(footprint_side=0.6)).clearance(pose, 1.0)[0]
    disc = StaticContact(wall_pts, RobotLimits(robot_radius=ROUND)).clearance(pose, 1.0)[0]
    assert rect == pytest.approx(0.1)  # the front reaches 0.5 m ahead of base_link
    assert square == pytest.approx(0.3)  # the bounding square models 0.3 m
    assert disc == pytest.approx(0.6 - ROUND)
    behind = StaticContact(wall_pts * [-1, 1], RobotLimits(footprint=RECT))
    assert behind.clearance(pose, 1.0)[0] == pytest.approx(0.5)  # the rear is 0.1 m behind


# -- closed loop: the simulator's robot is a point-sized square, the true footprint is checked
# here against the walls at every step (and between steps, along the straight chord)


def world(name, static, start, goal, bounds, tolerance=0.2, time_limit=60.0, max_v=0.5):
    robot = RobotSpec(side=0.02, max_v=max_v, max_omega=2.0, acc_v=1.5, acc_omega=4.0)
    return WorldSpec(name, 'custom', bounds, Pose2D(*start), goal, tolerance, time_limit,
                     robot, LidarSpec(noise_std=0.005), tuple(static), (), seed=1)


def limits_of(spec, **shape):
    r = spec.robot
    return RobotLimits(max_v=r.max_v, max_omega=r.max_omega, acc_v=r.acc_v,
                       acc_omega=r.acc_omega, control_period=0.1, **shape)


def first_contact(spec, traj, outline) -> float:
    """[s] When the footprint `outline` first touches a wall or the bounds (inf: never)."""
    xmin, ymin, xmax, ymax = spec.bounds
    inside = box(xmin, ymin, xmax, ymax)
    for k in range(len(traj.t)):
        body = affinity.rotate(Polygon(outline), traj.theta[k], origin=(0, 0), use_radians=True)
        body = affinity.translate(body, traj.x[k], traj.y[k])
        if not inside.contains(body) or any(body.intersects(o) for o in spec.static_obstacles):
            return traj.t[k]
    return math.inf


def drive(spec, min_margin=0.02, **shape):
    planner = MLDPlanner(limits_of(spec, **shape), safety_margin=0.05, min_margin=min_margin)
    return run_episode(spec, planner)


RECT_OUTLINE = RECT
DOOR = 0.8  # [m] the offset rectangle is 0.4 m wide; its bounding square 0.6 m (0.85 across)


def door_world():
    """Along the lower wall, then through a door of DOOR in a wall across the room."""
    lo, hi = 1.4 - DOOR / 2, 1.4 + DOOR / 2
    static = [wall((4.0, 0.0), (4.0, lo)), wall((4.0, hi), (4.0, 4.0))]
    return world('door', static, (1.0, 1.4, 0.0), (6.5, 1.4), (0.0, 0.0, 8.0, 4.0))


def test_offset_rectangle_drives_through_the_door_the_bounding_square_refuses():
    spec = door_world()
    true = drive(spec, footprint=RECT)
    assert true.metrics.success, true.metrics.reason
    assert first_contact(spec, true.trajectory, RECT_OUTLINE) == math.inf
    square = drive(spec, footprint_side=0.6)  # the bounding-square model of it
    crossed = max(square.trajectory.x) > 4.0
    touched = first_contact(spec, square.trajectory, RECT_OUTLINE) < math.inf
    assert not square.metrics.success or touched, square.metrics.reason
    assert touched or not crossed  # it refused the door, or went through touching


def test_offset_rectangle_up_to_a_wall_keeps_its_real_front_clear():
    """
    A goal just before a wall: the true footprint stops short of the wall.

    The square model thinks its front 0.3 m ahead and drives the real front (0.5 m) into the
    wall.
    """
    spec = world('wall_ahead', [], (1.0, 1.5, 0.0), (5.62, 1.5), (0.0, 0.0, 6.0, 3.0),
                 tolerance=0.12, time_limit=30.0)
    true = drive(spec, footprint=RECT)
    assert first_contact(spec, true.trajectory, RECT_OUTLINE) == math.inf
    assert not true.metrics.success  # its front cannot be where the goal asks
    square = drive(spec, footprint_side=0.6)
    assert first_contact(spec, square.trajectory, RECT_OUTLINE) < math.inf


def gap_world(gap):
    lo, hi = 1.5 - gap / 2, 1.5 + gap / 2
    static = [wall((3.0, 0.0), (3.0, lo)), wall((3.0, hi), (3.0, 3.0))]
    return world('gap', static, (1.0, 1.5, 0.0), (5.0, 1.5), (0.0, 0.0, 6.0, 3.0), max_v=0.22)


def test_round_robot_passes_a_gap_its_square_model_refuses():
    spec = gap_world(0.34)  # the circle needs 0.21 + 2 x 0.03, its square 0.297 + 2 x 0.03
    outline = Point(0, 0).buffer(ROUND, 32).exterior.coords[:-1]
    disc = drive(spec, min_margin=0.03, robot_radius=ROUND)
    assert disc.metrics.success, disc.metrics.reason
    assert first_contact(spec, disc.trajectory, outline) == math.inf
    square = drive(spec, min_margin=0.03, footprint_side=2 * ROUND)
    assert not square.metrics.success and max(square.trajectory.x) < 3.0
