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

"""`mld_nav benchmark`: bad input names the valid choices; a small run writes every output."""

import csv
import json
import warnings

from mld_nav.benchmark.cli import main
from mld_nav.cli import main as mld_nav_main
import pytest


def test_unknown_planner_names_the_valid_ones(tmp_path, capsys):
    assert main(['--planners', 'mld,nope', '--envs', 'convex_1', '--out', str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "unknown planner 'nope'" in err and 'valid: ' in err and 'bug2' in err


def test_unknown_environment_names_the_valid_ones(tmp_path, capsys):
    assert main(['--envs', 'convex_1,convex_99', '--out', str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "unknown environment 'convex_99'" in err and 'convex_1' in err


def test_a_broken_scenario_file_is_named(tmp_path, capsys):
    bad = tmp_path / 'broken.yaml'
    bad.write_text('name: broken\ncategory: custom\n')
    assert main(['--envs', str(bad), '--out', str(tmp_path / 'out')]) == 2
    assert 'broken.yaml' in capsys.readouterr().err


def test_bad_numbers_are_refused(tmp_path, capsys):
    assert main(['--envs', 'convex_1', '--runs', '0', '--out', str(tmp_path)]) == 2
    assert main(['--envs', 'convex_1', '--time-limit', '-1', '--out', str(tmp_path)]) == 2


@pytest.fixture(scope='module')
def small_benchmark(tmp_path_factory):
    out = tmp_path_factory.mktemp('bench')
    argv = ['benchmark', '--planners', 'mld,vfh', '--envs', 'convex_1,concave_1', '--runs', '1',
            '--obstacles', 'both', '--workers', '2', '--time-limit', '10', '--no-progress',
            '--out', str(out)]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter('always')
        assert mld_nav_main(argv) == 0  # through the `mld_nav` dispatcher
    (out / 'warnings.txt').write_text('\n'.join(str(w.message) for w in caught))
    return out


def test_the_figures_rerun_each_run_with_its_recorded_time_cap(small_benchmark):
    # concave_1 with MLD takes 16 s, longer than this run's --time-limit 10: a figure re-run
    # without the recorded cap would give 'reached' against the record's 'timeout' and mark it
    # stale, though the code has not changed
    said = (small_benchmark / 'warnings.txt').read_text()
    assert 'the re-run for the figure' not in said, said
    assert 'marked (*)' not in said


def test_table1_puts_the_papers_values_beside_ours(small_benchmark):
    rows = list(csv.DictReader((small_benchmark / 'table1.csv').open()))
    assert [r['env'] for r in rows] == ['convex_1', 'concave_1']
    assert float(rows[0]['paper_optimal']) == 13.12
    assert float(rows[1]['paper_actual_avg']) == 13.64
    assert float(rows[0]['optimal']) > 10.0  # our visibility-graph optimum
    assert 0.0 <= float(rows[0]['failure']) <= 1.0
    md = (small_benchmark / 'table1.md').read_text()
    assert '| convex_1 | 1 |' in md and '13.12' in md and 'wall-clock planner time' in md


def test_summary_has_every_planner_environment_and_mode(small_benchmark):
    rows = list(csv.DictReader((small_benchmark / 'summary.csv').open()))
    groups = {(r['scenario'], r['planner'], r['mode']) for r in rows}
    assert len(groups) == len(rows) == 2 * 2 * 2
    assert all(int(r['runs']) == 1 for r in rows)


def test_report_embeds_existing_pictures_and_the_elapsed_time(small_benchmark):
    report = (small_benchmark / 'REPORT.md').read_text()
    assert '## Elapsed time' in report and 'runs in' in report
    links = [line[line.index('(') + 1:-1] for line in report.splitlines()
             if line.startswith('![')]
    kinds = {link.split('/')[-1].split('_')[0] for link in links}
    assert {'trajectories', 'summary', 'compare', 'animation'} <= kinds
    for link in links:
        assert (small_benchmark / link).stat().st_size > 1000, link


def test_the_animation_has_frames(small_benchmark):
    from PIL import Image
    gif = next((small_benchmark / 'figures').glob('animation_*.gif'))
    with Image.open(gif) as im:
        assert im.n_frames > 5


def test_a_rerun_resumes_and_does_no_new_runs(small_benchmark, capsys):
    argv = ['--planners', 'mld,vfh', '--envs', 'convex_1,concave_1', '--runs', '1',
            '--obstacles', 'both', '--workers', '1', '--time-limit', '10', '--no-progress',
            '--no-figures', '--out', str(small_benchmark)]
    assert main(argv) == 0
    assert '0 runs in' in capsys.readouterr().out


def test_a_rerun_over_runs_of_other_code_warns_and_redoes_them_on_request(tmp_path, capsys):
    # a planner changed since the runs in runs.jsonl were made: resuming must not mix old runs
    # with new ones in one table, silently
    argv = ['--planners', 'vfh', '--envs', 'convex_1', '--runs', '2', '--obstacles', 'dynamic',
            '--workers', '1', '--time-limit', '5', '--no-progress', '--no-figures',
            '--out', str(tmp_path)]
    assert main(argv) == 0
    results = tmp_path / 'runs.jsonl'
    lines = [json.loads(line) for line in results.read_text().splitlines()]
    lines[1]['code'] = 'an older one'
    results.write_text(''.join(json.dumps(line) + '\n' for line in lines))
    capsys.readouterr()
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert 'warning: 1 of the runs already in' in err and '--rerun-stale' in err
    assert main(argv + ['--rerun-stale']) == 0
    captured = capsys.readouterr()
    assert '1 runs in' in captured.out and 'warning' not in captured.err
    assert main(argv) == 0 and 'warning' not in capsys.readouterr().err
