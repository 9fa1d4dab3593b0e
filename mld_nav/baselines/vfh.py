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
VFH+ (Ulrich & Borenstein 1998), the enhanced vector field histogram, on a laser scan.

The four stages of the paper:
1. primary polar histogram H^p: every return in the active window (radius `window`) adds
   m = c^2 (a - b d^2) to all sectors within the enlargement angle gamma = asin(r_rs / d) of
   its bearing, r_rs = circumradius + `safety_distance` (eqs. 1-5; c = 1 for a laser return,
   a - b window^2 = 0);
2. binary histogram H^b with the hysteresis thresholds tau_low / tau_high (eq. 6);
3. masked histogram H^m: sectors the robot cannot reach on its turning circles at the current
   speed (radius v / omega_max) are blocked beyond the limit angles phi_r, phi_l (eqs. 7-9);
4. selection: free valleys of H^m; a narrow valley (<= s_max sectors) proposes its centre, a
   wide one its two borders offset by s_max / 2 and the target direction if it lies between;
   the cost g = mu1 D(c, k_t) + mu2 D(c, theta) + mu3 D(c, k_{n-1}) picks the direction (eq. 10).
Speed (section 5): v = v_max (1 - min(H^p(theta), h_m) / h_m), then reduced for turning.

Departures: the histogram is built from scan points, not a certainty grid (c = 1 per return,
weighted by beam spacing / sector so thresholds do not depend on the beam count); returns
beyond the goal are ignored (they cannot block it); the same braking cap as Bug2 bounds the
speed so the robot can stop before the nearest return ahead; with no free valley the robot
stops and turns in place toward the goal (the paper only says it stops).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from mld_nav.baselines.common import (braking_speed, points_in_robot_frame, steer_to_heading,
                                      stop_before_step)
from mld_nav.planner_base import Planner, RobotLimits
from mld_nav.types import (Candidate, DebugInfo, Decision, Goal, Pose2D, Scan, StaticMap, Status,
                           Twist2D, wrap_angle)
import numpy as np

__all__ = ['VFHConfig', 'VFHPlanner', 'valleys']


@dataclass(frozen=True)
class VFHConfig:
    """VFH+ parameters (the paper's mu weights; tuning: docs/baselines.md)."""

    sector: float = math.radians(5.0)  # [rad] alpha, angular resolution
    window: float = 3.0  # [m] radius of the active window
    safety_distance: float = 0.1  # [m] d_s added to the circumradius
    tau_low: float = 15.0  # [m^2] below: free (hysteresis)
    tau_high: float = 30.0  # [m^2] above: blocked
    s_max: int = 16  # sectors: a valley wider than this is wide
    mu1: float = 5.0  # target direction weight
    mu2: float = 2.0  # current direction weight
    mu3: float = 2.0  # previous direction weight
    h_m: float = 60.0  # [m^2] obstacle density that stops the robot


def valleys(blocked: np.ndarray) -> list[tuple[int, int]]:
    """
    Return the runs of free sectors of a circular histogram.

    As (first, last) indices; last may wrap.
    """
    n = blocked.size
    if not blocked.any():
        return [(0, n - 1)]
    start = int(np.argmax(blocked))  # a blocked sector: runs never straddle it
    runs, first = [], None
    for j in range(1, n + 1):
        k = (start + j) % n
        if not blocked[k] and first is None:
            first = start + j
        if (blocked[k] or j == n) and first is not None:
            runs.append((first % n, (start + j - 1) % n))
            first = None
    return runs


