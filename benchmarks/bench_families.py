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
The generalisation suite's costs: drawing a family world, its optimal length, and MLD runs.

Budgets: a world drawn in < 0.2 s (median), its optimal length in < 1 s (the benchmark computes
it for every run), a headless MLD run about 1 s of wall time or less on average, so that the
validation split with faults `clean` and `all` (1200 runs) takes <= 15 min on 2 workers.

    PYTHONPATH=. .venv/bin/python benchmarks/bench_families.py [--split validation]
        [--seeds 30] [--runs 10] [--workers 2] [--families crossing,doors]

`--seeds N`: generation and optimal length over the split's first N seeds of every family.
`--runs K` (0: none): MLD on the first K seeds per family with faults clean and all, through
the benchmark runner; prints outcomes and wall time per run, and projects the 1200 runs from
the wall time and from the CPU time (what an idle machine would take). Timings on a shared
machine are noisy: the script prints the load average beside them.
"""

from __future__ import annotations

import argparse
import collections
import os
from pathlib import Path
import resource
import statistics
import sys
import tempfile
import time

from mld_nav.benchmark.runner import FAMILY_PREFIX, make_jobs, read_results, run_jobs
from sim_world.families import FAMILIES, LEVELS, name_parts, SPLITS
from sim_world.optimal import optimal_lengths

BUDGET = 900.0  # [s] validation split, faults clean and all, 2 workers
FULL_RUNS = 1200


def _generation(names: list[str], seeds: list[int]) -> None:
    print('| family | worlds | draw median / max [ms] | optimal median / max [ms] '
          '| levels e/m/h | robots tb3/jackal/paper |')
    print('|---|---|---|---|---|---|')
    for name in names:
        fam, t_gen, t_opt, parts = FAMILIES[name], [], [], []
        for seed in seeds:
            t0 = time.perf_counter()
            spec = fam.instantiate(seed)
            t1 = time.perf_counter()
            optimal_lengths(spec)
            t_opt.append(time.perf_counter() - t1)
            t_gen.append(t1 - t0)
            parts.append(name_parts(spec.name))
        levels = collections.Counter(p['level'] for p in parts)
        robots = collections.Counter(p['robot'] for p in parts)
        print(f'| {name} | {len(seeds)} | {1e3 * statistics.median(t_gen):.1f} / '
              f'{1e3 * max(t_gen):.1f} | {1e3 * statistics.median(t_opt):.1f} / '
              f'{1e3 * max(t_opt):.1f} | {levels["easy"]}/{levels["medium"]}/{levels["hard"]} '
              f'| {robots["turtlebot3"]}/{robots["jackal"]}/{robots["paper"]} |')
        sys.stdout.flush()


def _by_level(recs) -> str:
    """'reached/runs' per level, easy / medium / hard, from the worlds' names."""
    cells = []
    for level in LEVELS:
        rs = [r for r in recs if r.world and name_parts(r.world)['level'] == level]
        cells.append(f'{sum(r.metrics.reason == "reached" for r in rs)}/{len(rs)}')
    return ' / '.join(cells)


def _cpu() -> float:
    """CPU seconds of this process and its finished children (the pool's workers)."""
    own, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(
        resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + kids.ru_utime + kids.ru_stime


def _closed_loop(names: list[str], seeds: list[int], workers: int) -> None:
    envs = {name: FAMILY_PREFIX + name for name in names}
    jobs = make_jobs(envs, ['mld'], seeds, ['dynamic'], faults=('clean', 'all'))
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / 'runs.jsonl'
        t0, c0 = time.perf_counter(), _cpu()
        run_jobs(jobs, out, workers=workers, progress=False)
        wall, cpu = time.perf_counter() - t0, _cpu() - c0
        recs = list(read_results(out).values())
    print(f'\n{len(recs)} MLD runs ({len(names)} families x {len(seeds)} seeds x clean, all) in '
          f'{wall:.1f} s on {workers} workers: {wall / len(recs):.3f} s wall per run, '
          f'{cpu / len(recs):.3f} s CPU per run (load average {os.getloadavg()[0]:.1f})')
    print('| family | faults | runs | reached | collision | stuck | timeout | other '
          '| reached easy / medium / hard | wall per run [s] | sim time per run [s] |')
    print('|---|---|---|---|---|---|---|---|---|---|---|')
    groups = collections.defaultdict(list)
    for r in recs:
        groups[(r.key.scenario, r.key.faults)].append(r)
    for (name, faults), rs in sorted(groups.items(),
                                     key=lambda kv: (names.index(kv[0][0]), kv[0][1])):
        reasons = collections.Counter(r.metrics.reason for r in rs)
        other = len(rs) - sum(reasons[k] for k in ('reached', 'collision', 'stuck', 'timeout'))
        print(f'| {name} | {faults} | {len(rs)} | {reasons["reached"]} | '
              f'{reasons["collision"]} | {reasons["stuck"]} | {reasons["timeout"]} | {other} | '
              f'{_by_level(rs)} | '
              f'{statistics.mean(r.timing.get("episode", 0.0) for r in rs):.2f} | '
              f'{statistics.mean(r.metrics.sim_time for r in rs):.1f} |')
    errors = collections.Counter(r.error.split(':')[0] for r in recs if r.error)
    if errors:
        print(f'runs that could not be done: {dict(errors)}')
    for what, seconds in (('as measured', wall / len(recs) * FULL_RUNS),
                          (f'CPU / {workers} workers (an idle machine)',
                           cpu / workers / len(recs) * FULL_RUNS)):
        verdict = 'within' if seconds <= BUDGET else 'OVER'
        print(f'projected validation split x (clean, all) ({FULL_RUNS} runs), {what}: '
              f'{seconds:.0f} s ({verdict} the {BUDGET:.0f} s budget)')


def main(argv=None) -> int:
    """Print the generation table, then (with --runs) the closed-loop sample."""
    p = argparse.ArgumentParser()
    p.add_argument('--split', default='validation', choices=list(SPLITS))
    p.add_argument('--seeds', type=int, default=30)
    p.add_argument('--runs', type=int, default=0)
    p.add_argument('--workers', type=int, default=2)
    p.add_argument('--families', default=','.join(FAMILIES))
    args = p.parse_args(argv)
    names = [n for n in args.families.split(',') if n]
    unknown = [n for n in names if n not in FAMILIES]
    if unknown:
        p.error(f'unknown families {unknown}; valid: {", ".join(FAMILIES)}')
    seeds = list(SPLITS[args.split])
    print(f'{args.split} split, load average {os.getloadavg()[0]:.1f}')
    if args.seeds > 0:
        _generation(names, seeds[:args.seeds])
    if args.runs > 0:
        _closed_loop(names, seeds[:args.runs], args.workers)
    return 0


if __name__ == '__main__':
    sys.exit(main())
