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
The conversion rules shared by the ROS-message and the rosbags adapters (no ROS import).

rclpy messages and rosbags' typestore messages have the same field names, so one set of
duck-typed checks serves `msg_adapters.laser`, `msg_adapters.motion` and
`msg_adapters.rosbags_adapters`: a scan or a twist that the planner node rejects, the replay
rejects too, for the same reason.
"""

from __future__ import annotations

import math

from msg_adapters.errors import AdapterError
import numpy as np

__all__ = ['MAX_BEAMS', 'MAX_SPEED', 'SAFETY_LABEL', 'check_scan_fields', 'clean_ranges',
           'yaw_from_quaternion', 'twist_values', 'safety_values']

MAX_BEAMS = 100_000  # more beams than any planar lidar makes: a corrupt message
MAX_SPEED = 100.0  # [m/s] and [rad/s]: a command beyond this is corrupt, not ambitious
NEAREST = 0.05  # [m] nearest a -inf beam is put (range_min 0: a point inside the robot)
SAFETY_LABEL = 't,clearance,collision'  # layout of the simulator's /sim/safety array


def check_scan_fields(msg) -> None:
    """
    Raise AdapterError unless a LaserScan's fields are consistent.

    Empty or absurdly long ranges, non-finite or zero angle increment, a range interval that is
    not 0 <= range_min < range_max, or a ranges length that does not match
    (angle_max - angle_min) / angle_increment + 1 within one beam.
    """
    n = len(msg.ranges)
    if n == 0:
        raise AdapterError('scan has no ranges')
    if n > MAX_BEAMS:
        raise AdapterError(f'scan has {n} ranges, more than {MAX_BEAMS}')
    a_min, a_max, inc = float(msg.angle_min), float(msg.angle_max), float(msg.angle_increment)
    if not all(math.isfinite(v) for v in (a_min, a_max, inc)) or inc == 0.0:
        raise AdapterError(f'scan angles are invalid: angle_min={a_min}, angle_max={a_max}, '
                           f'angle_increment={inc}')
    r_min, r_max = float(msg.range_min), float(msg.range_max)
    if not (math.isfinite(r_min) and math.isfinite(r_max) and 0.0 <= r_min < r_max):
        raise AdapterError(f'scan range interval is invalid: range_min={r_min}, '
                           f'range_max={r_max}')
    expected = (a_max - a_min) / inc + 1.0
    if abs(expected - n) > 1.0:
        raise AdapterError(f'scan has {n} ranges but its angles imply {expected:.1f} '
                           f'(angle_min={a_min}, angle_max={a_max}, angle_increment={inc})')


def clean_ranges(r: np.ndarray, r_min: float, r_max: float) -> np.ndarray:
    """
    Apply REP-117 to raw ranges.

    +inf stays +inf (no return within range); NaN, a negative value, or a finite value below
    range_min or above range_max -> NaN (invalid: the message's own rule is to discard them);
    -inf -> range_min, at least NEAREST (something is closer than the sensor can see: an
    obstacle at range_min, assume the worst).
    """
    out = np.array(r, dtype=np.float64, copy=True)
    too_close = np.isneginf(out)
    with np.errstate(invalid='ignore'):
        out[(out < r_min) | (np.isfinite(out) & (out > r_max))] = np.nan
    out[too_close] = max(r_min, NEAREST)
    return out


def yaw_from_quaternion(q) -> float:
    """Yaw [rad] of a quaternion (normalised first); a zero or non-finite one raises."""
    w, x, y, z = float(q.w), float(q.x), float(q.y), float(q.z)
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    if not math.isfinite(norm) or norm < 1e-9:
        raise AdapterError(f'orientation quaternion is invalid: ({x}, {y}, {z}, {w})')
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    if x == 0.0 and y == 0.0:  # a pure yaw: 2 atan2(z, w) is closer to the original angle
        yaw = 2.0 * math.atan2(z, w)
        if yaw > math.pi:
            return yaw - 2.0 * math.pi
        return yaw + 2.0 * math.pi if yaw < -math.pi else yaw
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def twist_values(twist, name: str) -> tuple[float, float]:
    """(linear.x, angular.z) of a geometry_msgs/Twist; non-finite or absurd values raise."""
    v, w = float(twist.linear.x), float(twist.angular.z)
    if not (math.isfinite(v) and math.isfinite(w)) or abs(v) > MAX_SPEED or abs(w) > MAX_SPEED:
        raise AdapterError(f'{name} is invalid: linear.x={v}, angular.z={w}')
    return v, w


def safety_values(msg) -> tuple[float, float, bool]:
    """
    Return /sim/safety (Float64MultiArray) as (t [s], clearance [m], collision).

    Other layouts raise.
    """
    labels = [d.label for d in msg.layout.dim]
    if labels != [SAFETY_LABEL] or len(msg.data) != 3:
        raise AdapterError(f'safety message has layout {labels} and {len(msg.data)} values, '
                           f'expected [{SAFETY_LABEL!r}] and 3')
    t, clearance, collision = (float(v) for v in msg.data)
    if not math.isfinite(t):
        raise AdapterError(f'safety message has time {t}')
    return t, clearance, collision != 0.0
