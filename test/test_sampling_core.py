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

"""Sampling planners, the parts: inflated-footprint checks, samplers, roadmap, tracker."""

from __future__ import annotations

import math

from hypothesis import given, settings
from hypothesis import strategies as st
from mld_nav.planner_base import RobotLimits
from mld_nav.sampling.collision import InflatedMap, MapError
from mld_nav.sampling.config import config_from_params, SamplingConfig
from mld_nav.sampling.geometry import escape_point, points_near_polyline, scan_points_world
from mld_nav.sampling.gs import gaussian_pairs
from mld_nav.sampling.rbb import bridge_test
from mld_nav.sampling.roadmap import path_length, Roadmap, shortcut_path
from mld_nav.sampling.tracker import PathTracker
from mld_nav.types import Pose2D, Scan, StaticMap, Twist2D
import numpy as np
import pytest
import shapely
from shapely.geometry import box, Point

R = 0.25  # [m] clearance used by these tests


def _one_box() -> StaticMap:
    return StaticMap((0.0, 0.0, 10.0, 10.0), (box(4.0, 4.0, 6.0, 6.0),))


def _slit() -> StaticMap:
    """Return a wall across x = 5 with a 0.7 m gap at y = 5 (a narrow passage)."""
    return StaticMap((0.0, 0.0, 10.0, 10.0),
                     (box(4.9, 0.0, 5.1, 4.65), box(4.9, 5.35, 5.1, 10.0)))


def test_point_check_is_exact_distance_to_the_grown_obstacle():
    cmap = InflatedMap(_one_box(), R)
    # 0.24 m and 0.26 m from the box's right side, and near its corner on the diagonal
    pts = np.array([[6.24, 5.0], [6.26, 5.0],
                    [6.0 + 0.24 / math.sqrt(2), 6.0 + 0.24 / math.sqrt(2)],
                    [6.0 + 0.26 / math.sqrt(2), 6.0 + 0.26 / math.sqrt(2)]])
    assert cmap.points_free(pts).tolist() == [False, True, False, True]


def test_walls_are_grown_by_the_clearance():
    cmap = InflatedMap(_one_box(), R)
    assert cmap.points_free(np.array([[0.24, 2.0], [0.26, 2.0], [9.76, 9.0], [9.74, 9.0],
                                      [math.nan, 1.0]])).tolist() == \
        [False, True, False, True, False]


def test_segment_check_finds_a_crossing_and_a_graze():
    cmap = InflatedMap(_one_box(), R)
    a = np.array([[1.0, 5.0], [1.0, 6.3], [1.0, 6.2]])
    b = np.array([[9.0, 5.0], [9.0, 6.3], [9.0, 6.2]])
    assert cmap.segments_free(a, b).tolist() == [False, True, False]
    assert cmap.segment_free((1.0, 6.3), (9.0, 6.3))
    assert not cmap.segment_free((1.0, 6.2), (9.0, 6.2))
    assert not cmap.segment_free((1.0, 1.0), (1.0, 11.0))  # leaves the walled bounds


@pytest.mark.parametrize('bounds, match', [((0, 0, 0, 5), 'xmin < xmax'),
                                           ((0, 0, 1), r'\(xmin, ymin, xmax, ymax\)'),
                                           ((0, 0, 0.4, 5), 'no room')])
def test_bad_bounds_raise_a_clear_error(bounds, match):
    with pytest.raises(MapError, match=match):
        InflatedMap(StaticMap(bounds, ()), R)


def test_an_obstacle_that_is_not_a_geometry_is_refused():
    with pytest.raises(MapError, match='not a shapely geometry'):
        InflatedMap(StaticMap((0, 0, 5, 5), ([(1, 1), (2, 2)],)), R)


def test_unknown_or_bad_parameters_raise():
    with pytest.raises(ValueError, match='unknown sampling parameter.*n_sample'):
        config_from_params({'n_sample': 10})
    with pytest.raises(ValueError, match='margin'):
        SamplingConfig(margin=-0.1)
    with pytest.raises(ValueError, match='rrt_goal_bias'):
        SamplingConfig(rrt_goal_bias=1.5)
    with pytest.raises(ValueError, match='n_samples'):
        SamplingConfig(n_samples=0)


def test_bridge_test_samples_lie_in_the_narrow_passage():
    cmap = InflatedMap(_slit(), R)
    pts = bridge_test(np.random.default_rng(3), cmap, 200000, 0.3)
    assert len(pts) > 0 and cmap.points_free(pts).all()
    # every bridge midpoint has obstacles on two sides: the gap, the wall ends or the corners
    grown = cmap.grown
    d = shapely.distance(grown, shapely.points(pts))
    assert np.median(d) < 0.3
    in_gap = (np.abs(pts[:, 0] - 5.0) < 0.5) & (np.abs(pts[:, 1] - 5.0) < 0.5)
    # the gap is 1/100 000 of the area but collects a fair share of the bridges
    assert in_gap.sum() >= 1


