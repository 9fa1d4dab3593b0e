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

"""The planner node on its own spin loop (lean_spin.py): answers, parameters, watchdog, QoS."""

import math
import os
import time

from geometry_msgs.msg import PoseStamped, TwistStamped
from mld_nav.nodes.lean_spin import LeanLoop
from mld_nav.nodes.planner_node import PlannerNode
from mld_nav.nodes.probe import Probe, spin_until
from mld_nav.types import Goal, Pose2D, Scan, Twist2D
from msg_adapters import goal_to_msg, odometry_to_msg, scan_to_msg, stamp_to_sec
from nav_msgs.msg import Odometry
import numpy as np
import pytest
from rcl_interfaces.srv import SetParameters
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Empty

pytestmark = pytest.mark.ros
NS = f'/lean{os.getpid()}'


class Turns:
    """Spin the planner on its LeanLoop and the probe on an executor, in turns."""

    def __init__(self, node, probe):
        self.loop, self.ex = LeanLoop(node), SingleThreadedExecutor()
        self.ex.add_node(probe)

    def spin_once(self, timeout_sec=0.0):
        self.loop.spin_once(0.0)
        self.ex.spin_once(timeout_sec=timeout_sec)


@pytest.fixture()
def rig(fixed_planner):
    rclpy.init()
    node = PlannerNode(factory=fixed_planner, namespace=NS, parameter_overrides=[
        Parameter('planner', value='fixed'), Parameter('cmd_vel_stamped', value=True)])
    probe = Probe(namespace=NS)
    probe.publisher(LaserScan, 'scan', qos_profile_sensor_data)
    probe.publisher(Odometry, 'odom')
    probe.publisher(PoseStamped, 'goal_pose')
    probe.collect(TwistStamped, 'cmd_vel')
    probe.collect(LaserScan, 'scan', qos_profile_sensor_data)  # what the node was sent
    turns = Turns(node, probe)
    assert probe.wait_matched(turns)
    probe.pubs['goal_pose'].publish(goal_to_msg(Goal(5.0, 0.0)))
    assert spin_until(turns, lambda: node.planner.goal is not None)
    yield node, probe, turns
    turns.ex.shutdown()
    node.destroy_node()
    probe.destroy_node()
    rclpy.try_shutdown()


def send(probe, t, scan=True):
    probe.pubs['odom'].publish(odometry_to_msg(Pose2D(), Twist2D(0.2, 0.0), t))
    if scan:
        probe.pubs['scan'].publish(scan_to_msg(Scan(np.full(360, 2.0), -math.pi,
                                                    2 * math.pi / 360, 0.05, 6.0, stamp=t)))


def answered(probe, t):
    return any(abs(stamp_to_sec(m.header.stamp) - t) < 1e-6 for m in probe.got['cmd_vel'])


def last(probe):
    twist = probe.got['cmd_vel'][-1].twist
    return twist.linear.x, twist.angular.z


def test_lean_loop_answers_scans_serves_parameters_and_runs_the_watchdog(rig):
    node, probe, turns = rig
    t = time.time()
    send(probe, t)
    assert spin_until(turns, lambda: answered(probe, t))
    assert last(probe) == (0.4, -0.2)
    client = probe.create_client(SetParameters, f'{NS}/planner/set_parameters')
    assert spin_until(turns, client.service_is_ready)
    future = client.call_async(SetParameters.Request(
        parameters=[Parameter('max_vel_x', value=0.25).to_parameter_msg()]))
    assert spin_until(turns, future.done)
    assert future.result().results[0].successful
    t2 = time.time()
    send(probe, t2)
    assert spin_until(turns, lambda: answered(probe, t2))
    assert last(probe) == (0.25, -0.2)  # the cap set through the parameter service
    assert node.planner.sent_cmds[-1] == (0.25, -0.2)  # and the planner told so
    n = len(probe.got['cmd_vel'])  # no data from now on: the watchdog timer stops the robot
    assert spin_until(turns, lambda: len(probe.got['cmd_vel']) > n, timeout=5.0)
    assert last(probe) == (0.0, 0.0)


def test_a_busy_node_answers_the_newest_of_several_queued_scans(rig):
    node, probe, turns = rig
    t = time.time()
    send(probe, t + 0.1, scan=False)
    assert spin_until(turns, lambda: node._odom is not None)
    for dt in (0.0, 0.05, 0.1):  # three scans while the node is busy (not spun)
        send(probe, t + dt)
    assert spin_until(turns.ex, lambda: len(probe.got['scan']) == 3)
    assert spin_until(turns, lambda: answered(probe, t + 0.1))
    send(probe, t + 0.15)
    assert spin_until(turns, lambda: answered(probe, t + 0.15))
    assert node.planner.stamps == pytest.approx([t + 0.1, t + 0.15], abs=1e-6)
    assert not answered(probe, t) and not answered(probe, t + 0.05)


def test_lean_loop_refuses_a_node_it_cannot_run():
    rclpy.init()
    try:
        with_client = Node('with_client')
        with_client.create_client(SetParameters, 'elsewhere')
        with pytest.raises(ValueError, match='service clients'):
            LeanLoop(with_client)
        with_coroutine = Node('with_coroutine')

        async def on_empty(msg):
            pass
        with_coroutine.create_subscription(Empty, 'empty', on_empty, 1)
        with pytest.raises(ValueError, match='coroutine callback'):
            LeanLoop(with_coroutine).spin_once(0.0)
    finally:
        rclpy.try_shutdown()
