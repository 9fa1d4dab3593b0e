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

"""Scenario files: every kind of bad input is a ScenarioError naming the file, field and reason."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from sim_world.scenario import load_scenario, parse_scenario, scenario_path, ScenarioError
import yaml

BASE = {
    'name': 'tiny', 'category': 'custom', 'bounds': [0, 0, 10, 10],
    'start': {'x': 1.0, 'y': 1.0}, 'goal': {'x': 9.0, 'y': 9.0}, 'time_limit': 60,
    'static_obstacles': [
        {'type': 'circle', 'center': [5.0, 5.0], 'radius': 0.5},
        {'type': 'rectangle', 'center': [3.0, 7.0], 'width': 1.0, 'height': 0.5},
        {'type': 'polygon', 'points': [[7, 2], [8, 2], [8, 3]]},
    ],
    'dynamic_obstacles': [
        {'name': 'a', 'shape': {'type': 'circle', 'radius': 0.2}, 'position': [5.0, 8.0],
         'motion': {'kind': 'bounce', 'speed': 0.5}},
        {'name': 'b', 'shape': {'type': 'circle', 'radius': 0.2}, 'position': [8.0, 5.0],
         'motion': {'kind': 'random_walk', 'speed': 0.5}},
        {'name': 'c', 'shape': {'type': 'rectangle', 'width': 0.3, 'height': 0.3},
         'motion': {'kind': 'patrol', 'speed': 0.5, 'waypoints': [[2, 4], [2, 6]]}},
    ],
}


def parse(d: dict, source: str = 'convex_1.yaml'):
    return parse_scenario(yaml.safe_dump(d), source)


def changed(path: str, value):
    """Copy BASE with the dotted/indexed field `path` set to value (None deletes it)."""
    d = copy.deepcopy(BASE)
    keys = [int(k) if k.isdigit() else k for k in path.replace('[', '.').replace(']', '')
            .split('.')]
    node = d
    for k in keys[:-1]:
        node = node.setdefault(k, {}) if isinstance(node, dict) else node[k]
    if value is None:
        del node[keys[-1]]
    else:
        node[keys[-1]] = value
    return d


def test_base_is_valid():
    sc = parse(BASE)
    assert sc.name == 'tiny' and len(sc.static) == 3 and len(sc.dynamic) == 3


def test_message_names_file_field_and_reason():
    d = changed('dynamic_obstacles[2].motion.speed', -1)
    with pytest.raises(ScenarioError, match=r'^convex_1\.yaml: dynamic_obstacles\[2\]\.motion'
                       r'\.speed: must be >= 0, got -1$'):
        parse(d)


def test_malformed_yaml():
    with pytest.raises(ScenarioError, match=r'bad\.yaml: malformed YAML: line 3, column 1: '
                       r"(did not find )?expected ',' or ']'"):  # libyaml's words, or PyYAML's
        parse_scenario('name: x\nbounds: [0, 0, 1\n', 'bad.yaml')


def test_duplicate_keys_are_errors_not_silently_the_last():
    text = 'name: a\ncategory: custom\nname: b\n'
    with pytest.raises(ScenarioError, match=r'dup\.yaml: malformed YAML: line 3, column 1: '
                       r"duplicate key 'name'"):
        parse_scenario(text, 'dup.yaml')


def test_top_level_must_be_mapping():
    with pytest.raises(ScenarioError, match=r'x\.yaml: <top level>: must be a mapping'):
        parse_scenario('- 1\n- 2\n', 'x.yaml')


@pytest.mark.parametrize('path, value, match', [
    ('colour', 'red', r'colour: unknown field'),
    ('static_obstacles[0].colour', 'red', r'static_obstacles\[0\]\.colour: unknown field'),
    ('dynamic_obstacles[1].motion.waypoints', [[1, 1], [2, 2]],
     r'dynamic_obstacles\[1\]\.motion\.waypoints: unknown field'),
    ('robot.max_speed', 1.0, r'robot\.max_speed: unknown field \(allowed here: acc_omega'),
    ('randomisation', {'static': {'xyz': 1}}, r'randomisation\.static\.xyz: unknown field'),
])
def test_unknown_fields_are_errors(path, value, match):
    with pytest.raises(ScenarioError, match=match):
        parse(changed(path, value))


@pytest.mark.parametrize('path, value, match', [
    ('time_limit', 'soon', r'time_limit: must be a number, got \'soon\''),
    ('time_limit', True, r'time_limit: must be a number, got True'),
    ('bounds', [0, 0, 10], r'bounds: must be \[xmin, ymin, xmax, ymax\]'),
    ('bounds', [0, 0, -1, 10], r'bounds: must have xmin < xmax'),
    ('start', [1, 1], r'start: must be a mapping'),
    ('static_obstacles[0].center', [1, 'a'], r'static_obstacles\[0\]\.center: must be a point'),
    ('static_obstacles[0].segments', 7.5, r'segments: must be an integer'),
    ('static_obstacles[0].type', 'blob', r'static_obstacles\[0\]\.type: must be one of'),
    ('category', 'cave', r'category: must be one of convex, concave'),
    ('lidar', {'beams': 0}, r'lidar\.beams: must be >= 1, got 0'),
    ('lidar', {'range_min': 5, 'range_max': 4}, r'lidar\.range_max: must be > range_min'),
    ('dynamic_obstacles[0].motion.kind', 'teleport', r'motion\.kind: must be one of bounce'),
    ('dynamic_obstacles[0].motion.speed', [1.0, 0.5], r'range must have lo <= hi'),
    ('name', None, r'name: missing required field'),
    ('time_limit', math.nan, r'time_limit: must be finite'),
])
def test_wrong_types_and_values(path, value, match):
    with pytest.raises(ScenarioError, match=match):
        parse(changed(path, value))


@pytest.mark.parametrize('path, value, match', [
    ('static_obstacles[0].radius', -0.5, r'static_obstacles\[0\]\.radius: must be > 0, got -0\.5'),
    ('static_obstacles[1].width', 0, r'static_obstacles\[1\]\.width: must be > 0, got 0'),
    ('dynamic_obstacles[0].shape.radius', -1, r'dynamic_obstacles\[0\]\.shape\.radius: must be'),
    ('robot.side', -0.3, r'robot\.side: must be > 0'),
    ('dynamic_obstacles[0].motion.speed', -1.0, r'motion\.speed: must be >= 0, got -1'),
    ('time_limit', -5, r'time_limit: must be > 0, got -5'),
    ('goal', {'x': 9, 'y': 9, 'tolerance': 0}, r'goal\.tolerance: must be > 0'),
])
def test_negative_sizes_and_speeds(path, value, match):
    with pytest.raises(ScenarioError, match=match):
        parse(changed(path, value))


def test_self_intersecting_polygon():
    bowtie = [[6, 1], [8, 3], [8, 1], [6, 3]]
    with pytest.raises(ScenarioError, match=r'static_obstacles\[2\]\.points: must form a simple '
                       r'polygon .*Self-intersection'):
        parse(changed('static_obstacles[2].points', bowtie))


def test_u_trap_arms_thicker_than_the_opening():
    u = {'type': 'u_trap', 'center': [5, 2], 'width': 1.0, 'depth': 1.0, 'thickness': 0.6}
    with pytest.raises(ScenarioError, match=r'static_obstacles\[3\]\.thickness: must be < width'):
        parse(changed('static_obstacles', BASE['static_obstacles'] + [u]))


@pytest.mark.parametrize('path, value, match', [
    ('start', {'x': 5.0, 'y': 5.0}, r'start: \(5, 5\) is inside or within circumradius 0\.212 m'
     r' \+ margin 0\.1 m of static_obstacles\[0\] \(distance 0\.000 m\)'),
    ('goal', {'x': 5.0, 'y': 5.55}, r'goal: .* of static_obstacles\[0\] \(distance 0\.05'),
    ('start', {'x': -1.0, 'y': 1.0}, r'start: \(-1, 1\) is outside the bounds'),
    ('goal', {'x': 9.0, 'y': 9.85}, r'goal: \(9, 9\.85\) is outside the bounds or within'),
])
def test_start_or_goal_not_free(path, value, match):
    with pytest.raises(ScenarioError, match=match):
        parse(changed(path, value))


def test_goal_no_path_can_reach():
    # a wall across the world with a 0.35 m slot: narrower than the robot's 0.42 m circumcircle
    walls = [{'type': 'wall', 'from': [0, 5], 'to': [4.825, 5]},
             {'type': 'wall', 'from': [5.175, 5], 'to': [10, 5]}]
    with pytest.raises(ScenarioError, match=r'convex_1\.yaml: goal: unreachable: no collision-'
                       r'free path from the start'):
        parse(dict(changed('static_obstacles', walls), dynamic_obstacles=[]))
    walls[1]['from'] = [5.6, 5]  # a 0.775 m passage is wide enough
    assert parse(dict(changed('static_obstacles', walls), dynamic_obstacles=[])).goal == (9, 9)


@pytest.mark.parametrize('motion, match', [
    ({'kind': 'keyframes', 'keyframes': [[0, 2, 2], [2, 3, 3], [1, 2, 3]]},
     r'motion\.keyframes\[2\]: t must increase strictly, got 1 after 2'),
    ({'kind': 'keyframes', 'keyframes': [[1, 2, 2], [2, 3, 3], [3, 2, 3]]},
     r'motion\.keyframes\[0\]: t must be 0, got 1'),
    ({'kind': 'keyframes', 'keyframes': [[0, 2, 2], [2, 3, 3], [4, 2, 3]], 'period': 3},
     r'motion\.period: must be > the last keyframe time 4'),
    ({'kind': 'keyframes', 'keyframes': [[0, 2, 2], [2, 3]]}, r'must be a list of at least 3'),
    ({'kind': 'patrol', 'waypoints': [[2, 2]]},
     r'motion\.waypoints: must be a list of at least 2'),
])
def test_bad_motions(motion, match):
    d = changed('dynamic_obstacles[0].motion', motion)
    del d['dynamic_obstacles'][0]['position']
    with pytest.raises(ScenarioError, match=match):
        parse(d)


def test_position_rules():
    with pytest.raises(ScenarioError, match=r'dynamic_obstacles\[2\]\.position: not used for '
                       r'motion kind patrol'):
        parse(changed('dynamic_obstacles[2].position', [1, 1]))
    with pytest.raises(ScenarioError, match=r'dynamic_obstacles\[0\]\.position: missing'):
        parse(changed('dynamic_obstacles[0].position', None))
    with pytest.raises(ScenarioError, match=r'dynamic_obstacles\[0\]\.position: the obstacle at '
                       r'\[9\.9, 5\.0\] does not fit inside the bounds'):
        parse(changed('dynamic_obstacles[0].position', [9.9, 5.0]))


def test_patrol_through_a_static_obstacle():
    d = changed('dynamic_obstacles[2].motion.waypoints', [[4, 5], [6, 5]])
    with pytest.raises(ScenarioError, match=r'dynamic_obstacles\[2\]\.motion\.waypoints: the '
                       r'path of c runs through static_obstacles\[0\]'):
        parse(d)


def test_randomisation_ranges_checked():
    with pytest.raises(ScenarioError, match=r'randomisation\.extra_static\.count: must be whole'):
        parse(changed('randomisation', {'extra_static': {
            'count': [1.5, 2], 'shapes': [{'type': 'circle', 'radius': 0.2}]}}))
    with pytest.raises(ScenarioError, match=r'randomisation\.extra_dynamic\.motions\[0\]: must '
                       r'be bounce or random_walk'):
        parse(changed('randomisation', {'extra_dynamic': {
            'count': 1, 'motions': ['patrol'], 'shapes': [{'type': 'circle', 'radius': 0.2}]}}))
    with pytest.raises(ScenarioError, match=r'randomisation\.dynamic\.speed: must be >= 0'):
        parse(changed('randomisation', {'dynamic': {'speed': [-0.2, 2.5]}}))


def test_movers_faster_than_the_robot_load():
    """The paper bounds obstacle speeds by the robot's; the format does not (2.5x here)."""
    sc = parse(changed('dynamic_obstacles[0].motion.speed', 5.0))
    assert sc.dynamic[0].motion['speed'] == 5.0 >= 2.5 * sc.robot.max_v
    sc = parse(changed('randomisation', {'dynamic': {'speed': [3.0, 4.0]}}))
    assert sc.randomisation.dynamic_speed == (3.0, 4.0)


