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
Equal-effort tuning of the baselines, on seeds kept apart from the reported ones.

Every baseline gets the same budget: `GRIDS[name]` holds the same number of candidate settings
(its defaults first), each run on the same tuning environments and seeds (1000+, never used in
the reported runs, which use 0..99) with moving obstacles on. The setting with the highest
success rate wins, ties broken by the shorter mean path; it replaces the default when it is at
least 2 runs better (one run is noise). Run:

    python -m mld_nav.benchmark.tune --out results/tuning --workers 2

and copy the printed table into docs/baselines.md.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import statistics
import sys

from mld_nav.benchmark.runner import Job, read_results, run_jobs, RunKey

__all__ = ['GRIDS', 'TUNING_ENVS', 'TUNING_SEEDS', 'main']

TUNING_ENVS = ('convex_2', 'convex_4', 'concave_2', 'concave_3', 'maze_1', 'maze_4',
               'narrow_2', 'narrow_4', 'mix_1', 'mix_3')
TUNING_SEEDS = (1000, 1001)

# six settings per planner, as changes to the defaults. docs/baselines.md reports two rounds;
# a winner became the default when it beat it by >= 2 of 20 runs (round 1: bug2 follow_speed
# 0.6 -> 0.4, dwa gamma 0.2 -> 0.5, vfh window 2 -> 3; round 2: vfh tau 10/20 -> 15/30)
GRIDS: dict[str, list[dict]] = {
    'bug2': [{}, {'wall_distance': 0.35}, {'wall_distance': 0.6}, {'turn_direction': 'right'},
             {'follow_speed': 0.4}, {'hit_distance': 0.9}],
    'dwa': [{}, {'alpha': 2.0, 'beta': 0.2}, {'beta': 2.0}, {'horizon': 3.0, 'dist_cap': 3.0},
            {'gamma': 0.5}, {'alpha': 0.5}],
    'vfh': [{}, {'tau_low': 5.0, 'tau_high': 12.0}, {'tau_low': 15.0, 'tau_high': 30.0},
            {'window': 3.0}, {'safety_distance': 0.2}, {'s_max': 24}],
    'vo': [{}, {'horizon': 1.0}, {'horizon': 3.0}, {'turn_weight': 0.1},
           {'margin': 0.1}, {'collision_weight': 6.0}],
}


def _score(records) -> tuple[float, float]:
    ms = [r.metrics for r in records]
    ok = [m.path_length for m in ms if m.success]
    return len(ok) / max(len(ms), 1), statistics.fmean(ok) if ok else float('inf')


def main(argv: list[str] | None = None) -> int:
    """Sweep GRIDS and print, per planner, each setting's success and mean path."""
    from mld_nav.benchmark.cli import resolve_envs
    p = argparse.ArgumentParser(prog='python -m mld_nav.benchmark.tune')
    p.add_argument('--planners', default=','.join(GRIDS))
    p.add_argument('--out', default='results/tuning')
    p.add_argument('--workers', type=int, default=2)
    p.add_argument('--time-limit', type=float, default=60.0)
    args = p.parse_args(argv)
    envs = resolve_envs(','.join(TUNING_ENVS))
    out = Path(args.out)
    rows = []
    for name in args.planners.split(','):
        for i, params in enumerate(GRIDS[name]):
            jobs = [Job(RunKey(env, name, 'dynamic', seed), path, tuple(sorted(params.items())),
                        args.time_limit) for seed in TUNING_SEEDS for env, path in envs.items()]
            results = out / f'{name}_{i}.jsonl'
            run_jobs(jobs, results, workers=args.workers, progress=False)
            success, path = _score(read_results(results).values())
            rows.append((name, i, params, success, path))
            print(f'| {name} | {json.dumps(params)} | {100 * success:.0f}% | {path:.2f} |',
                  flush=True)
    best = {}
    for name, i, params, success, path in rows:
        if name not in best or (success, -path) > (best[name][0], -best[name][1]):
            best[name] = (success, path, params)
    for name, (success, path, params) in best.items():
        print(f'best {name}: {json.dumps(params)} success {100 * success:.0f}% path {path:.2f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
