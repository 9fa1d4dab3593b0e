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

"""Fault presets: each changes exactly its fields, combines with the world's own, and shows."""

import dataclasses
import math

from mld_nav.types import Twist2D
import numpy as np
import pytest
from sim_world.families import get_family, LIDAR_PROFILES
from sim_world.faults import apply_faults, FAULT_PRESETS
from sim_world.simulation import Simulation
from sim_world.spec import LidarSpec, OdometrySpec, RobotSpec, WorldSpec
from sim_world.world import World

CHANGES = {
    'clean': {},
    'dropout20_noise5cm': {'lidar.dropout': 0.2, 'lidar.noise_std': math.hypot(0.01, 0.05)},
    'delay100ms': {'robot.control_delay': 0.1},
    'odom_drift1pct': {'odometry.v_scale': 0.01, 'odometry.omega_scale': 0.01},
}
CHANGES['all'] = {k: v for name in ('dropout20_noise5cm', 'delay100ms', 'odom_drift1pct')
                  for k, v in CHANGES[name].items()}


def _fields(obj, prefix: str = '') -> dict:
    """Every field of a (nested) dataclass, by dotted path; polygons by WKB."""
    out = {}
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        if isinstance(value, (RobotSpec, LidarSpec, OdometrySpec)):
            out.update(_fields(value, f'{prefix}{f.name}.'))
        elif f.name == 'static_obstacles':
            out[prefix + f.name] = [p.wkb for p in value]
        elif f.name == 'dynamic_obstacles':
            out[prefix + f.name] = [(o.shape.wkb, o.x, o.y, o.motion, o.name) for o in value]
        else:
            out[prefix + f.name] = value
    return out


@pytest.fixture(scope='module')
def spec() -> WorldSpec:
    return get_family('crossing').instantiate(10_001)


def test_presets_are_the_documented_five():
    assert list(FAULT_PRESETS) == list(CHANGES)
    assert all(f.description for f in FAULT_PRESETS.values())


@pytest.mark.parametrize('preset', list(CHANGES))
def test_a_preset_changes_exactly_its_fields(spec, preset):
    assert spec.lidar.noise_std == 0.01 and spec.lidar.dropout == 0.0
    before, after = _fields(spec), _fields(apply_faults(spec, preset))
    changed = {k: after[k] for k in before if after[k] != before[k]}
    assert changed == CHANGES[preset]


def test_clean_is_the_world_itself(spec):
    assert apply_faults(spec, 'clean') is spec


def test_faults_combine_with_the_world_s_own(spec):
    own = dataclasses.replace(
        spec, lidar=dataclasses.replace(spec.lidar, dropout=0.1, noise_std=0.03),
        robot=dataclasses.replace(spec.robot, control_delay=0.05),
        odometry=OdometrySpec(v_scale=0.02, omega_scale=-0.01, v_noise=0.01))
    out = apply_faults(own, 'all')
    assert out.lidar.dropout == pytest.approx(1.0 - 0.9 * 0.8)
    assert out.lidar.noise_std == pytest.approx(math.sqrt(0.03 ** 2 + 0.05 ** 2))
    assert out.robot.control_delay == pytest.approx(0.15)
    assert out.odometry.v_scale == pytest.approx(1.02 * 1.01 - 1.0)
    assert out.odometry.omega_scale == pytest.approx(0.99 * 1.01 - 1.0)
    assert out.odometry.v_noise == 0.01


@pytest.mark.parametrize('bad', ['dropout', 'ALL', '', None, 3])
def test_unknown_preset_is_a_clear_error(spec, bad):
    with pytest.raises(ValueError, match='faults: must be one of clean, dropout20_noise5cm, '
                                         'delay100ms, odom_drift1pct, all'):
        apply_faults(spec, bad)


def test_dropout_and_noise_show_in_the_scan(spec):
    """With a 30 m lidar every beam hits a wall: about 20 % read nothing, the rest are noisier."""
    spec = dataclasses.replace(spec, lidar=LIDAR_PROFILES['hokuyo_1081'])
    exact = dataclasses.replace(spec, lidar=dataclasses.replace(spec.lidar, noise_std=0.0))
    clean, faulty = World(spec), World(apply_faults(spec, 'dropout20_noise5cm'))
    truth, a, b = World(exact).scan().ranges, clean.scan().ranges, faulty.scan().ranges
    assert np.isfinite(a).all()
    lost = ~np.isfinite(b)
    assert 0.15 < lost.mean() < 0.25
    assert np.std(a - truth) == pytest.approx(0.01, rel=0.1)
    assert np.std(b[~lost] - truth[~lost]) == pytest.approx(math.hypot(0.05, 0.01), rel=0.1)
    assert clean.pose == faulty.pose


def _drive(spec: WorldSpec, ticks: int, cmd: Twist2D):
    sim = Simulation(spec)
    poses = []
    for _ in range(ticks):
        sim.step(cmd)
        poses.append((sim.world.pose, sim.observe().pose))
    return poses


def test_delay_shifts_the_motion_by_100_ms(spec):
    cmd = Twist2D(0.5 * spec.robot.max_v, 0.3)
    clean = _drive(spec, 20, cmd)
    late = _drive(apply_faults(spec, 'delay100ms'), 21, cmd)
    first = late[0][0]  # nothing moves in the first 100 ms
    assert (first.x, first.y, first.theta) == pytest.approx(
        (spec.start.x, spec.start.y, spec.start.theta), abs=1e-12)
    for (p, _), (q, _) in zip(clean, late[1:]):
        assert (q.x, q.y, q.theta) == pytest.approx((p.x, p.y, p.theta), abs=1e-9)


def test_odometry_drift_over_reports_distance_by_1_pct(spec):
    cmd = Twist2D(0.5 * spec.robot.max_v, 0.0)
    truth, odom = _drive(apply_faults(spec, 'odom_drift1pct'), 20, cmd)[-1]
    s = spec.start
    moved = math.hypot(truth.x - s.x, truth.y - s.y)
    reported = math.hypot(odom.x - s.x, odom.y - s.y)
    assert moved > 0.5 and reported == pytest.approx(1.01 * moved, rel=1e-9)
    assert truth == _drive(spec, 20, cmd)[-1][0]  # the truth is the clean run's
