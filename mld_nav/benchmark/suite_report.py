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
The report of a benchmark over families (or environments) x fault presets x planners.

The generalisation suite's report (and any benchmark run with `--faults`): one row per
(environment or family, fault preset, planner) with success, collisions, timeouts, stuck,
planner-declared failures, optimality and arrival time, the rows over all environments per
(fault, planner), the fingerprints of the code that made the runs, and the pictures: success
and collision rates per family for every planner and fault preset, and sheets of failed runs
re-run from their keys (to look at how each family fails).
"""

from __future__ import annotations

from collections import Counter
import csv
import math
from pathlib import Path
import warnings

from mld_nav.benchmark.figures import _draw_run, _plt, PLANNER_COLOURS, rerun
from mld_nav.benchmark.report import _elapsed, time_breakdown
from mld_nav.benchmark.runner import RunKey, RunRecord
from mld_nav.benchmark.table import fmt, summarise, Summary

__all__ = ['fault_summaries', 'write_suite_outputs', 'SUITE_COLUMNS']

ALL = 'all'  # the row over every environment of a (fault, planner)
SUITE_COLUMNS = [
    ('env', 'family'), ('faults', 'faults'), ('planner', 'planner'), ('runs', 'runs'),
    ('success', 'success'), ('collisions', 'collisions'), ('timeouts', 'timeouts'),
    ('stuck', 'stuck'), ('planner_failed', 'planner failed'), ('errors', 'errors'),
    ('optimality', 'optimal / path'), ('arrival', 'arrival [s]'),
]


def fault_summaries(records: dict[RunKey, RunRecord], env_order: list[str]
                    ) -> list[tuple[str, Summary]]:
    """(fault preset, Summary) per (env, fault, planner, mode), and over all envs ('all')."""
    groups: dict[tuple[str, str, str, str], list[RunRecord]] = {}
    for key in sorted(records):
        for env in (key.scenario, ALL):
            groups.setdefault((env, key.faults, key.planner, key.mode), []).append(
                records[key])
    order = {name: i for i, name in enumerate(list(env_order) + [ALL])}
    keys = sorted(groups, key=lambda g: (order.get(g[0], len(order)), g[0], g[1], g[2], g[3]))
    out = []
    for g in keys:
        s = summarise(groups[g])
        if g[0] == ALL:
            s = Summary(**{**s.__dict__, 'scenario': ALL, 'category': ALL})
        out.append((g[1], s))
    return out


def _rows(sums: list[tuple[str, Summary]]) -> list[dict]:
    rows = []
    for fault, s in sums:
        def rate(n: int, s=s) -> str:
            return f'{n} ({fmt(n / s.runs, 1, pct=True)})'
        rows.append({'env': s.scenario, 'faults': fault, 'planner': s.planner, 'runs': s.runs,
                     'success': fmt(s.success, 1, pct=True), 'collisions': rate(s.collisions),
                     'timeouts': rate(s.timeouts), 'stuck': rate(s.stuck),
                     'planner_failed': rate(s.planner_failed), 'errors': s.errors,
                     'optimality': fmt(s.optimality_avg, 3), 'arrival': fmt(s.arrival_avg, 1)})
    return rows


def _write_tables(out: Path, sums: list[tuple[str, Summary]]) -> str:
    rows = _rows(sums)
    with (out / 'suite.csv').open('w', newline='', encoding='utf-8') as f:
        writer = csv.DictWriter(f, fieldnames=[c for c, _ in SUITE_COLUMNS])
        writer.writeheader()
        writer.writerows(rows)
    table = '\n'.join(['| ' + ' | '.join(h for _, h in SUITE_COLUMNS) + ' |',
                       '|' + '|'.join('---' for _ in SUITE_COLUMNS) + '|'] +
                      ['| ' + ' | '.join(str(row[c]) for c, _ in SUITE_COLUMNS) + ' |'
                       for row in rows])
    (out / 'suite.md').write_text(table + '\n', encoding='utf-8')
    return table


def _rate_figure(fig_dir: Path, sums: list[tuple[str, Summary]], field: str,
                 label: str) -> Path | None:
    """Bars of one rate per family, a bar per planner, a panel per fault preset."""
    faults = list(dict.fromkeys(f for f, _ in sums))
    envs = list(dict.fromkeys(s.scenario for _, s in sums))
    planners = list(dict.fromkeys(s.planner for _, s in sums))
    if not envs:
        return None
    plt = _plt()
    fig, axes = plt.subplots(1, len(faults), figsize=(1.2 + 0.9 * len(envs) * len(faults)
                                                      + 1.5 * len(faults), 3.4),
                             squeeze=False, sharey=True)
    width = 0.8 / max(len(planners), 1)
    try:
        for ax, fault in zip(axes[0], faults):
            by = {(s.scenario, s.planner): s for f, s in sums if f == fault}
            for j, planner in enumerate(planners):
                vals = []
                for env in envs:
                    s = by.get((env, planner))
                    v = (s.success if field == 'success' else getattr(s, field) / s.runs) \
                        if s else math.nan
                    vals.append(100.0 * v)
                xs = [i + (j - (len(planners) - 1) / 2) * width for i in range(len(envs))]
                ax.bar(xs, vals, width, label=planner,
                       color=PLANNER_COLOURS.get(planner, '#999999'))
            ax.set_xticks(range(len(envs)))
            ax.set_xticklabels(envs, rotation=35, ha='right', fontsize=7)
            ax.set_title(f'faults: {fault}', fontsize=9)
            ax.set_ylim(0, 100)
            ax.grid(axis='y', lw=0.3)
        axes[0][0].set_ylabel(f'{label} [%]')
        axes[0][-1].legend(fontsize=7, loc='lower right')
        fig.tight_layout()
        path = fig_dir / f'suite_{field}.png'
        fig.savefig(path, dpi=90)
    finally:
        plt.close(fig)
    return path


def _failures_figure(fig_dir: Path, records: dict[RunKey, RunRecord], envs: dict[str, str],
                     planner: str, per_env: int = 3) -> Path | None:
    """Return the first failed runs of `planner` in each environment, re-run and drawn."""
    failed = {}
    for key in sorted(records):
        rec = records[key]
        if key.planner == planner and not rec.metrics.success and not rec.error and \
                len(failed.setdefault(key.scenario, [])) < per_env:
            failed[key.scenario].append(key)
    keys = [k for env in envs for k in failed.get(env, [])]
    if not keys:
        return None
    plt = _plt()
    cols = per_env
    rows = math.ceil(len(keys) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.6 * cols, 3.3 * rows), squeeze=False)
    try:
        for ax in axes.flat[len(keys):]:
            ax.axis('off')
        for ax, key in zip(axes.flat, keys):
            spec, ep, waypoints = rerun(envs[key.scenario], key, records[key].time_cap,
                                        snapshot_every=5)
            _draw_run(ax, spec, ep, waypoints)
            m = ep.metrics
            ax.set_title(f'{spec.name} ({key.faults})\n{m.reason} at t={m.sim_time:.1f} s',
                         fontsize=7)
            ax.tick_params(labelsize=6)
        fig.suptitle(f'{planner}: failed runs (robot path black/red, optimal dashed, moving '
                     'obstacles at t=0 and their traces)', fontsize=9)
        fig.tight_layout()
        path = fig_dir / f'failures_{planner}.png'
        fig.savefig(path, dpi=80)
    finally:
        plt.close(fig)
    return path


def _code_lines(records: dict[RunKey, RunRecord]) -> list[str]:
    codes = Counter(r.code or 'unknown' for r in records.values())
    return [f'- `{code}`: {n} runs' for code, n in codes.most_common()]


def write_suite_outputs(out: Path, records: dict[RunKey, RunRecord], envs: dict[str, str],
                        log: list[dict], title: str, figures: bool = True) -> Path:
    """suite.md / suite.csv, the figures and REPORT.md for these records; REPORT.md's path."""
    sums = fault_summaries(records, list(envs))
    table = _write_tables(out, sums)
    pics: list[Path] = []
    if figures:
        fig_dir = out / 'figures'
        fig_dir.mkdir(parents=True, exist_ok=True)
        makers = [lambda: _rate_figure(fig_dir, sums, 'success', 'success'),
                  lambda: _rate_figure(fig_dir, sums, 'collisions', 'runs with a collision')]
        makers += [lambda p=p: _failures_figure(fig_dir, records, envs, p)
                   for p in sorted({k.planner for k in records})]
        for make in makers:
            try:
                path = make()
            except Exception as exc:  # noqa: BLE001 - a picture must not lose the tables
                warnings.warn(f'figure failed: {type(exc).__name__}: {exc}', stacklevel=2)
                continue
            if path:
                pics.append(path)
    seeds = sorted({k.seed for k in records})
    lines = [
        f'# {title}', '',
        f'{len(records)} runs: planners {", ".join(sorted({k.planner for k in records}))}; '
        f'{len({k.scenario for k in records})} families or environments; fault presets '
        f'{", ".join(sorted({k.faults for k in records}))}; seeds {seeds[0]}..{seeds[-1]}. '
        'Generated from `runs.jsonl` by `mld_nav benchmark`. Success and collisions are judged '
        "on the simulator's truth; optimality (optimal / path length) and arrival time over "
        'successful runs.', '',
        '## Results', '', table, '',
        '## Elapsed time', '', *_elapsed(log), '', *time_breakdown(records), '',
        '## Code', '', 'The fingerprint of the code that made the runs (sources of mld_nav and '
        'sim_world):', '', *_code_lines(records), '',
        '## Pictures', '',
        *[f'![{p.stem}]({p.relative_to(out).as_posix()})' for p in pics], '',
    ]
    path = out / 'REPORT.md'
    path.write_text('\n'.join(lines), encoding='utf-8')
    return path
