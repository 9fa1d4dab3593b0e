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
MLD in closed loop over the paper's 20 environments: success, collisions, optimality vs Table 1.

    PYTHONPATH=. .venv/bin/python benchmarks/mld_closed_loop.py [--seeds 20] [--envs a,b]
        [--static] [--jsonl out.jsonl]

Headless lock-step runs (mld_nav.harness.run_episode) with moving obstacles (or frozen with
--static). Prints one row per environment and a summary per category.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import time

from mld_nav.harness import run_episode
from sim_world.optimal import optimal_path
from sim_world.scenario import load_scenario, PAPER_ENVIRONMENTS

# paper Table 1: (optimal length, actual length avg, failure %, optimality %)
PAPER = {
    'convex_1': (13.12, 13.25, 0, 99.01), 'convex_2': (12.15, 12.95, 0, 93.82),
    'convex_3': (13.16, 13.21, 0, 99.62), 'convex_4': (13.01, 13.62, 0, 95.52),
    'concave_1': (12.90, 13.64, 0, 94.57), 'concave_2': (13.38, 17.24, 0, 77.61),
    'concave_3': (11.44, 13.02, 0, 87.86), 'concave_4': (7.56, 9.65, 0, 78.34),
    'maze_1': (15.89, 28.84, 0, 55.09), 'maze_2': (45.67, 51.18, 0, 89.23),
    'maze_3': (12.33, 17.67, 0, 69.77), 'maze_4': (8.88, 12.35, 0, 71.90),
    'narrow_1': (20.61, 23.82, 0, 86.52), 'narrow_2': (14.94, 15.32, 0, 97.51),
    'narrow_3': (8.75, 9.19, 0, 95.12), 'narrow_4': (9.65, 10.83, 0, 89.10),
    'mix_1': (9.59, 11.30, 0, 84.86), 'mix_2': (12.04, 12.95, 0, 92.97),
    'mix_3': (12.40, 13.06, 0, 94.94), 'mix_4': (23.20, 26.53, 0, 87.44),
}


def run_env(name: str, seeds, dynamic: bool, sink=None) -> dict:
    """All seeds of one environment; returns the aggregate row."""
    scenario = load_scenario(name)
    rows = []
    for seed in seeds:
        spec = scenario.instantiate(seed, dynamic=dynamic)
        try:
            optimal = optimal_path(spec)[0]
        except Exception:  # noqa: BLE001 - the optimum is a reference, not the run
            optimal = math.nan
        m = run_episode(spec, 'mld', optimal_length=optimal, dynamic=dynamic).metrics
        rows.append(m)
        if sink is not None:
            sink.write(json.dumps(m.to_dict()) + '\n')
        if not m.success:
            print(f'  {name} seed {seed}: {m.reason}', file=sys.stderr, flush=True)
    ok = [m for m in rows if m.success]
    opt = [m.optimality for m in ok if math.isfinite(m.optimality)]
    steps = sorted(x for m in rows for x in (m.step_time_p50, m.step_time_p99))
    return {
        'env': name, 'runs': len(rows), 'success': len(ok),
        'collisions': sum(m.collisions > 0 for m in rows),
        'optimal': statistics.fmean([m.optimal_length for m in rows]),
        'length': statistics.fmean([m.path_length for m in ok]) if ok else math.nan,
        'optimality': 100.0 * statistics.fmean(opt) if opt else math.nan,
        'arrival': statistics.fmean([m.arrival_time for m in ok]) if ok else math.nan,
        'min_clearance': min(m.min_clearance for m in rows),
        'p99_ms': 1e3 * max(m.step_time_p99 for m in rows),
        'steps': steps,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    ap.add_argument('--seeds', type=int, default=20)
    ap.add_argument('--first-seed', type=int, default=0)
    ap.add_argument('--envs', default=','.join(PAPER_ENVIRONMENTS))
    ap.add_argument('--static', action='store_true', help='freeze the moving obstacles')
    ap.add_argument('--jsonl', default='')
    args = ap.parse_args(argv)
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    sink = open(args.jsonl, 'w') if args.jsonl else None
    t0 = time.perf_counter()
    print(f'{"env":10s} {"succ":>7s} {"coll":>4s} {"optimal":>7s} {"actual":>7s} '
          f'{"optim%":>6s} {"paper%":>6s} {"paperL":>6s} {"arrive":>6s} {"minclr":>6s} '
          f'{"p99ms":>6s}')
    results = []
    for name in args.envs.split(','):
        r = run_env(name, seeds, not args.static, sink)
        results.append(r)
        paper = PAPER.get(name, (math.nan,) * 4)
        print(f'{name:10s} {r["success"]:3d}/{r["runs"]:<3d} {r["collisions"]:4d} '
              f'{r["optimal"]:7.2f} {r["length"]:7.2f} {r["optimality"]:6.1f} {paper[3]:6.1f} '
              f'{paper[1]:6.2f} {r["arrival"]:6.1f} {r["min_clearance"]:6.3f} '
              f'{r["p99_ms"]:6.1f}', flush=True)
    print('\ncategory   success  collisions  optimality%  paper%')
    for cat in ('convex', 'concave', 'maze', 'narrow', 'mix'):
        rs = [r for r in results if r['env'].startswith(cat)]
        if not rs:
            continue
        runs = sum(r['runs'] for r in rs)
        succ = sum(r['success'] for r in rs)
        opt = [r['optimality'] for r in rs if math.isfinite(r['optimality'])]
        pap = [PAPER[r['env']][3] for r in rs if r['env'] in PAPER]
        print(f'{cat:10s} {100.0 * succ / runs:6.1f}%  {sum(r["collisions"] for r in rs):10d}  '
              f'{statistics.fmean(opt) if opt else math.nan:11.1f}  '
              f'{statistics.fmean(pap) if pap else math.nan:6.1f}')
    runs = sum(r['runs'] for r in results)
    succ = sum(r['success'] for r in results)
    print(f'\nall: {succ}/{runs} success ({100.0 * succ / max(runs, 1):.1f}%), '
          f'{sum(r["collisions"] for r in results)} runs with a collision, '
          f'wall {time.perf_counter() - t0:.0f} s')
    if sink is not None:
        sink.close()
    return 0


if __name__ == '__main__':
    sys.exit(main())
