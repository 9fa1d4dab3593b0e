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

"""The rosbags adapters convert exactly as the ROS adapters the planner node uses."""

from __future__ import annotations

import math

from mld_nav.types import DebugInfo, Decision, Goal, Pose2D, Scan, TrackedObstacle, Twist2D
from msg_adapters.errors import AdapterError
from msg_adapters.rosbags_adapters import (goal_to_rosbags, markers_from_decision,
                                           odometry_from_rosbags, odometry_to_rosbags,
                                           safety_from_rosbags, scan_from_rosbags, scan_to_rosbags,
                                           twist_from_rosbags, twist_to_rosbags, TYPESTORE)
import numpy as np
import pytest

rclpy_serialization = pytest.importorskip('rclpy.serialization')


def _to_ros(msg):
    """Return the same message as an rclpy message, through CDR."""
    import importlib
    pkg, _, name = msg.__msgtype__.split('/')
    cls = getattr(importlib.import_module(f'{pkg}.msg'), name)
    raw = TYPESTORE.serialize_cdr(msg, msg.__msgtype__)
    return rclpy_serialization.deserialize_message(bytes(raw), cls)


def test_scan_conversion_equals_the_planner_nodes():
    from msg_adapters.laser import scan_from_msg
    rng = np.random.default_rng(3)
    r = rng.uniform(0.0, 7.0, 720)
    r[::37] = np.inf
    r[5::41] = np.nan
    r[7::53] = -np.inf
    scan = Scan(r, -2.3, 4.6 / 719, 0.05, 6.0, 12.3)
    msg = scan_to_rosbags(scan, 12_300_000_000)
    ours = scan_from_rosbags(TYPESTORE.deserialize_cdr(
        TYPESTORE.serialize_cdr(msg, msg.__msgtype__), msg.__msgtype__))
    theirs = scan_from_msg(_to_ros(msg))
    np.testing.assert_array_equal(ours.ranges, theirs.ranges)
    assert (ours.angle_min, ours.angle_increment, ours.range_min, ours.range_max, ours.stamp) \
        == (theirs.angle_min, theirs.angle_increment, theirs.range_min, theirs.range_max,
            theirs.stamp)


def test_odometry_conversion_equals_the_planner_nodes():
    from msg_adapters.motion import odometry_from_msg
    rng = np.random.default_rng(4)
    for theta in [*rng.uniform(-math.pi, math.pi, 200), math.pi, -math.pi, 0.0]:
        msg = odometry_to_rosbags(Pose2D(1.5, -2.0, theta), Twist2D(0.4, -0.2), 5)
        pose, vel = odometry_from_rosbags(msg)
        pose_r, vel_r, _ = odometry_from_msg(_to_ros(msg))
        assert pose == pose_r and vel == vel_r
    msg.pose.pose.orientation.x = 0.1  # not a pure yaw: the general formula
    assert odometry_from_rosbags(msg)[0] == odometry_from_msg(_to_ros(msg))[0]


def test_bad_messages_raise_adapter_errors():
    scan = scan_to_rosbags(Scan(np.ones(10), 0.0, 0.1, 0.05, 6.0), 0)
    scan.angle_max = 5.0
    with pytest.raises(AdapterError, match='10 ranges but its angles imply'):
        scan_from_rosbags(scan)
    odom = odometry_to_rosbags(Pose2D(), Twist2D(), 0)
    odom.pose.pose.orientation.w = 0.0
    with pytest.raises(AdapterError, match='quaternion is invalid'):
        odometry_from_rosbags(odom)
    cmd = twist_to_rosbags(Twist2D(math.nan, 0.0))
    with pytest.raises(AdapterError, match='twist is invalid'):
        twist_from_rosbags(cmd)
    bad = TYPESTORE.types['std_msgs/msg/Float64MultiArray'](
        layout=TYPESTORE.types['std_msgs/msg/MultiArrayLayout'](dim=[], data_offset=0),
        data=np.zeros(2))
    with pytest.raises(AdapterError, match='safety message has layout'):
        safety_from_rosbags(bad)


def test_markers_are_the_planner_nodes_markers():
    from msg_adapters.markers import debug_to_markers
    moving = TrackedObstacle(4, 1.0, 2.0, 0.3, 0.5, -0.5, True, ((0.5, 1.2, 1.8), (1.0, 1.5, 1.5)))
    still = TrackedObstacle(7, -1.0, 0.5, 0.2)
    debug = DebugInfo(tracks=(moving, still), chosen_heading=0.5, path=((0.0, 0.0), (1.0, 1.0)))
    pose = Pose2D(0.2, -0.1, 0.3)
    msg = markers_from_decision(Decision(Twist2D(1.0, 0.0), debug=debug), pose, 2_500_000_000)
    kind = 'visualization_msgs/msg/MarkerArray'
    back = TYPESTORE.deserialize_cdr(TYPESTORE.serialize_cdr(msg, kind), kind).markers
    theirs = TYPESTORE.deserialize_cdr(
        rclpy_serialization.serialize_message(debug_to_markers(debug, pose, 2.5)), kind).markers
    assert repr(back) == repr(theirs)  # every field (CDR padding bytes may differ)
    assert [(m.ns, m.type) for m in back] == [('', 0), ('tracks', 3), ('velocities', 0),
                                              ('predictions', 4), ('tracks', 3), ('path', 4),
                                              ('heading', 0)]
    assert back[0].action == 3 and (back[2].points[1].x, back[2].points[1].y) == (1.5, 1.5)


def test_goal_and_twist_round_trip():
    g = goal_to_rosbags(Goal(1.0, -2.0), 7)
    assert (g.pose.position.x, g.pose.position.y, g.header.stamp.nanosec) == (1.0, -2.0, 7)
    assert twist_from_rosbags(twist_to_rosbags(Twist2D(0.3, -0.7))) == Twist2D(0.3, -0.7)
