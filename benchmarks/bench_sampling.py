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
The sampling planners (PRM, RRT, RBB, GS) on the paper's 20 environments.

Planning: the first plan of each (environment, seed) in the static version of the world, its
wall time (median and max per category; budget: well under 1 s per plan) and whether a path
was found. With --closed-loop also the whole runs through the harness, static and dynamic:
success, path length against the optimum, clearance, time near obstacles, replans; with
--mld the MLD planner runs the same worlds for the crowded-region comparison (paper Sec. IV).

    PYTHONPATH=. .venv/bin/python benchmarks/bench_sampling.py [--seeds 3] [--closed-loop]
        [--mld] [--envs convex_1,maze_2]

Timings on a shared 2-core machine are noisy: medians are reported.
"""

from __future__ import annotations

import argparse
import collections
import math
import statistics
import time

from mld_nav.harness import limits_for, run_episode
from mld_nav.planner_base import make_planner, planner_names, RobotLimits
from mld_nav.types import Goal, Pose2D, Scan, StaticMap, Twist2D
import numpy as np
import shapely
from shapely.geometry import box
from sim_world.optimal import optimal_path
from sim_world.scenario import load_scenario, PAPER_ENVIRONMENTS, scenario_path, ScenarioError
from sim_world.world import World

PLANNERS = ('prm', 'rrt', 'rbb', 'gs')
PLAN_BUDGET = 1.0  # [s] per plan ("well under a second")
CROWD_RADIUS = 1.0  # [m] "crowded": obstacles this near the robot's centre
EMPTY_SCAN = Scan(np.full(360, np.inf), -math.pi, 2 * math.pi / 360, 0.05, 6.0)


def available(envs) -> list:
    """(name, Scenario) for the environments whose file exists."""
    out = []
    for name in envs:
        try:
            out.append((name, load_scenario(scenario_path(name))))
        except ScenarioError as exc:
            print(f'# skipped {name}: {exc}')
    return out


def first_plan(name: str, spec) -> tuple[float, bool, int, str]:
    """Time [s], success, samples and reason of the first plan in `spec` (static)."""
    world = World(spec)
    planner = make_planner(name, limits_for(spec), seed=spec.seed)
    planner.reset(Goal(*spec.goal, spec.goal_tolerance), world.static_map())
    t0 = time.perf_counter()
    decision = planner.step(world.scan(), world.pose, world.velocity, 0.0)
    elapsed = time.perf_counter() - t0
    plan = planner.plans[-1] if planner.plans else None
    return elapsed, plan is not None and plan.path is not None, \
        plan.samples if plan else 0, decision.reason


def large_map(seed: int) -> StaticMap:
    """Return a 40 x 40 m world: three walls with one 0.6-0.7 m passage each, 60 boxes between."""
    rng = np.random.default_rng(seed)
    obstacles = []
    for y, gap, width in ((10.0, 33.0, 0.6), (20.0, 6.0, 0.7), (30.0, 24.0, 0.65)):
        obstacles += [box(0.0, y - 0.15, gap - width / 2, y + 0.15),
                      box(gap + width / 2, y - 0.15, 40.0, y + 0.15)]
    walls = shapely.union_all(obstacles).buffer(1.5)
    while len(obstacles) < 66:
        x, y = rng.uniform(2.0, 38.0, 2)
        b = box(x - 0.5, y - 0.5, x + 0.5, y + 0.5)
        if not b.intersects(walls) and b.distance(shapely.Point(2, 2)) > 1 \
                and b.distance(shapely.Point(38, 38)) > 1:
            obstacles.append(b)
    return StaticMap((0.0, 0.0, 40.0, 40.0), tuple(obstacles))


def large_table(seeds: int) -> None:
    """First-plan time in the 40 x 40 m world with narrow passages (the issue's size)."""
    print('\n## synthetic 40 x 40 m world, 0.6-0.7 m passages: first plan [ms], '
          f'median (max) over {seeds} seeds')
    print('| planner | time | paths found | nodes/vertices median |')
    print('|---|---|---|---|')
    for name in PLANNERS:
        times, found, samples = [], 0, []
        for seed in range(seeds):
            planner = make_planner(name, RobotLimits(), seed=seed)
            planner.reset(Goal(38.0, 38.0, 0.2), large_map(seed))
            t0 = time.perf_counter()
            planner.step(EMPTY_SCAN, Pose2D(2.0, 2.0, 0.0), Twist2D(), 0.0)
            times.append(time.perf_counter() - t0)
            found += planner.plans[-1].path is not None
            samples.append(planner.plans[-1].samples)
        print(f'| {name} (map-based) | {statistics.median(times) * 1e3:.0f} '
              f'({max(times) * 1e3:.0f}) | {found}/{seeds} | {statistics.median(samples):.0f} |')


def planning_table(envs, seeds: int) -> None:
    """Median / max first-plan time per planner and category, and plan success."""
    times = collections.defaultdict(list)
    found = collections.Counter()
    tried = collections.Counter()
    for env, scenario in envs:
        for seed in range(seeds):
            spec = scenario.instantiate(seed, dynamic=False)
            for name in PLANNERS:
                elapsed, ok, _, reason = first_plan(name, spec)
                times[(name, spec.category)].append(elapsed)
                tried[name] += 1
                found[name] += ok
                if not ok:
                    print(f'# {name} {env} seed {seed}: {reason}')
    cats = sorted({c for _, c in times})
    print(f'\n## planning time of the first plan [ms], median (max) over envs x {seeds} seeds; '
          f'budget {PLAN_BUDGET * 1e3:.0f} ms')
    print('| planner | ' + ' | '.join(cats) + ' | all | paths found |')
    print('|---' * (len(cats) + 3) + '|')
    for name in PLANNERS:
        cells = [f'{statistics.median(times[(name, c)]) * 1e3:.0f} '
                 f'({max(times[(name, c)]) * 1e3:.0f})' for c in cats]
        every = [t for c in cats for t in times[(name, c)]]
        verdict = 'OK' if statistics.median(every) < PLAN_BUDGET else 'OVER'
        cells.append(f'{statistics.median(every) * 1e3:.0f} {verdict}')
        print(f'| {name} (map-based) | ' + ' | '.join(cells) + f' | {found[name]}/{tried[name]} |')


def crowding(episode) -> float:
    """Mean number of obstacles (static and moving, not walls) within CROWD_RADIUS of the robot."""
    traj = episode.trajectory
    counts = []
    for k, (_, states) in enumerate(episode.snapshots[:len(traj)]):
        polygons = np.array([s.polygon for s in states], dtype=object)
        if len(polygons):
            near = shapely.dwithin(polygons, shapely.Point(traj.x[k], traj.y[k]), CROWD_RADIUS)
            counts.append(int(near.sum()))
    return float(np.mean(counts)) if counts else 0.0


def closed_loop_table(envs, seeds: int, planners) -> None:
    """Whole runs, static and dynamic: success, length vs optimum, clearance, replans."""
    rows = collections.defaultdict(list)
    for env, scenario in envs:
        for seed in range(seeds):
            for dynamic in (False, True):
                spec = scenario.instantiate(seed, dynamic=dynamic)
                opt = optimal_path(spec)[0]
                for name in planners:
                    ep = run_episode(spec, name, optimal_length=opt, keep_decisions=True,
                                     dynamic=dynamic, snapshot_every=1)
                    m = ep.metrics
                    if not m.success:
                        print(f'# {name} {env} seed {seed} '
                              f'{"dynamic" if dynamic else "static"}: {m.reason}')
                    extra = dict(ep.decisions[-1].debug.extra) if ep.decisions else {}
                    clear = np.asarray(ep.trajectory.clearance, float)
                    rows[(name, dynamic)].append({
                        'ok': m.success, 'opt': m.optimality,
                        'near': m.time_near / max(m.sim_time, 1e-9),
                        'mean_clear': float(np.median(clear[np.isfinite(clear)])),
                        'runtime': m.runtime_planner, 'plans': extra.get('plans', math.nan),
                        'crowd': crowding(ep),
                        'reason': m.reason.split(':')[0]})
    print(f'\n## closed loop over {len(envs)} envs x {seeds} seeds')
    print('| planner | world | success | optimality (ok runs) | median clearance [m] | '
          f'time within 0.2 m | obstacles within {CROWD_RADIUS:g} m (mean) | '
          'planner runtime [s] med | plans/run | failures |')
    print('|---|---|---|---|---|---|---|---|---|---|')
    for (name, dynamic), rs in sorted(rows.items(), key=lambda kv: (kv[0][1], kv[0][0])):
        ok = [r for r in rs if r['ok']]
        fails = collections.Counter(r['reason'] for r in rs if not r['ok'])
        opt = statistics.mean(r['opt'] for r in ok) if ok else math.nan
        print(f'| {name} | {"dynamic" if dynamic else "static"} | {len(ok)}/{len(rs)} | '
              f'{opt:.3f} | {statistics.median(r["mean_clear"] for r in rs):.2f} | '
              f'{statistics.mean(r["near"] for r in rs) * 100:.1f}% | '
              f'{statistics.mean(r["crowd"] for r in rs):.2f} | '
              f'{statistics.median(r["runtime"] for r in rs):.3f} | '
              f'{plans_per_run(rs)} | {dict(fails)} |')


def trajectory_figure(path: str, env: str, seed: int, dynamic: bool) -> None:
    """Draw the runs of every sampling planner (and MLD, if present) in one world, like Fig. 24."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from sim_world.render import draw_trajectory, draw_world
    spec = load_scenario(scenario_path(env)).instantiate(seed, dynamic=dynamic)
    fig, ax = plt.subplots(figsize=(7, 7))
    draw_world(ax, spec, optimal=optimal_path(spec)[1], dynamic=dynamic)
    colours = {'prm': '#d62728', 'rrt': '#9467bd', 'rbb': '#2ca02c', 'gs': '#ff7f0e',
               'mld': '#1f77b4'}
    for name in PLANNERS + (('mld',) if 'mld' in planner_names() else ()):
        m = (ep := run_episode(spec, name, dynamic=dynamic)).metrics
        label = f'{name}{" (map-based)" if name != "mld" else ""}: ' \
            f'{m.path_length:.1f} m, {"ok" if m.success else m.reason.split(":")[0]}'
        draw_trajectory(ax, ep.trajectory.x, ep.trajectory.y, color=colours[name], label=label)
    ax.legend(loc='upper left', fontsize=8)
    ax.set_title(f'{env} seed {seed} ({"dynamic" if dynamic else "static"})')
    fig.savefig(path, dpi=110, bbox_inches='tight')
    plt.close(fig)
    print(f'# wrote {path}')


def plans_per_run(rows) -> str:
    """Mean number of plans per run, or '-' for a planner that does not plan (MLD)."""
    plans = [r['plans'] for r in rows if not math.isnan(r['plans'])]
    return f'{statistics.mean(plans):.1f}' if plans else '-'


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--seeds', type=int, default=3)
    ap.add_argument('--envs', default=','.join(PAPER_ENVIRONMENTS))
    ap.add_argument('--closed-loop', action='store_true')
    ap.add_argument('--mld', action='store_true', help='also run MLD in the closed loop')
    ap.add_argument('--large-only', action='store_true', help='only the 40 x 40 m world')
    ap.add_argument('--figure', help='write a trajectory figure (PNG) of --figure-env and stop')
    ap.add_argument('--figure-env', default='mix_2')
    ap.add_argument('--figure-seed', type=int, default=0)
    ap.add_argument('--figure-dynamic', action='store_true')
    args = ap.parse_args(argv)
    if args.figure:
        trajectory_figure(args.figure, args.figure_env, args.figure_seed, args.figure_dynamic)
        return 0
    if args.large_only:
        large_table(max(args.seeds, 5))
        return 0
    envs = available(args.envs.split(','))
    planning_table(envs, args.seeds)
    large_table(max(args.seeds, 5))
    if args.closed_loop:
        planners = PLANNERS + (('mld',) if args.mld and 'mld' in planner_names() else ())
        closed_loop_table(envs, args.seeds, planners)
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
