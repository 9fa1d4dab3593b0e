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
sensor_msgs/LaserScan <-> mld_nav.types.Scan.

The geometry comes from the message's own angle fields (docs/design.md, "ROS conventions"), never
from assumptions. Readings follow REP-117: +inf is "no return", NaN is "invalid", -inf is
"too close to measure". Defined conversions of unusual readings:

- +inf stays +inf (no return within range);
- a finite reading below range_min or above range_max, NaN, or a negative value becomes NaN
  (invalid: LaserScan's rule is to discard them);
- -inf becomes range_min, at least 5 cm (something is closer than the sensor can see: an
  obstacle at range_min, assume the worst).
"""

from __future__ import annotations

import array

from mld_nav.types import Pose2D, Scan
from msg_adapters.errors import AdapterError
from msg_adapters.rules import check_scan_fields, clean_ranges, MAX_BEAMS
from msg_adapters.stamps import sec_to_stamp, stamp_to_sec
import numpy as np
from sensor_msgs.msg import LaserScan

__all__ = ['scan_from_msg', 'scan_to_msg', 'MAX_BEAMS']


def scan_from_msg(msg: LaserScan, mount: Pose2D = Pose2D(),
                  frame_id: str | None = None) -> Scan:
    """
    Convert a LaserScan to a Scan.

    Parameters
    ----------
    msg : LaserScan
        the message
    mount : Pose2D
        the pose of the scan frame in the robot's base frame (no tf2 here)
    frame_id : str or None
        when given, the only accepted header.frame_id

    Raises
    ------
    AdapterError
        wrong frame, empty or absurdly long ranges, non-finite or zero angle increment,
        a range interval that is not 0 <= range_min < range_max, or a ranges length that
        does not match (angle_max - angle_min) / angle_increment + 1 within one beam.

    """
    if frame_id is not None and msg.header.frame_id != frame_id:
        raise AdapterError(f'scan frame is {msg.header.frame_id!r}, expected {frame_id!r}')
    check_scan_fields(msg)
    r_min, r_max = float(msg.range_min), float(msg.range_max)
    return Scan(clean_ranges(msg.ranges, r_min, r_max),
                float(msg.angle_min), float(msg.angle_increment), r_min, r_max,
                stamp_to_sec(msg.header.stamp), mount)


def scan_to_msg(scan: Scan, frame_id: str = 'base_scan') -> LaserScan:
    """Convert a Scan to a LaserScan (ranges float32, angle_max from the beam count)."""
    msg = LaserScan()
    msg.header.stamp = sec_to_stamp(scan.stamp)
    msg.header.frame_id = frame_id
    msg.angle_min = float(scan.angle_min)
    msg.angle_increment = float(scan.angle_increment)
    msg.angle_max = float(scan.angle_min + scan.angle_increment * (len(scan) - 1))
    msg.range_min = float(scan.range_min)
    msg.range_max = float(scan.range_max)
    # from bytes: an array.array made from an ndarray converts beam by beam (0.2-0.4 ms for
    # 1081 beams, against 5-11 us)
    msg.ranges = array.array('f', np.asarray(scan.ranges, dtype=np.float32).tobytes())
    return msg