class VFHPlanner(Planner):
    """VFH+ over the scan's returns."""

    name = 'vfh'

    def __init__(self, limits: RobotLimits, seed: int = 0, **params) -> None:
        self.limits = limits
        self.config = VFHConfig(**params)
        self.n = int(round(2.0 * math.pi / self.config.sector))
        self.angles = -math.pi + (np.arange(self.n) + 0.5) * (2.0 * math.pi / self.n)
        self.goal: Goal | None = None
        self.reset_memory()

    def reset_memory(self) -> None:
        """Forget the binary histogram and the previous direction."""
        self.binary = np.zeros(self.n, dtype=bool)
        self.previous: float | None = None  # [rad] world frame

    def reset(self, goal: Goal, static_map: StaticMap | None = None) -> None:
        """Aim for `goal`."""
        self.goal = goal
        self.reset_memory()

    def step(self, scan: Scan, pose: Pose2D, velocity: Twist2D, t: float) -> Decision:
        """One VFH+ cycle: histograms, valleys, the cheapest candidate direction."""
        done = stop_before_step(self.goal, scan, pose, 'vfh+')
        if done is not None:
            return done
        pts = points_in_robot_frame(scan)
        primary = self.primary_histogram(pts, scan.angle_increment,
                                         pose.distance_to(self.goal.x, self.goal.y))
        self.binary = self.binary_histogram(primary)
        masked = self.masked_histogram(pts, self.binary, abs(velocity.v))
        target = wrap_angle(math.atan2(self.goal.y - pose.y, self.goal.x - pose.x) - pose.theta)
        cands = self.candidate_directions(masked, target)
        if not cands:
            cmd = Twist2D(0.0, math.copysign(0.5 * self.limits.max_omega, target))
            return Decision(cmd, Status.RUNNING, 'no free valley', DebugInfo(mode='vfh+ blocked'))
        prev = target if self.previous is None else wrap_angle(self.previous - pose.theta)
        costs = [self.cost(c, target, prev) for c in cands]
        best = cands[int(np.argmin(costs))]
        self.previous = wrap_angle(pose.theta + best)
        speed = self.speed(primary, pts)
        cmd = steer_to_heading(best, speed, self.limits)
        return Decision(cmd, Status.RUNNING, '', DebugInfo(
            mode='vfh+', chosen_heading=self.previous,
            candidates=tuple(Candidate(wrap_angle(pose.theta + c), True, g)
                             for c, g in zip(cands, costs))))

    def primary_histogram(self, pts: np.ndarray, beam_step: float,
                          goal_distance: float = math.inf) -> np.ndarray:
        """
        H^p(k) = sum of m over returns whose enlarged sector range covers k (eqs. 1-5).

        Each return weighs beam_step / sector (one grid cell's worth of certainty per sector),
        so the thresholds do not depend on the scanner's resolution; returns beyond the goal
        (by more than r_rs) are ignored: they cannot block the way to it.
        """
        cfg = self.config
        if pts.size == 0:
            return np.zeros(self.n)
        r_rs = self.limits.radius + cfg.safety_distance
        d = np.hypot(pts[:, 0], pts[:, 1])
        keep = (d < cfg.window) & (d < goal_distance + r_rs)
        d, beta = d[keep], np.arctan2(pts[keep, 1], pts[keep, 0])
        weight = min(1.0, abs(beam_step) / cfg.sector)
        magnitude = weight * (cfg.window ** 2 - d ** 2)  # c^2 (a - b d^2), c = 1, b = 1
        gamma = np.arcsin(np.clip(r_rs / np.maximum(d, 1e-6), 0.0, 1.0))
        diff = np.abs(np.angle(np.exp(1j * (self.angles[None, :] - beta[:, None]))))
        return np.sum(np.where(diff <= gamma[:, None], magnitude[:, None], 0.0), axis=0)

    def binary_histogram(self, primary: np.ndarray) -> np.ndarray:
        """H^b with hysteresis: blocked above tau_high, free below tau_low, else as before."""
        out = self.binary.copy()
        out[primary > self.config.tau_high] = True
        out[primary < self.config.tau_low] = False
        return out

    def masked_histogram(self, pts: np.ndarray, binary: np.ndarray, v: float) -> np.ndarray:
        """H^m: also block directions behind the limit angles of the turning circles."""
        r_turn = v / max(self.limits.max_omega, 1e-6)  # [m] r_r = r_l for a differential drive
        phi_r, phi_l = -math.pi, math.pi
        if pts.size and r_turn > 0.0:
            r_rs = self.limits.radius + self.config.safety_distance
            d = np.hypot(pts[:, 0], pts[:, 1])
            near = d < self.config.window
            x, y = pts[near, 0], pts[near, 1]
            beta = np.arctan2(y, x)
            right = (beta < 0.0) & (np.hypot(x, y + r_turn) < r_turn + r_rs)
            left = (beta > 0.0) & (np.hypot(x, y - r_turn) < r_turn + r_rs)
            if right.any():
                phi_r = float(np.max(beta[right]))
            if left.any():
                phi_l = float(np.min(beta[left]))
        reachable = (self.angles > phi_r) & (self.angles < phi_l)
        return binary | ~reachable

    def candidate_directions(self, masked: np.ndarray, target: float) -> list[float]:
        """Candidate directions [rad, robot frame] from the free valleys (paper section 4)."""
        step, s_max = 2.0 * math.pi / self.n, self.config.s_max
        out = []
        for first, last in valleys(masked):
            width = (last - first) % self.n + 1
            a_first = self.angles[first]
            if width == self.n:
                return [target]
            if width <= s_max:
                out.append(wrap_angle(a_first + 0.5 * (width - 1) * step))
                continue
            c_r = a_first + 0.5 * s_max * step
            c_l = a_first + (width - 1 - 0.5 * s_max) * step
            out += [wrap_angle(c_r), wrap_angle(c_l)]
            if 0.0 <= wrap_angle(target - c_r) <= c_l - c_r:
                out.append(target)
        return out

    def cost(self, c: float, target: float, previous: float) -> float:
        """g(c) = mu1 D(c, k_t) + mu2 D(c, theta) + mu3 D(c, k_{n-1}), D in sectors (eq. 10)."""
        cfg = self.config

        def delta(a: float, b: float) -> float:
            return abs(wrap_angle(a - b)) / cfg.sector

        return cfg.mu1 * delta(c, target) + cfg.mu2 * delta(c, 0.0) + cfg.mu3 * delta(c, previous)

    def speed(self, primary: np.ndarray, pts: np.ndarray) -> float:
        """
        Return the speed v = v_max (1 - min(H^p(theta), h_m) / h_m), capped by braking.

        Braking before the returns ahead.
        """
        h_c = float(primary[int(np.argmin(np.abs(self.angles)))])
        v = self.limits.max_v * (1.0 - min(h_c, self.config.h_m) / self.config.h_m)
        return min(max(v, 0.1 * self.limits.max_v), braking_speed(pts, 0.0, self.limits))
