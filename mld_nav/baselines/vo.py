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
Velocity obstacles (Fiorini & Shiller 1998), mapped to a differential drive.

For an obstacle B at relative position p with velocity v_B, both grown into one disc of radius
R = r_B + r_robot + margin, the velocity obstacle is the set of robot velocities u for which
the relative velocity w = u - v_B leads into the disc: |p - w t| < R for some t >= 0 (the
collision cone translated by v_B, paper eqs. 1-3); truncated at the time horizon `horizon`
(eq. 5: only collisions within T count). The avoidance manoeuvre is chosen among the
reachable velocities outside every VO by the paper's "to goal" strategy: the one closest to the
preferred velocity (max speed toward the goal); when none is free, the one with the latest
collision (the paper's fall-back of maximising time to collision).

Inputs: moving obstacles come from our tracker (`mld_nav.mld.tracking.ObstacleTracker`, the
same estimator MLD uses, velocities in the odometry frame); static structure comes straight
from the scan's returns (each a disc of radius 0 and zero velocity; the nearest return per
3 deg bearing bin, to bound the cost), minus the returns that belong to a moving track.

Differential drive (departure: Fiorini & Shiller plan for a holonomic point): the chosen world
velocity u* gives a heading error e; omega = k e, and the forward speed |u*| cos^2 e is then
lowered until the motion actually commanded (straight ahead at v) is itself outside the VOs for
the time the robot needs to brake. Candidate headings away from the current one cost
`turn_weight` per radian, a stand-in for the reachable-velocity set of a robot that must turn.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

from mld_nav.baselines.common import points_in_world_frame, stop_before_step
from mld_nav.planner_base import Planner, RobotLimits
from mld_nav.types import (DebugInfo, Decision, Goal, Pose2D, Scan, StaticMap, Status,
                           TrackedObstacle, Twist2D, wrap_angle)
import numpy as np

__all__ = ['VOConfig', 'VOPlanner', 'time_to_collision']


@dataclass(frozen=True)
class VOConfig:
    """VO parameters (tuning: docs/baselines.md)."""

    horizon: float = 2.0  # [s] T of the truncated velocity obstacle
    headings: int = 48  # candidate directions over the full circle
    speeds: int = 5  # candidate speeds in (0, max_v], plus standing still
    margin: float = 0.05  # [m] added to every combined radius
    turn_weight: float = 0.4  # [m/s per rad] cost of a direction away from the current heading
    collision_weight: float = 2.0  # [m] fall-back cost weight of 1 / time to collision
    steer_gain: float = 2.5  # [1/s] omega = gain * heading error
    point_range: float = 4.0  # [m] scan returns farther than this are ignored
    track_exclusion: float = 0.15  # [m] returns this close to a moving track belong to it
    static_bins: int = 120  # keep the nearest static return per this many bearing bins
    tracker: dict = field(default_factory=dict)  # MLDConfig fields for the ObstacleTracker


def time_to_collision(u: np.ndarray, p: np.ndarray, v_b: np.ndarray,
                      r: np.ndarray) -> np.ndarray:
    """
    Earliest t >= 0 [s] with |p - (u - v_b) t| < r, +inf if never; shape (candidates, obstacles).

    u: (c, 2) robot velocities; p: (o, 2) obstacle positions relative to the robot; v_b: (o, 2)
    obstacle velocities; r: (o,) combined radii. Already overlapping: 0 while approaching
    (p . w > 0), +inf when moving apart.
    """
    wx = u[:, 0:1] - v_b[None, :, 0]
    wy = u[:, 1:2] - v_b[None, :, 1]
    a = wx * wx + wy * wy
    b = wx * p[None, :, 0] + wy * p[None, :, 1]  # p . w
    c = (p[:, 0] ** 2 + p[:, 1] ** 2 - r ** 2)[None, :]
    disc = b * b - a * c
    with np.errstate(divide='ignore', invalid='ignore'):
        t = (b - np.sqrt(np.maximum(disc, 0.0))) / a
    hit = (disc > 0.0) & (a > 1e-12) & (t >= 0.0)
    out = np.where(hit, t, np.inf)
    inside = c < 0.0
    return np.where(inside, np.where(b > 0.0, 0.0, np.inf), out)


