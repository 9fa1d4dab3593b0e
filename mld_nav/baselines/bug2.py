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
Bug2 (Lumelsky & Stepanov 1987), with wall following from the laser scan.

The robot moves along the m-line, the straight line from its start to the goal. When an
obstacle blocks the way it records the hit point H and follows the obstacle's boundary in a
fixed local direction until it meets the m-line again at a point closer to the goal than H from
which it can move toward the goal (the leave point); then it goes back to motion-to-goal. If it
comes back to H without finding a leave point the goal is unreachable: the planner says so.

Departures, all needed to run the algorithm on a real sensor and robot: the "obstacle
boundary" is the nearest scan return on the followed side, kept at `wall_distance` by a
proportional correction of the boundary's tangent; "blocked" means a return inside a corridor
one footprint wide and `hit_distance` long toward the goal; the forward speed is capped so the
robot can brake before the nearest return ahead (the original is kinematic and has no speed).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from mld_nav.baselines.common import (braking_speed, corridor_clear, points_in_robot_frame,
                                      steer_to_heading, stop_before_step)
from mld_nav.planner_base import Planner, RobotLimits
from mld_nav.types import (DebugInfo, Decision, Goal, Pose2D, Scan, StaticMap, Status, Twist2D,
                           wrap_angle)
import numpy as np

__all__ = ['Bug2Config', 'Bug2Planner']


@dataclass(frozen=True)
class Bug2Config:
    """Bug2 parameters (tuning: docs/baselines.md)."""

    hit_distance: float = 0.6  # [m] an obstacle this close along the goal direction is a hit
    wall_distance: float = 0.45  # [m] robot centre to the followed boundary
    wall_gain: float = 1.5  # [rad/m] tangent correction per metre of distance error
    wall_range: float = 1.5  # [m] returns farther than this are not "the boundary"
    turn_direction: str = 'left'  # local direction: 'left' keeps the obstacle on the right
    follow_speed: float = 0.4  # fraction of max_v while following the boundary
    leave_margin: float = 0.1  # [m] a leave point must be this much closer to the goal than H
    mline_tolerance: float = 0.1  # [m] how close to the m-line counts as "on it"
    return_radius: float = 0.3  # [m] back this close to H after a loop: goal unreachable
    min_loop: float = 1.5  # [m] boundary length before a return to H can count


