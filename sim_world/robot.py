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
The differential-drive robot: command limits and the exact motion of paper eqs. 1-8.

The paper's kinematics (eqs. 1-3): x' = v cos(phi), y' = v sin(phi), phi' = omega. For a
command (v, omega) held constant over a step of length h these integrate in closed form to a
circular arc of radius v / omega (a straight line when omega is 0), which is what
`integrate_arc` returns: no Euler error, whatever the step.
"""

from __future__ import annotations

import math

from mld_nav.types import Pose2D, Twist2D, wrap_angle
import numpy as np
import shapely
from shapely.geometry import Polygon
from sim_world.spec import RobotSpec

__all__ = ['limit_command', 'lagged', 'integrate_arc', 'footprint_corners', 'footprint_polygon',
           'outline_polygon', 'OMEGA_EPS']

OMEGA_EPS = 1e-9  # [rad/s] below this yaw rate a step is integrated as a straight line


def _finite_or_zero(value: float) -> float:
    value = float(value)
    return value if math.isfinite(value) else 0.0


def limit_command(cmd: Twist2D, current: Twist2D, robot: RobotSpec, dt: float) -> Twist2D:
    """
    Return the velocity the robot actually reaches over a step of `dt` [s] when asked for `cmd`.

    A NaN or infinite component is replaced by 0 (a safe stop request). The request is clamped
    to the velocity limits (min_v..max_v, +-max_omega), then the change from `current` is
    clamped to the acceleration limits (acc_v * dt, acc_omega * dt). The result is held
    constant over the step.
    """
    v = min(max(_finite_or_zero(cmd.v), robot.min_v), robot.max_v)
    w = min(max(_finite_or_zero(cmd.omega), -robot.max_omega), robot.max_omega)
    dv, dw = robot.acc_v * dt, robot.acc_omega * dt
    v = min(max(v, current.v - dv), current.v + dv)
    w = min(max(w, current.omega - dw), current.omega + dw)
    return Twist2D(v, w)


def lagged(target: Twist2D, current: Twist2D, lag: float, h: float) -> Twist2D:
    """
    Return the velocity after `h` [s] of a first-order lag (time constant `lag` [s]) to `target`.

    v(h) = target + (current - target) exp(-h / lag), held constant over the sub-step that
    follows (the simulator's sub-steps are short next to `lag`). lag = 0 reaches it at once.
    """
    if lag <= 0.0:
        return target
    k = 1.0 - math.exp(-h / lag)
    return Twist2D(current.v + k * (target.v - current.v),
                   current.omega + k * (target.omega - current.omega))


def integrate_arc(pose: Pose2D, v: float, omega: float, h: float) -> Pose2D:
    """
    Pose after `h` [s] at constant (v [m/s], omega [rad/s]) from `pose`: eqs. 1-3 solved exactly.

    x(h) = x + v/omega (sin(phi + omega h) - sin(phi)), y(h) = y - v/omega (cos(phi + omega h)
    - cos(phi)), phi(h) = phi + omega h; the limit omega -> 0 is the straight line.
    """
    phi = pose.theta
    dphi = omega * h
    if abs(omega) < OMEGA_EPS:
        return Pose2D(pose.x + v * h * math.cos(phi), pose.y + v * h * math.sin(phi),
                      wrap_angle(phi + dphi))
    # chord form (numerically better than differences of sines for small dphi)
    chord = 2.0 * v / omega * math.sin(0.5 * dphi)
    mid = phi + 0.5 * dphi
    return Pose2D(pose.x + chord * math.cos(mid), pose.y + chord * math.sin(mid),
                  wrap_angle(phi + dphi))


def footprint_corners(pose: Pose2D, side: float) -> np.ndarray:
    """Corners (4, 2) [m] of the square footprint at `pose`, counter-clockwise from front-left."""
    h = side / 2.0
    c, s = h * math.cos(pose.theta), h * math.sin(pose.theta)
    ax, ay = c - s, s + c  # front-left corner relative to the centre
    bx, by = -c - s, -s + c  # rear-left
    x, y = pose.x, pose.y
    return np.array([(x + ax, y + ay), (x + bx, y + by), (x - ax, y - ay), (x - bx, y - by)])


def footprint_polygon(pose: Pose2D, side: float) -> Polygon:
    """Return the square footprint at `pose` as a shapely Polygon."""
    return shapely.polygons(footprint_corners(pose, side))


def outline_polygon(pose: Pose2D, outline: np.ndarray) -> Polygon:
    """Return a footprint given by its corners (k, 2) [m] in the base frame, placed at `pose`."""
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    rot = np.array([[c, s], [-s, c]])
    return shapely.polygons(outline @ rot + (pose.x, pose.y))
