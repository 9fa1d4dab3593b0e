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

"""The runner: JSON lines appended at once, resume without redoing, corrupted lines skipped."""

import json
import warnings

from mld_nav.benchmark.runner import (code_version, make_jobs, read_results, run_job, run_jobs,
                                      RunKey, RunRecord)
from mld_nav.metrics import RunMetrics
import pytest
from sim_world.scenario import scenario_path

ENVS = {'convex_1': str(scenario_path('convex_1'))}
CAP = 6.0  # [s] short runs: these tests are about the bookkeeping, not the planners


def jobs(seeds=(0, 1, 2), planners=('vfh',)):
    return make_jobs(ENVS, list(planners), list(seeds), ['dynamic'], time_cap=CAP)


def test_record_round_trips_through_json():
    m = RunMetrics(scenario='x', planner='vfh', seed=3, success=True, reason='reached',
                   path_length=1.5)
    rec = RunRecord(RunKey('x', 'vfh', 'static', 3), m, 'x.yaml', {'optimal': 0.1})
    back = RunRecord.from_json(rec.to_json())
    assert back.key == rec.key and back.metrics == m and back.timing == {'optimal': 0.1}


def test_a_run_is_capped_and_records_its_optimal_length():
    rec = run_job(jobs(seeds=(0,))[0])
    assert rec.error == ''
    assert rec.metrics.sim_time <= CAP + 1e-6
    m = rec.metrics
    # to the goal point: no shorter than the straight line; to the goal disc: tolerance less
    assert rec.optimal_point >= m.straight_line - 1e-9
    assert m.optimal_length < rec.optimal_point
    assert m.optimal_length >= m.straight_line - 0.3 - 1e-9  # convex_1's tolerance is 0.3 m


def test_resume_keeps_earlier_lines_and_does_not_redo_them(tmp_path):
    out = tmp_path / 'runs.jsonl'
    first = run_jobs(jobs(), out, workers=1, progress=False, limit=2)  # "interrupted"
    assert first['ran'] == 2
    before = out.read_bytes()
    second = run_jobs(jobs(), out, workers=1, progress=False)
    assert second['before'] == 2 and second['ran'] == 1
    after = out.read_bytes()
    assert after.startswith(before)  # earlier lines untouched
    keys = [json.loads(line)['key']['seed'] for line in after.decode().splitlines()]
    assert sorted(keys) == [0, 1, 2]  # each run exactly once
    assert run_jobs(jobs(), out, workers=1, progress=False)['ran'] == 0


def test_corrupted_lines_are_reported_and_skipped(tmp_path):
    out = tmp_path / 'runs.jsonl'
    run_jobs(jobs(seeds=(0, 1)), out, workers=1, progress=False)
    lines = out.read_text().splitlines()
    # a garbage line, and the last line cut in half by an interruption
    out.write_text(lines[0] + '\n{"key": oops\n' + lines[1][:40])
    with pytest.warns(UserWarning, match=r'runs.jsonl:2: skipping a corrupted results line'):
        held = read_results(out)
    assert [k.seed for k in held] == [0]
    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        summary = run_jobs(jobs(seeds=(0, 1)), out, workers=1, progress=False)
        assert summary['ran'] == 1  # only the lost run is redone
        assert sorted(k.seed for k in read_results(out)) == [0, 1]


def test_a_run_that_raises_becomes_an_error_record():
    job = jobs(seeds=(0,))[0]
    bad = type(job)(job.key, '/no/such/scenario.yaml', time_cap=CAP)
    rec = run_job(bad)
    assert 'no/such/scenario.yaml' in rec.error
    assert rec.metrics.reason.startswith('error') and not rec.metrics.success


def test_a_different_time_cap_is_not_taken_for_a_finished_run(tmp_path):
    out = tmp_path / 'runs.jsonl'
    run_jobs(jobs(seeds=(0,)), out, workers=1, progress=False)
    longer = make_jobs(ENVS, ['vfh'], [0], ['dynamic'], time_cap=CAP + 1.0)
    assert run_jobs(longer, out, workers=1, progress=False)['ran'] == 1


def test_a_hung_run_is_abandoned_with_an_error_record(monkeypatch):
    import time

    from mld_nav.benchmark import runner
    import mld_nav.harness

    def hang(*args, **kwargs):
        time.sleep(30)

    monkeypatch.setattr(mld_nav.harness, 'run_episode', hang)
    monkeypatch.setattr(runner, 'RUN_WALL_LIMIT', 1)
    t0 = time.monotonic()
    rec = run_job(jobs(seeds=(0,))[0])
    assert time.monotonic() - t0 < 10
    assert 'RunTimeout' in rec.error and 'exceeded 1 s' in rec.error


def test_runs_made_by_other_code_are_counted_and_redone_on_request(tmp_path):
    out = tmp_path / 'runs.jsonl'
    run_jobs(jobs(seeds=(0, 1)), out, workers=1, progress=False)
    assert {r.code for r in read_results(out).values()} == {code_version()}
    # seed 0's run as an older planner (or an older file, with no fingerprint) made it
    lines = [json.loads(line) for line in out.read_text().splitlines()]
    lines[0]['code'], lines[0]['metrics']['path_length'] = 'f00dfeedbeef', -1.0
    out.write_text(''.join(json.dumps(line) + '\n' for line in lines))
    again = run_jobs(jobs(seeds=(0, 1)), out, workers=1, progress=False)
    assert (again['before'], again['stale'], again['ran']) == (2, 1, 0)  # kept, counted
    redo = run_jobs(jobs(seeds=(0, 1)), out, workers=1, progress=False, rerun_stale=True)
    assert (redo['before'], redo['stale'], redo['ran']) == (1, 0, 1)
    held = read_results(out)  # the newer line of the key wins; nothing recorded was lost
    assert held[jobs(seeds=(0,))[0].key].metrics.path_length > 0
    assert len(out.read_text().splitlines()) == 3
    assert run_jobs(jobs(seeds=(0, 1)), out, workers=1, progress=False)['stale'] == 0
