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

"""Closed loop through DDS: sim_world + planner + recorder, against the headless harness."""

import json
import math
import os

from mld_nav.harness import run_episode
from mld_nav.nodes.bringup import run_scenario
import pytest
from rosbags.highlevel import AnyReader
from sim_world.scenario import load_scenario

pytestmark = pytest.mark.ros

NS = f'/h4l{os.getpid()}'  # our own topics, even if another test run shares the domain
SCENARIOS = ['convex_1', 'mix_1']  # concave_1: see docs/ros.md (MLD is chaotic there)
STAMPED_TOPICS = ('/clock', '/sim/ground_truth', '/sim/safety', '/sim/obstacles', '/odom',
                  '/scan', '/planner_markers')


@pytest.mark.parametrize('scenario', SCENARIOS)
def test_mld_through_ros_reaches_the_goal_like_the_headless_harness(tmp_path, scenario):
    m = run_scenario(scenario, 0, tmp_path, picture=scenario == SCENARIOS[0], namespace=NS)
    assert (m.success, m.reason, m.collisions) == (True, 'reached', 0)
    assert m.min_clearance > 0.0
    ref = run_episode(load_scenario(scenario).instantiate(0), 'mld').metrics
    assert ref.success
    assert m.path_length == pytest.approx(ref.path_length, rel=0.01)
    assert m.arrival_time == pytest.approx(ref.arrival_time, abs=0.2 + 1e-9)
    assert m.optimal_length > 0 and m.optimality == pytest.approx(
        m.optimal_length / m.path_length)
    saved = json.loads((tmp_path / 'metrics.json').read_text())
    assert saved['path_length'] == m.path_length and saved['scenario'] == scenario
    rows = (tmp_path / 'metrics.csv').read_text().splitlines()
    assert len(rows) == 2 and rows[0].startswith('scenario,category,planner,seed')
    if scenario == SCENARIOS[0]:
        assert (tmp_path / 'trajectory.png').stat().st_size > 10_000
    check_bag(tmp_path / 'bag', samples=m.steps + 1)


def stamp_of(topic, msg):
    """Return the sim time [ns] a recorded message belongs to."""
    if topic == '/clock':
        stamp = msg.clock
    elif topic == '/sim/safety':
        return round(msg.data[0] * 1e9)
    elif topic in ('/sim/obstacles', '/planner_markers'):
        stamp = msg.markers[0].header.stamp
    else:
        stamp = msg.header.stamp
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def check_bag(path, samples):
    """Topics, types and counts of a lock-step run's bag, read without ROS."""
    stamps = {}
    with AnyReader([path]) as reader:
        topics = {c.topic.removeprefix(NS): (c.msgtype, c.msgcount) for c in reader.connections}
        for c, _, raw in reader.messages():
            msg = reader.deserialize(raw, c.msgtype)
            topic = c.topic.removeprefix(NS)
            if topic == '/scan' and topic not in stamps:
                first_scan = msg
            if topic in STAMPED_TOPICS:
                stamps.setdefault(topic, set()).add(stamp_of(topic, msg))
    assert topics['/scan'][0] == 'sensor_msgs/msg/LaserScan'
    assert topics['/odom'][0] == topics['/sim/ground_truth'][0] == 'nav_msgs/msg/Odometry'
    assert topics['/cmd_vel'][0] == 'geometry_msgs/msg/Twist'
    assert topics['/goal_pose'] == ('geometry_msgs/msg/PoseStamped', 1)
    assert topics['/planner_status'][0] == 'diagnostic_msgs/msg/DiagnosticArray'
    assert topics['/sim/safety'][0] == 'std_msgs/msg/Float64MultiArray'
    assert topics['/sim/obstacles'][0] == 'visualization_msgs/msg/MarkerArray'
    # one message per observation (a re-sent observation repeats a stamp, never adds one)
    for topic in STAMPED_TOPICS:
        assert len(stamps[topic]) == samples, topic
    assert stamps['/scan'] == stamps['/sim/ground_truth'] == stamps['/planner_markers']
    assert topics['/cmd_vel'][1] == samples  # the planner answers each observation once
    assert first_scan.header.frame_id == 'base_scan' and len(first_scan.ranges) == 360
    meta = (path / 'metadata.yaml').read_text()
    assert 'storage_identifier: mcap' in meta and 'offered_qos_profiles' in meta
    assert 'reliability: best_effort' in meta  # /scan on sensor-data QoS


def test_a_frozen_world_run_is_labelled_static(tmp_path):
    m = run_scenario('convex_1', 3, tmp_path, dynamic=False, record_bag=False, picture=False,
                     namespace=NS)
    assert m.dynamic is False and m.seed == 3
    ref = run_episode(load_scenario('convex_1').instantiate(3, dynamic=False), 'mld').metrics
    assert m.reason == ref.reason
    if ref.success:
        assert m.path_length == pytest.approx(ref.path_length, rel=0.01)
    assert not (tmp_path / 'bag').exists() and math.isfinite(m.path_length)


def test_realtime_mode_reaches_the_goal_too(tmp_path):
    m = run_scenario('convex_1', 0, tmp_path, mode='realtime', record_bag=False,
                     picture=False, namespace=NS)
    assert (m.success, m.collisions) == (True, 0)
    assert m.path_length < 1.2 * m.optimal_length


def test_a_control_rate_above_the_scan_rate_and_drifting_odometry_match_the_headless_run(
        tmp_path):
    """
    A 20 Hz world, 10 Hz scans and drifting odometry: ROS and headless runs end alike.

    The world ticks at 20 Hz, scans come at 10 Hz, odometry over-reports by 1 %: the planner
    aims for the goal's centre (arrival_share of the tolerance), so the drift leaves the robot
    inside the true goal's tolerance, on both paths alike.
    """
    from sim_world.scenario import scenario_path
    text = scenario_path('convex_1').read_text()
    path = tmp_path / 'convex_1_realism.yaml'
    path.write_text(text + '\ncontrol_rate: 20\nodometry: {v_scale: 0.01, omega_scale: 0.01}\n')
    m = run_scenario(str(path), 0, tmp_path / 'run', picture=False, record_bag=False,
                     namespace=NS + 'r')
    ref = run_episode(load_scenario(str(path)).instantiate(0), 'mld').metrics
    assert (m.reason, ref.reason) == ('reached', 'reached')
    assert m.path_length == pytest.approx(ref.path_length, rel=1e-6)
    assert m.sim_time == pytest.approx(ref.sim_time, abs=1e-6)