class VOPlanner(Planner):
    """Truncated velocity obstacles over tracked moving obstacles and the scan's returns."""

    name = 'vo'

    def __init__(self, limits: RobotLimits, seed: int = 0, **params) -> None:
        self.limits = limits
        self.config = VOConfig(**params)
        self.tracker = self._new_tracker()
        self.goal: Goal | None = None

    def _new_tracker(self):
        """Return the estimator MLD uses, with MLDConfig fields from `tracker` overridden."""
        from mld_nav.mld.config import MLDConfig
        from mld_nav.mld.tracking import ObstacleTracker
        return ObstacleTracker(MLDConfig(**self.config.tracker))

    def reset(self, goal: Goal, static_map: StaticMap | None = None) -> None:
        """Aim for `goal` and forget the tracks."""
        self.goal = goal
        self.tracker = self._new_tracker()

    def step(self, scan: Scan, pose: Pose2D, velocity: Twist2D, t: float) -> Decision:
        """Choose the velocity outside the VOs closest to the preferred one."""
        done = stop_before_step(self.goal, scan, pose, 'velocity_obstacle')
        if done is not None:
            return done
        tracks = tuple(self.tracker.update(scan, pose, t))
        p, v_b, r = self.obstacles(scan, pose, tracks)
        u, phi = self.candidates(pose)
        ttc = np.min(time_to_collision(u, p, v_b, r), axis=1) if len(r) else np.full(len(u),
                                                                                     np.inf)
        best = self.choose(pose, u, phi, ttc)
        cmd = self.differential_drive(pose, u[best], phi[best], p, v_b, r)
        free = bool(ttc[best] >= self.config.horizon)
        return Decision(cmd, Status.RUNNING, '', DebugInfo(
            mode='velocity_obstacle' if free else 'velocity_obstacle: no free velocity',
            tracks=tracks, chosen_heading=float(phi[best])))

    def obstacles(self, scan: Scan, pose: Pose2D, tracks: tuple[TrackedObstacle, ...]
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Relative positions, velocities and combined radii of everything to avoid."""
        cfg = self.config
        base = self.limits.radius + cfg.margin
        pts = points_in_world_frame(scan, pose) - np.array([pose.x, pose.y])
        pts = pts[np.hypot(pts[:, 0], pts[:, 1]) < cfg.point_range]
        moving = [tr for tr in tracks if tr.dynamic]
        for tr in moving:
            d = np.hypot(pts[:, 0] - (tr.x - pose.x), pts[:, 1] - (tr.y - pose.y))
            pts = pts[d > tr.radius + cfg.track_exclusion]
        pts = _nearest_per_bearing(pts, cfg.static_bins)
        p = [pts] + [np.array([[tr.x - pose.x, tr.y - pose.y]]) for tr in moving]
        v = [np.zeros_like(pts)] + [np.array([[tr.vx, tr.vy]]) for tr in moving]
        r = [np.full(len(pts), base)] + [np.array([tr.radius + base]) for tr in moving]
        return np.concatenate(p), np.concatenate(v), np.concatenate(r)

    def candidates(self, pose: Pose2D) -> tuple[np.ndarray, np.ndarray]:
        """World velocities on a polar grid around the current heading, plus standing still."""
        cfg = self.config
        phi = pose.theta + np.arange(cfg.headings) * (2.0 * math.pi / cfg.headings)
        speeds = np.linspace(0.0, self.limits.max_v, cfg.speeds + 1)[1:]
        pp, ss = np.meshgrid(phi, speeds, indexing='ij')
        pp = np.append(pp.ravel(), pose.theta)
        ss = np.append(ss.ravel(), 0.0)
        u = np.column_stack((ss * np.cos(pp), ss * np.sin(pp)))
        return u, np.angle(np.exp(1j * pp))

    def choose(self, pose: Pose2D, u: np.ndarray, phi: np.ndarray, ttc: np.ndarray) -> int:
        """Return the 'to goal' strategy: nearest to the preferred velocity outside every VO."""
        cfg = self.config
        dx, dy = self.goal.x - pose.x, self.goal.y - pose.y
        dist = math.hypot(dx, dy)
        speed = min(self.limits.max_v, dist / max(cfg.horizon * 0.5, 1e-6))
        u_pref = np.array([dx, dy]) / max(dist, 1e-9) * speed
        turn = np.abs(np.angle(np.exp(1j * (phi - pose.theta))))
        moving = np.hypot(u[:, 0], u[:, 1]) > 0.0
        cost = np.hypot(u[:, 0] - u_pref[0], u[:, 1] - u_pref[1]) + cfg.turn_weight * turn * moving
        free = ttc >= cfg.horizon
        if free.any():
            return int(np.argmin(np.where(free, cost, np.inf)))
        return int(np.argmin(cost + cfg.collision_weight / np.maximum(ttc, 1e-3)))

    def differential_drive(self, pose: Pose2D, u: np.ndarray, phi: float, p: np.ndarray,
                           v_b: np.ndarray, r: np.ndarray) -> Twist2D:
        """Map a world velocity to (v, omega); the straight-ahead motion must stay safe."""
        lim, cfg = self.limits, self.config
        err = wrap_angle(phi - pose.theta)
        omega = float(np.clip(cfg.steer_gain * err, -lim.max_omega, lim.max_omega))
        v = float(np.hypot(*u)) * (math.cos(err) ** 2 if abs(err) < math.pi / 2 else 0.0)
        if v <= 0.0 or not len(r):
            return Twist2D(max(v, 0.0), omega)
        trial = np.linspace(v, 0.0, 9)[:-1]
        heading = np.array([math.cos(pose.theta), math.sin(pose.theta)])
        ttc = np.min(time_to_collision(trial[:, None] * heading, p, v_b, r), axis=1)
        safe = ttc >= trial / lim.acc_v + lim.control_period * 2.0
        return Twist2D(float(trial[np.argmax(safe)]) if safe.any() else 0.0, omega)


def _nearest_per_bearing(pts: np.ndarray, bins: int) -> np.ndarray:
    """Return the nearest point (robot-relative, (n, 2)) in each of `bins` bearing bins."""
    if len(pts) <= bins:
        return pts
    d = np.hypot(pts[:, 0], pts[:, 1])
    b = ((np.arctan2(pts[:, 1], pts[:, 0]) + math.pi) * (bins / (2.0 * math.pi))).astype(int)
    order = np.lexsort((d, b))  # by bin, then distance
    first = np.ones(len(order), dtype=bool)
    first[1:] = b[order][1:] != b[order][:-1]
    return pts[order[first]]
