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

"""The scenario loader's caps on hostile files: each case of the fault campaign, by name."""

from __future__ import annotations

import pytest
from sim_world import render
from sim_world.scenario import load_scenario, parse_scenario, SCENARIO_DIR, ScenarioError
from sim_world.scenario_schema import file_stem
import yaml

CONVEX_1 = (SCENARIO_DIR / 'convex_1.yaml').read_text()


def with_field(path: str, value) -> str:
    doc = yaml.safe_load(CONVEX_1)
    node = doc
    keys = path.split('.')
    for k in keys[:-1]:
        node = node[int(k)] if k.isdigit() else node.setdefault(k, {})
    node[int(keys[-1]) if keys[-1].isdigit() else keys[-1]] = value
    return yaml.safe_dump(doc)


@pytest.mark.parametrize('path, value, message', [
    ('static_obstacles.0.segments', 100_000_000, 'segments: must be <= 1000'),
    ('static_obstacles.0.segments', 1e30, 'segments: must be an integer'),
    ('goal.tolerance', 1e30, r'goal.tolerance: must be within \+-1e\+06'),
    ('goal.tolerance', 50.0, 'the start is within the tolerance'),
    ('lidar.beams', 10 ** 9, 'lidar.beams: must be <= 10000'),
    ('time_limit', 1e300, r'time_limit: must be within \+-1e\+06'),
    ('time_limit', 900_000, 'steps, more than 1000000'),
    ('name', 'two\nlines', 'name: must be one line'),
    ('description', 'x' * 20_000, 'description: must have at most 10000 characters'),
    ('static_obstacles', [{'type': 'circle', 'center': [5, 5], 'radius': 0.1}] * 1001,
     'static_obstacles: must have at most 1000 items'),
    ('static_obstacles.0', {'type': ['circle'], 'radius': 1.0}, 'type: must be one of'),
    ('bounds', [0, 0, 10 ** 400, 10], 'bounds: must be'),
])
def test_out_of_bounds_values_name_the_field(path, value, message):
    with pytest.raises(ScenarioError, match=message):
        parse_scenario(with_field(path, value), 'convex_1.yaml')


def test_the_counts_together_are_capped():
    circle = {'type': 'circle', 'center': [0, 0], 'radius': 0.05, 'segments': 1000}
    text = with_field('randomisation.extra_static', {'count': [0, 900], 'shapes': [circle]})
    with pytest.raises(ScenarioError, match='vertices, more than 100000'):
        parse_scenario(text, 'convex_1.yaml')


@pytest.mark.parametrize('where', ['name', 'description', 'static_obstacles.0.points'])
def test_an_alias_bomb_is_refused_at_once(where):
    bomb = '\n'.join(['a: &a ["lol", "lol", "lol", "lol", "lol", "lol", "lol", "lol"]'] +
                     [f'{c}: &{c} [{", ".join(["*" + p] * 8)}]'
                      for p, c in zip('abcdefgh', 'bcdefghi')])
    text = with_field(where, 'PLACEHOLDER').replace("'PLACEHOLDER'", '*i').replace(
        'PLACEHOLDER', '*i')
    with pytest.raises(ScenarioError, match='alias'):
        parse_scenario(bomb + '\n' + text, 'bomb.yaml')


def test_size_and_encoding_are_checked_before_parsing(tmp_path):
    big = tmp_path / 'big.yaml'
    big.write_text(CONVEX_1 + 'description: ' + 'x' * 10_000_000 + '\n')
    with pytest.raises(ScenarioError, match=r'big\.yaml: <top level>: the file has \d+ bytes'):
        load_scenario(big)
    latin = tmp_path / 'latin.yaml'
    latin.write_bytes(CONVEX_1.replace('description:', 'description: caf\xe9').encode('latin-1'))
    with pytest.raises(ScenarioError, match=r'latin\.yaml: <top level>: not UTF-8 text: byte '
                       r'0xe9 at offset \d+'):
        load_scenario(latin)
    deep = tmp_path / 'deep.yaml'
    deep.write_text('[' * 100_000 + ']' * 100_000)
    with pytest.raises(ScenarioError, match='nested more than 100 deep'):
        load_scenario(deep)


def test_names_in_file_names_are_sanitised(tmp_path, monkeypatch):
    assert file_stem('../../x') == 'x' and file_stem('a b/c') == 'a_b_c'
    assert file_stem('...') == 'scenario' and file_stem('mix_1') == 'mix_1'
    scenario = tmp_path / 'evil.yaml'
    scenario.write_text(with_field('name', '../../escaped'))
    out = tmp_path / 'out'
    out.mkdir()
    monkeypatch.chdir(out)
    assert render.main([str(scenario), '--no-optimal']) == 0
    assert [p.name for p in out.iterdir()] == ['escaped_seed0.png']
    assert not (tmp_path.parent / 'escaped_seed0.png').exists()
