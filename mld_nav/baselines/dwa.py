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
The dynamic window approach (Fox, Burgard & Thrun 1997).

Search space (paper section 4.1): circular trajectories (v, omega) that are
  - possible: inside the robot's velocity limits V_s;
  - admissible: v <= sqrt(2 dist(v, omega) a_v), so the robot can stop before the nearest
    obstacle on that curvature (dist: arc length to the first collision, V_a; we use the
    discrete-time form dist >= v dt + v^2 / (2 a_v), the command being held for dt);
  - reachable in the next interval: the dynamic window
    V_d = [v_a - a_v dt, v_a + a_v dt] x [omega_a - a_omega dt, omega_a + a_omega dt].
Objective (section 4.2): G(v, omega) = sigma(alpha heading + beta dist + gamma velocity), each
term normalised to [0, 1] (we divide by the term's natural range: 180 deg, dist_cap, v_max;
min-max over the window would blow a 0.01 rad heading difference up to the full weight), sigma
a smoothing over neighbouring velocities.
heading = 180 deg - |goal bearing at the predicted pose|, predicted after the next interval and
braking; dist = the clearance arc length, capped; velocity = v / v_max.

Obstacles are the scan's returns in the odometry frame (the original used the sonar / laser
readings the same way). Departure: the arc is sampled in time (collision when a sample comes
within the circumradius + `safety_margin` of a return) instead of intersected analytically with
circles; an arc that starts inside the margin (a moving obstacle came close) collides only where
it gets closer still, so the robot can back off; the heading term uses radians.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from mld_nav.baselines.common import points_in_world_frame, stop_before_step
from mld_nav.planner_base import Planner, RobotLimits
from mld_nav.types import (Candidate, DebugInfo, Decision, Goal, Pose2D, Scan, StaticMap, Status,
                           Twist2D, wrap_angle)
import numpy as np
from scipy.ndimage import uniform_filter
from scipy.spatial import cKDTree

__all__ = ['DWAConfig', 'DWAPlanner', 'arc_poses']


@dataclass(frozen=True)
class DWAConfig:
    """DWA parameters (tuning: docs/baselines.md)."""

    alpha: float = 0.8  # heading weight (Fox et al.: 2.0)
    beta: float = 1.0  # clearance weight (Fox et al.: 0.2)
    gamma: float = 0.5  # velocity weight (Fox et al.: 0.2)
    v_samples: int = 7  # velocities sampled across the window
    omega_samples: int = 15  # yaw rates sampled across the window
    horizon: float = 2.0  # [s] how far each arc is simulated
    time_samples: int = 20  # samples along each arc
    dist_cap: float = 2.0  # [m] clearance beyond this scores as this
    safety_margin: float = 0.0  # [m] added to the circumradius for a collision
    smoothing: int = 3  # width of sigma, the box filter over the (v, omega) grid; 1 = none


