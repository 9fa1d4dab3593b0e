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
A path tracker for a differential-drive robot: follow a polyline within the robot's limits.

Pure pursuit restricted to the current segment (the carrot never leaves the segment, so the
robot does not cut the corners a shortcut path wraps around obstacles), turn in place when the
heading error is large, and a speed profile that brakes for sharp corners and the goal:
v(vertex) = min(v_corner, sqrt(v(next)^2 + 2 a L)). Every command respects max_v, max_omega
and the acceleration limits relative to the measured velocity, over one control period.
"""

from __future__ import annotations

import math

from mld_nav.planner_base import RobotLimits
from mld_nav.types import Pose2D, Twist2D, wrap_angle
import numpy as np

__all__ = ['PathTracker']

_SWITCH = 0.05  # [m] a vertex this near counts as reached
_BRAKE = 0.8  # share of the acceleration limit the speed profile plans with


class PathTracker:
    """Follows one polyline; `set_path` replaces it."""

    def __init__(self, limits: RobotLimits, lookahead: float, rotate_threshold: float) -> None:
        self.limits = limits
        self.lookahead = float(lookahead)  # [m]
        self.rotate_threshold = float(rotate_threshold)  # [rad]
        self.path = np.zeros((0, 2))
        self.index = 0  # current segment: path[index] -> path[index + 1]
        self.vertex_speed = np.zeros(0)  # [m/s] allowed speed at each vertex

    def set_path(self, path: np.ndarray) -> None:
        """Follow `path` (m, 2) [m] from its first vertex."""
        self.path = np.asarray(path, float).reshape(-1, 2)
        self.index = 0
        self.vertex_speed = self._speed_profile()

    def _speed_profile(self) -> np.ndarray:
        """Backward pass: corner speed limits, then what braking allows before each vertex."""
        n = len(self.path)
        v = np.zeros(n)
        a = _BRAKE * self.limits.acc_v
        for j in range(n - 2, 0, -1):
            turn = abs(_turn_angle(self.path[j - 1], self.path[j], self.path[j + 1]))
            corner = self.limits.max_v * max(0.0, 1.0 - turn / self.rotate_threshold) ** 2
            seg = float(np.linalg.norm(self.path[j + 1] - self.path[j]))
            v[j] = min(corner, math.sqrt(v[j + 1] ** 2 + 2.0 * a * seg))
        return v

    def remaining(self, pose: Pose2D, horizon: float) -> np.ndarray:
        """Return the path ahead of the robot, from its position, cut after `horizon` [m]."""
        pts = [np.array([pose.x, pose.y])]
        left = horizon
        for j in range(self.index + 1, len(self.path)):
            step = float(np.linalg.norm(self.path[j] - pts[-1]))
            if step >= left:
                pts.append(pts[-1] + (self.path[j] - pts[-1]) * (left / max(step, 1e-12)))
                break
            pts.append(self.path[j])
            left -= step
        return np.array(pts)

    def command(self, pose: Pose2D, velocity: Twist2D) -> Twist2D:
        """Return the command that follows the path from `pose`, within the limits."""
        if len(self.path) < 2:
            return self.brake(velocity)
        pos = np.array([pose.x, pose.y])
        self._advance(pos)
        a, b = self.path[self.index], self.path[self.index + 1]
        target = _carrot(pos, a, b, self.lookahead)
        error = wrap_angle(math.atan2(target[1] - pos[1], target[0] - pos[0]) - pose.theta)
        d_end = float(np.linalg.norm(b - pos))
        v_end = self.vertex_speed[self.index + 1]
        dt = self.limits.control_period
        v_des = min(self.limits.max_v,
                    math.sqrt(v_end ** 2 + 2.0 * _BRAKE * self.limits.acc_v * d_end),
                    v_end + d_end / dt)
        if abs(error) > self.rotate_threshold:
            v_des = 0.0  # turn in place first
        else:
            v_des *= max(0.0, math.cos(error))
        return self._within_limits(v_des, self._turn_rate(error), velocity)

    def brake(self, velocity: Twist2D) -> Twist2D:
        """Slow down to a stop as fast as the acceleration limits allow."""
        return self._within_limits(0.0, 0.0, velocity)

    def _advance(self, pos: np.ndarray) -> None:
        """Move to the next segment once the current one's end is reached or passed."""
        while self.index < len(self.path) - 2:
            a, b = self.path[self.index], self.path[self.index + 1]
            ab = b - a
            t = float(np.dot(pos - a, ab) / max(np.dot(ab, ab), 1e-12))
            if t >= 1.0 or np.linalg.norm(b - pos) < _SWITCH:
                self.index += 1
            else:
                break

    def _turn_rate(self, error: float) -> float:
        """Yaw rate [rad/s] that removes `error` without overshoot (bang-bang with braking)."""
        lim = self.limits
        rate = min(lim.max_omega, math.sqrt(2.0 * _BRAKE * lim.acc_omega * abs(error)),
                   abs(error) / lim.control_period)
        return math.copysign(rate, error)

    def limited(self, v: float, omega: float, velocity: Twist2D) -> Twist2D:
        """(v, omega) clamped to the robot's velocity and acceleration limits."""
        return self._within_limits(v, omega, velocity)

    def _within_limits(self, v: float, omega: float, velocity: Twist2D) -> Twist2D:
        """Clamp (v, omega) to the velocity limits and to what acceleration allows in one step."""
        lim = self.limits
        dt = lim.control_period
        v0 = velocity.v if math.isfinite(velocity.v) else 0.0
        w0 = velocity.omega if math.isfinite(velocity.omega) else 0.0
        v = min(max(v, v0 - lim.acc_v * dt), v0 + lim.acc_v * dt)
        omega = min(max(omega, w0 - lim.acc_omega * dt), w0 + lim.acc_omega * dt)
        v = min(max(v, lim.min_v), lim.max_v)
        omega = min(max(omega, -lim.max_omega), lim.max_omega)
        return Twist2D(float(v), float(omega))


def _carrot(pos: np.ndarray, a: np.ndarray, b: np.ndarray, lookahead: float) -> np.ndarray:
    """Return the point `lookahead` past pos's projection on segment a-b, clipped to b."""
    ab = b - a
    length = float(np.linalg.norm(ab))
    if length < 1e-9:
        return b
    s = float(np.dot(pos - a, ab)) / length
    return a + ab * (min(max(s, 0.0) + lookahead, length) / length)


def _turn_angle(p0: np.ndarray, p1: np.ndarray, p2: np.ndarray) -> float:
    """Heading change [rad] at p1 between segments p0-p1 and p1-p2."""
    h0 = math.atan2(p1[1] - p0[1], p1[0] - p0[0])
    h1 = math.atan2(p2[1] - p1[1], p2[0] - p1[0])
    return wrap_angle(h1 - h0)
