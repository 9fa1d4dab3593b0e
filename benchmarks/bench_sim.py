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
Speed of the simulated world against docs/design.md's budgets (timings are medians of many calls).

Budget: a 360-beam scan in a world of 50 obstacles <= 1 ms median. Also printed: the 1081-beam
scan, clearance(), world steps per second, and a ~20 m drive like a planner's run.

    PYTHONPATH=. .venv/bin/python benchmarks/bench_sim.py [--repeats N] [--figure PNG]
    PYTHONPATH=. .venv/bin/python benchmarks/bench_sim.py --closed-loop [ENV ...] --repeats 5
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import statistics
import time

from mld_nav.types import Pose2D, Twist2D
import numpy as np
from sim_world.geometry import circle, rectangle, regular_polygon
from sim_world.spec import DynamicObstacleSpec, LidarSpec, MotionSpec, RobotSpec, WorldSpec
from sim_world.world import World

SCAN_BUDGET = 1e-3  # [s] median, 360 beams, 50 obstacles


def fifty_obstacle_world(beams: int = 360, fov: float = 2.0 * math.pi, seed: int = 0,
                         static_only: bool = False) -> WorldSpec:
    """Return a 15 x 15 m world with 30 static and 20 moving obstacles of mixed shapes."""
    rng = np.random.default_rng(1234)
    statics, moving = [], []
    for i in range(30):
        x, y = rng.uniform(1.5, 13.5, 2)
        kind = i % 3
        if kind == 0:
            statics.append(circle(x, y, rng.uniform(0.2, 0.5), 20))
        elif kind == 1:
            statics.append(rectangle(x, y, *rng.uniform(0.3, 1.0, 2), rng.uniform(0, 3)))
        else:
            statics.append(regular_polygon(int(rng.integers(3, 8)), rng.uniform(0.2, 0.5), x, y))
    kinds = ('bounce', 'random_walk', 'patrol', 'keyframes')
    for i in range(20):
        x, y = rng.uniform(1.0, 14.0, 2)
        kind = 'static' if static_only else kinds[i % 4]
        motion = MotionSpec(kind, speed=rng.uniform(0.3, 1.5), heading=rng.uniform(-3, 3),
                            waypoints=((x + 2.0, y), (x + 2.0, y + 1.0)),
                            keyframes=((0.0, x, y), (3.0, x + 1.0, y), (6.0, x, y + 1.0)),
                            period=9.0)
        moving.append(DynamicObstacleSpec(circle(0.0, 0.0, rng.uniform(0.15, 0.35), 16),
                                          x, y, motion, f'm{i}'))
    return WorldSpec('bench50', 'mix', (0.0, 0.0, 15.0, 15.0), Pose2D(0.5, 0.5, 0.8),
                     (14.5, 14.5), 0.2, 60.0, RobotSpec(),
                     LidarSpec(beams=beams, fov=fov, angle_min=-fov / 2.0),
                     tuple(statics), tuple(moving), seed=seed)


def median_time(fn, repeats: int) -> float:
    """
    Median CPU time [s] of fn() over `repeats` calls (after a warm-up call).

    CPU time of this process, not wall time: on a shared machine the wall time of a call
    includes the time other processes hold the core, which says nothing about our code.
    """
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return statistics.median(times)


def drive_20m(spec: WorldSpec) -> tuple[float, int, float]:
    """CPU time [s] of a planner-like run: scan + clearance + step every 0.1 s for 20 m."""
    world = World(spec)
    t0 = time.process_time()
    steps = 0
    travelled = 0.0
    while travelled < 20.0 - 1e-9 and not world.collided and steps < 400:
        world.scan()
        world.clearance()
        before = world.pose
        world.step(Twist2D(2.0, 0.0), 0.1)
        travelled += math.hypot(world.pose.x - before.x, world.pose.y - before.y)
        steps += 1
    if world.collided:
        raise RuntimeError('the benchmark drive collided: fix drive_world()')
    return time.process_time() - t0, steps, travelled


