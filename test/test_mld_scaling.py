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
"""The paper-tuned lengths scaled down for a smaller, slower robot (mld_nav/mld/scaling.py)."""

import dataclasses

from mld_nav.harness import run_episode
from mld_nav.mld.config import MLDConfig
from mld_nav.mld.planner import MLDPlanner
from mld_nav.mld.priority import drivable_least
from mld_nav.mld.scaling import robot_scaled, SIZE_LENGTHS, STEP_WEIGHTS
from mld_nav.planner_base import RobotLimits
from mld_nav.types import Pose2D
import numpy as np
import pytest
from shapely.geometry import Point
from sim_world.families.profiles import LIDAR_PROFILES, ROBOT_PROFILES
from sim_world.spec import WorldSpec

TB3 = RobotLimits(footprint_side=0.1414, max_v=0.22, min_v=-0.22, max_omega=2.84, acc_v=2.5,
                  acc_omega=3.2, robot_radius=0.1)
JACKAL = RobotLimits(max_v=2.0, footprint=((0.255, 0.215), (-0.255, 0.215), (-0.255, -0.215),
                                           (0.255, -0.215)))


@pytest.mark.parametrize('limits', [RobotLimits(), JACKAL], ids=['paper', 'jackal_2ms'])
def test_a_robot_as_large_and_fast_as_the_paper_robot_keeps_every_parameter(limits):
    cfg = MLDConfig()
    assert robot_scaled(cfg, limits) is cfg
    assert MLDPlanner(limits).config == cfg


def test_a_small_slow_robot_has_its_lengths_and_weights_scaled_and_nothing_else():
    cfg = MLDConfig()
    out = robot_scaled(cfg, TB3)
    size, step = 0.1 / cfg.reference_radius, 0.22 * cfg.step_time / cfg.reference_step
    for name in SIZE_LENGTHS:
        assert getattr(out, name) == pytest.approx(getattr(cfg, name) * size), name
    for name in STEP_WEIGHTS:
        assert getattr(out, name) == pytest.approx(getattr(cfg, name) * step), name
    others = set(MLDConfig.field_names()) - set(SIZE_LENGTHS) - set(STEP_WEIGHTS)
    assert {n for n in others if getattr(out, n) != getattr(cfg, n)} == set()
    # the margins that stand for the range noise stay what they are
    assert (out.min_margin, out.shield_margin) == (cfg.min_margin, cfg.shield_margin)
    assert out.memory_cell < 0.13 and out.stop_distance < 0.03


def test_scaling_is_off_with_zero_references_as_in_the_turtlebot3_profile():
    import pathlib
    root = pathlib.Path(__file__).resolve().parents[1]
    tb3 = MLDConfig.from_yaml(root / 'config' / 'mld_turtlebot3.yaml')
    assert robot_scaled(tb3, TB3) is tb3
    off = dataclasses.replace(MLDConfig(), reference_radius=0.0, reference_step=0.0)
    assert robot_scaled(off, TB3) is off


def _cylinder(x, y):
    return Point(x, y).buffer(0.075, 2)  # the obstacle field's 0.15 m octagon


def _pocket_world(lidar: str) -> WorldSpec:
    """Return a TurtleBot3 facing a pocket of touching cylinders open to it, the goal behind."""
    d, cx, cy = 0.15, 2.0, 1.5
    centres = [(cx, cy + j * d) for j in range(-3, 4)]
    centres += [(cx - i * d, cy + s * 3 * d) for i in range(1, 4) for s in (-1, 1)]
    return WorldSpec('pocket', 'custom', (0, 0, 5, 3), Pose2D(0.5, 1.5, 0.0), (4.5, 1.5), 0.2,
                     60.0, ROBOT_PROFILES['turtlebot3'], LIDAR_PROFILES[lidar],
                     tuple(_cylinder(x, y) for x, y in centres), (), seed=3)


@pytest.mark.parametrize('lidar', ['lds', 'hokuyo_720'])
def test_a_turtlebot3_with_the_default_parameters_leaves_a_pocket_of_cylinders(lidar):
    """
    Drive out of the pocket with the scaled lengths.

    With the paper robot's lengths the TurtleBot3 stood in front of the pocket: its 0.13 m
    steps ended in its own 0.25 m cell of the escape's grid and gained nothing on waiting.
    """
    m = run_episode(_pocket_world(lidar), 'mld').metrics
    assert m.success, m.reason
    assert m.collisions == 0 and m.min_clearance >= 0.03


def test_the_least_step_is_the_quarter_step_or_the_braking_allowance_and_half_a_period():
    # a TurtleBot3's 1.7-3.3 cm quarter steps against the 5 cm allowance, and the paper robot's
    quarter = np.array([0.017, 0.033, 0.3, 0.1])
    speed = np.array([0.22, 0.22, 2.0, 2.0])
    got = drivable_least(quarter, speed, 0.05, 0.1)
    np.testing.assert_allclose(got, [0.061, 0.061, 0.3, 0.15])
    assert drivable_least(quarter, speed, 0.05, 0.0) is quarter  # no period: the quarter step
