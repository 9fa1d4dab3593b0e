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
The headless closed loop: one simulated world, one planner, one run.

This is the only place (with the benchmark built on it) where the simulator and a planner meet.
The loop ticks at the world's control period (`sim_world.simulation.Simulation`): the planner
is stepped once per scan delivered, with the odometry of that tick, and the base holds the last
command between scans (a zero command before the first). By default a scan is taken and
delivered at every tick, which is the lock-step scan -> planner.step -> world.step of the
paper's experiments. The same scenario and seed always give the same run.
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, field
import math
import time

from mld_nav.metrics import compute_metrics, RunMetrics, Trajectory
from mld_nav.planner_base import make_planner, Planner, RobotLimits
from mld_nav.types import Decision, Goal, Status, Twist2D
import numpy as np
from sim_world.simulation import Simulation
from sim_world.spec import WorldSpec

__all__ = ['Episode', 'limits_for', 'run_episode', 'STUCK_WINDOW', 'STUCK_DISTANCE']

STUCK_WINDOW = 15.0  # [s] a run that moves less than STUCK_DISTANCE in this long is stuck
STUCK_DISTANCE = 0.1  # [m]


@dataclass
class Episode:
    """A finished run: its metrics, the trajectory and (optionally) what the planner said."""

    metrics: RunMetrics
    trajectory: Trajectory
    decisions: list[Decision] = field(default_factory=list)  # filled when keep_decisions
    # obstacle snapshots (t, [(polygon, vx, vy), ...]) every `snapshot_every` steps, for figures
    snapshots: list = field(default_factory=list)


def limits_for(spec: WorldSpec) -> RobotLimits:
    """
    Return the robot limits a planner gets for a world.

    Its robot, its footprint and scan period.
    """
    r = spec.robot
    shape = {}
    if r.footprint == 'circle':
        shape = {'robot_radius': r.radius}
    elif r.footprint == 'polygon':
        shape = {'footprint': tuple(r.points)}
    side = r.side if r.footprint == 'square' else r.circumradius * math.sqrt(2.0)
    return RobotLimits(footprint_side=side, max_v=r.max_v, min_v=r.min_v,
                       max_omega=r.max_omega, acc_v=r.acc_v, acc_omega=r.acc_omega,
                       control_period=1.0 / spec.lidar.rate,
                       control_delay=r.control_delay, **shape)


def run_episode(spec: WorldSpec, planner: Planner | str, *, optimal_length: float = math.nan,
                keep_decisions: bool = False, snapshot_every: int = 0,
                planner_params: dict | None = None, dynamic: bool = True) -> Episode:
    """
    Run `planner` in `spec` until the goal, a collision, a planner failure, stuck or timeout.

    `planner` is a Planner or a registered name (built with the world's robot limits and the
    world's seed). Success is judged on the ground truth, never on the planner's word.
    """
    if isinstance(planner, str):
        planner = make_planner(planner, limits_for(spec), seed=spec.seed,
                               **(planner_params or {}))
    wall_start = time.perf_counter()
    sim = Simulation(spec)
    world = sim.world
    gx, gy = spec.goal
    planner.reset(Goal(gx, gy, spec.goal_tolerance),
                  world.static_map() if planner.map_based else None)
    cmd = Twist2D()
    traj = Trajectory()
    episode = Episode(RunMetrics(), traj)
    step_times: list[float] = []
    collided = False
    reason = 'timeout'
    k = 0
    while True:
        pose, vel = world.pose, world.velocity
        traj.add(world.t, pose.x, pose.y, pose.theta, vel.v, vel.omega, world.clearance(),
                 collided)
        if snapshot_every and k % snapshot_every == 0:
            episode.snapshots.append((world.t, world.obstacle_states()))
        if collided:
            reason = 'collision'
            break
        if math.hypot(pose.x - gx, pose.y - gy) <= spec.goal_tolerance:
            reason = 'reached'
            break
        if world.t >= spec.time_limit - 1e-9:
            reason = 'timeout'
            break
        if _stuck(traj):
            reason = 'stuck'
            break
        obs = sim.observe()
        if obs.fresh:
            t0 = time.perf_counter()
            decision = planner.step(obs.scan, obs.pose, obs.velocity, obs.t)
            step_times.append(time.perf_counter() - t0)
            if keep_decisions:
                episode.decisions.append(decision)
            if decision.status is Status.FAILED:
                reason = f'planner_failed: {decision.reason}'
                break
            # a planner that says it arrived stops there (as the ROS node does); the run goes
            # on to the truth's verdict: with drifting odometry it may be short of the goal
            cmd = decision.cmd if decision.status is Status.RUNNING else Twist2D()
        collided = sim.step(cmd)
        k += 1
    episode.metrics = compute_metrics(
        traj, spec.goal, spec.goal_tolerance, reason=reason, optimal_length=optimal_length,
        step_times=step_times, runtime_total=time.perf_counter() - wall_start,
        scenario=spec.name, category=spec.category, planner=getattr(planner, 'name', ''),
        seed=spec.seed, dynamic=dynamic)
    return episode


def _stuck(traj: Trajectory) -> bool:
    """Return True when the robot has moved less than STUCK_DISTANCE over the last STUCK_WINDOW."""
    if not traj.t or traj.t[-1] - traj.t[0] < STUCK_WINDOW:
        return False
    # the last sample at least STUCK_WINDOW old (times are strictly increasing)
    i = max(bisect.bisect_right(traj.t, traj.t[-1] - STUCK_WINDOW) - 1, 0)
    # the sample at the window's start alone often proves it moved (the margin keeps this
    # shortcut from deciding a borderline case the exact maximum below would decide)
    if math.hypot(traj.x[i] - traj.x[-1], traj.y[i] - traj.y[-1]) > STUCK_DISTANCE * 1.000001:
        return False
    xs, ys = np.asarray(traj.x[i:]), np.asarray(traj.y[i:])
    return float(np.max(np.hypot(xs - xs[-1], ys - ys[-1]))) < STUCK_DISTANCE
