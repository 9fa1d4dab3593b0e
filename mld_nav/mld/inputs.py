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
Defined behaviour for bad input to MLDPlanner.step (never an exception, never a wild command).

| input                                   | behaviour                                         |
|-----------------------------------------|---------------------------------------------------|
| NaN / +-inf / <= 0 / out-of-range beams | the beam is ignored (perception.py)               |
| empty scan, angle metadata not matching | brake to a stop, reason given, tracks reset       |
| pose or t not finite                    | brake to a stop, reason given                     |
| t equal to the previous step            | brake, reason 'time did not advance'              |
| t earlier than the previous step        | brake, tracks reset (clock jumped back)           |
| pose jump beyond max_v * dt + max_jump  | tracks and memory reset, planning continues       |
| velocity not finite                     | the last command is used as the measured velocity |
| goal at the robot's position            | REACHED at once                                   |
| goal inside static obstacle points      | FAILED after `goal_blocked_after` seconds         |
"""

from __future__ import annotations

import math

from mld_nav.types import Pose2D, Twist2D

__all__ = ['pose_problem', 'time_problem', 'pose_jumped', 'measured_velocity']


def pose_problem(pose: Pose2D) -> str:
    """Why a pose is unusable ('' when fine)."""
    if not all(math.isfinite(v) for v in (pose.x, pose.y, pose.theta)):
        return f'invalid pose ({pose.x}, {pose.y}, {pose.theta})'
    return ''


def time_problem(t: float, last_t: float | None) -> str:
    """Why a step time is unusable ('' when fine)."""
    if not math.isfinite(t):
        return f'invalid time {t}'
    if last_t is not None and t == last_t:
        return 'time did not advance'
    if last_t is not None and t < last_t:
        return f'time went backwards ({last_t} -> {t})'
    return ''


def pose_jumped(pose: Pose2D, last: Pose2D | None, dt: float, max_v: float,
                allowance: float) -> bool:
    """
    Tell whether the robot moved farther than its speed allows.

    An odometry reset or a teleport.
    """
    if last is None:
        return False
    return math.hypot(pose.x - last.x, pose.y - last.y) > max_v * max(dt, 0.0) * 1.5 + allowance


def measured_velocity(velocity: Twist2D, last_cmd: Twist2D) -> Twist2D:
    """
    Return the velocity the acceleration limits are applied around.

    The last command if not finite.
    """
    if math.isfinite(velocity.v) and math.isfinite(velocity.omega):
        return velocity
    return last_cmd
