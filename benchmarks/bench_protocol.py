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
Check the full-protocol budget: 20 environments x 100 runs of MLD in <= 10 minutes on 2 cores.

The runs have moving obstacles (docs/design.md). The script runs a sample (every environment,
a few seeds), measures where the time goes (drawing the world, optimal path, simulation,
planner) and projects the full protocol.

    PYTHONPATH=. .venv/bin/python benchmarks/bench_protocol.py [--planner mld] [--seeds 3]
        [--workers 2]

Timings on a shared machine are noisy: the script prints medians and says what it measured.
"""

from __future__ import annotations

import argparse
from pathlib import Path
import statistics
import sys
import tempfile
import time

from mld_nav.benchmark.cli import resolve_envs
from mld_nav.benchmark.runner import make_jobs, read_results, run_jobs

BUDGET = 600.0  # [s] the whole 20 x 100 protocol
FULL_RUNS = 2000


def main(argv=None) -> int:
    """Measure a sample and print the projection against the budget."""
    p = argparse.ArgumentParser()
    p.add_argument('--planner', default='mld')
    p.add_argument('--seeds', type=int, default=3)
    p.add_argument('--workers', type=int, default=2)
    args = p.parse_args(argv)
    envs = resolve_envs('all')
    jobs = make_jobs(envs, [args.planner], list(range(args.seeds)), ['dynamic'])
    with tempfile.TemporaryDirectory() as tmp:
        out = Path(tmp) / 'runs.jsonl'
        t0 = time.perf_counter()
        run_jobs(jobs, out, workers=args.workers, progress=False)
        wall = time.perf_counter() - t0
        recs = list(read_results(out).values())
    per_run = wall / len(recs)
    parts = {
        'instantiate': [r.timing.get('instantiate', 0.0) for r in recs],
        'optimal path': [r.timing.get('optimal', 0.0) for r in recs],
        'simulation': [r.metrics.runtime_total - r.metrics.runtime_planner for r in recs],
        'planner': [r.metrics.runtime_planner for r in recs],
    }
    print(f'{len(recs)} {args.planner} runs ({len(envs)} envs x {args.seeds} seeds, dynamic) '
          f'in {wall:.1f} s on {args.workers} workers: {per_run:.3f} s wall per run')
    for name, vals in parts.items():
        print(f'  {name:<13} median {1000 * statistics.median(vals):8.1f} ms/run   '
              f'total {sum(vals):7.1f} s')
    steps = [r.metrics.step_time_p50 for r in recs if r.metrics.step_time_p50]
    if steps:
        print(f'  planner step  median of per-run p50: {1000 * statistics.median(steps):.2f} ms')
    projected = per_run * FULL_RUNS
    verdict = 'within' if projected <= BUDGET else 'OVER'
    print(f'projected full protocol ({FULL_RUNS} runs): {projected:.0f} s '
          f'({verdict} the {BUDGET:.0f} s budget)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
