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
results/REPORT.md: the tables, the pictures and what they say, written from the numbers.

No sentence here is a hand-written claim: each is a comparison computed from the records
(success rates, paired path lengths and runtimes, the paper's figures), so the report stays
true whatever the runs turn out to be.
"""

from __future__ import annotations

import math
from pathlib import Path
import statistics

from mld_nav.benchmark.paper_table1 import PAPER_ABSTRACT, PAPER_TABLE1
from mld_nav.benchmark.runner import RunKey, RunRecord
from mld_nav.benchmark.table import fmt

__all__ = ['write_report', 'paired', 'time_breakdown', 'findings']


def _mean(xs) -> float:
    xs = [x for x in xs if x is not None and math.isfinite(x)]
    return statistics.fmean(xs) if xs else math.nan


def time_breakdown(records: dict[RunKey, RunRecord]) -> list[str]:
    """Where the wall-clock time went: scenario drawing, optimal path, world, planner."""
    recs = list(records.values())
    parts = {
        'draw the world (instantiate)': [r.timing.get('instantiate', 0.0) for r in recs],
        'optimal path (visibility graph, once per env and seed)':
            [r.timing.get('optimal', 0.0) for r in recs],
        'simulation (episode minus planner)':
            [r.metrics.runtime_total - r.metrics.runtime_planner for r in recs],
        'planner (sum of step calls)': [r.metrics.runtime_planner for r in recs],
    }
    total = sum(sum(v) for v in parts.values()) or 1.0
    lines = ['| part | total [s] | share | median per run [ms] |', '|---|---|---|---|']
    for name, vals in parts.items():
        lines.append(f'| {name} | {sum(vals):.1f} | {100 * sum(vals) / total:.0f}% | '
                     f'{1000 * statistics.median(vals):.1f} |')
    lines.append(f'| all (CPU seconds summed over workers) | {total:.1f} | 100% | '
                 f'{1000 * total / max(len(recs), 1):.1f} (mean) |')
    per_planner = {}
    for r in recs:
        per_planner.setdefault(r.key.planner, []).append(r.metrics.runtime_total
                                                         + r.timing.get('optimal', 0.0))
    lines += ['', '| planner | runs | mean wall-clock per run [s] |', '|---|---|---|']
    lines += [f'| {p} | {len(v)} | {statistics.fmean(v):.3f} |'
              for p, v in sorted(per_planner.items())]
    return lines


def paired(records: dict[RunKey, RunRecord], a: str, b: str, mode: str) -> dict:
    """
    Return the ratios of two planners on the runs both finished with success.

    Runs on the same env and seed.
    """
    ratios_len, ratios_time, wins = [], [], 0
    for k, r in records.items():
        if k.planner != a or k.mode != mode or not r.metrics.success:
            continue
        other = records.get(RunKey(k.scenario, b, mode, k.seed, k.faults))
        if other is None or not other.metrics.success:
            continue
        ratios_len.append(r.metrics.path_length / max(other.metrics.path_length, 1e-9))
        ratios_time.append(r.metrics.arrival_time / max(other.metrics.arrival_time, 1e-9))
        wins += r.metrics.path_length < other.metrics.path_length
    n = len(ratios_len)
    return {'n': n, 'length_ratio': _mean(ratios_len), 'arrival_ratio': _mean(ratios_time),
            'shorter': wins / n if n else math.nan}


def _overall(sums, planner: str, mode: str) -> dict:
    mine = [s for s in sums if s.planner == planner and s.mode == mode]
    runs = sum(s.runs for s in mine)
    return {
        'envs': len(mine), 'runs': runs,
        'success': sum(s.success * s.runs for s in mine) / runs if runs else math.nan,
        'collided': sum(s.collisions for s in mine), 'timeouts': sum(s.timeouts for s in mine),
        'at_rest': sum(s.collided_at_rest for s in mine),
        'path': _mean(s.path_avg for s in mine),
        'optimality': _mean(s.optimality_avg for s in mine),
        'runtime': _mean(s.runtime_avg for s in mine),
        'arrival': _mean(s.arrival_avg for s in mine),
        'clearance': min((s.clearance_min for s in mine if math.isfinite(s.clearance_min)),
                         default=math.nan),
    }


def findings(records, sums, planner: str) -> list[str]:
    """Sentences on where `planner` wins and loses, computed from the summaries."""
    out = []
    modes = sorted({s.mode for s in sums})
    others = sorted({s.planner for s in sums} - {planner})
    for mode in modes:
        me = {s.scenario: s for s in sums if s.planner == planner and s.mode == mode}
        if not me:
            continue
        best_or_tied, lost = 0, []
        for env, s in me.items():
            rivals = [t for t in sums if t.scenario == env and t.mode == mode
                      and t.planner != planner]
            top = max(rivals, key=lambda t: t.success, default=None)
            if top is None or s.success >= top.success:
                best_or_tied += 1
            else:
                lost.append(f'{env} ({top.planner} {fmt(top.success, 0, True)} vs '
                            f'{fmt(s.success, 0, True)})')
        out.append(f'- **{mode} obstacles, success**: {planner} has the highest (or a tied) '
                   f'success rate in {best_or_tied} of {len(me)} environments.'
                   + (f' It is beaten in: {", ".join(lost)}.' if lost else ''))
        for other in others:
            p = paired(records, planner, other, mode)
            if p['n']:
                out.append(
                    f'- {mode}, {planner} vs {other} on the {p["n"]} runs both finished: '
                    f'{planner}\'s path is shorter in {fmt(p["shorter"], 0, True)} of them, '
                    f'path length ratio {p["length_ratio"]:.2f}, arrival time ratio '
                    f'{p["arrival_ratio"]:.2f} (below 1: {planner} better).')
    out += _moving_obstacle_effect(sums)
    return out


def _moving_obstacle_effect(sums) -> list[str]:
    """Per planner: success with the obstacles frozen and moving, on the same worlds."""
    modes = {s.mode for s in sums}
    if modes != {'static', 'dynamic'}:
        return []
    parts = []
    for planner in sorted({s.planner for s in sums}):
        st, dy = _overall(sums, planner, 'static'), _overall(sums, planner, 'dynamic')
        if st['runs'] and dy['runs']:
            parts.append(f'{planner} {fmt(st["success"], 0, True)} -> '
                         f'{fmt(dy["success"], 0, True)}')
    ranked = sorted(((_overall(sums, p, 'dynamic')['success'], p)
                     for p in {s.planner for s in sums}), reverse=True)
    return [f'- **Moving obstacles** (success frozen -> moving, same worlds and seeds): '
            f'{"; ".join(parts)}. Ranking with moving obstacles: '
            f'{", ".join(f"{p} ({fmt(v, 0, True)})" for v, p in ranked)}.']


def _versus_paper(sums, planner: str, mode: str) -> list[str]:
    o = _overall(sums, planner, mode)
    rows = [s for s in sums if s.planner == planner and s.mode == mode
            and s.scenario in PAPER_TABLE1]
    if not rows:
        return []
    beat_opt = sum(s.optimality_of_means >= PAPER_TABLE1[s.scenario].optimality for s in rows
                   if math.isfinite(s.optimality_of_means))
    return [
        f'- Failure: ours {fmt(1 - o["success"], 1, True)} over {o["runs"]} runs '
        f'({o["collided"]} runs with a collision, in {o["at_rest"]} of them with the robot at '
        f'rest: a moving obstacle ran into it; {o["timeouts"]} timeouts); the paper: 0 %.',
        f'- Optimality (mean of per-environment means): ours {fmt(o["optimality"], 1, True)}, '
        f'the paper\'s abstract {fmt(PAPER_ABSTRACT["optimality"], 2, True)}; ours is at least '
        f"the paper's in {beat_opt} of {len(rows)} environments.",
        f'- Path length (mean of environment means): ours {fmt(o["path"])} m, the paper '
        f'{PAPER_ABSTRACT["path_length_avg"]} units; the worlds are ours, so compare '
        'optimality rather than lengths.',
        f'- Runtime: our planner spends {fmt(o["runtime"], 3)} s of wall-clock per run '
        f'(simulated arrival {fmt(o["arrival"], 1)} s); the paper reports '
        f'{PAPER_ABSTRACT["runtime_avg"]} s of MATLAB run time, '
        f'{_closer(PAPER_ABSTRACT["runtime_avg"], o["arrival"], o["runtime"])}.',
    ]


def _closer(paper: float, arrival: float, runtime: float) -> str:
    if not (math.isfinite(arrival) and math.isfinite(runtime)):
        return 'not comparable here'
    if abs(paper - arrival) < abs(paper - runtime):
        return 'closer to our simulated arrival time than to our computing time'
    return 'closer to our computing time than to our simulated arrival time'


def _comparison_table(sums) -> list[str]:
    lines = ['| planner | mode | runs | success | collided runs | of them at rest | timeouts | '
             'path [m] | arrival [s] | runtime/run [s] | optimality | min clearance [m] |',
             '|---|---|---|---|---|---|---|---|---|---|---|---|']
    for planner in sorted({s.planner for s in sums}):
        for mode in sorted({s.mode for s in sums}):
            o = _overall(sums, planner, mode)
            if not o['runs']:
                continue
            lines.append(f'| {planner} | {mode} | {o["runs"]} | {fmt(o["success"], 1, True)} | '
                         f'{o["collided"]} | {o["at_rest"]} | {o["timeouts"]} | '
                         f'{fmt(o["path"])} | '
                         f'{fmt(o["arrival"], 1)} | {fmt(o["runtime"], 3)} | '
                         f'{fmt(o["optimality"], 1, True)} | {fmt(o["clearance"], 3)} |')
    return lines


def _by_category(sums) -> list[str]:
    """Success per planner and category, both modes: where each method breaks."""
    cats = list(dict.fromkeys(s.category or 'custom' for s in sums))
    modes = sorted({s.mode for s in sums})
    head = [f'{c} ({m[0]})' for c in cats for m in modes]
    lines = ['| planner | ' + ' | '.join(head) + ' |', '|---' * (len(head) + 1) + '|']
    for planner in sorted({s.planner for s in sums}):
        cells = []
        for c in cats:
            for m in modes:
                group = [s for s in sums if s.planner == planner and s.mode == m
                         and (s.category or 'custom') == c]
                runs = sum(s.runs for s in group)
                cells.append(fmt(sum(s.success * s.runs for s in group) / runs, 0, True)
                             if runs else '-')
        lines.append(f'| {planner} | ' + ' | '.join(cells) + ' |')
    return ['Success by category ((d) moving obstacles, (s) frozen):', '', *lines]


def _elapsed(log: list[dict]) -> list[str]:
    if not log:
        return ['(no run log: the tables were rebuilt from an existing runs.jsonl)']
    last = log[-1]
    total = sum(e.get('elapsed', 0.0) for e in log)
    return [f'- Last invocation: {last.get("ran", 0)} runs in {last.get("elapsed", 0.0):.1f} s '
            f'on {last.get("workers")} workers ({last.get("before", 0)} already done; '
            f'`mld_nav benchmark {" ".join(last.get("argv", []))}`).',
            f'- All {len(log)} invocations into this folder: {total:.1f} s wall-clock.']


def _pictures(out: Path, pics: dict) -> list[str]:
    lines = []
    titles = {'trajectories': 'Trajectories (paper Fig. 7)',
              'summary': 'Per-environment summary (paper Fig. 18)',
              'compare': 'Planners, static vs dynamic (paper Figs. 19-23)',
              'animation': 'One run, animated, with the predicted obstacle trajectories'}
    for kind, title in titles.items():
        if pics.get(kind):
            lines += ['', f'### {title}', '']
            lines += [f'![{p.stem}]({p.relative_to(out).as_posix()})' for p in pics[kind]]
    return lines


def write_report(out: Path, records, sums, pics: dict, planner: str, mode: str,
                 log: list[dict]) -> Path:
    """Write <out>/REPORT.md and return its path."""
    table1 = (out / 'table1.md').read_text(encoding='utf-8').split('\n', 2)[-1]
    planners = ', '.join(sorted({k.planner for k in records}))
    seeds = sorted({k.seed for k in records})
    lines = [
        '# Benchmark report', '',
        f'{len(records)} runs: planners {planners}; {len({k.scenario for k in records})} '
        f'environments; modes {", ".join(sorted({k.mode for k in records}))}; seeds '
        f'{seeds[0]}..{seeds[-1]} ({len(seeds)} per environment). Generated from '
        '`runs.jsonl` by `mld_nav benchmark`.', '',
        '## Elapsed time', '', *_elapsed(log), '', *time_breakdown(records), '',
        f'## {planner} against the paper', '', *_versus_paper(sums, planner, mode), '',
        f'## Table 1 ({planner})', '', table1, '',
        '## All planners', '', *_comparison_table(sums), '', *_by_category(sums), '',
        'Per environment: `summary.md` / `summary.csv`.', '',
        f'## Where {planner} wins and loses', '', *findings(records, sums, planner), '',
        '## Pictures', *_pictures(out, pics), '',
    ]
    path = out / 'REPORT.md'
    path.write_text('\n'.join(lines), encoding='utf-8')
    return path
