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

"""`mld_paper`, the MLD of the paper as written: its equations against analytic values."""

import math

from mld_nav.harness import run_episode
from mld_nav.mld.paper import (next_positions, off_trajectories, PaperMLDPlanner,
                               predict_trajectories, split_obstacles, two_sample_velocity,
                               way_clear)
from mld_nav.planner_base import make_planner, planner_names, RobotLimits
from mld_nav.types import Goal, Pose2D, Scan, Status, Twist2D
import numpy as np
import pytest
from sim_world.scenario import load_scenario

LIMITS = RobotLimits()
N_BEAMS = 720


def disc_scan(discs, range_max=10.0):
    """Return a 360 deg scan from the origin (robot there, heading 0) of discs (x, y, r)."""
    a = -math.pi + (np.arange(N_BEAMS) + 0.5) * 2.0 * math.pi / N_BEAMS
    u = np.column_stack((np.cos(a), np.sin(a)))
    ranges = np.full(N_BEAMS, np.inf)
    for x, y, r in discs:
        b = u @ np.array([x, y])
        disc = b * b - (x * x + y * y - r * r)
        hit = (disc >= 0.0) & (b > 0.0)
        ranges = np.where(hit, np.minimum(ranges, b - np.sqrt(np.where(hit, disc, 0.0))),
                          ranges)
    return Scan(ranges, -math.pi + math.pi / N_BEAMS, 2.0 * math.pi / N_BEAMS, 0.05, range_max)


def test_mld_paper_is_registered_and_rejects_unknown_or_bad_parameters():
    assert 'mld_paper' in planner_names()
    assert isinstance(make_planner('mld_paper', LIMITS), PaperMLDPlanner)
    with pytest.raises(ValueError, match='unknown parameter.*tracker_gain'):
        make_planner('mld_paper', LIMITS, tracker_gain=1.0)
    with pytest.raises(ValueError, match='circle_ratios'):
        make_planner('mld_paper', LIMITS, circle_ratios=[0.6, 0.4, 0.8])


def test_obstacles_are_split_at_gaps_and_joined_across_the_seam():
    xy = np.array([[0.0, 0.0], [0.1, 0.0], [2.0, 0.0], [2.1, 0.0], [0.0, 0.05]])
    obs = split_obstacles(xy, 0.3)
    assert obs.centroid.shape == (2, 2)  # the last point closes the first obstacle
    assert obs.label.tolist() == [0, 0, 1, 1, 0]
    assert obs.centroid[1] == pytest.approx([2.05, 0.0])
    assert obs.radius[1] == pytest.approx(0.05)


def test_velocity_is_the_difference_of_two_positions_over_the_sample_time():
    before = split_obstacles(np.array([[2.0, 1.0], [2.0, 1.1]]), 0.3)
    now = split_obstacles(np.array([[1.9, 1.0], [1.9, 1.1]]), 0.3)
    vel, found = two_sample_velocity(before, now, 0.1, 0.5)
    assert found.tolist() == [True]
    assert vel[0] == pytest.approx([-1.0, 0.0])
    vel, found = two_sample_velocity(before, now, 0.1, 0.05)  # farther than it can go
    assert found.tolist() == [False] and vel[0].tolist() == [0.0, 0.0]


def test_trajectories_extrapolate_the_velocity_and_eq16_keeps_next_positions_off_them():
    future = predict_trajectories(np.array([[2.0, 0.0]]), np.array([[-1.0, 0.0]]), 0.1, 0.5)
    assert future.shape == (1, 5, 2)
    assert future[0, -1] == pytest.approx([1.5, 0.0])
    ends = next_positions(np.zeros(2), np.array([0.0, math.pi / 2]), np.array([1.6, 1.0]))
    assert ends == pytest.approx(np.array([[1.6, 0.0], [0.0, 1.0]]))
    assert off_trajectories(ends, future, np.array([0.3])).tolist() == [False, True]


def test_a_way_keeps_its_distance_and_a_robot_near_a_wall_may_leave_it():
    wall = np.array([[0.5, 0.25], [1.0, 0.25]])
    ends = np.array([[1.0, 0.0]])
    assert way_clear(np.zeros(2), ends, wall, 0.2).tolist() == [True]
    assert way_clear(np.zeros(2), ends, wall, 0.3).tolist() == [False]
    near = np.array([[0.0, 0.2]])  # nearer than keep already
    away = np.array([[0.0, -1.0], [1.0, 0.0], [0.0, 1.0]])
    assert way_clear(np.zeros(2), away, near, 0.3).tolist() == [True, True, False]


