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

"""The planner node through DDS, with a stand-in planner: commands, bad input, watchdog."""

import math
import os

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from mld_nav.nodes.params import ParameterError
from mld_nav.nodes.planner_node import PlannerNode
from mld_nav.nodes.probe import Probe, spin_until
from mld_nav.planner_base import Planner
from mld_nav.types import Decision, Goal, Pose2D, Scan, Status, Twist2D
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
NS = f'/h4p{os.getpid()}'  # our own topics, even if another test run shares the domain
STATUS_QOS = QoSProfile(depth=1, durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)


class StandIn(Planner):
    """Drives at 0.5 m/s; a scan with a range of exactly 0.123 makes it raise."""

    name = 'stand_in'

    def __init__(self, cfg):
        self.cfg = cfg
        self.goal = None
        self.steps = []

    def reset(self, goal, static_map=None):
        self.goal = goal

    def step(self, scan, pose, velocity, t):
        self.steps.append((scan, pose, velocity, t))
        if np.any(np.isclose(scan.ranges, 0.123)):
            raise RuntimeError('stand-in core failure')
        if pose.distance_to(self.goal.x, self.goal.y) <= self.goal.tolerance:
            return Decision.stop(Status.REACHED, '')
        return Decision(Twist2D(0.5, 0.1))


@pytest.fixture(scope='module')
def ros():
    rclpy.init()
    yield
    rclpy.try_shutdown()


def make(ros, overrides=(), stamped=False):
    """Make a planner node on sim time (`feed` sets the clock) and a probe around it."""
    params = [Parameter('planner', value='stand_in'), Parameter('cmd_vel_stamped', value=stamped),
              *overrides]
    for name, value in (('sync_odom', True), ('use_sim_time', True)):
        if not any(p.name == name for p in params):
            params.append(Parameter(name, value=value))
    node = PlannerNode(factory=StandIn, parameter_overrides=params, namespace=NS)
    probe = Probe(namespace=NS)
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    ex.add_node(probe)
    probe.node, probe.ex = node, ex
    probe.publisher(Clock, '/clock')
    probe.publisher(LaserScan, 'scan', qos_profile_sensor_data)
    probe.publisher(Odometry, 'odom')
    probe.publisher(PoseStamped, 'goal_pose')
    probe.collect(TwistStamped if stamped else Twist, 'cmd_vel')
    probe.collect(DiagnosticArray, 'planner_status', STATUS_QOS)
    assert probe.wait_matched(ex)
    return node, probe, ex


def scan_msg(t, value=2.0, n=360):
    return scan_to_msg(Scan(np.full(n, value), -math.pi, 2 * math.pi / n, 0.05, 6.0, stamp=t))


def set_clock(probe, t):
    """Set the node's sim time to `t` [s] (never back: the node would start its run over)."""
    probe.pubs['/clock'].publish(clock_to_msg(t))
    assert spin_until(probe.ex, lambda: probe.node._now() >= t - 1e-9)


def feed(probe, t, pose=Pose2D(), value=2.0):
    if probe.node._now() < t:
        set_clock(probe, t)
    probe.pubs['odom'].publish(odometry_to_msg(pose, Twist2D(0.2, 0.0), t))
    probe.pubs['scan'].publish(scan_msg(t, value))


def last_cmd(probe):
    if not probe.got['cmd_vel']:
        return None
    msg = probe.got['cmd_vel'][-1]
    twist = getattr(msg, 'twist', msg)
    return twist.linear.x, twist.angular.z


def teardown(node, probe, ex):
    ex.shutdown()
    node.destroy_node()
    probe.destroy_node()


def test_scan_and_odom_give_the_planners_command(ros):
    node, probe, ex = make(ros)
    probe.pubs['goal_pose'].publish(goal_to_msg(Goal(5.0, 0.0)))
    assert spin_until(ex, lambda: node.planner.goal is not None)
    feed(probe, 1.0, Pose2D(1.0, 2.0, 0.5))
    assert spin_until(ex, lambda: node.planner.steps and last_cmd(probe) == (0.5, 0.1))
    scan, pose, vel, t = node.planner.steps[-1]
    assert (pose.x, pose.y) == (1.0, 2.0) and pose.theta == pytest.approx(0.5)
    assert vel == Twist2D(0.2, 0.0) and t == 1.0 and len(scan) == 360
    assert spin_until(ex, lambda: status_from_msg(probe.got['planner_status'][-1]).status
                      is Status.RUNNING)
    feed(probe, 2.0, Pose2D(4.9, 0.0))  # within the 0.2 m tolerance
    assert spin_until(ex, lambda: status_from_msg(probe.got['planner_status'][-1]).status
                      is Status.REACHED)
    assert last_cmd(probe) == (0.0, 0.0)
    teardown(node, probe, ex)


