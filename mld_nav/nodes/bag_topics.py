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
The topics the recorder writes to its rosbag2, their types and how QoS is noted in the bag.

Recorded QoS is what the publishers offered (from the ROS graph), as `ros2 bag record` does;
the subscription's own profile is the fallback when no publisher is known.
"""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from msg_adapters.transforms import tf_message_type
from nav_msgs.msg import Odometry
from rclpy.qos import (qos_profile_sensor_data, QoSDurabilityPolicy, QoSProfile,
                       QoSReliabilityPolicy)
from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness, QosReliability,
                                QosTime)
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from std_msgs.msg import Float64MultiArray
from visualization_msgs.msg import MarkerArray

__all__ = ['recorded_topics', 'to_bag_qos', 'msgtype_name', 'LATCHED', 'BEST_EFFORT_10']

LATCHED = QoSProfile(depth=1, durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)
BEST_EFFORT_10 = QoSProfile(depth=10, reliability=QoSReliabilityPolicy.BEST_EFFORT)


def recorded_topics(stamped_cmd: bool) -> dict[str, tuple[type, QoSProfile]]:
    """
    Topic -> (message class, subscription QoS) of everything the recorder records.

    Names are relative (they follow the node's namespace) except /clock, which is global in
    ROS; the bag holds the resolved names (/scan, ... in the root namespace).
    """
    topics = {
        'scan': (LaserScan, qos_profile_sensor_data),
        'odom': (Odometry, BEST_EFFORT_10),
        'cmd_vel': (TwistStamped if stamped_cmd else Twist, QoSProfile(depth=10)),
        'goal_pose': (PoseStamped, QoSProfile(depth=10)),
        '/clock': (Clock, QoSProfile(depth=10)),
        'planner_status': (DiagnosticArray, LATCHED),
        'planner_markers': (MarkerArray, QoSProfile(depth=10)),
        'sim/ground_truth': (Odometry, QoSProfile(depth=100)),
        'sim/safety': (Float64MultiArray, QoSProfile(depth=100)),
        'sim/obstacles': (MarkerArray, QoSProfile(depth=10)),
    }
    tf = tf_message_type()
    if tf is not None:  # tf2_msgs is there on a ROS install (not from PyPI)
        topics['/tf'] = (tf, QoSProfile(depth=100))
        topics['/tf_static'] = (tf, LATCHED)
    return topics


def msgtype_name(cls: type) -> str:
    """'sensor_msgs/msg/LaserScan' for sensor_msgs.msg.LaserScan."""
    return f'{cls.__module__.split(".")[0]}/msg/{cls.__name__}'


def _time(duration) -> QosTime:
    ns = duration.nanoseconds
    if ns >= 2**63 - 1 or ns < 0:  # "infinite" in rclpy
        return QosTime(0, 0)
    return QosTime(ns // 1_000_000_000, ns % 1_000_000_000)


def to_bag_qos(q: QoSProfile) -> Qos:
    """Return the rosbags record of an rclpy QoSProfile (the enums share their values)."""
    return Qos(history=QosHistory(int(q.history)), depth=int(q.depth),
               reliability=QosReliability(int(q.reliability)),
               durability=QosDurability(int(q.durability)),
               deadline=_time(q.deadline), lifespan=_time(q.lifespan),
               liveliness=QosLiveliness(int(q.liveliness)),
               liveliness_lease_duration=_time(q.liveliness_lease_duration),
               avoid_ros_namespace_conventions=bool(q.avoid_ros_namespace_conventions))
