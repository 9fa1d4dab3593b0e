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

"""The baselines in the simulated world: outcomes judged on the ground truth."""

from mld_nav.harness import run_episode
import pytest
from sim_world.scenario import parse_scenario

END_STATES = ('reached', 'collision', 'timeout', 'stuck', 'planner_failed')

BLOCK = """
name: block
category: custom
bounds: [0, 0, 10, 6]
start: {x: 1, y: 3, theta_deg: 0}
goal: {x: 9, y: 3, tolerance: 0.3}
time_limit: 40
static_obstacles:
  - {type: rectangle, center: [5, 3.2], width: 1.0, height: 1.6}
"""

# a cup open toward the robot: the classic local minimum of goal-greedy planners
CUP = """
name: cup
category: custom
bounds: [0, 0, 12, 10]
start: {x: 1.5, y: 5, theta_deg: 0}
goal: {x: 10.5, y: 5, tolerance: 0.3}
time_limit: 90
static_obstacles:
  - {type: rectangle, center: [6.5, 5], width: 0.3, height: 4.0}
  - {type: rectangle, center: [5.25, 6.85], width: 2.5, height: 0.3}
  - {type: rectangle, center: [5.25, 3.15], width: 2.5, height: 0.3}
"""

# a ball rolling head-on at the robot along its straight line to the goal
HEAD_ON = """
name: head_on
category: custom
bounds: [0, 0, 12, 6]
start: {x: 1, y: 3, theta_deg: 0}
goal: {x: 11, y: 3, tolerance: 0.3}
time_limit: 40
dynamic_obstacles:
  - name: ball
    shape: {type: circle, radius: 0.35, segments: 16}
    position: [8, 3]
    motion: {kind: bounce, speed: 1.0, heading_deg: 180}
"""


def run(text, planner, seed=0, dynamic=True):
    return run_episode(parse_scenario(text).instantiate(seed, dynamic=dynamic), planner).metrics


@pytest.mark.parametrize('planner', ['bug2', 'vfh', 'vo'])
def test_goal_behind_a_block_is_reached_without_collision(planner):
    m = run(BLOCK, planner)
    assert m.success, m.reason
    assert m.collisions == 0 and m.min_clearance > 0.0
    assert m.path_length < 1.5 * 8.0


def test_dwa_brakes_in_front_of_a_block_instead_of_hitting_it():
    m = run(BLOCK, 'dwa')
    assert m.reason in END_STATES
    assert m.collisions == 0 and m.min_clearance > 0.05


def test_bug2_leaves_a_cup_by_following_its_boundary():
    m = run(CUP, 'bug2')
    assert m.success, m.reason
    assert m.collisions == 0


def test_velocity_obstacles_dodge_a_head_on_ball_using_the_tracked_velocity():
    m = run(HEAD_ON, 'vo')
    assert m.success, m.reason
    assert m.collisions == 0 and m.min_clearance > 0.05


def test_frozen_ball_is_passed_by_every_scan_based_baseline():
    for planner in ('bug2', 'vfh', 'vo'):
        m = run(HEAD_ON, planner, dynamic=False)
        assert m.success and m.collisions == 0, (planner, m.reason)
