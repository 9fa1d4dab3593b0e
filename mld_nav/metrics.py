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
The run metrics, one definition used everywhere (docs/design.md, "Metrics").

The headless harness, the recorder node and the rosbag replay all fill a `Trajectory` and call
`compute_metrics`; nothing else computes a path length or a success.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
import math

import numpy as np

__all__ = ['Trajectory', 'RunMetrics', 'compute_metrics', 'path_length', 'heading_change',
           'rms_jerk', 'time_near', 'rising_edges', 'impact', 'at_rest', 'NEAR_DISTANCE',
           'REST_V', 'REST_OMEGA']

NEAR_DISTANCE = 0.2  # [m] clearance under which time counts as "near an obstacle"
REST_V = 0.05  # [m/s] a robot slower than this (and turning slower than REST_OMEGA) is at rest
REST_OMEGA = 0.1  # [rad/s]


@dataclass
class Trajectory:
    """Samples of a run, one per control step (times strictly increasing)."""

    t: list[float] = field(default_factory=list)  # [s]
    x: list[float] = field(default_factory=list)  # [m]
    y: list[float] = field(default_factory=list)  # [m]
    theta: list[float] = field(default_factory=list)  # [rad]
    v: list[float] = field(default_factory=list)  # [m/s] measured forward speed
    omega: list[float] = field(default_factory=list)  # [rad/s]
    clearance: list[float] = field(default_factory=list)  # [m] footprint to nearest obstacle
    collision: list[bool] = field(default_factory=list)  # in contact at this sample

    def add(self, t: float, x: float, y: float, theta: float, v: float = 0.0,
            omega: float = 0.0, clearance: float = math.inf, collision: bool = False) -> None:
        """Append one sample; a sample not later than the last one is ignored."""
        if self.t and not t > self.t[-1]:
            return
        self.t.append(float(t))
        self.x.append(float(x))
        self.y.append(float(y))
        self.theta.append(float(theta))
        self.v.append(float(v))
        self.omega.append(float(omega))
        self.clearance.append(float(clearance))
        self.collision.append(bool(collision))

    def __len__(self) -> int:
        return len(self.t)


@dataclass
class RunMetrics:
    """The outcome of one run."""

    scenario: str = ''
    category: str = ''
    planner: str = ''
    seed: int = 0
    dynamic: bool = True
    success: bool = False
    reason: str = ''  # reached | collision | timeout | stuck | planner_failed: <why> | ...
    path_length: float = 0.0  # [m] eq. 17
    optimal_length: float = math.nan  # [m] visibility graph through inflated static obstacles
    straight_line: float = math.nan  # [m] start to goal
    optimality: float = math.nan  # optimal / actual path length (successful runs)
    arrival_time: float = math.nan  # [s] sim time start -> goal (eq. 18), successful runs
    sim_time: float = 0.0  # [s] simulated duration of the run
    steps: int = 0
    runtime_planner: float = 0.0  # [s] wall-clock time spent in planner.step over the run
    runtime_total: float = 0.0  # [s] wall-clock time of the whole run
    step_time_p50: float = math.nan  # [s]
    step_time_p99: float = math.nan  # [s]
    min_clearance: float = math.inf  # [m]
    time_near: float = 0.0  # [s] with clearance < NEAR_DISTANCE
    collisions: int = 0  # rising edges of contact
    # the robot's measured velocity at the last sample before its first contact (nan: none):
    # a collision with the robot at rest (`at_rest`) is a moving obstacle running into a
    # standing robot; a planner whose collisions all are is "passively safe" (Fraichard)
    impact_v: float = math.nan  # [m/s]
    impact_omega: float = math.nan  # [rad/s]
    heading_change: float = 0.0  # [rad] sum |delta heading|
    jerk_rms: float = 0.0  # [m/s^3]

    def to_dict(self) -> dict:
        """Plain dict for JSON; non-finite floats become None."""
        out = asdict(self)
        for key, value in out.items():
            if isinstance(value, float) and not math.isfinite(value):
                out[key] = None
        return out

    @staticmethod
    def from_dict(data: dict) -> RunMetrics:
        """Inverse of `to_dict`; unknown keys raise ValueError."""
        known = RunMetrics.__dataclass_fields__
        unknown = set(data) - set(known)
        if unknown:
            raise ValueError(f'unknown metric fields: {sorted(unknown)}')
        values = {}
        for key, value in data.items():
            default = known[key].default
            if value is None and isinstance(default, float):
                value = math.inf if key == 'min_clearance' else math.nan
            values[key] = value
        return RunMetrics(**values)