def test_a_template_that_draws_an_impossible_shape():
    u = {'type': 'u_trap', 'width': [0.5, 0.6], 'depth': 1.0, 'thickness': 0.4}
    sc = parse(changed('randomisation', {'extra_static': {'count': 1, 'shapes': [u]}}))
    with pytest.raises(ScenarioError, match=r'convex_1\.yaml: randomisation\.extra_static\.shapes'
                       r'\[0\]\.thickness: must be < width/2 .*drawn from the ranges'):
        sc.instantiate(0)


def test_exhausted_rejection_sampling_is_a_clear_error():
    d = changed('dynamic_obstacles[0].position', [1.8, 1.8])  # on top of the start, never moved
    sc = parse(dict(d, randomisation={'max_attempts': 5}))
    with pytest.raises(ScenarioError, match=r'convex_1\.yaml: randomisation: no valid world for '
                       r'seed 4 in 5 attempts; last: a: starts within keep_clear 1\.5 m of the '
                       r'start'):
        sc.instantiate(4)


@pytest.mark.parametrize('seed', [-1, 1.5, 'zero', True])
def test_bad_seed(seed):
    with pytest.raises(ScenarioError, match=r'seed: must be an integer >= 0'):
        parse(BASE).instantiate(seed)


def test_unknown_scenario_name_and_missing_file(tmp_path):
    with pytest.raises(ScenarioError, match=r'no_such_world: no such scenario .*convex_1'):
        scenario_path('no_such_world')
    with pytest.raises(ScenarioError, match=r'missing\.yaml: cannot read'):
        load_scenario(tmp_path / 'missing.yaml')


