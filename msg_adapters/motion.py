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
Odometry, Twist / TwistStamped, PoseStamped <-> Pose2D, Twist2D, Goal.

Planar only (REP-103): yaw from the quaternion, x forward and z yaw rate from the twist.
"""

from __future__ import annotations

import math

from geometry_msgs.msg import PoseStamped, Quaternion, Twist, TwistStamped
from mld_nav.types import Goal, Pose2D, Twist2D
from msg_adapters.errors import AdapterError
from msg_adapters.rules import MAX_SPEED, yaw_from_quaternion
from msg_adapters.stamps import sec_to_stamp, stamp_to_sec
from nav_msgs.msg import Odometry

__all__ = ['yaw_from_quaternion', 'quaternion_from_yaw', 'odometry_from_msg', 'odometry_to_msg',
           'twist_from_msg', 'twist_to_msg', 'twist_stamped_to_msg', 'goal_from_msg',
           'goal_to_msg', 'MAX_SPEED']


def quaternion_from_yaw(yaw: float) -> Quaternion:
    """Return the quaternion of a rotation by `yaw` [rad] about z."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def _finite(name: str, *values: float) -> None:
    if not all(math.isfinite(float(v)) for v in values):
        raise AdapterError(f'{name} has non-finite values: {values}')


def odometry_from_msg(msg: Odometry, frame_id: str | None = None,
                      child_frame_id: str | None = None) -> tuple[Pose2D, Twist2D, float]:
    """Return (pose in the odom frame, velocity in the base frame, stamp [s])."""
    if frame_id is not None and msg.header.frame_id != frame_id:
        raise AdapterError(f'odometry frame is {msg.header.frame_id!r}, expected {frame_id!r}')
    if child_frame_id is not None and msg.child_frame_id != child_frame_id:
        raise AdapterError(f'odometry child frame is {msg.child_frame_id!r}, '
                           f'expected {child_frame_id!r}')
    p = msg.pose.pose.position
    _finite('odometry position', p.x, p.y)
    pose = Pose2D(float(p.x), float(p.y), yaw_from_quaternion(msg.pose.pose.orientation))
    return pose, _twist2d(msg.twist.twist, 'odometry twist'), stamp_to_sec(msg.header.stamp)


def odometry_to_msg(pose: Pose2D, velocity: Twist2D, t: float, frame_id: str = 'odom',
                    child_frame_id: str = 'base_link') -> Odometry:
    """Return an Odometry message for a planar pose and body velocity at time `t` [s]."""
    msg = Odometry()
    msg.header.stamp = sec_to_stamp(t)
    msg.header.frame_id = frame_id
    msg.child_frame_id = child_frame_id
    msg.pose.pose.position.x = float(pose.x)
    msg.pose.pose.position.y = float(pose.y)
    msg.pose.pose.orientation = quaternion_from_yaw(pose.theta)
    msg.twist.twist.linear.x = float(velocity.v)
    msg.twist.twist.angular.z = float(velocity.omega)
    return msg


def _twist2d(twist: Twist, name: str) -> Twist2D:
    v, w = float(twist.linear.x), float(twist.angular.z)
    _finite(name, v, w)
    if abs(v) > MAX_SPEED or abs(w) > MAX_SPEED:
        raise AdapterError(f'{name} is absurd: linear.x={v}, angular.z={w}')
    return Twist2D(v, w)


def twist_from_msg(msg: Twist | TwistStamped) -> Twist2D:
    """Return the planar command of a Twist or TwistStamped; NaN, inf or absurd speeds raise."""
    twist = msg.twist if isinstance(msg, TwistStamped) else msg
    return _twist2d(twist, 'twist')


def twist_to_msg(cmd: Twist2D) -> Twist:
    """Return a Twist for a planar command."""
    msg = Twist()
    msg.linear.x = float(cmd.v)
    msg.angular.z = float(cmd.omega)
    return msg


def twist_stamped_to_msg(cmd: Twist2D, t: float, frame_id: str = 'base_link') -> TwistStamped:
    """Return a TwistStamped for a planar command at time `t` [s]."""
    msg = TwistStamped()
    msg.header.stamp = sec_to_stamp(t)
    msg.header.frame_id = frame_id
    msg.twist = twist_to_msg(cmd)
    return msg


def goal_from_msg(msg: PoseStamped, tolerance: float,
                  frames: tuple[str, ...] = ('odom',)) -> Goal:
    """
    Return a Goal from a PoseStamped; its frame must be one of `frames` (no tf2 here).

    An empty frame_id is read as the first accepted frame.
    """
    frame = msg.header.frame_id or frames[0]
    if frame not in frames:
        raise AdapterError(f'goal frame is {frame!r}, expected one of {list(frames)}')
    p = msg.pose.position
    _finite('goal position', p.x, p.y)
    return Goal(float(p.x), float(p.y), float(tolerance))


def goal_to_msg(goal: Goal, t: float = 0.0, frame_id: str = 'odom') -> PoseStamped:
    """Return a PoseStamped at the goal position (identity orientation)."""
    msg = PoseStamped()
    msg.header.stamp = sec_to_stamp(t)
    msg.header.frame_id = frame_id
    msg.pose.position.x = float(goal.x)
    msg.pose.position.y = float(goal.y)
    msg.pose.orientation.w = 1.0
    return msg
