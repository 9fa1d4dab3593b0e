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
What the lidar shows of the robot's own way: a base reverses only into space its scan covers.

A lidar with a field of view under 360 deg (a 270 deg Hokuyo at the front) leaves a sector
behind the robot unseen. The evasive fan and the stopping shield check their moves against
the points in view only, so a reverse there is blind: a robot that backed away from a mover
at full speed ran into a wall or a pedestrian it could not see. `motion_limits` gives the
decision layers the robot's limits without reverse when the rear half-plane is out of view.
"""

from __future__ import annotations

import dataclasses
import functools
import math

from mld_nav.planner_base import RobotLimits
from mld_nav.types import Scan
import numpy as np

__all__ = ['REAR_HALF', 'rear_in_view', 'scan_sees_rear', 'motion_limits']

REAR_HALF = 0.5 * math.pi  # [rad] the rear: bearings within this of straight behind
_SAMPLES = 181  # bearings of the rear checked against the beams' coverage


@functools.lru_cache(maxsize=16)
def rear_in_view(angle_min: float, increment: float, beams: int, mount_theta: float) -> bool:
    """
    Return whether the beams cover every bearing of the rear half-plane.

    `beams` beams from `angle_min` [rad] by `increment` [rad], in a sensor frame turned by
    `mount_theta` [rad] on the base, each standing for the sector half an increment either
    side of it.
    """
    inc = abs(increment)
    span = inc * beams
    if span >= 2.0 * math.pi - 1e-6:
        return True
    lowest = angle_min if increment > 0.0 else angle_min + increment * (beams - 1)
    start = lowest + mount_theta - 0.5 * inc  # the covered arc: [start, start + span]
    bearings = math.pi + np.linspace(-REAR_HALF, REAR_HALF, _SAMPLES)
    return bool(np.all(np.mod(bearings - start, 2.0 * math.pi) <= span + 1e-9))


def scan_sees_rear(scan: Scan) -> bool:
    """`rear_in_view` for a scan's own angle fields and mount."""
    return rear_in_view(float(scan.angle_min), float(scan.angle_increment), len(scan),
                        float(scan.mount.theta))


def motion_limits(limits: RobotLimits, rear_seen: bool, v_now: float) -> RobotLimits:
    """
    Return the limits the evasive fan and the shield may use.

    `limits`, without reverse when the rear is out of view (`rear_seen` False). A robot
    already backing (`v_now` < 0 [m/s]) gets as floor the speed it can brake to within one
    control period.
    """
    if rear_seen or limits.min_v >= 0.0:
        return limits
    braked = float(v_now) + limits.acc_v * limits.control_period
    return _forward_only(limits, round(min(0.0, max(limits.min_v, braked)), 6))


@functools.lru_cache(maxsize=8)
def _forward_only(limits: RobotLimits, floor: float) -> RobotLimits:
    return dataclasses.replace(limits, min_v=floor)