def test_robot_footprints_from_the_file():
    circle = parse(changed('robot', {'footprint': {'type': 'circle', 'radius': 0.105}})).robot
    assert (circle.footprint, circle.radius, circle.circumradius) == ('circle', 0.105, 0.105)
    rect = parse(changed('robot', {'footprint': {'type': 'rectangle', 'length': 0.6,
                                                 'width': 0.4, 'offset': [0.2, 0.0]}})).robot
    assert rect.footprint == 'polygon'
    assert np.allclose(sorted(rect.points), sorted([(0.5, 0.2), (-0.1, 0.2), (-0.1, -0.2),
                                                    (0.5, -0.2)]), atol=1e-12)
    assert rect.circumradius == pytest.approx(math.hypot(0.5, 0.2))
    square = parse(changed('robot', {'footprint': {'type': 'square', 'side': 0.2}})).robot
    assert (square.footprint, square.side) == ('square', 0.2)


@pytest.mark.parametrize('robot, match', [
    ({'side': 0.3, 'footprint': {'type': 'circle', 'radius': 0.1}},
     r'robot\.footprint: robot\.side is for the square footprint'),
    ({'footprint': {'type': 'blob'}}, r'robot\.footprint\.type: must be one of square, circle'),
    ({'footprint': {'type': 'circle'}}, r'robot\.footprint\.radius: missing required field'),
    ({'footprint': {'type': 'polygon', 'points': [[0, 0], [1, 1], [1, 0], [0, 1]]}},
     r'robot\.footprint\.points: must be a simple polygon'),
    ({'control_delay': -0.1}, r'robot\.control_delay: must be >= 0'),
    ({'actuator_lag': math.inf}, r'robot\.actuator_lag: must be finite'),
])
def test_bad_robot_footprints_and_bases(robot, match):
    with pytest.raises(ScenarioError, match=match):
        parse(changed('robot', robot))