def path_length(x: np.ndarray, y: np.ndarray) -> float:
    """Paper eq. 17: L = sum sqrt((x_{i+1} - x_i)^2 + (y_{i+1} - y_i)^2)."""
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    if x.size < 2:
        return 0.0
    return float(np.sum(np.hypot(np.diff(x), np.diff(y))))


def heading_change(theta: np.ndarray) -> float:
    """Sum of |wrapped heading differences| [rad]: a smoothness measure."""
    theta = np.asarray(theta, dtype=float)
    if theta.size < 2:
        return 0.0
    d = (np.diff(theta) + math.pi) % (2.0 * math.pi) - math.pi
    return float(np.sum(np.abs(d)))


def rms_jerk(t: np.ndarray, v: np.ndarray) -> float:
    """RMS of the forward jerk d^2 v / dt^2 [m/s^3] from speed samples."""
    t = np.asarray(t, dtype=float)
    v = np.asarray(v, dtype=float)
    if t.size < 3:
        return 0.0
    acc = np.diff(v) / np.diff(t)
    jerk = np.diff(acc) / np.diff(t)[1:]
    return float(np.sqrt(np.mean(jerk ** 2)))


def time_near(t: np.ndarray, clearance: np.ndarray, threshold: float = NEAR_DISTANCE) -> float:
    """Time [s] spent with clearance below `threshold` (each sample holds until the next)."""
    t = np.asarray(t, dtype=float)
    c = np.asarray(clearance, dtype=float)
    if t.size < 2:
        return 0.0
    return float(np.sum(np.diff(t)[c[:-1] < threshold]))


def rising_edges(flags) -> int:
    """
    Return the number of False -> True transitions.

    A contact that starts at sample 0 counts.
    """
    f = np.asarray(flags, dtype=bool)
    if f.size == 0:
        return 0
    return int(f[0]) + int(np.count_nonzero(f[1:] & ~f[:-1]))


def impact(v, omega, collision) -> tuple[float, float]:
    """
    Return the velocity (v [m/s], omega [rad/s]) the robot met the obstacle with.

    The velocity at the last sample before the first contact (the contact sample itself says 0: the
    robot has stopped); the first sample's when the run starts in contact; (nan, nan) without a
    contact.
    """
    c = np.asarray(collision, dtype=bool)
    if not c.any():
        return math.nan, math.nan
    i = max(int(np.argmax(c)) - 1, 0)
    return float(v[i]), float(omega[i])


def at_rest(m: RunMetrics) -> bool:
    """
    Tell whether the run collided with the robot at rest.

    At rest: |v| < REST_V and |omega| < REST_OMEGA.
    """
    return (m.collisions > 0 and abs(m.impact_v) < REST_V
            and abs(m.impact_omega) < REST_OMEGA)


def compute_metrics(traj: Trajectory, goal: tuple[float, float], tolerance: float, *,
                    reason: str, optimal_length: float = math.nan,
                    step_times: list[float] | None = None, runtime_total: float = 0.0,
                    **labels) -> RunMetrics:
    """
    Compute every metric of a run from its trajectory.

    `reason` is why the run ended; the run is a success only when it is 'reached', the last
    sample is within `tolerance` of `goal` and no collision happened.
    """
    t = np.asarray(traj.t, dtype=float)
    x = np.asarray(traj.x, dtype=float)
    y = np.asarray(traj.y, dtype=float)
    collisions = rising_edges(traj.collision)
    at_goal = bool(len(traj)) and math.hypot(x[-1] - goal[0], y[-1] - goal[1]) <= tolerance
    success = reason == 'reached' and at_goal and collisions == 0
    length = path_length(x, y)
    steps = list(step_times or [])
    impact_v, impact_omega = impact(traj.v, traj.omega, traj.collision)
    m = RunMetrics(
        success=success,
        reason=reason,
        path_length=length,
        optimal_length=float(optimal_length),
        straight_line=(math.hypot(goal[0] - x[0], goal[1] - y[0]) if len(traj) else math.nan),
        sim_time=float(t[-1] - t[0]) if len(traj) else 0.0,
        steps=len(steps),
        runtime_planner=float(sum(steps)),
        runtime_total=float(runtime_total),
        step_time_p50=float(np.percentile(steps, 50)) if steps else math.nan,
        step_time_p99=float(np.percentile(steps, 99)) if steps else math.nan,
        min_clearance=float(np.min(traj.clearance)) if len(traj) else math.inf,
        time_near=time_near(t, traj.clearance),
        collisions=collisions,
        impact_v=impact_v,
        impact_omega=impact_omega,
        heading_change=heading_change(traj.theta),
        jerk_rms=rms_jerk(t, traj.v),
        **labels,
    )
    if success:
        m.arrival_time = m.sim_time
        if length > 0 and math.isfinite(m.optimal_length):
            m.optimality = m.optimal_length / length
    return m
