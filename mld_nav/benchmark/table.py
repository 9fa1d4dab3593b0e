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
Tables from the per-run records.

The paper's Table 1 with its values beside ours, and the per-planner, per-environment, per-mode
summary.

Every number is computed here from the records, sorted by key, so the same runs always give the
same tables whatever order the workers finished in. Path length, arrival time, runtime and
optimality are averaged over *successful* runs (as the paper does: all its runs succeed);
success, collisions and timeouts over all runs.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
import math
from pathlib import Path
import statistics

from mld_nav.benchmark.paper_table1 import PAPER_TABLE1, PaperRow
from mld_nav.benchmark.runner import RunKey, RunRecord
from mld_nav.metrics import at_rest

__all__ = ['Summary', 'summarise', 'summaries', 'write_table1', 'write_summary', 'table1_rows',
           'fmt']


@dataclass(frozen=True)
class Summary:
    """Aggregates of the runs of one (environment, planner, mode)."""

    scenario: str
    category: str
    planner: str
    mode: str
    runs: int
    success: float  # fraction of runs
    collisions: int  # runs with at least one collision
    collided_at_rest: int  # ... of which the robot was at rest (a mover ran into it)
    timeouts: int
    stuck: int
    planner_failed: int
    errors: int
    path_avg: float  # [m] successful runs
    path_std: float
    optimal_avg: float  # [m] to the goal's tolerance disc, all runs with a finite optimum
    optimal_point_avg: float  # [m] to the goal point (the paper's optimal length)
    straight_avg: float  # [m]
    arrival_avg: float  # [s] sim time, successful runs
    arrival_std: float
    runtime_avg: float  # [s] wall-clock planner time per run, successful runs
    runtime_std: float
    optimality_avg: float  # mean of per-run optimal / actual, successful runs
    optimality_of_means: float  # optimal_avg / path_avg over successful runs (paper rows)
    clearance_min: float  # [m] over all runs
    clearance_avg: float  # [m] mean of per-run minimum clearance
    step_p99: float  # [s] median over runs of the per-run p99 step time


def _mean(xs: list[float]) -> float:
    return statistics.fmean(xs) if xs else math.nan


def _std(xs: list[float]) -> float:
    return statistics.stdev(xs) if len(xs) > 1 else (0.0 if xs else math.nan)


def _finite(xs) -> list[float]:
    return [float(x) for x in xs if x is not None and math.isfinite(x)]


def summarise(records: list[RunRecord]) -> Summary:
    """Return the summary of the runs of one group (all with the same env, planner and mode)."""
    k = records[0].key
    ms = [r.metrics for r in sorted(records, key=lambda r: r.key)]
    ok = [m for m in ms if m.success]
    opt_ok = _finite(m.optimal_length for m in ok)
    path_ok = [m.path_length for m in ok if math.isfinite(m.optimal_length)]
    return Summary(
        scenario=k.scenario, category=next((m.category for m in ms if m.category), ''),
        planner=k.planner, mode=k.mode, runs=len(ms), success=len(ok) / len(ms),
        collisions=sum(m.collisions > 0 for m in ms),
        collided_at_rest=sum(at_rest(m) for m in ms),
        timeouts=sum(m.reason == 'timeout' for m in ms),
        stuck=sum(m.reason == 'stuck' for m in ms),
        planner_failed=sum(m.reason.startswith('planner_failed') for m in ms),
        errors=sum(bool(r.error) for r in records),
        path_avg=_mean([m.path_length for m in ok]), path_std=_std([m.path_length for m in ok]),
        optimal_avg=_mean(_finite(m.optimal_length for m in ms)),
        optimal_point_avg=_mean(_finite(r.optimal_point for r in records)),
        straight_avg=_mean(_finite(m.straight_line for m in ms)),
        arrival_avg=_mean(_finite(m.arrival_time for m in ok)),
        arrival_std=_std(_finite(m.arrival_time for m in ok)),
        runtime_avg=_mean([m.runtime_planner for m in ok]),
        runtime_std=_std([m.runtime_planner for m in ok]),
        optimality_avg=_mean(_finite(m.optimality for m in ok)),
        optimality_of_means=(_mean(opt_ok) / _mean(path_ok) if path_ok else math.nan),
        clearance_min=min(_finite(m.min_clearance for m in ms), default=math.nan),
        clearance_avg=_mean(_finite(m.min_clearance for m in ms)),
        step_p99=(statistics.median(_finite(m.step_time_p99 for m in ms))
                  if _finite(m.step_time_p99 for m in ms) else math.nan),
    )


def summaries(records: dict[RunKey, RunRecord], env_order: list[str] | None = None
              ) -> list[Summary]:
    """One Summary per (env, planner, mode), in env_order (then name), planner, mode order."""
    groups: dict[tuple[str, str, str], list[RunRecord]] = {}
    for key in sorted(records):
        groups.setdefault((key.scenario, key.planner, key.mode), []).append(records[key])
    order = {name: i for i, name in enumerate(env_order or [])}
    keys = sorted(groups, key=lambda g: (order.get(g[0], len(order)), g[0], g[1], g[2]))
    return [summarise(groups[g]) for g in keys]


def fmt(value: float | None, digits: int = 2, pct: bool = False) -> str:
    """Return a table cell: '-' for missing or non-finite values."""
    if value is None or not math.isfinite(value):
        return '-'
    return f'{100.0 * value:.{digits}f}%' if pct else f'{value:.{digits}f}'


