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

"""The publish mode puts a bag's scans, odometry and clock back on (shared-memory) DDS."""

from __future__ import annotations

import threading
import time

from mld_nav.replay.synth import synthetic_run, write_synthetic_bag
from mld_nav.types import Goal
import numpy as np
import pytest

rclpy = pytest.importorskip('rclpy')

N = 25


@pytest.mark.ros
def test_publish_mode_replays_scans_odometry_clock_and_goal(tmp_path):
    from geometry_msgs.msg import PoseStamped
    from mld_nav.nodes.replay_publisher_node import ReplayPublisherNode
    from nav_msgs.msg import Odometry
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.qos import QoSDurabilityPolicy, QoSProfile, QoSReliabilityPolicy
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import LaserScan

    bag = write_synthetic_bag(tmp_path / 'bag', N, beams=90, goal=Goal(1.0, 2.0))
    rclpy.init()
    got = {'scan': [], 'odom': [], 'clock': [], 'goal': []}
    try:
        sub = rclpy.create_node('replay_probe')
        depth = QoSProfile(depth=100)
        best_effort = QoSProfile(depth=100, reliability=QoSReliabilityPolicy.BEST_EFFORT)
        sub.create_subscription(LaserScan, 'scan', got['scan'].append, best_effort)
        sub.create_subscription(Odometry, 'odom', got['odom'].append, depth)
        sub.create_subscription(Clock, 'clock', got['clock'].append, depth)
        sub.create_subscription(PoseStamped, 'goal_pose', got['goal'].append, QoSProfile(
            depth=1, durability=QoSDurabilityPolicy.TRANSIENT_LOCAL))
        ex = SingleThreadedExecutor()
        ex.add_node(sub)
        spinner = threading.Thread(target=ex.spin, daemon=True)
        spinner.start()
        pub = ReplayPublisherNode(str(bag), rate=10.0)
        assert pub.wait_for_subscribers(1, timeout=15.0)
        counts = pub.play()
        assert counts == {'scan': N, 'odom': N, 'clock': N, 'goal': 1}
        deadline = time.monotonic() + 10.0
        while len(got['scan']) < N and time.monotonic() < deadline:
            time.sleep(0.05)
        ex.shutdown()
        pub.destroy_node()
        sub.destroy_node()
    finally:
        rclpy.try_shutdown()
    expected = list(synthetic_run(N, beams=90))
    stamps = [m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for m in got['scan']]
    assert stamps == [t for t, *_ in expected]
    np.testing.assert_array_equal(np.asarray(got['scan'][3].ranges),
                                  expected[3][1].ranges.astype(np.float32))
    assert got['odom'][5].pose.pose.position.x == expected[5][2].x
    clock = [m.clock.sec * 10**9 + m.clock.nanosec for m in got['clock']]
    assert clock == sorted(clock) and clock[-1] == expected[-1][0]
    assert (got['goal'][0].pose.position.x, got['goal'][0].pose.position.y) == (1.0, 2.0)


@pytest.mark.ros
def test_a_live_planner_node_answers_the_replayed_bag_as_recorded(tmp_path):
    """Publish a recorded MLD run to a live planner node (use_sim_time): same commands."""
    scenario = pytest.importorskip('sim_world.scenario')
    from geometry_msgs.msg import TwistStamped
    from mld_nav.harness import limits_for, run_episode
    from mld_nav.nodes.planner_node import PlannerNode
    from mld_nav.nodes.replay_publisher_node import ReplayPublisherNode
    from mld_nav.nodes.scenario_params import planner_overrides
    from mld_nav.planner_base import make_planner
    from mld_nav.replay.offline import published_command
    from mld_nav.replay.synth import WireFaithful, write_recorded_steps
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    spec = scenario.load_scenario('convex_1').instantiate(0)
    run = WireFaithful(make_planner('mld', limits_for(spec), seed=spec.seed))
    run_episode(spec, run)
    bag = write_recorded_steps(tmp_path / 'bag', run, limits=limits_for(spec))
    recorded = {ns: published_command(d, limits_for(spec)) for ns, _, _, _, d in run.steps}
    rclpy.init()
    answers = {}
    try:
        params = planner_overrides(spec, 'mld', {})
        params.append(Parameter('cmd_vel_stamped', value=True))
        planner = PlannerNode(parameter_overrides=params)
        probe = rclpy.create_node('cmd_probe')
        probe.create_subscription(
            TwistStamped, 'cmd_vel',
            lambda m: answers.setdefault(m.header.stamp.sec * 10**9 + m.header.stamp.nanosec,
                                         (m.twist.linear.x, m.twist.angular.z)), 100)
        ex = SingleThreadedExecutor()
        ex.add_node(planner)
        ex.add_node(probe)
        spinner = threading.Thread(target=ex.spin, daemon=True)
        spinner.start()
        pub = ReplayPublisherNode(str(bag), rate=3.0)
        assert pub.wait_for_subscribers(1, timeout=15.0)
        pub.play()
        time.sleep(0.5)
        ex.shutdown()
        for node in (pub, planner, probe):
            node.destroy_node()
    finally:
        rclpy.try_shutdown()
    stamps = sorted(recorded)
    answered = [ns for ns in stamps if ns in answers]
    assert len(answered) >= 0.8 * len(recorded)  # a loaded machine may skip a scan
    # the planner is stateful (tracks): once the live node skips a scan, it may diverge
    first_skip = next((i for i, ns in enumerate(stamps) if ns not in answers), len(stamps))
    assert first_skip >= 10
    for ns in stamps[:first_skip]:
        assert answers[ns] == (recorded[ns].v, recorded[ns].omega), ns
