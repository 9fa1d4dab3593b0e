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
Scan and steering helpers shared by the baselines.

All of them read the scan the same way (beam geometry from the Scan's own fields, the sensor
mount applied, invalid beams dropped) and turn a desired heading into a differential-drive
command the same way, so the comparison differs only in the planning rule itself.
"""

from __future__ import annotations

import math

from mld_nav.planner_base import RobotLimits
from mld_nav.types import DebugInfo, Decision, Goal, Pose2D, Scan, Status, Twist2D, wrap_angle
import numpy as np

__all__ = ['points_in_robot_frame', 'points_in_world_frame', 'polar_in_robot_frame',
           'steer_to_heading', 'valid_inputs', 'goal_decision', 'stop_before_step', 'clamp_twist',
           'corridor_clear', 'braking_speed']


def points_in_robot_frame(scan: Scan) -> np.ndarray:
    """Scan returns as (n, 2) points [m] in the robot's base frame; no-return beams dropped."""
    r = np.asarray(scan.ranges, dtype=float)
    a = scan.angles
    ok = np.isfinite(r) & (r >= scan.range_min) & (r < scan.range_max)
    r, a = r[ok], a[ok]
    m = scan.mount
    c, s = math.cos(m.theta), math.sin(m.theta)
    xs, ys = r * np.cos(a), r * np.sin(a)
    return np.column_stack((m.x + c * xs - s * ys, m.y + s * xs + c * ys))


def points_in_world_frame(scan: Scan, pose: Pose2D) -> np.ndarray:
    """Scan returns as (n, 2) points [m] in the odometry frame."""
    p = points_in_robot_frame(scan)
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    return np.column_stack((pose.x + c * p[:, 0] - s * p[:, 1],
                            pose.y + s * p[:, 0] + c * p[:, 1]))


def polar_in_robot_frame(scan: Scan) -> tuple[np.ndarray, np.ndarray]:
    """Scan returns as (bearing [rad], distance [m]) from the robot's centre, robot frame."""
    p = points_in_robot_frame(scan)
    return np.arctan2(p[:, 1], p[:, 0]), np.hypot(p[:, 0], p[:, 1])


def corridor_clear(points: np.ndarray, heading: float, length: float, half_width: float) -> bool:
    """Return True when no robot-frame point lies in the rectangle ahead along `heading` [rad]."""
    if points.size == 0:
        return True
    c, s = math.cos(heading), math.sin(heading)
    along = points[:, 0] * c + points[:, 1] * s
    across = -points[:, 0] * s + points[:, 1] * c
    inside = (along > 0.0) & (along < length) & (np.abs(across) < half_width)
    return not bool(np.any(inside))


def clamp_twist(v: float, omega: float, limits: RobotLimits) -> Twist2D:
    """
    Return a command inside the velocity limits.

    The world also applies the acceleration limits.
    """
    v = min(max(v, limits.min_v), limits.max_v)
    omega = min(max(omega, -limits.max_omega), limits.max_omega)
    return Twist2D(float(v), float(omega))


def steer_to_heading(heading_error: float, speed: float, limits: RobotLimits,
                     gain: float = 2.5) -> Twist2D:
    """
    Turn toward a relative heading [rad] while driving at up to `speed` [m/s].

    Proportional yaw rate, saturated; forward speed scaled by cos(error) so the robot turns on
    the spot for a direction behind it (a differential drive cannot move sideways).
    """
    err = wrap_angle(heading_error)
    omega = gain * err
    v = speed * max(0.0, math.cos(err)) ** 2 if abs(err) < math.pi / 2 else 0.0
    return clamp_twist(v, omega, limits)


def valid_inputs(scan: Scan, pose: Pose2D) -> str:
    """Why the inputs cannot be used ('' when they can): a defined stop instead of a crash."""
    if not all(math.isfinite(v) for v in (pose.x, pose.y, pose.theta)):
        return 'non-finite pose'
    if not math.isfinite(scan.angle_min) or not math.isfinite(scan.angle_increment):
        return 'non-finite scan geometry'
    if len(scan) == 0:
        return 'empty scan'
    return ''


def goal_decision(goal: Goal | None, pose: Pose2D, mode: str) -> Decision | None:
    """Return a stop decision when there is no goal or it is reached, else None."""
    if goal is None:
        return Decision.stop(Status.FAILED, 'no goal: call reset(goal) first',
                             DebugInfo(mode=mode))
    if pose.distance_to(goal.x, goal.y) <= goal.tolerance:
        return Decision.stop(Status.REACHED, 'goal reached', DebugInfo(mode='reached'))
    return None


def stop_before_step(goal: Goal | None, scan: Scan, pose: Pose2D, mode: str) -> Decision | None:
    """
    Return the decision a baseline answers before planning, or None to plan.

    No goal -> FAILED; goal reached -> REACHED; bad input -> RUNNING with a zero command and the
    reason (the next good scan resumes).
    """
    done = goal_decision(goal, pose, mode)
    if done is not None:
        return done
    bad = valid_inputs(scan, pose)
    if bad:
        return Decision.stop(Status.RUNNING, bad, DebugInfo(mode=mode))
    return None


def braking_speed(points: np.ndarray, heading: float, limits: RobotLimits,
                  margin: float = 0.1, horizon: float = 4.0) -> float:
    """
    Highest speed [m/s] from which the robot can still stop before the first point ahead.

    d = v dt + v^2 / (2 a): the command is held for one control period dt before the next one
    can brake. d is the free distance [m] along the robot-frame `heading` in a corridor of
    half-width circumradius + `margin`, less the circumradius and `margin`; `horizon` [m] caps
    the look-ahead.
    """
    if points.size == 0:
        return limits.max_v
    c, s = math.cos(heading), math.sin(heading)
    along = points[:, 0] * c + points[:, 1] * s
    across = -points[:, 0] * s + points[:, 1] * c
    ahead = (along > 0.0) & (np.abs(across) < limits.radius + margin)
    free = float(np.min(along[ahead])) if np.any(ahead) else horizon
    d = max(0.0, min(free, horizon) - limits.radius - margin)
    a, dt = limits.acc_v, limits.control_period
    return min(limits.max_v, -a * dt + math.sqrt((a * dt) ** 2 + 2.0 * a * d))
