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

"""Frames and TF: the base frame adopted from odometry, tf2 lookups against a buffer double."""

import math
import os
import time

from geometry_msgs.msg import PoseStamped, Twist
from mld_nav.nodes import planner_node
from mld_nav.nodes.frames import BaseFrame, TransformError, Transforms
from mld_nav.nodes.planner_node import PlannerNode
from mld_nav.nodes.probe import Probe, spin_until
from mld_nav.planner_base import Planner
from mld_nav.types import Decision, Goal, Pose2D, Scan, Twist2D
from msg_adapters import goal_to_msg, odometry_to_msg, scan_to_msg, transform_to_msg
from nav_msgs.msg import Odometry
import numpy as np
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import LaserScan

NS = f'/h4f{os.getpid()}'


class LookupError_(Exception):
    """What tf2_ros raises (LookupException and its kin), as far as the node can tell."""


class BufferDouble:
    """tf2_ros.Buffer's `lookup_transform(target, source, time)` over a fixed tree."""

    def __init__(self, transforms):
        self.transforms = dict(transforms)  # (parent, child) -> Pose2D of child in parent
        self.calls = []

    def lookup_transform(self, target, source, time):
        self.calls.append((target, source))
        if (target, source) not in self.transforms:
            raise LookupError_(f'"{source}" passed to lookupTransform does not exist')
        return transform_to_msg(self.transforms[(target, source)], 0.0, target, source)


TB3_TREE = {('base_footprint', 'base_scan'): Pose2D(-0.032, 0.0, 0.0),
            ('odom', 'map'): Pose2D(1.0, 0.5, math.pi / 2)}


def test_base_frame_is_adopted_from_the_first_odometry_and_then_held():
    base = BaseFrame('')
    assert base.check('base_footprint') == '' and base.name == 'base_footprint'
    assert 'expected' in base.check('base_link')
    assert "expected 'base_link'" in BaseFrame('base_link').check('base_footprint')


def test_tf2_gives_the_scan_mount_once_and_a_goal_in_map_in_odom():
    buffer = BufferDouble(TB3_TREE)
    tf = Transforms('odom', (0.0, 0.0, 0.0), ('odom',), buffer)
    assert tf.source == 'tf2'
    assert tf.scan_mount('base_scan', 'base_footprint') == Pose2D(-0.032, 0.0, 0.0)
    tf.scan_mount('base_scan', 'base_footprint')
    assert buffer.calls.count(('base_footprint', 'base_scan')) == 1  # static: cached
    x, y = tf.goal_in_odom('map', 2.0, 0.0)  # odom <- map: (1, 0.5), turned 90 degrees
    assert (x, y) == pytest.approx((1.0, 2.5))
    assert tf.goal_in_odom('odom', 2.0, 0.0) == (2.0, 0.0)
    with pytest.raises(TransformError, match='no transform odom <- earth.*LookupError_'):
        tf.goal_in_odom('earth', 1.0, 1.0)
    with pytest.raises(TransformError, match='base_link <- laser'):
        tf.scan_mount('laser', 'base_link')


def test_without_tf2_the_parameters_stand_in():
    tf = Transforms('odom', (0.1, 0.0, 0.0), ('odom', 'map'), None)
    assert tf.source == 'parameters' and tf.scan_mount('base_scan', 'base_link').x == 0.1
    assert tf.goal_in_odom('map', 2.0, 1.0) == (2.0, 1.0)  # listed: map taken as odom
    with pytest.raises(TransformError, match='goal_frames'):
        Transforms('odom', (0.0, 0.0, 0.0), ('odom',), None).goal_in_odom('map', 1.0, 1.0)


# -- through DDS: a TurtleBot3's topics (base_footprint, base_scan), goals in map via tf2

class Recording(Planner):
    name = 'recording'

    def __init__(self, cfg):
        self.goal, self.scans = None, []

    def reset(self, goal, static_map=None):
        self.goal = goal

    def step(self, scan, pose, velocity, t):
        self.scans.append(scan)
        return Decision(Twist2D(0.2, 0.0))


@pytest.fixture
def tb3(monkeypatch):
    buffer = BufferDouble(TB3_TREE)
    monkeypatch.setattr(planner_node, 'tf2_buffer', lambda node: (buffer, None))
    rclpy.init()
    node = PlannerNode(factory=Recording, namespace=NS, parameter_overrides=[
        Parameter('planner', value='recording'), Parameter('scan_frame', value='base_scan')])
    probe = Probe('frames_probe', namespace=NS)
    ex = SingleThreadedExecutor()
    for n in (node, probe):
        ex.add_node(n)
    probe.publisher(LaserScan, 'scan', qos_profile_sensor_data)
    probe.publisher(Odometry, 'odom')
    probe.publisher(PoseStamped, 'goal_pose')
    probe.collect(Twist, 'cmd_vel')
    assert probe.wait_matched(ex)
    yield node, probe, ex
    ex.shutdown()
    node.destroy_node()
    probe.destroy_node()
    rclpy.try_shutdown()


@pytest.mark.ros
def test_a_turtlebot3_s_topics_drive_and_a_goal_in_map_lands_in_odom(tb3):
    node, probe, ex = tb3
    probe.pubs['goal_pose'].publish(goal_to_msg(Goal(2.0, 0.0), frame_id='map'))
    assert spin_until(ex, lambda: node.planner.goal is not None)
    assert (node.planner.goal.x, node.planner.goal.y) == pytest.approx((1.0, 2.5))
    for _ in range(5):
        t = time.time()  # the node runs on the wall clock: stamps of now
        probe.pubs['odom'].publish(odometry_to_msg(Pose2D(), Twist2D(), t,
                                                   child_frame_id='base_footprint'))
        scan = scan_to_msg(Scan(np.full(360, 2.0), 0.0, math.pi / 180, 0.12, 3.5, stamp=t))
        probe.pubs['scan'].publish(scan)
        spin_until(ex, lambda: False, timeout=0.05)
    assert spin_until(ex, lambda: any(m.linear.x == 0.2 for m in probe.got['cmd_vel']))
    assert node.bad_messages == 0
    assert node.planner.scans[0].mount == Pose2D(-0.032, 0.0, 0.0)  # from /tf_static
    before = node.bad_messages
    probe.pubs['goal_pose'].publish(goal_to_msg(Goal(2.0, 0.0), frame_id='earth'))
    assert spin_until(ex, lambda: node.bad_messages > before)  # refused, with the reason
    assert node.planner.goal.x == pytest.approx(1.0)  # the goal in map still stands
