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

"""Odometry, Twist, TwistStamped and PoseStamped adapters: round trips and bad input."""

import math

from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from mld_nav.types import Goal, Pose2D, Twist2D
from msg_adapters import (AdapterError, goal_from_msg, goal_to_msg, odometry_from_msg,
                          odometry_to_msg, sec_to_stamp, stamp_to_sec, twist_from_msg,
                          twist_stamped_to_msg, twist_to_msg, yaw_from_quaternion)
import pytest


@pytest.mark.parametrize('theta', [0.0, 0.7, -2.9, math.pi - 1e-9])
def test_odometry_round_trip(theta):
    msg = odometry_to_msg(Pose2D(1.5, -2.0, theta), Twist2D(0.4, -0.3), 7.1)
    assert (msg.header.frame_id, msg.child_frame_id) == ('odom', 'base_link')
    pose, vel, t = odometry_from_msg(msg, frame_id='odom', child_frame_id='base_link')
    assert (pose.x, pose.y) == (1.5, -2.0)
    assert pose.theta == pytest.approx(theta, abs=1e-12)
    assert vel == Twist2D(0.4, -0.3)
    assert t == pytest.approx(7.1, abs=1e-9)


def test_unnormalised_quaternion_gives_its_yaw():
    msg = odometry_to_msg(Pose2D(0, 0, 1.0), Twist2D(), 0.0)
    q = msg.pose.pose.orientation
    q.z, q.w = 3 * q.z, 3 * q.w
    assert yaw_from_quaternion(q) == pytest.approx(1.0)


@pytest.mark.parametrize('mutate, match', [
    (lambda m: setattr(m.pose.pose.orientation, 'w', 0.0), 'quaternion is invalid'),
    (lambda m: setattr(m.pose.pose.position, 'x', float('nan')), 'position has non-finite'),
    (lambda m: setattr(m.twist.twist.linear, 'x', float('inf')), 'twist has non-finite'),
    (lambda m: setattr(m, 'child_frame_id', 'base_footprint'), "child frame is 'base_foot"),
])
def test_bad_odometry_raises(mutate, match):
    msg = odometry_to_msg(Pose2D(), Twist2D(), 0.0)
    msg.pose.pose.orientation.z = 0.0
    msg.pose.pose.orientation.w = 1.0 if 'quaternion' not in match else 0.0
    mutate(msg)
    with pytest.raises(AdapterError, match=match):
        odometry_from_msg(msg, frame_id='odom', child_frame_id='base_link')


def test_twist_and_twist_stamped_round_trip():
    cmd = Twist2D(0.25, -1.5)
    assert twist_from_msg(twist_to_msg(cmd)) == cmd
    stamped = twist_stamped_to_msg(cmd, 2.5)
    assert stamped.header.frame_id == 'base_link'
    assert stamp_to_sec(stamped.header.stamp) == 2.5
    assert twist_from_msg(stamped) == cmd


@pytest.mark.parametrize('v, w, match', [(float('nan'), 0.0, 'non-finite'),
                                         (0.0, float('-inf'), 'non-finite'),
                                         (1e6, 0.0, 'absurd')])
def test_bad_twist_raises(v, w, match):
    msg = Twist()
    msg.linear.x, msg.angular.z = v, w
    with pytest.raises(AdapterError, match=match):
        twist_from_msg(msg)
    with pytest.raises(AdapterError, match=match):
        twist_from_msg(TwistStamped(twist=msg))


def test_goal_round_trip_and_frames():
    msg = goal_to_msg(Goal(3.0, 4.0, 0.3), t=1.0)
    assert goal_from_msg(msg, 0.25) == Goal(3.0, 4.0, 0.25)
    msg.header.frame_id = ''
    assert goal_from_msg(msg, 0.25) == Goal(3.0, 4.0, 0.25)
    msg.header.frame_id = 'map'
    with pytest.raises(AdapterError, match="goal frame is 'map', expected one of"):
        goal_from_msg(msg, 0.25)
    assert goal_from_msg(msg, 0.25, frames=('odom', 'map')).x == 3.0
    nan_goal = PoseStamped()
    nan_goal.pose.position.y = float('nan')
    with pytest.raises(AdapterError, match='goal position has non-finite'):
        goal_from_msg(nan_goal, 0.2)


def test_stamps_round_trip_and_refuse_negative_time():
    assert stamp_to_sec(sec_to_stamp(123.456789012)) == pytest.approx(123.456789012, abs=1e-9)
    with pytest.raises(AdapterError, match='time must be finite and >= 0'):
        sec_to_stamp(-1.0)
