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
A reduced paper protocol: every environment, one seed, every planner, moving obstacles on.

Outcomes: MLD never collides, every baseline's run ends in a defined end state, and the
results do not depend on the number of worker processes.
"""

from mld_nav.benchmark.runner import make_jobs, NONDETERMINISTIC_FIELDS, read_results, run_jobs
from mld_nav.planner_base import planner_names
import pytest
from sim_world.scenario import PAPER_ENVIRONMENTS, SCENARIO_DIR

CAP = 25.0  # [s] sim time per run: enough for MLD to cross most worlds, short enough for CI
END_STATES = ('reached', 'collision', 'timeout', 'stuck', 'planner_failed')


def environments():
    paper = {n: str(SCENARIO_DIR / f'{n}.yaml') for n in PAPER_ENVIRONMENTS
             if (SCENARIO_DIR / f'{n}.yaml').is_file()}
    return paper or {p.stem: str(p) for p in sorted(SCENARIO_DIR.glob('*.yaml'))}


def comparable(record):
    m = record.metrics.to_dict()
    return {k: v for k, v in m.items() if k not in NONDETERMINISTIC_FIELDS}


@pytest.fixture(scope='module')
def protocol(tmp_path_factory):
    envs = environments()
    jobs = make_jobs(envs, planner_names(), [0], ['dynamic'], time_cap=CAP)
    out = tmp_path_factory.mktemp('protocol') / 'runs.jsonl'
    summary = run_jobs(jobs, out, workers=2, progress=False)
    return envs, jobs, read_results(out), summary


def test_every_run_of_the_reduced_protocol_is_recorded(protocol):
    envs, jobs, records, summary = protocol
    assert len(envs) >= 3
    assert summary['errors'] == 0
    assert {j.key for j in jobs} == set(records)
    assert all(r.error == '' for r in records.values())


def test_mld_never_collides(protocol):
    _, _, records, _ = protocol
    mld = [r.metrics for k, r in records.items() if k.planner == 'mld']
    assert mld, 'the MLD planner is not installed'
    hits = [(m.scenario, m.reason) for m in mld if m.collisions]
    assert hits == []


def test_every_baseline_run_ends_in_an_end_state(protocol):
    _, _, records, _ = protocol
    for key, rec in records.items():
        reason = rec.metrics.reason.split(':')[0]
        assert reason in END_STATES, (key, rec.metrics.reason)
        assert rec.metrics.sim_time <= CAP + 1e-6


def test_results_are_the_same_on_one_and_two_workers(protocol, tmp_path):
    _, jobs, records, _ = protocol
    step = max(1, len(jobs) // 18)
    subset = jobs[::step]  # every planner, most environments
    out = tmp_path / 'one_worker.jsonl'
    run_jobs(subset, out, workers=1, progress=False)
    again = read_results(out)
    assert set(again) == {j.key for j in subset}
    for key, rec in again.items():
        assert comparable(rec) == comparable(records[key]), key
