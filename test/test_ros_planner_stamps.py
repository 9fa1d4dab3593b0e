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

"""The planner node through DDS: odd stamps, jumps, blind scans, goal QoS (a stand-in core)."""

import math
import os

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, TwistStamped
from mld_nav.nodes.planner_node import PlannerNode
from mld_nav.nodes.probe import Probe, spin_until
from mld_nav.planner_base import Planner
from mld_nav.types import Decision, Goal, Pose2D, Scan, Twist2D
from msg_adapters import (clock_to_msg, goal_to_msg, odometry_to_msg, scan_to_msg, stamp_to_sec,
                          status_from_msg)
from nav_msgs.msg import Odometry
import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data, QoSDurabilityPolicy, QoSProfile
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan

pytestmark = pytest.mark.ros
NS = f'/stamps{os.getpid()}'
STATUS_QOS = QoSProfile(depth=1, durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)
DRIVE = (0.5, 0.1)


class Driver(Planner):
    """Drives at 0.5 m/s, 0.1 rad/s; counts its resets."""

    name = 'driver'

    def __init__(self, cfg):
        self.goal, self.steps, self.resets = None, [], 0

    def reset(self, goal, static_map=None):
        self.goal, self.resets = goal, self.resets + 1

    def step(self, scan, pose, velocity, t):
        self.steps.append((scan, pose, t))
        return Decision(Twist2D(*DRIVE))


@pytest.fixture
def rig():
    """Return a planner node on sim time, a probe publishing its inputs, the goal (5, 0) set."""
    rclpy.init()
    node = PlannerNode(factory=Driver, namespace=NS, parameter_overrides=[
        Parameter('planner', value='driver'), Parameter('cmd_vel_stamped', value=True),
        Parameter('use_sim_time', value=True), Parameter('sync_odom', value=True)])
    probe = Probe(namespace=NS)
    ex = SingleThreadedExecutor()
    for n in (node, probe):
        ex.add_node(n)
    probe.node, probe.ex = node, ex
    probe.publisher(Clock, '/clock')
    probe.publisher(LaserScan, 'scan', qos_profile_sensor_data)
    probe.publisher(Odometry, 'odom')
    probe.publisher(PoseStamped, 'goal_pose')
    probe.collect(TwistStamped, 'cmd_vel')
    probe.collect(DiagnosticArray, 'planner_status', STATUS_QOS)
    assert probe.wait_matched(ex)
    clock(probe, 100.0)
    probe.pubs['goal_pose'].publish(goal_to_msg(Goal(5.0, 0.0)))
    assert spin_until(ex, lambda: node.planner.goal is not None)
    yield node, probe
    ex.shutdown()
    node.destroy_node()
    probe.destroy_node()
    rclpy.try_shutdown()


def clock(probe, t):
    probe.pubs['/clock'].publish(clock_to_msg(t))
    assert spin_until(probe.ex, lambda: abs(probe.node._now() - t) < 1e-9)


def send(probe, t, scan_t=None, ranges=None, pose=Pose2D(), odom=True):
    """Set the clock to t, publish odometry stamped t and a scan stamped scan_t (t)."""
    clock(probe, t)
    if odom:
        probe.pubs['odom'].publish(odometry_to_msg(pose, Twist2D(0.2, 0.0), t))
    r = np.full(360, 2.0) if ranges is None else np.asarray(ranges, dtype=float)
    stamp = t if scan_t is None else scan_t
    probe.pubs['scan'].publish(scan_to_msg(Scan(r, -math.pi, 2 * math.pi / r.size, 0.05, 6.0,
                                                stamp=stamp)))


def answers(probe, n):
    """Wait for n commands in all; their (v, omega)."""
    spin_until(probe.ex, lambda: len(probe.got['cmd_vel']) >= n, timeout=5.0)
    return [(m.twist.linear.x, m.twist.angular.z) for m in probe.got['cmd_vel']]


@pytest.mark.parametrize('odd', ['future', 'far_past', 'duplicate', 'out_of_order'])
def test_an_odd_scan_stamp_is_dropped_with_a_log_and_the_next_scans_are_answered(
        rig, odd, capfd):
    node, probe = rig
    send(probe, 100.1)
    assert answers(probe, 1) == [DRIVE]
    scan_t = {'future': 160.2, 'far_past': 50.0, 'duplicate': 100.1, 'out_of_order': 100.05}
    send(probe, 100.2, scan_t[odd])
    kind = f'scan_{odd.replace("far_past", "stale")}'
    assert spin_until(probe.ex, lambda: node.inputs.dropped[kind] == 1)
    assert len(node.planner.steps) == 1  # not planned on
    for k in range(3, 6):  # the planner is not silenced by a stamp it has seen
        send(probe, 100.0 + 0.1 * k)
        answers(probe, k - 1)  # each answered before the next (the node keeps the newest)
    assert answers(probe, 4)[-3:] == [DRIVE] * 3
    assert [t for _, _, t in node.planner.steps] == pytest.approx([100.1, 100.3, 100.4, 100.5])
    assert 'dropped: scan' in capfd.readouterr().err