@pytest.mark.parametrize('path, value, match', [
    ('lidar', {'latency': -0.05}, r'lidar\.latency: must be >= 0'),
    ('lidar', {'spurious': 1.5}, r'lidar\.spurious: must be <= 1'),
    ('odometry', {'v_scale': 0.8}, r'odometry\.v_scale: must be <= 0\.5'),
    ('odometry', {'omega_noise': -1}, r'odometry\.omega_noise: must be >= 0'),
    ('odometry', {'drift': 0.01}, r'odometry\.drift: unknown field'),
    ('control_rate', -10, r'control_rate: must be >= 0'),
])
def test_bad_sensor_and_odometry_fields(path, value, match):
    with pytest.raises(ScenarioError, match=match):
        parse(changed(path, value))


def test_sensor_odometry_and_rate_fields_reach_the_world():
    d = changed('lidar', {'latency': 0.05, 'spurious': 0.01})
    d['odometry'] = {'v_scale': 0.01, 'omega_noise': 0.02}
    d['control_rate'] = 20
    spec = parse(d).instantiate(0)
    assert (spec.lidar.latency, spec.lidar.spurious) == (0.05, 0.01)
    assert (spec.odometry.v_scale, spec.odometry.omega_noise) == (0.01, 0.02)
    assert spec.control_period == pytest.approx(0.05)