@pytest.mark.parametrize('bad', ['ranges', 'nan_odom', 'goal_frame', 'core_error'])
def test_malformed_input_gets_a_zero_twist_and_the_node_keeps_running(ros, bad):
    node, probe, ex = make(ros)
    probe.pubs['goal_pose'].publish(goal_to_msg(Goal(5.0, 0.0)))
    assert spin_until(ex, lambda: node.planner.goal is not None)
    feed(probe, 1.0)
    assert spin_until(ex, lambda: len(probe.got['cmd_vel']) == 1)
    if bad == 'ranges':
        msg = scan_msg(2.0)
        msg.ranges = msg.ranges[:100]
        probe.pubs['scan'].publish(msg)
    elif bad == 'nan_odom':
        probe.pubs['odom'].publish(odometry_to_msg(Pose2D(math.nan, 0.0), Twist2D(), 2.0))
    elif bad == 'goal_frame':
        goal = goal_to_msg(Goal(1.0, 1.0), frame_id='map')
        probe.pubs['goal_pose'].publish(goal)
    else:
        feed(probe, 2.0, value=0.123)
    assert spin_until(ex, lambda: len(probe.got['cmd_vel']) >= 2)
    assert last_cmd(probe) == (0.0, 0.0)
    assert node.bad_messages == (0 if bad == 'core_error' else 1)
    assert node.planner.goal == Goal(5.0, 0.0)  # a refused goal changes nothing
    feed(probe, 3.0)
    assert spin_until(ex, lambda: last_cmd(probe) == (0.5, 0.1))
    teardown(node, probe, ex)


@pytest.mark.parametrize('stopped', ['scan_and_odom', 'odom_only'])
def test_watchdog_zero_twist_within_timeout_plus_one_cycle_of_sim_time(ros, stopped):
    node, probe, ex = make(ros, [Parameter('sync_odom', value=False)], stamped=True)
    clock = probe.pubs['/clock']
    probe.pubs['goal_pose'].publish(goal_to_msg(Goal(5.0, 0.0)))
    assert spin_until(ex, lambda: node.planner.goal is not None)
    t = 0.0

    def tick(k, odom=True, scan=True):
        """0.01 s of sim time; data at 20 Hz."""
        nonlocal t
        t = round(0.01 * k, 6)
        clock.publish(clock_to_msg(t))
        spin_until(ex, lambda: node._now() >= t - 1e-9, timeout=2.0)
        if k % 5 == 0:
            if odom:
                probe.pubs['odom'].publish(odometry_to_msg(Pose2D(), Twist2D(0.2, 0.0), t))
            if scan:
                probe.pubs['scan'].publish(scan_msg(t))
        for _ in range(3):
            ex.spin_once(timeout_sec=0.002)
    for k in range(1, 41):
        tick(k)
    last_odom = t
    n_before = len(probe.got['cmd_vel'])
    assert n_before > 0 and last_cmd(probe) == (0.5, 0.1)
    k = 41
    while not any(m.twist.linear.x == 0.0 for m in probe.got['cmd_vel'][n_before:]):
        tick(k, odom=False, scan=stopped == 'odom_only')
        k += 1
        assert t < last_odom + 2.0
    after = probe.got['cmd_vel'][n_before:]
    first_zero = next(m for m in after if m.twist.linear.x == 0.0)
    delay = stamp_to_sec(first_zero.header.stamp) - last_odom
    assert 0.3 < delay <= 0.3 + 0.1 + 1e-6  # timeout + one cycle of 10 Hz, in sim time
    for _ in range(20):  # still without odometry: only zeros
        tick(k, odom=False, scan=stopped == 'odom_only')
        k += 1
    assert all(m.twist.linear.x == 0.0 for m in after[after.index(first_zero):])
    n_zero = len(probe.got['cmd_vel'])
    for _ in range(10):  # data returns: so do the planner's commands
        tick(k)
        k += 1
    assert (0.5, 0.1) in [(m.twist.linear.x, m.twist.angular.z)
                          for m in probe.got['cmd_vel'][n_zero:]]
    teardown(node, probe, ex)