def test_zero_stamps_are_timed_by_arrival_and_every_scan_is_answered(rig, capfd):
    node, probe = rig
    for k in range(1, 6):
        send(probe, 100.0 + 0.1 * k, scan_t=0.0)
        assert answers(probe, k) == [DRIVE] * k
    assert [t for _, _, t in node.planner.steps] == pytest.approx(
        [100.1, 100.2, 100.3, 100.4, 100.5])
    assert 'zero stamps' in capfd.readouterr().err


def test_scans_that_arrive_but_cannot_be_used_trip_the_watchdog(rig):
    node, probe = rig
    send(probe, 100.1)
    assert answers(probe, 1) == [DRIVE]
    t = 100.1
    while not any(m.twist.linear.x == 0.0 for m in probe.got['cmd_vel']):
        t = round(t + 0.02, 6)
        send(probe, t, scan_t=t + 60.0)  # odometry fine, every scan from the future
        probe.ex.spin_once(timeout_sec=0.01)
        assert t < 102.0
    first_zero = next(m for m in probe.got['cmd_vel'] if m.twist.linear.x == 0.0)
    assert 0.3 < stamp_to_sec(first_zero.header.stamp) - 100.1 <= 0.3 + 0.1 + 1e-6
    assert node.inputs.dropped['scan_future'] >= 10


def test_an_odometry_jump_restarts_the_run_with_a_zero_twist(rig, capfd):
    node, probe = rig
    send(probe, 100.1)
    assert answers(probe, 1) == [DRIVE]
    resets = node.planner.resets
    send(probe, 100.2, pose=Pose2D(100.0, 0.0))  # 100 m in 0.1 s
    cmds = answers(probe, 3)
    assert cmds[1:3] == [(0.0, 0.0), DRIVE]  # a zero Twist, then the fresh run's command
    assert node.planner.resets == resets + 1 and node.inputs.restarts == 1
    assert node.planner.goal == Goal(5.0, 0.0, 0.2)  # the same goal
    assert 'odometry jumped 100.000 m' in capfd.readouterr().err


def test_time_going_back_drops_old_odometry_and_a_clock_gone_back_restarts(rig):
    node, probe = rig
    send(probe, 100.1)
    assert answers(probe, 1) == [DRIVE]
    probe.pubs['odom'].publish(odometry_to_msg(Pose2D(), Twist2D(), 90.1))  # 10 s back
    assert spin_until(probe.ex, lambda: node.inputs.dropped['odometry_stale'] == 1)
    resets = node.planner.resets
    send(probe, 90.2)  # the simulation started over: clock and data 10 s back
    cmds = answers(probe, 3)
    assert cmds[1:3] == [(0.0, 0.0), DRIVE]
    assert node.planner.resets == resets + 1 and node.inputs.restarts == 1


@pytest.mark.parametrize('reliability', ['reliable', 'best_effort'])
def test_goals_come_from_reliable_and_best_effort_publishers_once(rig, reliability):
    node, probe = rig
    qos = 10 if reliability == 'reliable' else qos_profile_sensor_data
    pub = probe.create_publisher(PoseStamped, 'goal_pose', qos)
    assert spin_until(probe.ex, lambda: pub.get_subscription_count() >= 1)
    resets = node.planner.resets
    pub.publish(goal_to_msg(Goal(-3.0, 4.0)))
    assert spin_until(probe.ex, lambda: node.planner.goal.x == -3.0)
    spin_until(probe.ex, lambda: node.planner.resets > resets + 1, timeout=0.5)
    assert node.planner.resets == resets + 1  # once, though both subscriptions may see it


@pytest.mark.parametrize('case, expected', [
    ('nan', (0.0, 0.0)), ('below_min', (0.0, 0.0)), ('beyond_max', (0.0, 0.0)),
    ('open_space', DRIVE), ('too_close', DRIVE), ('three_quarters_nan', (0.25, 0.05))])
def test_blind_scans_stop_with_a_reason_and_unknown_ones_slow_down(rig, case, expected):
    node, probe = rig
    r = {'nan': np.nan, 'below_min': 0.01, 'beyond_max': 7.0, 'open_space': np.inf,
         'too_close': -np.inf, 'three_quarters_nan': np.nan}[case]
    ranges = np.full(400, r)
    if case == 'three_quarters_nan':
        ranges[:100] = 2.0
    send(probe, 100.1, ranges=ranges)
    assert answers(probe, 1) == [pytest.approx(expected)]
    assert spin_until(probe.ex, lambda: status_from_msg(probe.got['planner_status'][-1]).t
                      == pytest.approx(100.1))
    reason = status_from_msg(probe.got['planner_status'][-1]).reason
    if expected == (0.0, 0.0):
        assert reason.startswith('blind scan') and not node.planner.steps
    elif case == 'too_close':  # an obstacle at range_min for the planner, not blindness
        assert np.all(node.planner.steps[-1][0].ranges == pytest.approx(0.05))
    elif case == 'three_quarters_nan':
        assert 'slowed to 50%: 300 of 400 beams unknown' in reason