def drive_world(beams: int = 360) -> WorldSpec:
    """
    Return a 24 x 22 m world the robot crosses along y = 11 at 2 m/s (20 m, ~110 steps).

    30 static obstacles in bands beside the lane, 10 moving ones: bouncing along lanes
    parallel to it, patrols and keyframed loops beside it, slow random walks far from it.
    """
    rng = np.random.default_rng(99)
    statics = []
    for i in range(30):
        x = rng.uniform(1.0, 23.0)
        y = rng.uniform(1.0, 6.0) if i % 2 else rng.uniform(16.0, 21.0)
        statics.append(circle(x, y, rng.uniform(0.2, 0.5), 20) if i % 3 else
                       rectangle(x, y, *rng.uniform(0.3, 1.0, 2), rng.uniform(0.0, 3.0)))
    shape = circle(0.0, 0.0, 0.25, 16)
    moving = [
        DynamicObstacleSpec(shape, 3.0, 8.0, MotionSpec('bounce', 1.5, 0.0), 'lane_a'),
        DynamicObstacleSpec(shape, 20.0, 14.0, MotionSpec('bounce', 1.0, math.pi), 'lane_b'),
        DynamicObstacleSpec(shape, 6.0, 13.5, MotionSpec('bounce', 2.0, 0.0), 'lane_c'),
        DynamicObstacleSpec(shape, 2.0, 8.5, MotionSpec(
            'patrol', 1.0, waypoints=((22.0, 8.5),), loop=False), 'patrol_a'),
        DynamicObstacleSpec(shape, 4.0, 14.0, MotionSpec(
            'patrol', 0.8, waypoints=((8.0, 14.0), (8.0, 15.0), (4.0, 15.0))), 'patrol_b'),
        DynamicObstacleSpec(shape, 0.0, 0.0, MotionSpec('keyframes', keyframes=(
            (0.0, 10.0, 7.0), (3.0, 14.0, 7.5), (6.0, 12.0, 8.5)), period=9.0), 'kf_a'),
        DynamicObstacleSpec(shape, 0.0, 0.0, MotionSpec('keyframes', keyframes=(
            (0.0, 16.0, 14.0), (2.0, 18.0, 15.0), (4.0, 15.0, 15.0)), period=6.0), 'kf_b'),
    ] + [DynamicObstacleSpec(shape, x, 20.5, MotionSpec('random_walk', 0.2, -1.5), f'rw{i}')
         for i, x in enumerate((4.0, 12.0, 20.0))]
    return WorldSpec('drive', 'mix', (0.0, 0.0, 24.0, 22.0), Pose2D(1.0, 11.0, 0.0),
                     (21.5, 11.0), 0.2, 60.0, RobotSpec(), LidarSpec(beams=beams),
                     tuple(statics), tuple(moving))


