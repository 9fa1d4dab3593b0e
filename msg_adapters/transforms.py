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
geometry_msgs/TransformStamped <-> planar poses (REP-105 frames), for tf2 and /tf publishers.

Planar only: x, y and the yaw of the rotation; a transform whose rotation is not about z is
still read by its yaw (a scanner mounted upside down is not a planar scanner).
"""

from __future__ import annotations

import math

from geometry_msgs.msg import TransformStamped
from mld_nav.types import Pose2D
from msg_adapters.errors import AdapterError
from msg_adapters.motion import quaternion_from_yaw
from msg_adapters.rules import yaw_from_quaternion
from msg_adapters.stamps import sec_to_stamp

__all__ = ['pose_from_transform', 'transform_to_msg', 'compose', 'tf_message_type',
           'tf_message']


def pose_from_transform(msg: TransformStamped) -> Pose2D:
    """Return the child frame's planar pose in the parent frame; non-finite values raise."""
    tr = msg.transform.translation
    x, y = float(tr.x), float(tr.y)
    if not (math.isfinite(x) and math.isfinite(y)):
        raise AdapterError(f'transform {msg.header.frame_id} <- {msg.child_frame_id} has '
                           f'non-finite translation ({x}, {y})')
    return Pose2D(x, y, yaw_from_quaternion(msg.transform.rotation))


def transform_to_msg(pose: Pose2D, t: float, parent: str, child: str) -> TransformStamped:
    """Return a TransformStamped placing `child` at `pose` in `parent` at time `t` [s]."""
    msg = TransformStamped()
    msg.header.stamp = sec_to_stamp(t)
    msg.header.frame_id = parent
    msg.child_frame_id = child
    msg.transform.translation.x = float(pose.x)
    msg.transform.translation.y = float(pose.y)
    msg.transform.rotation = quaternion_from_yaw(pose.theta)
    return msg


def compose(a: Pose2D, b: Pose2D) -> Pose2D:
    """Return the pose b given in frame a, in a's parent: a * b."""
    c, s = math.cos(a.theta), math.sin(a.theta)
    return Pose2D(a.x + c * b.x - s * b.y, a.y + s * b.x + c * b.y,
                  math.remainder(a.theta + b.theta, 2.0 * math.pi))


def tf_message_type():
    """tf2_msgs/msg/TFMessage, or None where tf2_msgs is not installed (it is not on PyPI)."""
    try:
        from tf2_msgs.msg import TFMessage
    except ImportError:
        return None
    return TFMessage


def tf_message(transforms: list[TransformStamped]):
    """Return a TFMessage (for /tf or /tf_static) of `transforms`; tf2_msgs must be installed."""
    return tf_message_type()(transforms=list(transforms))
