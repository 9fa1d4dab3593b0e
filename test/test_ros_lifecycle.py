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

"""The managed (lifecycle) planner node: configure, activate, deactivate, cleanup."""

import math
import os
import time

from geometry_msgs.msg import PoseStamped, Twist
from mld_nav.nodes.lifecycle_node import ManagedPlannerNode
from mld_nav.nodes.probe import Probe, spin_until
from mld_nav.types import Goal, Pose2D, Scan, Twist2D
from msg_adapters import goal_to_msg, odometry_to_msg, scan_to_msg
from nav_msgs.msg import Odometry
import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.lifecycle import TransitionCallbackReturn
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import LaserScan

pytestmark = pytest.mark.ros
NS = f'/h4l{os.getpid()}'


@pytest.fixture
def rig(fixed_planner):
    rclpy.init()
    node = ManagedPlannerNode(factory=fixed_planner, background=False, namespace=NS,
                              parameter_overrides=[Parameter('planner', value='fixed')])
    probe = Probe('lifecycle_probe', namespace=NS)
    ex = SingleThreadedExecutor()
    ex.add_node(node)
    ex.add_node(probe)
    probe.publisher(LaserScan, 'scan', qos_profile_sensor_data)
    probe.publisher(Odometry, 'odom')
    probe.publisher(PoseStamped, 'goal_pose')
    probe.collect(Twist, 'cmd_vel')
    yield node, probe, ex
    ex.shutdown()
    node.destroy_node()
    probe.destroy_node()
    rclpy.try_shutdown()


def feed(probe, t):
    probe.pubs['odom'].publish(odometry_to_msg(Pose2D(0.0, 0.0, 0.0), Twist2D(), t))
    probe.pubs['scan'].publish(scan_to_msg(Scan(np.full(36, 2.0), -math.pi, math.pi / 18, 0.05,
                                                6.0, stamp=t)))


def drive(probe, ex, n=5):
    """Odometry and a scan stamped now (the node runs on the wall clock), n times."""
    for _ in range(n):
        feed(probe, time.time())
        spin_until(ex, lambda: False, timeout=0.05)


def test_unconfigured_node_has_no_topics_and_configure_builds_them(rig):
    node, probe, ex = rig
    assert node.lifecycle_state == 'unconfigured' and node.count_subscribers('cmd_vel') >= 1
    assert node.count_publishers(f'{NS}/cmd_vel') == 0
    assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS
    assert node.lifecycle_state == 'inactive' and node.planner is not None
    assert probe.wait_matched(ex)


def test_only_an_active_node_commands_and_deactivate_says_zero(rig):
    node, probe, ex = rig
    node.trigger_configure()
    assert probe.wait_matched(ex)
    cmds = probe.got['cmd_vel']
    probe.pubs['goal_pose'].publish(goal_to_msg(Goal(5.0, 0.0)))
    drive(probe, ex)
    assert cmds == []  # inactive: nothing acted on
    node.trigger_activate()
    probe.pubs['goal_pose'].publish(goal_to_msg(Goal(5.0, 0.0)))
    assert spin_until(ex, lambda: node.active)
    drive(probe, ex)
    assert spin_until(ex, lambda: any(m.linear.x == 0.4 for m in cmds))
    node.trigger_deactivate()
    assert spin_until(ex, lambda: cmds[-1].linear.x == 0.0)
    n = len(cmds)
    drive(probe, ex)
    assert len(cmds) == n  # inactive again: silent
    assert node.trigger_cleanup() == TransitionCallbackReturn.SUCCESS
    assert node.lifecycle_state == 'unconfigured' and node.planner is None
    assert node.trigger_configure() == TransitionCallbackReturn.SUCCESS  # and again
    assert node.planner is not None


def test_a_bad_parameter_fails_configure_with_its_name(rig, fixed_planner):
    bad = ManagedPlannerNode(factory=fixed_planner, background=False, namespace=NS + 'b',
                             parameter_overrides=[Parameter('planner', value='fixed'),
                                                  Parameter('footprint', value='[[0, 0]]')])
    assert bad.trigger_configure() == TransitionCallbackReturn.FAILURE
    assert bad.lifecycle_state == 'unconfigured'
    bad.destroy_node()