def draw_figure(path: str) -> None:
    """Draw the 50-obstacle world: a scan's rays, and 8 s of every moving obstacle's path."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from shapely.plotting import plot_polygon

    world = World(dataclasses.replace(fifty_obstacle_world(360), start=Pose2D(6.3, 6.6, 0.4)))
    scan = world.scan()
    fig, ax = plt.subplots(figsize=(7, 7))
    for s in world.obstacle_states():
        plot_polygon(s.polygon, ax=ax, add_points=False, color='tab:blue' if s.dynamic else 'k',
                     alpha=0.5)
    paths = [[] for _ in world.spec.dynamic_obstacles]
    for _ in range(80):
        world.step(Twist2D(0.0, 0.0), 0.1)
        for trace, s in zip(paths, world.obstacle_states()[len(world.spec.static_obstacles):]):
            trace.append(s.polygon.centroid.coords[0])
    for trace in paths:
        ax.plot(*np.array(trace).T, color='tab:blue', lw=0.8)
    ok = np.isfinite(scan.ranges)
    ang = scan.angles[ok] + world.spec.start.theta
    x0, y0 = world.spec.start.x, world.spec.start.y
    r = scan.ranges[ok]
    ends = np.column_stack([x0 + r * np.cos(ang), y0 + r * np.sin(ang)])
    for ex, ey in ends[::3]:
        ax.plot([x0, ex], [y0, ey], color='tab:red', lw=0.3)
    ax.plot(*ends.T, '.', color='tab:red', ms=1.5)
    plot_polygon(world.footprint(world.spec.start), ax=ax, add_points=False, color='tab:green')
    ax.set_xlim(-0.2, 15.2)
    ax.set_ylim(-0.2, 15.2)
    ax.set_aspect('equal')
    ax.set_title('bench50: static (black), moving (blue, 8 s paths), 360-beam scan (red)')
    fig.savefig(path, dpi=110, bbox_inches='tight')
    plt.close(fig)


def closed_loop(names: list[str], seed: int, repeats: int) -> None:
    """
    Measure the simulator's CPU time per closed-loop step, per environment.

    One `run_episode(spec, 'mld')` records the planner's commands; then the world alone
    replays them `repeats` times, calling clearance(), scan() and step() as the harness does
    (the planner is left out: its time is not the simulator's, and it is another's budget).
    """
    import hashlib

    from mld_nav.harness import run_episode
    from sim_world.scenario import load_scenario

    print(f'closed loop, seed {seed}: simulator CPU per step (median of {repeats} replays of '
          "the commands of one run_episode(spec, 'mld'))")
    print(f'  {"env":10s} {"steps":>5s} {"movers":>6s} {"clear":>7s} {"scan":>7s} {"step":>7s} '
          f'{"total":>7s} ms/step {"per run":>8s}  digest')
    for name in names:
        spec = load_scenario(name).instantiate(seed)
        cmds = [d.cmd for d in run_episode(spec, 'mld', keep_decisions=True).decisions]
        runs = []
        for _ in range(repeats):
            world, parts, digest = World(spec), [0.0, 0.0, 0.0], hashlib.sha256()
            for cmd in cmds:
                t0 = time.process_time()
                clear = world.clearance()
                t1 = time.process_time()
                scan = world.scan()
                t2 = time.process_time()
                world.step(cmd, 1.0 / spec.lidar.rate)
                t3 = time.process_time()
                parts = [parts[0] + t1 - t0, parts[1] + t2 - t1, parts[2] + t3 - t2]
                digest.update(scan.ranges.tobytes() + np.array(
                    [clear, world.pose.x, world.pose.y, world.pose.theta]).tobytes())
            runs.append(parts)
        med = [statistics.median(r[i] for r in runs) / max(len(cmds), 1) for i in range(3)]
        print(f'  {name:10s} {len(cmds):5d} {len(spec.dynamic_obstacles):6d} '
              + ' '.join(f'{m * 1e3:7.3f}' for m in med)
              + f' {sum(med) * 1e3:7.3f}         {sum(med) * len(cmds) * 1e3:6.1f} ms'
              f'  {digest.hexdigest()[:12]}')


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--repeats', type=int, default=300)
    parser.add_argument('--figure', default='', help='also draw the benchmark world to this PNG')
    parser.add_argument('--closed-loop', nargs='*', metavar='ENV', default=None,
                        help='only the per-step simulator cost in these scenarios (none: all '
                             '20 paper environments), replaying MLD runs')
    parser.add_argument('--seed', type=int, default=0, help='scenario seed for --closed-loop')
    args = parser.parse_args(argv)
    if args.closed_loop is not None:
        from sim_world.scenario import PAPER_ENVIRONMENTS
        closed_loop(args.closed_loop or list(PAPER_ENVIRONMENTS), args.seed,
                    max(1, min(args.repeats, 20)))
        return 0
    if args.figure:
        draw_figure(args.figure)
    n = args.repeats
    world = World(fifty_obstacle_world(360))
    for _ in range(5):
        world.step(Twist2D(0.0, 0.0), 0.1)
    scan360 = median_time(world.scan, n)
    hits = int(np.isfinite(world.scan().ranges).sum())
    w1081 = World(fifty_obstacle_world(1081, fov=math.radians(270.0)))
    scan1081 = median_time(w1081.scan, n)
    clear = median_time(world.clearance, n)
    states = median_time(world.obstacle_states, n)
    stepper = World(fifty_obstacle_world(360))
    step = median_time(lambda: stepper.step(Twist2D(0.0, 0.0), 0.1), n)
    frozen = World(fifty_obstacle_world(360, static_only=True))
    step_frozen = median_time(lambda: frozen.step(Twist2D(0.0, 0.0), 0.1), n)
    drives = [drive_20m(drive_world()) for _ in range(7)]
    drive_t = statistics.median(d[0] for d in drives)
    _, steps, dist = drives[0]
    ok = 'OK' if scan360 <= SCAN_BUDGET else 'OVER BUDGET'
    print('sim_world benchmark (median CPU times of this process; the machine is shared)')
    print(f'  scan 360 beams, 50 obstacles : {scan360 * 1e3:7.3f} ms  '
          f'(budget {SCAN_BUDGET * 1e3:.1f} ms: {ok}; {hits} returns)')
    print(f'  scan 1081 beams 270 deg      : {scan1081 * 1e3:7.3f} ms')
    print(f'  clearance()                  : {clear * 1e6:7.1f} us')
    print(f'  obstacle_states()            : {states * 1e6:7.1f} us')
    print(f'  step(), 20 moving obstacles  : {step * 1e6:7.1f} us  '
          f'({1.0 / step:,.0f} steps/s)')
    print(f'  step(), obstacles frozen     : {step_frozen * 1e6:7.1f} us  '
          f'({1.0 / step_frozen:,.0f} steps/s)')
    print(f'  ~20 m drive (scan+clearance+step, {steps} steps, {dist:.1f} m): '
          f'{drive_t * 1e3:.1f} ms of simulator time')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
