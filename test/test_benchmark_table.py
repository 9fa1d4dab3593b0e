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

"""Tables from records: exact aggregates, independent of the order the runs finished in."""

import math
import random

from mld_nav.benchmark.paper_table1 import PAPER_TABLE1
from mld_nav.benchmark.report import findings, paired
from mld_nav.benchmark.runner import RunKey, RunRecord
from mld_nav.benchmark.table import summaries, table1_rows
from mld_nav.metrics import RunMetrics
import pytest


def record(env, planner, seed, success, length, optimal=10.0, mode='dynamic', **kw):
    m = RunMetrics(scenario=env, category='convex', planner=planner, seed=seed,
                   success=success, reason='reached' if success else 'collision',
                   path_length=length, optimal_length=optimal,
                   optimality=optimal / length if success else math.nan,
                   arrival_time=length / 2.0 if success else math.nan,
                   collisions=0 if success else 1, runtime_planner=0.01 * (seed + 1), **kw)
    return RunRecord(RunKey(env, planner, mode, seed), m)


def records():
    recs = [record('convex_1', 'mld', 0, True, 12.5), record('convex_1', 'mld', 1, True, 10.0),
            record('convex_1', 'mld', 2, False, 3.0),
            record('convex_1', 'vfh', 0, True, 15.0), record('convex_1', 'vfh', 1, False, 4.0),
            record('convex_1', 'vfh', 2, True, 20.0)]
    return {r.key: r for r in recs}


def test_summary_counts_and_means_over_successful_runs():
    (mld, vfh) = summaries(records(), ['convex_1'])
    assert (mld.planner, mld.runs, mld.collisions) == ('mld', 3, 1)
    assert mld.success == pytest.approx(2 / 3)
    assert mld.path_avg == pytest.approx(11.25)  # the failed 3 m run is not averaged
    assert mld.optimality_of_means == pytest.approx(10.0 / 11.25)
    assert mld.optimality_avg == pytest.approx((0.8 + 1.0) / 2)
    assert mld.runtime_avg == pytest.approx(0.015)
    assert vfh.path_std == pytest.approx(math.sqrt(12.5))


def test_summaries_do_not_depend_on_the_order_of_the_records():
    items = list(records().items())
    random.Random(4).shuffle(items)
    assert summaries(dict(items), ['convex_1']) == summaries(records(), ['convex_1'])


def test_table1_rows_carry_the_papers_values():
    (row,) = table1_rows(summaries(records(), ['convex_1']))
    paper = PAPER_TABLE1['convex_1']
    assert row['paper_optimal'] == paper.optimal_length == 13.12
    assert row['paper_optimality'] == pytest.approx(0.9901)
    assert row['failure'] == pytest.approx(1 / 3)


def test_paper_rows_check_optimality_is_optimal_over_actual():
    for env, row in PAPER_TABLE1.items():
        assert row.optimal_length / row.actual_avg == pytest.approx(row.optimality, abs=0.006), env


def test_paired_comparison_and_findings_come_from_the_numbers():
    p = paired(records(), 'mld', 'vfh', 'dynamic')
    assert p['n'] == 1 and p['shorter'] == 1.0  # only seed 0 succeeded for both
    assert p['length_ratio'] == pytest.approx(12.5 / 15.0)
    text = '\n'.join(findings(records(), summaries(records()), 'mld'))
    assert 'highest (or a tied) success rate in 1 of 1' in text
    assert 'ratio 0.83' in text
