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

"""The simulator's speed-ups change nothing: contact horizons, block draws, scan buffers."""

import math

from mld_nav.types import Pose2D, Twist2D
import numpy as np
import pytest
import shapely
from sim_world import motion, movers
from sim_world.geometry import circle, rectangle
from sim_world.lidar import Lidar
from sim_world.movers import Horizon, HORIZON_MARGIN
from sim_world.spec import DynamicObstacleSpec, LidarSpec, MotionSpec, RobotSpec, WorldSpec
from sim_world.world import World


def crowded_spec(seed=0, noise=0.0):
    """Return a 6 x 6 m room with pillars and 16 bouncing / random-walking obstacles near walls."""
    rng = np.random.default_rng(seed)
    static = [rectangle(1.5, 1.5, 0.6, 0.6), circle(4.5, 1.5, 0.4, 12),
              rectangle(3.0, 3.0, 1.2, 0.2, 0.5), circle(1.5, 4.5, 0.3, 8)]
    dyn = []
    for i in range(16):
        kind = 'bounce' if i % 2 else 'random_walk'
        shape = circle(0.0, 0.0, 0.15, 10) if i % 3 else rectangle(0.0, 0.0, 0.3, 0.2)
        x, y = rng.uniform(0.4, 5.6, 2)
        while any(shapely.distance(shapely.Point(x, y), s) < 0.3 for s in static):
            x, y = rng.uniform(0.4, 5.6, 2)
        dyn.append(DynamicObstacleSpec(shape, float(x), float(y), MotionSpec(
            kind, float(rng.uniform(0.3, 1.5)), float(rng.uniform(-3, 3)), turn_rate=2.0),
            f'm{i}'))
    return WorldSpec('crowded', 'custom', (0.0, 0.0, 6.0, 6.0), Pose2D(0.3, 3.0, 0.0),
                     (5.5, 5.5), 0.2, 60.0, RobotSpec(), LidarSpec(noise_std=noise),
                     tuple(static), tuple(dyn), seed=seed)


def trace(world, steps=300, cmd=Twist2D(0.0, 0.0), dt=0.1):
    """Every obstacle's origin and velocity after every step, and every scan."""
    out = []
    for _ in range(steps):
        scan = world.scan()
        world.step(cmd, dt)
        states = world.obstacle_states()
        out.append((scan.ranges.tobytes(), world.clearance(),
                    tuple((shapely.get_coordinates(s.polygon).tobytes(), s.vx, s.vy)
                          for s in states)))
    return out


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_contact_horizons_do_not_change_any_obstacle_path(seed, monkeypatch):
    fast = trace(World(crowded_spec(seed)))
    monkeypatch.setattr(Horizon, 'safe', lambda self, pos, check, t0, t1: np.zeros_like(check))
    plain = trace(World(crowded_spec(seed)))
    assert fast == plain  # bit for bit: scans, clearances, polygons, velocities


def test_the_crowded_world_exercises_the_horizons_and_the_bounces(monkeypatch):
    safe_counts, bounces = [], []
    real_safe = Horizon.safe
    real_reflect = motion.reflect

    def counting_safe(self, pos, check, t0, t1):
        mask = real_safe(self, pos, check, t0, t1)
        safe_counts.append(int(mask.sum()))
        return mask

    def counting_reflect(*args):
        bounces.append(1)
        return real_reflect(*args)

    monkeypatch.setattr(Horizon, 'safe', counting_safe)
    monkeypatch.setattr(motion, 'reflect', counting_reflect)
    trace(World(crowded_spec(0)), steps=200)
    assert sum(safe_counts) > 100  # many tests skipped by a horizon...
    assert len(bounces) > 20  # ...and many real bounces in the same run


def test_block_draws_give_the_same_random_walks_as_single_draws(monkeypatch):
    blocks = trace(World(crowded_spec(3)), steps=150)
    monkeypatch.setattr(motion, 'TURN_DRAWS', 1)
    single = trace(World(crowded_spec(3)), steps=150)
    assert blocks == single


def test_horizon_is_the_distance_over_the_speed():
    wall = shapely.STRtree([shapely.box(10.0, -5.0, 11.0, 5.0)])  # face at x = 10
    h = Horizon(wall, reach=np.array([0.5, 0.5]), speed=np.array([2.0, 2.0]))
    pos = np.array([[5.0, 0.0], [9.6, 0.0]])  # gaps 4.5 m and < 0 (circle over the face)
    check = np.array([True, True])
    assert h.safe(pos, check, 0.0, 0.1).tolist() == [True, False]
    until = (4.5 - HORIZON_MARGIN) / 2.0  # [s]
    assert h.safe(pos, check, 0.0, until).tolist() == [True, False]
    assert h.safe(pos, check, 0.0, until + 1e-9).tolist() == [False, False]
    # not asked: never safe
    assert h.safe(pos, np.array([False, True]), 0.0, 0.1).tolist() == [False, False]


def test_horizon_of_an_obstacle_inside_a_fixed_polygon_is_none():
    h = Horizon(shapely.STRtree([shapely.box(0.0, 0.0, 2.0, 2.0)]), np.array([0.1]),
                np.array([1.0]))
    assert not h.safe(np.array([[1.0, 1.0]]), np.array([True]), 0.0, 1e-6).any()


def _reference_corrupt(spec, true, noise_rng, dropout_rng):
    """Corrupt ranges the straightforward way: the reference for Lidar.corrupt."""
    out = np.where(true <= spec.range_max, true, np.inf)
    if spec.noise_std > 0.0:
        noise = noise_rng.normal(0.0, spec.noise_std, out.size)
        out = np.where(np.isfinite(out), out + noise, out)
    finite = np.isfinite(out)
    out[finite] = np.clip(out[finite], spec.range_min, spec.range_max)
    if spec.dropout > 0.0:
        out[dropout_rng.random(out.size) < spec.dropout] = np.inf
    return out


@pytest.mark.parametrize('noise, dropout', [(0.0, 0.0), (0.05, 0.0), (0.5, 0.1)])
def test_corrupt_equals_the_reference_on_edge_values(noise, dropout):
    spec = LidarSpec(beams=12, range_min=0.1, range_max=5.0, noise_std=noise, dropout=dropout)
    true = np.array([0.0, 0.05, 0.1, 0.10001, 2.0, 4.99, 5.0, 5.0001, 7.0, np.inf, np.nan,
                     1e-300])
    rngs = [np.random.default_rng(7), np.random.default_rng(8)]
    fast = Lidar(spec, *rngs).corrupt(true.copy())
    ref = _reference_corrupt(spec, true.copy(), np.random.default_rng(7),
                             np.random.default_rng(8))
    assert fast.tobytes() == ref.tobytes()
    assert math.isinf(fast[10])  # NaN in: no return out


def test_scans_do_not_alias_the_segment_buffer():
    world = World(crowded_spec(0))
    first = world.scan()
    kept = first.ranges.copy()
    for _ in range(5):
        world.step(Twist2D(0.0, 0.0), 0.1)
        world.scan()
    assert first.ranges.tobytes() == kept.tobytes()
    assert not np.array_equal(world.scan().ranges, kept)  # the movers did move


def test_horizon_margin_is_far_above_the_contact_tolerances():
    # the contact test accepts hits 1e-12 of a segment beyond its ends: a few 1e-11 m here
    assert HORIZON_MARGIN >= 1e3 * 1e-12 * 30.0
    assert movers.HORIZON_RETRY > 0.0
