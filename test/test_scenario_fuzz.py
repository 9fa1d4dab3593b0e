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
Fuzzing the scenario loader and the message adapters with hypothesis.

The fuzzing is derandomised: the same cases every run. A hostile input gives a ScenarioError /
AdapterError or a valid result, never another exception; and the loader's caps hold (no alias
bomb is built, no count is unbounded).
"""

import copy
import math
from pathlib import Path

from geometry_msgs.msg import PoseStamped
from hypothesis import event, given, HealthCheck, settings
from hypothesis import strategies as st
from mld_nav.input_gate import coverage
from msg_adapters import AdapterError, goal_from_msg, odometry_from_msg, scan_from_msg
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from sensor_msgs.msg import LaserScan
from sim_world.scenario import load_scenario, parse_scenario, Scenario, SCENARIO_DIR, ScenarioError
from sim_world.scenario_yaml import MAX_YAML_NODES
import yaml

FUZZ = settings(max_examples=120, deadline=None, derandomize=True, database=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
BASES = {n: yaml.safe_load((SCENARIO_DIR / f'{n}.yaml').read_text())
         for n in ('convex_1', 'mix_4', 'example_annotated')}
HOSTILE = st.one_of(
    st.none(), st.booleans(), st.integers(-10**40, 10**40), st.floats(), st.text(max_size=20),
    st.sampled_from(['../../x', '', '\x00', 10**8, 1e30, -1, 0, 1e-300, [], {}, [[0, 0]] * 1500,
                     'a' * 20_000, [1e300, 1e300], [math.nan, 0]]),
    st.lists(st.floats(), max_size=4),
    st.dictionaries(st.text(max_size=6), st.integers(), max_size=3))


def _paths(node, prefix=()):
    """Every place in a YAML document: (path, value)."""
    yield prefix, node
    items = node.items() if isinstance(node, dict) else enumerate(node) \
        if isinstance(node, list) else ()
    for key, child in items:
        yield from _paths(child, prefix + (key,))


def _mutate(doc, path, op, value):
    if not path:
        return value if op == 'replace' else doc
    parent = doc
    for key in path[:-1]:
        parent = parent[key]
    key = path[-1]
    if op == 'replace':
        parent[key] = value
    elif op == 'delete':
        del parent[key]
    elif op == 'unknown' and isinstance(parent, dict):
        parent[f'extra_{len(parent)}'] = value
    elif isinstance(parent, list):
        parent.extend(copy.deepcopy([parent[key]] * 3))  # duplicate an item
    return doc


def loads_or_refuses(text: str):
    """Check the loader's contract: a Scenario or a ScenarioError naming the place."""
    try:
        sc = parse_scenario(text, source='fuzz.yaml')
    except ScenarioError as exc:
        assert str(exc).startswith('fuzz.yaml: ') and len(str(exc)) < 2000
        event('refused')
        return None
    assert isinstance(sc, Scenario)
    event('loaded')
    return sc


@settings(FUZZ, max_examples=300)
@given(base=st.sampled_from(sorted(BASES)), data=st.data())
def test_mutated_scenarios_load_or_are_refused_with_file_and_field(base, data):
    doc = yaml.safe_load(yaml.safe_dump(BASES[base]))
    for _ in range(data.draw(st.integers(1, 3))):
        places = list(_paths(doc))
        path, _ = places[data.draw(st.integers(0, len(places) - 1))]
        op = data.draw(st.sampled_from(['replace', 'replace', 'delete', 'unknown', 'duplicate']))
        doc = _mutate(doc, path, op, copy.deepcopy(data.draw(HOSTILE)))
    sc = loads_or_refuses(yaml.safe_dump(doc, allow_unicode=True))
    if sc is not None and sc.randomisation.max_attempts <= 200:
        try:
            spec = sc.instantiate(0)
        except ScenarioError:
            return
        assert spec.lidar.beams <= 10_000 and spec.time_limit <= 1e6


def alias_bomb(depth: int, fan: int, where: str) -> str:
    lines = ['a0: &a0 [x]'] + [f'a{i}: &a{i} [{", ".join([f"*a{i - 1}"] * fan)}]'
                               for i in range(1, depth + 1)]
    return '\n'.join(lines + [f'{where}: *a{depth}'])


