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

"""The planner node's parameter table without ROS: control_delay, and the shipped profiles."""

import pathlib

from mld_nav.harness import limits_for
from mld_nav.mld.config import MLDConfig, robot_limits_from_dict
from mld_nav.mld.planner import MLDPlanner
from mld_nav.nodes.params import ParameterError
from mld_nav.nodes.planner_params import config_from_values, planner_table
import pytest
from sim_world.faults import apply_faults
from sim_world.scenario import load_scenario
import yaml

ROOT = pathlib.Path(__file__).resolve().parents[1]
PROFILES = ['planner.yaml', 'mld_paper.yaml', 'mld_turtlebot3.yaml', 'mld_jackal.yaml']


def defaults(**changes):
    values = {s.name: s.default for s in planner_table('mld')}
    values.update(changes)
    return values


def test_control_delay_defaults_to_zero_and_reaches_the_planner():
    assert config_from_values(defaults()).limits.control_delay == 0.0
    cfg = config_from_values(defaults(control_delay=0.1))
    assert cfg.limits.control_delay == pytest.approx(0.1)
    assert MLDPlanner(cfg.limits).forecast.delay == pytest.approx(0.1)


@pytest.mark.parametrize('value', [-1.0, 10.5, float('nan')])
def test_control_delay_outside_its_range_is_refused_by_name(value):
    with pytest.raises(ParameterError, match=r'control_delay=.* is outside \[0.0, 10.0\]'):
        config_from_values(defaults(control_delay=value))


@pytest.mark.parametrize('name', PROFILES)
def test_every_shipped_profile_lists_the_control_delay_and_is_a_valid_table(name):
    params = yaml.safe_load((ROOT / 'config' / name).read_text())['planner']['ros__parameters']
    assert params['control_delay'] == 0.0
    known = {s.name for s in planner_table('mld')}
    assert set(params) <= known, sorted(set(params) - known)
    cfg = config_from_values(defaults(**params))
    assert cfg.limits.control_delay == 0.0
    MLDConfig.from_dict(params)  # the MLD parts of the file are valid, its robot keys skipped


@pytest.mark.parametrize('name', ['mld_paper.yaml', 'mld_turtlebot3.yaml'])
def test_the_full_mld_profiles_list_every_mld_parameter(name):
    params = yaml.safe_load((ROOT / 'config' / name).read_text())['planner']['ros__parameters']
    missing = sorted(set(MLDConfig.field_names()) - set(params))
    assert not missing, f'{name} lacks {missing}'


def test_a_profile_control_delay_feeds_robot_limits():
    data = {'planner': {'ros__parameters': {'control_delay': 0.08, 'max_vel_x': 1.0}}}
    limits = robot_limits_from_dict(data)
    assert (limits.control_delay, limits.max_v) == (0.08, 1.0)
    assert MLDConfig.from_dict(data) == MLDConfig()


def test_the_bring_up_passes_the_worlds_command_delay_as_the_harness_does():
    from mld_nav.nodes.scenario_params import planner_overrides

    spec = apply_faults(load_scenario('convex_1').instantiate(0), 'delay100ms')
    params = {p.name: p.value for p in planner_overrides(spec, 'mld', {})}
    assert params['control_delay'] == pytest.approx(0.1) == limits_for(spec).control_delay
    cfg = config_from_values(defaults(**{k: v for k, v in params.items() if k != 'use_sim_time'}))
    assert cfg.limits.control_delay == pytest.approx(0.1)