TABLE1_COLUMNS = [
    ('env', 'environment'), ('runs', 'runs'),
    ('runtime_avg', 'runtime avg [s]'), ('paper_runtime_avg', 'paper'),
    ('runtime_std', 'runtime std [s]'), ('paper_runtime_std', 'paper'),
    ('arrival_avg', 'sim arrival avg [s]'),
    ('optimal', 'optimal length [m]'), ('paper_optimal', 'paper'),
    ('optimal_disc', 'optimal to goal disc [m]'),
    ('actual_avg', 'actual avg [m]'), ('paper_actual_avg', 'paper'),
    ('actual_std', 'actual std [m]'), ('paper_actual_std', 'paper'),
    ('failure', 'failure'), ('paper_failure', 'paper'),
    ('optimality', 'optimality'), ('paper_optimality', 'paper'),
]


def table1_rows(sums: list[Summary], planner: str = 'mld', mode: str = 'dynamic') -> list[dict]:
    """Table 1 rows for one planner and mode: our values and the paper's (numbers, not text)."""
    rows = []
    for s in sums:
        if s.planner != planner or s.mode != mode:
            continue
        p = PAPER_TABLE1.get(s.scenario, PaperRow(*(None,) * 7))
        rows.append({
            'env': s.scenario, 'runs': s.runs,
            'runtime_avg': s.runtime_avg, 'paper_runtime_avg': p.runtime_avg,
            'runtime_std': s.runtime_std, 'paper_runtime_std': p.runtime_std,
            'arrival_avg': s.arrival_avg,
            'optimal': s.optimal_point_avg, 'paper_optimal': p.optimal_length,
            'optimal_disc': s.optimal_avg,
            'actual_avg': s.path_avg, 'paper_actual_avg': p.actual_avg,
            'actual_std': s.path_std, 'paper_actual_std': p.actual_std,
            'failure': 1.0 - s.success, 'paper_failure': p.failure,
            'optimality': s.optimality_of_means, 'paper_optimality': p.optimality,
        })
    return rows


def _cell(col: str, value) -> str:
    if col in ('env', 'runs'):
        return str(value)
    digits = 3 if col in ('runtime_avg', 'runtime_std') else 2
    return fmt(value, 2, pct=True) if col.endswith(('failure', 'optimality')) else \
        fmt(value, digits)


def markdown(rows: list[dict], columns: list[tuple[str, str]]) -> str:
    """Return a Markdown table of `rows` (dicts) with the given (key, header) columns."""
    lines = ['| ' + ' | '.join(h for _, h in columns) + ' |',
             '|' + '|'.join('---' for _ in columns) + '|']
    for row in rows:
        lines.append('| ' + ' | '.join(_cell(c, row.get(c)) for c, _ in columns) + ' |')
    return '\n'.join(lines) + '\n'


def _write_csv(path: Path, rows: list[dict], fields: list[str]) -> None:
    with path.open('w', newline='', encoding='utf-8') as f:
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        for row in rows:
            w.writerow({k: ('' if row.get(k) is None or (isinstance(row.get(k), float) and
                                                         not math.isfinite(row[k]))
                            else row[k]) for k in fields})


def write_table1(sums: list[Summary], out: Path, planner: str = 'mld',
                 mode: str = 'dynamic') -> list[dict]:
    """results/table1.md and table1.csv; returns the rows."""
    rows = table1_rows(sums, planner, mode)
    note = (f'Planner `{planner}`, moving obstacles {"on" if mode == "dynamic" else "frozen"}. '
            '"runtime" is our wall-clock planner time per run (sum of `step` calls, successful '
            'runs); the paper\'s is MATLAB run time. "sim arrival" is simulated seconds to the '
            'goal. Lengths and optimality over successful runs; optimality = mean optimal / '
            "mean actual, with the optimum to the goal disc (the way the paper's rows check, "
            'like for like: a run ends on entering the goal tolerance); failure over all runs. '
            '"optimal '
            'length" is to the goal point, as the paper\'s. Optima are for the circumscribed '
            'disc; the square robot can pass a little closer, so optimality can exceed 100 %.'
            '\n\n')
    (out / 'table1.md').write_text('# Table 1\n\n' + note + markdown(rows, TABLE1_COLUMNS),
                                   encoding='utf-8')
    _write_csv(out / 'table1.csv', rows, [c for c, _ in TABLE1_COLUMNS])
    return rows


SUMMARY_FIELDS = list(Summary.__dataclass_fields__)


def write_summary(sums: list[Summary], out: Path) -> None:
    """results/summary.md and summary.csv: every planner, environment and mode."""
    rows = [s.__dict__ for s in sums]
    _write_csv(out / 'summary.csv', rows, SUMMARY_FIELDS)
    cols = [('scenario', 'env'), ('planner', 'planner'), ('mode', 'mode'), ('runs', 'runs'),
            ('success', 'success'), ('collisions', 'collided'),
            ('collided_at_rest', 'of them at rest'), ('timeouts', 'timeouts'),
            ('path_avg', 'path [m]'), ('arrival_avg', 'arrival [s]'),
            ('runtime_avg', 'runtime [s]'), ('optimality_avg', 'optimality'),
            ('clearance_min', 'min clearance [m]')]
    lines = ['| ' + ' | '.join(h for _, h in cols) + ' |', '|' + '|'.join('---' for _ in cols)
             + '|']
    for r in rows:
        cells = []
        for c, _ in cols:
            v = r[c]
            if c in ('success', 'optimality_avg'):
                cells.append(fmt(v, 1, pct=True))
            elif isinstance(v, float):
                cells.append(fmt(v, 3 if c == 'runtime_avg' else 2))
            else:
                cells.append(str(v))
        lines.append('| ' + ' | '.join(cells) + ' |')
    (out / 'summary.md').write_text('# Summary per planner, environment and mode\n\n'
                                    + '\n'.join(lines) + '\n', encoding='utf-8')
