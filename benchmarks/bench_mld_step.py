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
MLD step time: p50 / p99 for 360 and 1081 beams with 20 moving obstacles in view.

    PYTHONPATH=. .venv/bin/python benchmarks/bench_mld_step.py [--steps 300] [--repeat 3]

A 16 x 16 m walled world with 20 moving obstacles (circles and boxes, 0.3-1.5 m/s) around the
robot, a few static ones, the robot driving through it with MLD in closed loop. Only
planner.step is timed. Budgets (docs/design.md): p99 <= 2 ms at 360 beams, <= 5 ms at 1081.
Wall-clock and thread CPU time are both printed: on a shared machine the wall clock includes
time the process waited for a core, the CPU time does not (the budget verdict uses CPU time).
On a virtual machine whose host is busy even the CPU time includes time the virtual core was
not running: with --repeat N the same run (the planner and the world are deterministic) is
timed N more times and each step's least CPU time is printed too, an estimate of what the
planner itself needs (for information; the verdict stays on the single run's CPU time).
The step does not build its debug records (tracks, candidates, the sensing circles'
reading: mld_nav.mld.debug.Deferred builds them when read, as the planner node does after it
has published the command); a line for information times the step with them read.
"""

from __future__ import annotations

import argparse
import math
import sys
import time

from mld_nav.harness import limits_for
from mld_nav.mld.planner import MLDPlanner
from mld_nav.types import Goal, Pose2D
import numpy as np
from shapely.geometry import box, Point
from sim_world.spec import DynamicObstacleSpec, LidarSpec, MotionSpec, RobotSpec, WorldSpec
from sim_world.world import World

BUDGET_MS = {360: 2.0, 1081: 5.0}


def crowd(beams: int, seed: int = 0) -> WorldSpec:
    """20 movers within the lidar's range of the robot's route, a few static obstacles."""
    rng = np.random.default_rng(seed)
    movers = []
    for i in range(20):
        shape = (Point(0, 0).buffer(rng.uniform(0.15, 0.3), 16) if i % 2 else
                 box(-0.2, -0.15, 0.2, 0.15))
        movers.append(DynamicObstacleSpec(
            shape, rng.uniform(3.0, 13.0), rng.uniform(3.0, 13.0),
            MotionSpec('bounce', speed=rng.uniform(0.3, 1.5), heading=rng.uniform(-3, 3)),
            name=f'mover_{i}'))
    static = (box(4, 11, 5, 12), Point(12, 4).buffer(0.5), box(11, 11, 11.5, 13))
    fov = 2 * math.pi if beams == 360 else math.radians(270)
    lidar = LidarSpec(beams=beams, fov=fov, angle_min=-fov / 2 if beams != 360 else -math.pi)
    return WorldSpec('crowd', 'custom', (0, 0, 16, 16), Pose2D(1.0, 1.0, math.pi / 4),
                     (15.0, 15.0), 0.3, 60.0, RobotSpec(), lidar, static, tuple(movers),
                     seed=seed)


def measure(beams: int, steps: int, seed: int, clock=time.perf_counter,
            read_debug: bool = False) -> list[float]:
    """
    Return the step times [s] of one run (restarted at the start when it ends early).

    With `read_debug` each step's time includes building its debug records.
    """
    times: list[float] = []
    while len(times) < steps:
        spec = crowd(beams, seed)
        world = World(spec)
        planner = MLDPlanner(limits_for(spec))
        planner.reset(Goal(*spec.goal, spec.goal_tolerance))
        for _ in range(steps - len(times)):
            scan = world.scan()
            t0 = clock()
            d = planner.step(scan, world.pose, world.velocity, world.t)
            if read_debug:
                len(d.debug.tracks), len(d.debug.candidates), len(d.debug.extra)
            times.append(clock() - t0)
            if world.step(d.cmd, 0.1) or d.status.value != 'running':
                break
        seed += 1
    return times


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    ap.add_argument('--steps', type=int, default=300)
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--repeat', type=int, default=0,
                    help="also time the same run this many times: each step's least CPU time")
    args = ap.parse_args(argv)
    ok = True
    for beams in (360, 1081):
        measure(beams, 20, args.seed)  # warm-up (imports, caches)
        for label, clock in (('wall', time.perf_counter), ('cpu ', time.thread_time)):
            t = np.array(measure(beams, args.steps, args.seed, clock)) * 1e3
            p50, p99 = np.percentile(t, 50), np.percentile(t, 99)
            budget = BUDGET_MS[beams]
            ok &= p99 <= budget or label == 'wall'
            print(f'{beams:5d} beams, 20 movers, {label} time: step p50 {p50:5.2f} ms  '
                  f'p99 {p99:5.2f} ms  max {t.max():6.2f} ms  (budget p99 <= {budget} ms: '
                  f'{"ok" if p99 <= budget else "OVER"})')
        t = np.array(measure(beams, args.steps, args.seed, time.thread_time, True)) * 1e3
        print(f'{beams:5d} beams, 20 movers, cpu  time with the debug read: step p50 '
              f'{np.percentile(t, 50):5.2f} ms  p99 {np.percentile(t, 99):5.2f} ms  '
              f'max {t.max():6.2f} ms  (for information)')
        if args.repeat > 0:
            least = least_times(beams, args.steps, args.seed, args.repeat) * 1e3
            print(f'{beams:5d} beams, 20 movers, least cpu time of {args.repeat} runs: step p50 '
                  f'{np.percentile(least, 50):5.2f} ms  p99 {np.percentile(least, 99):5.2f} ms  '
                  f'max {least.max():6.2f} ms  (for information)')
    return 0 if ok else 1


def least_times(beams: int, steps: int, seed: int, repeat: int) -> np.ndarray:
    """Each step's least thread CPU time [s] over `repeat` runs of the same `steps` steps."""
    return np.min([measure(beams, steps, seed, time.thread_time) for _ in range(repeat)],
                  axis=0)


if __name__ == '__main__':
    sys.exit(main())
