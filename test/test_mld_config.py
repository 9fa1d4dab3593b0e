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

"""MLDConfig: paper defaults, validation with clear errors, the two profiles."""

import dataclasses
import pathlib

from mld_nav.mld.config import ConfigError, MLDConfig, robot_limits_from_dict
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]


def test_circle_radii_keep_the_paper_ratios():
    r1, r2, r3, r4 = MLDConfig().circle_radii
    assert (r1 / r4, r2 / r4, r3 / r4) == pytest.approx((0.2 / 0.5, 0.3 / 0.5, 0.4 / 0.5))
    assert r1 < r2 < r3 < r4 == MLDConfig().sensing_radius


def test_every_field_has_a_description_and_a_range_containing_the_default():
    for f in dataclasses.fields(MLDConfig):
        lo, hi = f.metadata['range']
        assert f.metadata['description']
        assert lo <= getattr(MLDConfig(), f.name) <= hi, f.name


def test_out_of_range_value_names_the_field():
    with pytest.raises(ConfigError, match=r'n_headings: 3 is outside \[8, 720\]'):
        MLDConfig(n_headings=3)
    with pytest.raises(ConfigError, match='safety_margin'):
        MLDConfig(safety_margin=float('nan'))
    with pytest.raises(ConfigError, match='expected an integer'):
        MLDConfig(n_headings=12.5)


def test_circle_order_is_enforced():
    with pytest.raises(ConfigError, match='R1 < R2 < R3 < R4'):
        MLDConfig(circle_r1=0.7, circle_r2=0.6)


def test_profiles_load_and_the_paper_profile_is_the_default():
    assert MLDConfig.from_yaml(ROOT / 'config' / 'mld_paper.yaml') == MLDConfig()
    tb3 = MLDConfig.from_yaml(ROOT / 'config' / 'mld_turtlebot3.yaml')
    assert tb3.sensing_radius < MLDConfig().sensing_radius


def test_profile_robot_keys_give_robot_limits():
    import yaml

    data = yaml.safe_load((ROOT / 'config' / 'mld_turtlebot3.yaml').read_text())
    limits = robot_limits_from_dict(data)
    assert (limits.max_v, limits.footprint_side, limits.control_period) == (0.22, 0.18, 0.2)
    assert limits.shape == 'circle' and limits.radius == 0.105


def test_unknown_key_in_a_file_names_file_and_key(tmp_path):
    path = tmp_path / 'bad.yaml'
    path.write_text('planner:\n  ros__parameters:\n    sensing_radius: 2.0\n    sensng: 1\n')
    with pytest.raises(ConfigError, match=r"bad.yaml: unknown MLD parameter\(s\) \['sensng'\]"):
        MLDConfig.from_yaml(path)


def test_out_of_range_in_a_file_names_file_and_field(tmp_path):
    path = tmp_path / 'range.yaml'
    path.write_text('planner:\n  ros__parameters:\n    prediction_horizon: -1.0\n')
    with pytest.raises(ConfigError, match=r'range.yaml: prediction_horizon: -1.0 is outside'):
        MLDConfig.from_yaml(path)


def test_unreadable_or_malformed_file(tmp_path):
    with pytest.raises(ConfigError, match='cannot read'):
        MLDConfig.from_yaml(tmp_path / 'missing.yaml')
    path = tmp_path / 'list.yaml'
    path.write_text('- 1\n- 2\n')
    with pytest.raises(ConfigError, match='expected a mapping'):
        MLDConfig.from_yaml(path)


def test_flat_dict_and_replace():
    cfg = MLDConfig.from_dict({'n_headings': 36})
    assert cfg.n_headings == 36 and isinstance(cfg.n_headings, int)
    assert cfg.replace(step_time=1.0).step_time == 1.0
    with pytest.raises(ConfigError, match='unknown'):
        cfg.replace(nope=1)