def arc_poses(x: float, y: float, th: float, v: np.ndarray, w: np.ndarray,
              t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact poses after time t [s] on circular arcs (v [m/s], w [rad/s]), broadcast."""
    small = np.abs(w) < 1e-6
    ws = np.where(small, 1.0, w)
    th_t = th + w * t
    xs = np.where(small, x + v * t * np.cos(th), x + v / ws * (np.sin(th_t) - np.sin(th)))
    ys = np.where(small, y + v * t * np.sin(th), y - v / ws * (np.cos(th_t) - np.cos(th)))
    return xs, ys, th_t


class DWAPlanner(Planner):
    """Dynamic window approach over the scan's returns."""

    name = 'dwa'

    def __init__(self, limits: RobotLimits, seed: int = 0, **params) -> None:
        self.limits = limits
        self.config = DWAConfig(**params)
        self.goal: Goal | None = None

    def reset(self, goal: Goal, static_map: StaticMap | None = None) -> None:
        """Aim for `goal`; DWA keeps no other memory."""
        self.goal = goal

    def step(self, scan: Scan, pose: Pose2D, velocity: Twist2D, t: float) -> Decision:
        """Pick the admissible (v, omega) in the dynamic window that maximises G."""
        done = stop_before_step(self.goal, scan, pose, 'dynamic_window')
        if done is not None:
            return done
        v, w = self.dynamic_window(velocity)
        dist = self.clearance_along_arcs(pose, v, w, points_in_world_frame(scan, pose))
        admissible = self.admissible(v, dist)
        score = self.objective(pose, v, w, dist, admissible)
        i = int(np.argmax(score))
        cmd = Twist2D(float(v.flat[i]), float(w.flat[i]))
        if not np.isfinite(score.flat[i]):
            cmd = Twist2D(0.0, 0.0)  # nothing admissible: brake
        heading = wrap_angle(pose.theta + cmd.omega * self.limits.control_period)
        return Decision(cmd, Status.RUNNING, '', DebugInfo(
            mode='dynamic_window', chosen_heading=heading,
            candidates=self._candidates(pose, v, w, score)))

    def admissible(self, v: np.ndarray, dist: np.ndarray) -> np.ndarray:
        """
        V_a: the robot can stop before the obstacle on its arc.

        Fox et al.: v <= sqrt(2 dist a_v). The command is held for one control period before
        the next one can brake, so the discrete-time form asks dist >= v dt + v^2 / (2 a_v).
        """
        lim = self.limits
        need = np.abs(v) * lim.control_period + v ** 2 / (2.0 * lim.acc_v)
        return need <= dist + 1e-9

    def dynamic_window(self, velocity: Twist2D) -> tuple[np.ndarray, np.ndarray]:
        """V_s intersected with V_d, sampled as a (v_samples, omega_samples) grid."""
        lim, cfg, dt = self.limits, self.config, self.limits.control_period
        v_lo = max(lim.min_v, velocity.v - lim.acc_v * dt)
        v_hi = min(lim.max_v, velocity.v + lim.acc_v * dt)
        w_lo = max(-lim.max_omega, velocity.omega - lim.acc_omega * dt)
        w_hi = min(lim.max_omega, velocity.omega + lim.acc_omega * dt)
        v_hi, w_hi = max(v_hi, v_lo), max(w_hi, w_lo)
        vs = np.linspace(v_lo, v_hi, cfg.v_samples)
        ws = np.linspace(w_lo, w_hi, cfg.omega_samples)
        if w_lo < 0.0 < w_hi:
            ws[np.argmin(np.abs(ws))] = 0.0  # keep the straight line in the search space
        return np.meshgrid(vs, ws, indexing='ij')

    def clearance_along_arcs(self, pose: Pose2D, v: np.ndarray, w: np.ndarray,
                             points: np.ndarray) -> np.ndarray:
        """dist(v, omega): arc length [m] to the first collision, capped at dist_cap."""
        cfg = self.config
        cap = np.full(v.shape, cfg.dist_cap)
        if points.size == 0:
            return cap
        ts = np.linspace(cfg.horizon / cfg.time_samples, cfg.horizon, cfg.time_samples)
        xs, ys, _ = arc_poses(pose.x, pose.y, pose.theta, v[..., None], w[..., None], ts)
        tree = cKDTree(points)
        near, _ = tree.query(np.column_stack((xs.ravel(), ys.ravel())))
        near = near.reshape(xs.shape)
        now, _ = tree.query([pose.x, pose.y])
        # an arc that starts inside the margin collides only where it gets closer still
        hit = (near < self.limits.radius + cfg.safety_margin) & (near < now - 1e-3)
        first = np.where(hit.any(axis=-1), hit.argmax(axis=-1), -1)
        t_hit = ts[np.maximum(first, 0)] - ts[0]
        return np.where(first >= 0, np.minimum(np.abs(v) * t_hit, cap), cap)

    def objective(self, pose: Pose2D, v: np.ndarray, w: np.ndarray, dist: np.ndarray,
                  admissible: np.ndarray) -> np.ndarray:
        """G = sigma(alpha heading + beta dist + gamma velocity); -inf where inadmissible."""
        cfg, lim = self.config, self.limits
        t_pred = lim.control_period + np.abs(v) / lim.acc_v  # the next interval, then braking
        xs, ys, th = arc_poses(pose.x, pose.y, pose.theta, v, w, t_pred)
        err = np.abs(np.angle(np.exp(1j * (np.arctan2(self.goal.y - ys, self.goal.x - xs)
                                           - th))))
        # each term on [0, 1] by its natural range (180 deg, dist_cap, v_max)
        g = (cfg.alpha * (math.pi - err) / math.pi + cfg.beta * dist / cfg.dist_cap
             + cfg.gamma * v / max(lim.max_v, 1e-9))
        if cfg.smoothing > 1:
            mask = admissible.astype(float)
            num = uniform_filter(np.where(admissible, g, 0.0), cfg.smoothing, mode='nearest')
            den = uniform_filter(mask, cfg.smoothing, mode='nearest')
            g = np.where(den > 0, num / np.maximum(den, 1e-12), g)
        return np.where(admissible, g, -np.inf)

    def _candidates(self, pose: Pose2D, v: np.ndarray, w: np.ndarray,
                    score: np.ndarray) -> tuple[Candidate, ...]:
        """
        Return the best score per yaw rate, as headings one interval ahead.

        For visualisation.
        """
        best = np.max(score, axis=0)
        dt = self.limits.control_period
        return tuple(Candidate(wrap_angle(pose.theta + float(wk) * dt), bool(np.isfinite(b)),
                               float(-b) if np.isfinite(b) else math.inf)
                     for wk, b in zip(w[0], best))