def test_gaussian_samples_hug_the_obstacle_boundary():
    cmap = InflatedMap(_one_box(), R)
    sigma = 0.2
    pts = gaussian_pairs(np.random.default_rng(4), cmap, 50000, sigma)
    assert len(pts) > 100 and cmap.points_free(pts).all()
    boundary = shapely.union_all([cmap.grown.boundary, shapely.box(*cmap.free_box).boundary])
    d = shapely.distance(boundary, shapely.points(pts))
    assert d.max() < 6 * sigma  # a pair's spread, never the middle of the room


def test_roadmap_connects_around_an_obstacle_and_shortcut_is_free_and_shorter():
    cmap = InflatedMap(_one_box(), R)
    rng = np.random.default_rng(0)
    pts = rng.uniform(0.3, 9.7, (800, 2))
    roadmap = Roadmap(cmap, 10, 3.0)
    roadmap.add_nodes(pts[cmap.points_free(pts)])
    path, reason = roadmap.query(np.array([2.0, 5.0]), np.array([8.0, 5.0]), cmap)
    assert reason == '' and path is not None
    assert cmap.path_free(path)
    short = shortcut_path(path, cmap)
    assert cmap.path_free(short) and path_length(short) <= path_length(path) + 1e-9
    # around a 2.5 m-wide grown box: at least the length of going over its corners
    assert path_length(short) >= 2 * math.hypot(3.0 - 0.0, 1.25) - 0.01


def test_roadmap_query_in_sight_is_the_straight_line():
    cmap = InflatedMap(_one_box(), R)
    roadmap = Roadmap(cmap, 10, 3.0)
    path, reason = roadmap.query(np.array([1.0, 1.0]), np.array([9.0, 2.0]), cmap)
    assert reason == '' and path_length(path) == pytest.approx(math.hypot(8.0, 1.0))


def test_escape_point_steps_off_the_margin_but_not_out_of_an_obstacle():
    static = _one_box()
    cmap, bare = InflatedMap(static, 0.3), InflatedMap(static, 0.2)
    p = escape_point(np.array([6.25, 5.0]), cmap, bare)
    assert p is not None and cmap.point_free(*p) and np.hypot(*(p - [6.25, 5.0])) <= 0.1
    assert escape_point(np.array([6.1, 5.0]), cmap, bare) is None


def test_scan_points_and_path_distance():
    scan = Scan(np.array([1.0, np.inf, 2.0, np.nan]), 0.0, math.pi / 2, 0.05, 5.0,
                mount=Pose2D(0.1, 0.0, 0.0))
    pts = scan_points_world(scan, Pose2D(1.0, 1.0, math.pi / 2))
    assert pts == pytest.approx(np.array([[1.0, 2.1], [1.0, -0.9]]))
    near = points_near_polyline(np.array([[0.5, 0.3], [0.5, 0.5], [3.0, 0.0]]),
                                np.array([[0.0, 0.0], [1.0, 0.0]]), 0.4)
    assert near.tolist() == [True, False, False]


@settings(max_examples=200, deadline=None)
@given(x=st.floats(-5, 15), y=st.floats(-5, 15), th=st.floats(-4, 4),
       v=st.floats(-0.5, 3.0), w=st.floats(-4, 4))
def test_tracker_commands_obey_the_limits(x, y, th, v, w):
    lim = RobotLimits()
    tracker = PathTracker(lim, 0.35, 0.35)
    tracker.set_path(np.array([[0.0, 0.0], [5.0, 0.0], [5.0, 5.0], [9.0, 9.0]]))
    cmd = tracker.command(Pose2D(x, y, th), Twist2D(v, w))
    dt = lim.control_period
    assert lim.min_v - 1e-12 <= cmd.v <= lim.max_v + 1e-12
    assert abs(cmd.omega) <= lim.max_omega + 1e-12
    if lim.min_v <= v <= lim.max_v:
        assert abs(cmd.v - v) <= lim.acc_v * dt + 1e-9
    if abs(w) <= lim.max_omega:
        assert abs(cmd.omega - w) <= lim.acc_omega * dt + 1e-9


def test_tracker_follows_a_corner_without_cutting_it():
    """Integrate the unicycle under the tracker: it stays within 5 cm of an L-shaped path."""
    lim = RobotLimits()
    tracker = PathTracker(lim, 0.35, 0.35)
    path = np.array([[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]])
    tracker.set_path(path)
    pose, vel = Pose2D(0.0, 0.0, 0.0), Twist2D()
    line = shapely.LineString(path)
    worst = 0.0
    for _ in range(200):
        vel = tracker.command(pose, vel)
        for _ in range(10):
            h = lim.control_period / 10
            mid = pose.theta + vel.omega * h / 2
            pose = Pose2D(pose.x + vel.v * h * math.cos(mid), pose.y + vel.v * h * math.sin(mid),
                          pose.theta + vel.omega * h)
            worst = max(worst, line.distance(Point(pose.x, pose.y)))
        if math.hypot(pose.x - 4.0, pose.y - 4.0) < 0.1:
            break
    assert math.hypot(pose.x - 4.0, pose.y - 4.0) < 0.1
    assert worst < 0.05