def step_twice(planner, first, second, dt=0.1):
    planner.reset(Goal(5.0, 0.0, 0.2))
    planner.step(first, Pose2D(), Twist2D(), 0.0)
    return planner.step(second, Pose2D(), Twist2D(), dt)


def test_the_sensing_circles_call_an_unmoved_scene_static():
    p = PaperMLDPlanner(LIMITS)
    d = step_twice(p, disc_scan([(1.2, 0.6, 0.2)]), disc_scan([(1.2, 0.6, 0.2)]))
    assert d.status is Status.RUNNING
    assert d.debug.tracks and not any(o.dynamic for o in d.debug.tracks)


def test_an_approaching_obstacle_is_dynamic_with_its_two_sample_velocity_and_is_avoided():
    p = PaperMLDPlanner(LIMITS)
    c, s = math.cos(0.35), math.sin(0.35)
    d = step_twice(p, disc_scan([(1.5 * c, 1.5 * s, 0.2)]), disc_scan([(1.2 * c, 1.2 * s, 0.2)]),
                   dt=0.2)
    moving = [o for o in d.debug.tracks if o.dynamic]
    assert len(moving) == 1
    # the centroid of the side seen moves with the disc: 0.3 m in 0.2 s toward the robot
    assert (moving[0].vx, moving[0].vy) == pytest.approx((-1.5 * c, -1.5 * s), abs=0.05)
    assert d.debug.mode == 'priority'  # the goal step lies on its predicted trajectory
    heading = d.debug.chosen_heading
    step = LIMITS.max_v * LIMITS.control_period + LIMITS.max_v ** 2 / (2 * LIMITS.acc_v)
    end = np.array([math.cos(heading), math.sin(heading)]) * step
    pred = np.array([q[1:] for q in moving[0].predicted])
    assert np.hypot(*(pred - end).T).min() >= moving[0].radius + LIMITS.radius


def test_no_new_position_is_a_reported_failure_with_the_robot_stopped():
    ring = [(0.3 * math.cos(a), 0.3 * math.sin(a), 0.05) for a in np.arange(0, 2 * math.pi, 0.3)]
    p = PaperMLDPlanner(LIMITS)
    d = step_twice(p, disc_scan(ring), disc_scan(ring))
    assert d.status is Status.FAILED and 'no new position' in d.reason
    assert (d.cmd.v, d.cmd.omega) == (0.0, 0.0)


def test_bad_input_stops_the_robot_and_the_next_good_scan_resumes():
    p = PaperMLDPlanner(LIMITS)
    d = p.step(disc_scan([]), Pose2D(), Twist2D(), 0.0)
    assert d.status is Status.FAILED and 'no goal' in d.reason  # before reset
    p.reset(Goal(5.0, 0.0, 0.2))
    d = p.step(disc_scan([]), Pose2D(float('nan'), 0.0, 0.0), Twist2D(), 0.0)
    assert d.status is Status.RUNNING and (d.cmd.v, d.cmd.omega) == (0.0, 0.0)
    empty = Scan(np.zeros(0), 0.0, 0.01, 0.05, 10.0)
    d = p.step(empty, Pose2D(), Twist2D(), 0.1)
    assert d.status is Status.RUNNING and (d.cmd.v, d.cmd.omega) == (0.0, 0.0)
    d = p.step(disc_scan([]), Pose2D(), Twist2D(), 0.2)
    assert d.status is Status.RUNNING and d.cmd.v > 0.0 and d.debug.mode == 'goal_seeking'


@pytest.mark.parametrize('name, optimal', [('convex_1', 13.12), ('maze_4', 8.88)])
def test_a_paper_world_is_crossed_without_collision_in_the_simulated_world(name, optimal):
    m = run_episode(load_scenario(name).instantiate(0, dynamic=True), 'mld_paper').metrics
    assert m.success, m.reason
    assert m.collisions == 0 and m.min_clearance > 0.0
    assert m.path_length < 1.1 * optimal  # the paper's Table 1 optimum
