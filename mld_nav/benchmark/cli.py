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

r"""
`mld_nav benchmark`: planners x environments x seeds, headless; Table 1, figures, report.

The defaults are the paper's protocol: MLD, the 20 environments, 100 randomised runs each
(seeds 0..99), moving obstacles on. Example (the full comparison, static and dynamic):

    mld_nav benchmark --planners mld,bug2,dwa,vfh,vo --envs all --runs 100 \
        --obstacles both --workers 2 --out results/

The generalisation suite (procedural families x robots x lidars, sim_world.families) with
fault presets (sim_world.faults), on its validation split:

    mld_nav benchmark --suite generalisation --split validation --faults clean,all \
        --planners mld,dwa,vfh --workers 2 --out results/generalisation

`--faults` applies to scenario files too (the paper's worlds under faults). Rerunning the same
command resumes: the runs already in <out>/runs.jsonl are not redone. Runs there that other
code made (the planners or the simulator changed since) are kept and counted, with a warning
on stderr; `--rerun-stale` does them again.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import sys
import time

from mld_nav.benchmark.runner import make_jobs, read_results, RESULTS_FILE, run_jobs

__all__ = ['main', 'parse_planners', 'parse_faults', 'resolve_envs', 'resolve_suite',
           'BenchmarkInputError']


class BenchmarkInputError(ValueError):
    """A bad command-line value: an unknown planner or environment, an unreadable scenario."""


def parse_planners(text: str) -> list[str]:
    """Comma-separated planner names ('all' = every installed one); unknown names raise."""
    from mld_nav.planner_base import planner_names
    valid = planner_names()
    names = valid if text.strip() == 'all' else [n.strip() for n in text.split(',') if n.strip()]
    bad = [n for n in names if n not in valid]
    if bad or not names:
        raise BenchmarkInputError(f'unknown planner {", ".join(map(repr, bad)) or "(none)"}; '
                                  f'valid: {", ".join(valid)}')
    return list(dict.fromkeys(names))


def _known_envs() -> list[str]:
    from sim_world.scenario import PAPER_ENVIRONMENTS, SCENARIO_DIR
    files = sorted(p.stem for p in SCENARIO_DIR.glob('*.yaml'))
    return list(dict.fromkeys(list(PAPER_ENVIRONMENTS) + files))


def resolve_envs(text: str) -> dict[str, str]:
    """
    Environment name -> scenario file, from comma-separated names, files and folders.

    'all' is the paper's 20; a folder means every *.yaml in it; a name is looked up in
    config/scenarios (or the installed share dir); `family:<name>` is a procedural family.
    Each file is loaded once to validate it.
    """
    from mld_nav.benchmark.runner import FAMILY_PREFIX
    from sim_world.scenario import load_scenario, PAPER_ENVIRONMENTS, scenario_path, ScenarioError
    items = [s.strip() for s in text.split(',') if s.strip()]
    paths: list[Path] = []
    families: dict[str, str] = {}
    for item in items:
        if item.startswith(FAMILY_PREFIX):
            from sim_world.families import FAMILIES
            name = item[len(FAMILY_PREFIX):]
            if name not in FAMILIES:
                raise BenchmarkInputError(f'unknown family {name!r}; valid: '
                                          f'{", ".join(FAMILIES)}')
            families[name] = item
        elif item == 'all':
            items_all = [scenario_path(n) if _exists(n) else None for n in PAPER_ENVIRONMENTS]
            missing = [n for n, p in zip(PAPER_ENVIRONMENTS, items_all) if p is None]
            if missing:
                raise BenchmarkInputError(f'scenario files missing for: {", ".join(missing)}')
            paths += items_all
        elif Path(item).is_dir():
            paths += sorted(Path(item).glob('*.yaml'))
        else:
            try:
                paths.append(scenario_path(item))
            except ScenarioError:
                raise BenchmarkInputError(f'unknown environment {item!r}; valid: '
                                          f'{", ".join(_known_envs())}, or a scenario file '
                                          'or folder') from None
    out: dict[str, str] = dict(families)
    for p in paths:
        if not p.is_file():
            raise BenchmarkInputError(f'unknown environment {str(p)!r}: no such file; valid: '
                                      f'{", ".join(_known_envs())}')
        try:
            load_scenario(p)
        except ScenarioError as exc:
            raise BenchmarkInputError(str(exc)) from None
        if p.stem in out and out[p.stem] != str(p):
            raise BenchmarkInputError(f'two scenario files named {p.stem!r}: {out[p.stem]}, {p}')
        out[p.stem] = str(p)
    if not out:
        raise BenchmarkInputError(f'no environments given; valid: {", ".join(_known_envs())}')
    return out


def _exists(name: str) -> bool:
    from sim_world.scenario import scenario_path, ScenarioError
    try:
        return scenario_path(name).is_file()
    except ScenarioError:
        return False


def build_parser() -> argparse.ArgumentParser:
    """Return the command-line parser."""
    p = argparse.ArgumentParser(prog='mld_nav benchmark', description=__doc__.strip(),
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument('--planners', default='mld', help="comma list, or 'all' (default: mld)")
    p.add_argument('--envs', default='all',
                   help="comma list of names, scenario files or folders; 'all' = the paper's 20")
    p.add_argument('--suite', default='',
                   help="a suite of procedural families instead of --envs ('generalisation')")
    p.add_argument('--split', default='validation',
                   help='with --suite: train | validation | test (its fixed seeds; '
                   '--runs and --seed-start then only narrow them)')
    p.add_argument('--faults', default='clean',
                   help='comma list of fault presets (clean, dropout20_noise5cm, delay100ms, '
                   'odom_drift1pct, all); default clean')
    p.add_argument('--runs', type=int, default=100, help='randomised runs per environment')
    p.add_argument('--seed-start', type=int, default=0, help='first seed (seeds: start..+runs)')
    p.add_argument('--obstacles', choices=('dynamic', 'static', 'both'), default='dynamic',
                   help='moving obstacles on, frozen, or both (default: dynamic)')
    p.add_argument('--workers', type=int, default=min(2, os.cpu_count() or 1),
                   help='worker processes (default: 2, or 1 on a 1-core machine)')
    p.add_argument('--out', default='results', help='output folder (runs.jsonl, tables, ...)')
    p.add_argument('--no-progress', action='store_true', help='no progress bar')
    p.add_argument('--no-figures', action='store_true', help='tables and report only')
    p.add_argument('--report-only', action='store_true',
                   help='do no runs: rebuild tables, figures and report from runs.jsonl')
    p.add_argument('--rerun-stale', action='store_true',
                   help='redo the runs in runs.jsonl that other code made (see the warning)')
    p.add_argument('--time-limit', type=float, default=None,
                   help='cap every scenario time limit at this many seconds (quick looks)')
    p.add_argument('--animate', default='', help='environment of the GIF (default: the first)')
    p.add_argument('--trajectories', default='',
                   help="also draw trajectory sheets for these planners (comma list or 'all')")
    return p


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark, then write tables, figures and REPORT.md."""
    p = build_parser()
    args = p.parse_args(argv)
    runs_given = any(a == '--runs' or a.startswith('--runs=') for a in (argv or sys.argv[1:]))
    try:
        planners = parse_planners(args.planners)
        if args.runs < 1 or args.workers < 1:
            raise BenchmarkInputError('--runs and --workers must be at least 1')
        if args.time_limit is not None and not args.time_limit > 0:
            raise BenchmarkInputError('--time-limit must be positive')
        faults = parse_faults(args.faults)
        if args.suite:
            envs, seeds = resolve_suite(args.suite, args.split)
            seeds = [s for s in seeds if s >= args.seed_start]
            seeds = seeds[:args.runs if runs_given else None]
        else:
            envs = resolve_envs(args.envs)
            seeds = list(range(args.seed_start, args.seed_start + args.runs))
    except BenchmarkInputError as exc:
        print(f'mld_nav benchmark: {exc}', file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    modes = ['dynamic', 'static'] if args.obstacles == 'both' else [args.obstacles]
    jobs = make_jobs(envs, planners, seeds, modes, args.time_limit, tuple(faults))
    summary = {'ran': 0, 'elapsed': 0.0, 'before': 0, 'errors': 0, 'workers': args.workers}
    if not args.report_only:
        try:
            summary = run_jobs(jobs, out / RESULTS_FILE, workers=args.workers,
                               progress=not args.no_progress, rerun_stale=args.rerun_stale)
        except KeyboardInterrupt:
            print(f'\ninterrupted: the finished runs are kept in {out / RESULTS_FILE}; '
                  'rerun the same command to resume', file=sys.stderr)
            return 130
        _log_invocation(out, argv, summary, len(jobs))
        print(f'{summary["ran"]} runs in {summary["elapsed"]:.1f} s on {args.workers} '
              f'workers ({summary["before"]} already done, {summary["errors"]} errors)')
        if summary.get('stale'):
            print(f'mld_nav benchmark: warning: {summary["stale"]} of the runs already in '
                  f'{out / RESULTS_FILE} were made by other code (the planners or the '
                  'simulator changed since, or the file predates code fingerprints); they '
                  'are kept and reported with the new ones. Rerun with --rerun-stale to redo '
                  'them, or use a new --out.', file=sys.stderr)
    extra = planners if args.trajectories == 'all' else \
        [p for p in args.trajectories.split(',') if p in planners]
    if args.suite or faults != ['clean']:
        return write_fault_outputs(out, jobs, envs, figures=not args.no_figures,
                                   title=f'{args.suite} suite, {args.split} split'
                                   if args.suite else 'Benchmark under faults')
    return write_outputs(out, jobs, envs, figures=not args.no_figures, animate=args.animate,
                         trajectory_planners=tuple(extra))


def parse_faults(text: str) -> list[str]:
    """Comma-separated fault presets; unknown names raise (naming the valid ones)."""
    names = list(dict.fromkeys(n.strip() for n in text.split(',') if n.strip())) or ['clean']
    if names == ['clean']:
        return names
    from sim_world.faults import FAULT_PRESETS
    bad = [n for n in names if n not in FAULT_PRESETS]
    if bad:
        raise BenchmarkInputError(f'unknown fault preset {", ".join(map(repr, bad))}; valid: '
                                  f'{", ".join(FAULT_PRESETS)}')
    return names


def resolve_suite(suite: str, split: str) -> tuple[dict[str, str], list[int]]:
    """Return the families of a suite (name -> job path) and the seeds of one of its splits."""
    from mld_nav.benchmark.runner import FAMILY_PREFIX
    from sim_world.families import SPLITS, SUITES
    if suite not in SUITES:
        raise BenchmarkInputError(f'unknown suite {suite!r}; valid: {", ".join(SUITES)}')
    if split not in SPLITS:
        raise BenchmarkInputError(f'unknown split {split!r}; valid: {", ".join(SPLITS)}')
    envs = {name: FAMILY_PREFIX + name for name in SUITES[suite]}
    return envs, list(SPLITS[split])


def write_fault_outputs(out: Path, jobs, envs: dict[str, str], figures: bool = True,
                        title: str = '') -> int:
    """Write the family/environment x fault x planner tables, figures and report."""
    from mld_nav.benchmark.suite_report import write_suite_outputs
    wanted = {j.key: j.time_cap for j in jobs}
    records = {k: r for k, r in read_results(out / RESULTS_FILE).items()
               if k in wanted and r.time_cap == wanted[k]}
    if not records:
        print('mld_nav benchmark: no finished runs to report', file=sys.stderr)
        return 1
    path = write_suite_outputs(out, records, envs, _invocations(out), title, figures)
    print(f'wrote {out / "suite.md"}, {out / "suite.csv"} and {path}')
    return 0


def write_outputs(out: Path, jobs, envs: dict[str, str], figures: bool = True,
                  animate: str = '', trajectory_planners: tuple[str, ...] = ()) -> int:
    """Tables, figures and the report for the runs of `jobs` found in <out>/runs.jsonl."""
    from mld_nav.benchmark import report
    from mld_nav.benchmark.table import summaries, write_summary, write_table1
    wanted = {j.key: j.time_cap for j in jobs}
    records = {k: r for k, r in read_results(out / RESULTS_FILE).items()
               if k in wanted and r.time_cap == wanted[k]}
    if not records:
        print('mld_nav benchmark: no finished runs to report', file=sys.stderr)
        return 1
    sums = summaries(records, list(envs))
    write_summary(sums, out)
    planners = sorted({k.planner for k in records})
    table_planner = 'mld' if 'mld' in planners else planners[0]
    mode = 'dynamic' if any(k.mode == 'dynamic' for k in records) else 'static'
    write_table1(sums, out, table_planner, mode)
    pictures = {}
    if figures:
        from mld_nav.benchmark import figures as figs
        pictures = figs.make_all(out, records, sums, envs, table_planner, mode,
                                 animate or next(iter(envs)), trajectory_planners)
    path = report.write_report(out, records, sums, pictures, table_planner, mode,
                               _invocations(out))
    print(f'wrote {out / "table1.md"}, {out / "summary.md"} and {path}')
    return 0


def _log_invocation(out: Path, argv, summary: dict, n_jobs: int) -> None:
    log = _invocations(out)
    log.append({'time': time.strftime('%Y-%m-%dT%H:%M:%S'), 'argv': list(argv or sys.argv[1:]),
                'jobs': n_jobs, **summary})
    (out / 'benchmark_log.json').write_text(json.dumps(log, indent=1), encoding='utf-8')


def _invocations(out: Path) -> list[dict]:
    try:
        data = json.loads((out / 'benchmark_log.json').read_text(encoding='utf-8'))
        return data if isinstance(data, list) else []
    except (OSError, ValueError):
        return []