class Bug2Planner(Planner):
    """Bug2: motion to goal along the m-line, boundary following after a hit."""

    name = 'bug2'

    def __init__(self, limits: RobotLimits, seed: int = 0, **params) -> None:
        self.limits = limits
        self.config = Bug2Config(**params)
        if self.config.turn_direction not in ('left', 'right'):
            raise ValueError(f'turn_direction must be left or right, '
                             f'not {self.config.turn_direction!r}')
        self.side = 1.0 if self.config.turn_direction == 'left' else -1.0
        self.goal: Goal | None = None
        self._reset_state()

    def _reset_state(self) -> None:
        self.start: tuple[float, float] | None = None
        self.mode = 'motion_to_goal'
        self.hit: tuple[float, float] | None = None
        self.hit_goal_distance = math.inf
        self.followed = 0.0  # [m] boundary length since the hit
        self.left_hit_area = False
        self.last_xy: tuple[float, float] | None = None
        self.last_mline_side = 0.0

    def reset(self, goal: Goal, static_map: StaticMap | None = None) -> None:
        """Aim for `goal`; the m-line starts where the first step finds the robot."""
        self.goal = goal
        self._reset_state()

    def step(self, scan: Scan, pose: Pose2D, velocity: Twist2D, t: float) -> Decision:
        """One Bug2 step."""
        done = stop_before_step(self.goal, scan, pose, self.mode)
        if done is not None:
            return done
        pts = points_in_robot_frame(scan)
        self._advance(pose)
        goal_bearing = wrap_angle(math.atan2(self.goal.y - pose.y, self.goal.x - pose.x)
                                  - pose.theta)
        if self.mode == 'motion_to_goal' and not self._way_clear(pts, goal_bearing):
            self._hit(pose)
        elif self.mode == 'boundary_following':
            if self._back_at_hit(pose):
                return Decision.stop(Status.FAILED, 'bug2: back at the hit point, '
                                     'goal unreachable', DebugInfo(mode=self.mode))
            if self._at_leave_point(pose) and self._way_clear(pts, goal_bearing):
                self.mode = 'motion_to_goal'
        if self.mode == 'motion_to_goal':
            heading, speed = goal_bearing, self.limits.max_v
        else:
            heading = self._boundary_heading(pts)
            speed = self.config.follow_speed * self.limits.max_v
        speed = min(speed, braking_speed(pts, 0.0, self.limits))
        cmd = steer_to_heading(heading, speed, self.limits)
        return Decision(cmd, Status.RUNNING, '', DebugInfo(
            mode=self.mode, chosen_heading=wrap_angle(pose.theta + heading)))

    # -- the m-line and the hit / leave points ------------------------------------------------

    def _advance(self, pose: Pose2D) -> None:
        if self.start is None:
            self.start = (pose.x, pose.y)
        if self.last_xy is not None and self.mode == 'boundary_following':
            self.followed += math.hypot(pose.x - self.last_xy[0], pose.y - self.last_xy[1])
        self.last_xy = (pose.x, pose.y)

    def _way_clear(self, pts: np.ndarray, bearing: float) -> bool:
        return corridor_clear(pts, bearing, self.config.hit_distance, self.limits.radius + 0.05)

    def _hit(self, pose: Pose2D) -> None:
        self.mode = 'boundary_following'
        self.hit = (pose.x, pose.y)
        self.hit_goal_distance = pose.distance_to(self.goal.x, self.goal.y)
        self.followed = 0.0
        self.left_hit_area = False
        self.last_mline_side = self._mline_offset(pose)

    def _mline_offset(self, pose: Pose2D) -> float:
        """Signed distance [m] of the robot from the m-line (left of start -> goal positive)."""
        sx, sy = self.start
        dx, dy = self.goal.x - sx, self.goal.y - sy
        norm = math.hypot(dx, dy) or 1.0
        return (dx * (pose.y - sy) - dy * (pose.x - sx)) / norm

    def _at_leave_point(self, pose: Pose2D) -> bool:
        offset = self._mline_offset(pose)
        crossed = offset * self.last_mline_side < 0.0 or abs(offset) < self.config.mline_tolerance
        self.last_mline_side = offset if offset != 0.0 else self.last_mline_side
        closer = (pose.distance_to(self.goal.x, self.goal.y)
                  < self.hit_goal_distance - self.config.leave_margin)
        return crossed and closer and self.followed > self.config.return_radius

    def _back_at_hit(self, pose: Pose2D) -> bool:
        near = pose.distance_to(*self.hit) < self.config.return_radius
        if not near:
            self.left_hit_area = True
        return near and self.left_hit_area and self.followed > self.config.min_loop

    # -- wall following from the scan ----------------------------------------------------------

    def _boundary_heading(self, pts: np.ndarray) -> float:
        """
        Heading [rad, robot frame] along the followed boundary.

        The boundary's tangent at the nearest return on the followed side, corrected toward or
        away from it to hold `wall_distance`; with nothing on that side, turn toward it.
        """
        cfg = self.config
        if pts.size:
            bearing = np.arctan2(pts[:, 1], pts[:, 0])
            dist = np.hypot(pts[:, 0], pts[:, 1])
            # the followed side is the right for a left turn: bearings in [-(pi - 0.3), pi / 3]
            on_side = (-self.side * bearing > -math.pi / 3) & (np.abs(bearing) < math.pi - 0.3)
            use = on_side & (dist < cfg.wall_range)
            if np.any(use):
                i = int(np.argmin(np.where(use, dist, np.inf)))
                tangent = bearing[i] + self.side * math.pi / 2
                error = float(dist[i]) - cfg.wall_distance
                correction = float(np.clip(cfg.wall_gain * error, -0.6, 0.6))
                return wrap_angle(tangent - self.side * correction)
        return -self.side * math.pi / 4