@FUZZ
@given(depth=st.integers(1, 12), fan=st.integers(2, 12),
       where=st.sampled_from(['name', 'description', 'bounds']))
def test_alias_bombs_are_refused_before_they_are_built(depth, fan, where):
    text = alias_bomb(depth, fan, where)
    with pytest.raises(ScenarioError) as err:
        parse_scenario(text, 'bomb.yaml')
    if fan ** depth > MAX_YAML_NODES:  # refused for its size, whatever else is wrong
        assert 'alias' in str(err.value) and len(str(err.value)) < 300


@FUZZ
@given(raw=st.one_of(
    st.binary(max_size=400),
    st.builds(lambda k, junk: (SCENARIO_DIR / 'convex_1.yaml').read_bytes()[:k] + junk,
              st.integers(0, 3476), st.binary(min_size=1, max_size=20)),
    st.builds(lambda n: b'[' * n + b']' * n, st.integers(1, 5000)),
    st.builds(lambda n: b'description: ' + b'x' * n, st.sampled_from([10, 2_000_000]))))
def test_raw_bytes_give_a_scenario_error_never_a_traceback(raw, tmp_path_factory):
    path = tmp_path_factory.mktemp('raw') / 'raw.yaml'
    path.write_bytes(raw)
    with pytest.raises(ScenarioError, match=r'raw\.yaml: '):
        load_scenario(path)


def _scan(ranges, a_min, a_inc, r_min, r_max):
    msg = LaserScan()
    try:
        msg.angle_min, msg.angle_increment = a_min, a_inc
        msg.angle_max = a_min + a_inc * (len(ranges) - 1) if math.isfinite(a_min + a_inc) \
            else a_min
        msg.range_min, msg.range_max = r_min, r_max
        msg.ranges = np.asarray(ranges, dtype=np.float32)
    except (AssertionError, ValueError, OverflowError):
        return None  # a value the message type itself cannot hold
    return msg


FLOAT32 = st.floats(width=32)


@FUZZ
@given(ranges=st.lists(FLOAT32, max_size=400), a_min=FLOAT32, a_inc=FLOAT32,
       r_min=FLOAT32, r_max=FLOAT32)
def test_laser_scans_convert_or_raise_adapter_error(ranges, a_min, a_inc, r_min, r_max):
    msg = _scan(ranges, a_min, a_inc, r_min, r_max)
    if msg is None:
        return
    try:
        scan = scan_from_msg(msg)
    except AdapterError:
        return
    cov = coverage(scan)
    assert cov.returns + cov.free + cov.unknown == len(ranges) > 0
    finite = scan.ranges[np.isfinite(scan.ranges)]
    assert np.all((finite >= scan.range_min) & (finite <= scan.range_max))  # REP-117 cleaned


@FUZZ
@given(values=st.lists(st.floats(), min_size=9, max_size=9), frame=st.sampled_from(
    ['odom', 'map', '']))
def test_odometry_and_goals_convert_or_raise_adapter_error(values, frame):
    odom, goal = Odometry(), PoseStamped()
    p, q = odom.pose.pose.position, odom.pose.pose.orientation
    p.x, p.y, q.x, q.y, q.z, q.w = values[:6]
    odom.twist.twist.linear.x, odom.twist.twist.angular.z = values[6:8]
    odom.header.frame_id = goal.header.frame_id = frame
    goal.pose.position.x, goal.pose.position.y = values[7:9]
    try:
        pose, vel, _ = odometry_from_msg(odom, 'odom')
        assert all(math.isfinite(v) for v in (pose.x, pose.y, pose.theta, vel.v, vel.omega))
    except AdapterError:
        pass
    try:
        g = goal_from_msg(goal, 0.2, ('odom',))
        assert math.isfinite(g.x) and math.isfinite(g.y)
    except AdapterError:
        pass


def test_the_shipped_scenarios_are_within_the_caps():
    for path in sorted(Path(SCENARIO_DIR).glob('*.yaml')):
        assert isinstance(load_scenario(path), Scenario)
