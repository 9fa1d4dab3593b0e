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

"""`mld_nav benchmark --suite ... --faults ...`: the generalisation suite and fault presets."""

from __future__ import annotations

import csv
import json

from mld_nav.benchmark.cli import main
from mld_nav.benchmark.runner import FAMILY_PREFIX, Job, read_results, run_job, RunKey
import pytest
from sim_world.families import FAMILIES, name_parts, SPLITS


@pytest.mark.parametrize('argv, match', [
    (['--suite', 'nope'], "unknown suite 'nope'; valid: generalisation"),
    (['--suite', 'generalisation', '--split', 'dev'], "unknown split 'dev'; valid: train"),
    (['--envs', 'convex_1', '--faults', 'clean,gremlins'],
     "unknown fault preset 'gremlins'; valid: clean, dropout20_noise5cm"),
])
def test_bad_suite_split_or_fault_names_the_valid_ones(tmp_path, capsys, argv, match):
    assert main(argv + ['--out', str(tmp_path)]) == 2
    assert match in capsys.readouterr().err


@pytest.fixture(scope='module')
def suite_run(tmp_path_factory):
    out = tmp_path_factory.mktemp('suite')
    argv = ['--suite', 'generalisation', '--split', 'validation', '--runs', '1',
            '--faults', 'clean,delay100ms', '--planners', 'mld', '--workers', '2',
            '--out', str(out), '--no-progress']
    assert main(argv) == 0
    return out, argv


def test_a_suite_run_has_every_family_fault_and_the_worlds_it_drew(suite_run):
    out, _ = suite_run
    records = read_results(out / 'runs.jsonl')
    keys = {(k.scenario, k.faults, k.seed) for k in records}
    first = SPLITS['validation'][0]
    assert keys == {(f, fault, first) for f in FAMILIES for fault in ('clean', 'delay100ms')}
    for key, rec in records.items():
        assert not rec.error, rec.error
        assert rec.path == FAMILY_PREFIX + key.scenario
        assert name_parts(rec.world)['family'] == key.scenario
        assert rec.code
    rows = list(csv.DictReader((out / 'suite.csv').open()))
    assert {(r['env'], r['faults']) for r in rows} == {
        (f, fault) for f in [*FAMILIES, 'all'] for fault in ('clean', 'delay100ms')}
    report = (out / 'REPORT.md').read_text()
    assert 'generalisation suite, validation split' in report
    assert '![suite_success](figures/suite_success.png)' in report
    assert (out / 'figures' / 'suite_success.png').stat().st_size > 5_000


def test_a_suite_run_is_a_pure_function_of_its_key(suite_run):
    """The record in the file is what one more run of its key gives (fault applied)."""
    out, _ = suite_run
    records = read_results(out / 'runs.jsonl')
    key = RunKey('corridor', 'mld', 'dynamic', SPLITS['validation'][0], 'delay100ms')
    again = run_job(Job(key, FAMILY_PREFIX + 'corridor'))
    for field in ('reason', 'path_length', 'sim_time', 'min_clearance'):
        assert getattr(again.metrics, field) == getattr(records[key].metrics, field)
    clean = records[RunKey('corridor', 'mld', 'dynamic', key.seed, 'clean')]
    assert clean.world == again.world  # the same world, only the base differs


def test_a_suite_rerun_resumes(suite_run, capsys):
    out, argv = suite_run
    assert main(argv) == 0
    assert '0 runs in' in capsys.readouterr().out
    log = json.loads((out / 'benchmark_log.json').read_text())
    assert log[-1]['ran'] == 0 and log[-1]['before'] == 12


def test_a_results_line_written_without_a_fault_preset_reads_as_clean(tmp_path):
    from mld_nav.benchmark.runner import RunRecord
    line = json.dumps({'key': {'scenario': 'convex_1', 'planner': 'mld', 'mode': 'dynamic',
                               'seed': 4}, 'metrics': {'reason': 'reached'}, 'path': 'x'})
    rec = RunRecord.from_json(line)
    assert rec.key == RunKey('convex_1', 'mld', 'dynamic', 4, 'clean')
    assert json.loads(rec.to_json())['key']['faults'] == 'clean'


def test_a_family_can_be_given_as_an_environment(tmp_path, capsys):
    assert main(['--envs', 'family:nope', '--out', str(tmp_path)]) == 2
    assert "unknown family 'nope'; valid: obstacle_field" in capsys.readouterr().err
    out = tmp_path / 'one'
    assert main(['--envs', 'family:corridor,convex_1', '--runs', '1', '--seed-start', '10000',
                 '--faults', 'clean,delay100ms', '--out', str(out), '--no-progress',
                 '--no-figures', '--workers', '1']) == 0
    keys = set(read_results(out / 'runs.jsonl'))
    assert {(k.scenario, k.seed, k.faults) for k in keys} == {
        (e, 10000, f) for e in ('corridor', 'convex_1') for f in ('clean', 'delay100ms')}
