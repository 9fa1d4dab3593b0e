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
Paired comparison of two benchmark result files (the same keys run by two versions of the code).

    PYTHONPATH=. .venv/bin/python benchmarks/compare_runs.py BEFORE/runs.jsonl AFTER/runs.jsonl \
        [--planner mld] [--by family|world]

For every (family or environment, fault preset) it prints the runs both files hold, success and
collisions before and after, and the discordant pairs (runs that succeed in one and fail in the
other): `+` won, `-` lost, with a two-sided sign test p-value on them. Only the pairs decide
whether a change moved anything: two files with the same success rate can differ in many runs,
and a few points up can be noise. `--by world` splits the rows by the robot and lidar of family
worlds (from the drawn world's name).
"""

from __future__ import annotations

import argparse
from collections import defaultdict
import math
from pathlib import Path
import sys

from mld_nav.benchmark.runner import read_results


def sign_test(wins: int, losses: int) -> float:
    """Two-sided exact sign test p-value for `wins` against `losses` (ties dropped)."""
    n = wins + losses
    if n == 0:
        return 1.0
    k = min(wins, losses)
    tail = sum(math.comb(n, i) for i in range(k + 1)) / 2.0 ** n
    return min(1.0, 2.0 * tail)


def _group(key, rec, by: str) -> tuple[str, str]:
    if by == 'world' and rec.world:
        from sim_world.families import name_parts
        try:
            parts = name_parts(rec.world)
            return (f'{key.scenario}/{parts["robot"]}/{parts["lidar"]}', key.faults)
        except ValueError:
            pass
    return key.scenario, key.faults


def compare(before: dict, after: dict, planner: str, by: str = 'family') -> list[dict]:
    """One row per group and one over all: counts before and after, discordant pairs."""
    rows: dict[tuple[str, str], dict] = defaultdict(lambda: {
        'n': 0, 'ok_a': 0, 'ok_b': 0, 'col_a': 0, 'col_b': 0, 'won': 0, 'lost': 0})
    for key, a in before.items():
        b = after.get(key)
        if b is None or key.planner != planner:
            continue
        for group in (_group(key, a, by), ('all', key.faults)):
            r = rows[group]
            sa, sb = a.metrics.success, b.metrics.success
            r['n'] += 1
            r['ok_a'] += sa
            r['ok_b'] += sb
            r['col_a'] += a.metrics.collisions > 0
            r['col_b'] += b.metrics.collisions > 0
            r['won'] += sb and not sa
            r['lost'] += sa and not sb
    out = []
    for (group, faults), r in sorted(rows.items(), key=lambda kv: (kv[0][0] == 'all', kv[0])):
        out.append(dict(group=group, faults=faults, **r, p=sign_test(r['won'], r['lost'])))
    return out


def main(argv: list[str] | None = None) -> int:
    """Print the paired comparison table."""
    ap = argparse.ArgumentParser(description=__doc__.strip().split('\n\n')[0])
    ap.add_argument('before', type=Path)
    ap.add_argument('after', type=Path)
    ap.add_argument('--planner', default='mld')
    ap.add_argument('--by', choices=('family', 'world'), default='family')
    args = ap.parse_args(argv)
    for path in (args.before, args.after):
        if not path.is_file():
            print(f'compare_runs: no such file: {path}', file=sys.stderr)
            return 2
    rows = compare(read_results(args.before), read_results(args.after), args.planner, args.by)
    if not rows:
        print('compare_runs: the files hold no runs in common', file=sys.stderr)
        return 1
    print(f'{"group":32s} {"faults":18s} {"runs":>5s} {"success":>15s} {"collisions":>11s} '
          f'{"+":>4s} {"-":>4s} {"p":>6s}')
    for r in rows:
        n = r['n']
        print(f'{r["group"]:32s} {r["faults"]:18s} {n:5d} '
              f'{100 * r["ok_a"] / n:6.1f} -> {100 * r["ok_b"] / n:5.1f}% '
              f'{r["col_a"]:4d} -> {r["col_b"]:3d} {r["won"]:4d} {r["lost"]:4d} {r["p"]:6.3f}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