def test_out_of_range_parameter_is_refused_with_its_name(ros):
    with pytest.raises(rclpy.exceptions.InvalidParameterValueException, match='max_vel_x'):
        PlannerNode(factory=StandIn, parameter_overrides=[
            Parameter('planner', value='stand_in'), Parameter('max_vel_x', value=-1.0)])
    with pytest.raises(ParameterError, match='footprint: cannot read'):
        PlannerNode(factory=StandIn, parameter_overrides=[
            Parameter('planner', value='stand_in'), Parameter('footprint', value='[[1, 2')])


def test_speed_caps_change_at_run_time_but_never_above_the_built_limits(ros):
    node, probe, ex = make(ros, [Parameter('max_vel_x', value=1)])  # an int for a double
    assert node.cfg.limits.max_v == 1.0
    ok = node.set_parameters([Parameter('max_vel_x', value=0.3)])[0]
    assert ok.successful
    refused = node.set_parameters([Parameter('max_vel_x', value=1.5)])[0]
    assert not refused.successful and 'exceeds' in refused.reason
    frozen = node.set_parameters([Parameter('acc_lim_x', value=1.0)])[0]
    assert not frozen.successful
    probe.pubs['goal_pose'].publish(goal_to_msg(Goal(5.0, 0.0)))
    assert spin_until(ex, lambda: node.planner.goal is not None)
    feed(probe, 1.0)
    assert spin_until(ex, lambda: probe.got['cmd_vel'])
    assert last_cmd(probe) == (0.3, 0.1)
    teardown(node, probe, ex)


def test_goal_from_parameters_and_nav2_footprints(ros):
    node = PlannerNode(factory=StandIn, namespace=NS, parameter_overrides=[
        Parameter('planner', value='stand_in'), Parameter('goal_x', value=3.0),
        Parameter('goal_y', value=-1.0), Parameter('xy_goal_tolerance', value=0.4),
        Parameter('footprint', value='[[0.2, 0.1], [0.2, -0.1], [-0.2, -0.1], [-0.2, 0.1]]')])
    assert node.planner.goal == Goal(3.0, -1.0, 0.4) and node.active
    assert node.cfg.limits.footprint_side == pytest.approx(0.4)  # the larger side
    node.destroy_node()
    round_robot = PlannerNode(factory=StandIn, namespace=NS, parameter_overrides=[
        Parameter('planner', value='stand_in'), Parameter('robot_radius', value=0.2)])
    assert round_robot.cfg.limits.footprint_side == pytest.approx(0.4)  # contains the circle
    round_robot.destroy_node()
    with pytest.raises(ParameterError, match='goal_x, goal_y: give both'):
        PlannerNode(factory=StandIn, namespace=NS, parameter_overrides=[
            Parameter('planner', value='stand_in'), Parameter('goal_x', value=1.0)])


def test_markers_are_built_for_a_listener_only(ros, monkeypatch):
    from visualization_msgs.msg import MarkerArray

    import mld_nav.nodes.planner_node as planner_node
    built = []

    def counted(*args):
        built.append(args[2])  # the scan's stamp
        return real(*args)
    real = planner_node.planner_markers
    monkeypatch.setattr(planner_node, 'planner_markers', counted)
    node, probe, ex = make(ros)
    probe.pubs['goal_pose'].publish(goal_to_msg(Goal(5.0, 0.0)))
    assert spin_until(ex, lambda: node.planner.goal is not None)
    feed(probe, 1.0)
    assert spin_until(ex, lambda: len(node.planner.steps) == 1 and probe.got['cmd_vel'])
    assert built == []  # nobody listens: the view is not built
    markers = probe.collect(MarkerArray, 'planner_markers')
    assert spin_until(ex, lambda: node.marker_pub.get_subscription_count() > 0)
    feed(probe, 2.0)
    assert spin_until(ex, lambda: markers)
    assert built == [2.0] and markers[0].markers[0].header.stamp.sec == 2
    teardown(node, probe, ex)


def test_control_delay_reaches_the_robot_limits_and_a_negative_one_is_refused(ros):
    node = PlannerNode(factory=StandIn, namespace=NS, parameter_overrides=[
        Parameter('planner', value='stand_in'), Parameter('control_delay', value=0.12)])
    assert node.cfg.limits.control_delay == pytest.approx(0.12)
    node.destroy_node()
    with pytest.raises(rclpy.exceptions.InvalidParameterValueException, match='control_delay'):
        PlannerNode(factory=StandIn, namespace=NS, parameter_overrides=[
            Parameter('planner', value='stand_in'), Parameter('control_delay', value=-1.0)])
