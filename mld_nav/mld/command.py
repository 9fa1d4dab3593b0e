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
The command (v, omega) for the differential-drive base (paper eqs. 1-8), within its limits.

Turn toward the chosen heading (omega proportional to the heading error), drive only when
roughly facing it, never faster than allows stopping before the nearest static point ahead,
slower near obstacles and near the goal, and within the velocity and acceleration limits
relative to the measured velocity.
"""

from __future__ import annotations

import math

from mld_nav.mld.config import MLDConfig
from mld_nav.planner_base import RobotLimits
from mld_nav.types import Twist2D, wrap_angle

__all__ = ['velocity_command', 'brake', 'limit']


def limit(v: float, omega: float, limits: RobotLimits, ref: Twist2D) -> Twist2D:
    """Clip to the acceleration limits around `ref`, then to the velocity limits."""
    dt = limits.control_period
    v = min(max(v, ref.v - limits.acc_v * dt), ref.v + limits.acc_v * dt)
    omega = min(max(omega, ref.omega - limits.acc_omega * dt), ref.omega + limits.acc_omega * dt)
    v = min(max(v, limits.min_v), limits.max_v)
    omega = min(max(omega, -limits.max_omega), limits.max_omega)
    return Twist2D(float(v), float(omega))


def brake(limits: RobotLimits, ref: Twist2D) -> Twist2D:
    """Fastest stop the acceleration limits allow."""
    return limit(0.0, 0.0, limits, ref)


def velocity_command(cfg: MLDConfig, limits: RobotLimits, theta: float, heading: float,
                     speed: float, ref: Twist2D, free_ahead: float, clearance: float,
                     goal_distance: float) -> Twist2D:
    """(v, omega) that follows `heading` at up to `speed` (see the module docstring)."""
    err = wrap_angle(heading - theta)
    omega = cfg.heading_gain * err
    v = speed * max(0.0, math.cos(err)) if abs(err) < cfg.turn_in_place else 0.0
    a_brake = cfg.brake_fraction * limits.acc_v
    room = max(free_ahead - cfg.stop_distance - ref.v * limits.control_period, 0.0)
    v = min(v, math.sqrt(2.0 * a_brake * room))
    if cfg.slow_distance > 0.0:
        f = min(max(clearance / cfg.slow_distance, 0.0), 1.0)
        v *= cfg.min_slow_factor + (1.0 - cfg.min_slow_factor) * f
    v = min(v, math.sqrt(2.0 * a_brake * max(goal_distance, 0.0)))
    if cfg.goal_slowdown > 0.0:
        v = min(v, limits.max_v * max(goal_distance / cfg.goal_slowdown, 0.15))
    return limit(v, omega, limits, ref)
