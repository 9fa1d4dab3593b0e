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

"""The loader's reachability check: exact enough to open a corridor 1 cm wider than the robot."""

from __future__ import annotations

import math

import pytest
from sim_world.optimal import optimal_path, reachable
from sim_world.scenario import parse_scenario, ScenarioError
import yaml

SIDE = 0.47  # [m] square robot, circumradius 0.332 m
R = SIDE * math.sqrt(0.5)


def corridor_file(width: float) -> str:
    """Return a wall across the arena with one gap of `width` [m]; start and goal either side."""
    gap_lo, gap_hi = 5.0 - width / 2.0, 5.0 + width / 2.0
    return yaml.safe_dump({
        'name': 'slot', 'category': 'custom', 'bounds': [0, 0, 10, 10],
        'start': {'x': 2.0, 'y': 5.0}, 'goal': {'x': 8.0, 'y': 5.0}, 'time_limit': 60,
        'robot': {'side': SIDE},
        'static_obstacles': [
            {'type': 'rectangle', 'center': [5.0, gap_lo / 2.0], 'width': 0.2, 'height': gap_lo},
            {'type': 'rectangle', 'center': [5.0, (10.0 + gap_hi) / 2.0], 'width': 0.2,
             'height': 10.0 - gap_hi}]})


def test_a_gap_one_centimetre_wider_than_the_robot_loads_and_has_an_optimal_path():
    sc = parse_scenario(corridor_file(2.0 * R + 0.01), 'slot.yaml')
    spec = sc.instantiate(0)
    length, path = optimal_path(spec)
    assert length == pytest.approx(6.0, abs=1e-6)  # straight through the gap
    assert len(path) == 2


def test_a_gap_one_centimetre_narrower_than_the_robot_is_refused_with_the_reason():
    with pytest.raises(ScenarioError, match=r'slot\.yaml: goal: unreachable: no collision-free '
                       r'path from the start for the robot \(circumradius 0\.332 m\)'):
        parse_scenario(corridor_file(2.0 * R - 0.01), 'slot.yaml')


def test_a_field_whose_only_path_keeps_0375_m_loads_for_circumradius_0332():
    """Cylinders of 0.075 m whose only gap leaves 0.375 m to the passing centre line."""
    r_cyl, keep = 0.075, 0.375
    pitch = 2.0 * (r_cyl + keep)  # cylinder centres either side of the gap
    cylinders = [{'type': 'circle', 'center': [5.0, y], 'radius': r_cyl, 'segments': 32}
                 for y in (5.0 - pitch / 2.0, 5.0 + pitch / 2.0)]
    # walls of cylinders, touching one another, close everything else
    for y0, sign in ((5.0 - pitch / 2.0, -1), (5.0 + pitch / 2.0, 1)):
        y = y0 + sign * 2 * r_cyl
        while 0.0 < y < 10.0:
            cylinders.append({'type': 'circle', 'center': [5.0, y], 'radius': r_cyl,
                              'segments': 32})
            y += sign * 2 * r_cyl
    text = yaml.safe_dump({
        'name': 'field', 'category': 'custom', 'bounds': [0, 0, 10, 10],
        'start': {'x': 2.0, 'y': 5.0}, 'goal': {'x': 8.0, 'y': 5.0}, 'time_limit': 60,
        'robot': {'side': SIDE}, 'static_obstacles': cylinders})
    sc = parse_scenario(text, 'field.yaml')
    assert sc.robot.circumradius == pytest.approx(0.332, abs=5e-4)
    spec = sc.instantiate(0)
    assert math.isfinite(optimal_path(spec)[0])
    # and it is the only way: a robot 2 cm wider has none
    polys = [s.polygon for s in sc.static]
    assert not reachable(sc.bounds, polys, keep + 0.02, (2.0, 5.0), (8.0, 5.0))
