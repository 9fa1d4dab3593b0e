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
The MLD planner's fast paths give the same numbers, bit for bit, as their definitions.

The definitions are mld_nav.mld.kernels.reference (the planner is chaotic: a last-bit
difference changes whole runs).
"""

import math

from mld_nav.mld.escape import _wall_costs, BLOCKED_COST, ScanMemory
from mld_nav.mld.kernels.reference import motion as ref_motion
from mld_nav.mld.kernels.reference import wavefront as ref_wavefront
from mld_nav.mld.prediction import predict_with_bounces
from mld_nav.mld.priority import free_distance, free_distances
import numpy as np
import pytest
from scipy.spatial import cKDTree


@pytest.mark.parametrize('seed', range(4))
def test_free_distance_equals_its_definition(seed):
    rng = np.random.default_rng(seed)
    pts = rng.uniform(-1.2, 1.2, (30, 2))  # some inside the disc, some ahead, some beyond
    origin = rng.uniform(-0.2, 0.2, 2)
    headings = np.append(rng.uniform(-1, 1) + np.linspace(-np.pi, np.pi, 36, endpoint=False),
                         rng.uniform(-np.pi, np.pi))
    wide, tight = free_distances(pts, origin, headings, (0.33, 0.24), 0.6)
    assert np.array_equal(wide, ref_motion.free_distance(pts, origin, headings, 0.33, 0.6))
    assert np.array_equal(tight, ref_motion.free_distance(pts, origin, headings, 0.24, 0.6))
    per_point = rng.uniform(0.1, 0.8, pts.shape[0])  # discs of their own radius
    assert np.array_equal(free_distance(pts, origin, headings[:3], per_point, 4.0),
                          ref_motion.free_distance(pts, origin, headings[:3], per_point, 4.0))
    assert np.all(tight >= wide)  # a thinner disc gets at least as far
    assert np.any((wide > 0.0) & (wide < 0.6))  # (the cases are not all trivial)


@pytest.mark.parametrize('fill', [0.0, 0.002, 0.02, 0.2, 0.6])
def test_wall_costs_equal_the_costs_of_the_distance_transform(fill):
    rng = np.random.default_rng(1)
    hits = np.where(rng.random((60, 45)) < fill, 4, rng.integers(0, 2, (60, 45)))
    hits = hits.astype(np.int16)
    penalty = np.where(rng.random(hits.shape) < 0.1, 3.0, 0.0)
    spread = seen_blocked = seen_soft = 0
    for cell, inflation, soft in ((0.25, 0.0, 0.35), (0.1, 0.2, 0.35), (0.3, 0.0, 0.9),
                                  (0.05, 0.3, 1.0), (0.25, 0.6, 0.35)):
        want = ref_wavefront.wall_costs(hits, 2, penalty, cell, inflation, soft)
        cost, blocked = _wall_costs(hits, 2, penalty, cell, inflation, soft)
        assert np.array_equal(cost, want[0]) and np.array_equal(blocked, want[1])
        spread += (max(soft, inflation) / cell) ** 2 * np.count_nonzero(hits >= 2) <= 20000
        seen_blocked += np.any(blocked)
        seen_soft += np.any(cost[~blocked] > 1.0 + penalty[~blocked])
    assert seen_blocked == 5 and seen_soft >= 2 if fill else seen_blocked == seen_soft == 0
    assert spread >= 2  # the spreading kernel is checked, not only the distance transform


@pytest.mark.parametrize('inflation', [0.0, 0.3])
def test_wavefront_equals_the_undirected_dijkstra_of_its_definition(inflation):
    memory = ScanMemory((0.0, 0.0), (4.0, 3.0), 0.25, 1.0, 40000)
    rng = np.random.default_rng(2)
    for _ in range(2):
        memory.hits = np.where(rng.random(memory.shape) < 0.08, 4, 0).astype(np.int16)
        memory.hits[10:12, 3:20] = 4  # a wall
        memory.penalty = np.where(rng.random(memory.shape) < 0.05, 3.0, 0.0)
        memory.dirty, memory.field_time = True, -math.inf
        memory.refresh(0.0, 1.0, 2, inflation, 0.35)
        plain = ref_wavefront.field(memory, 2, inflation, 0.35)
        # the search runs only as far as the cells asked for: near the goal first, then far
        for xy in ([[3.9, 2.8], [4.2, 3.1]], [[-0.5, 0.3], [2.0, 1.0], [40.0, 0.0]]):
            xy = np.array(xy)
            i, j, ok = memory.cells(xy)
            want = np.where(ok, 0.0, np.hypot(*(xy - memory.goal).T) + 10.0)
            want[ok] = plain[i[ok], j[ok]]
            assert np.array_equal(memory.distance_to_goal(xy), want)
        assert np.array_equal(memory.field, plain)


def test_bounces_equal_the_step_by_step_prediction():
    rng = np.random.default_rng(3)
    # a box room of chords (midpoints every 5 cm)
    s = np.arange(0.025, 4.0, 0.05)
    xy = np.concatenate([np.c_[s, 0 * s], np.c_[s, 0 * s + 4], np.c_[0 * s, s],
                         np.c_[0 * s + 4, s]])
    tree = cKDTree(xy)
    centre = rng.uniform(0.5, 3.5, (12, 2))
    velocity = rng.uniform(-1.5, 1.5, (12, 2))
    radius = rng.uniform(0.15, 0.3, 12)
    times = 0.1 * np.arange(1, 21)
    fast = predict_with_bounces(centre, velocity, radius, times, xy)
    straight = centre[:, None] + velocity[:, None] * times[None, :, None]
    touching = np.any(tree.query(straight.reshape(-1, 2), distance_upper_bound=0.4)[0].reshape(
        12, -1) <= radius[:, None] + 0.05, axis=1)
    assert touching.any() and not touching.all()
    assert np.array_equal(fast[~touching], straight[~touching])
    rows = np.flatnonzero(touching)
    want = ref_motion.reflecting(centre[rows], velocity[rows], radius[rows], times, tree, xy)
    assert np.array_equal(fast[rows], want)
    assert np.all((fast > -0.1) & (fast < 4.1))  # nobody leaves the room


def test_wavefront_with_small_queues_compacts_to_the_same_field():
    from mld_nav.mld import kernels
    memory = ScanMemory((0.0, 0.0), (4.0, 3.0), 0.25, 1.0, 40000)
    rng = np.random.default_rng(4)
    memory.hits = np.where(rng.random(memory.shape) < 0.15, 4, 0).astype(np.int16)
    memory.dirty = True
    memory.refresh(0.0, 1.0, 2, 0.3, 0.35)
    cost, blocked, *state = memory._wave
    n = cost.size
    # bucket entries for just over the most this search has live at once (93): the stale
    # ones are compacted away (the planner's queues hold 8 per cell, more than ever live)
    state[4] = tuple(a[:94] for a in state[4])
    kernels.settle((cost, blocked), tuple(state), np.arange(n), 0.5 * math.sqrt(2), BLOCKED_COST)
    plain = ref_wavefront.field(memory, 2, 0.3, 0.35)
    assert np.array_equal(state[1].reshape(memory.shape) * memory.cell, plain)


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_aimed_wavefront_gives_dijkstras_labels_and_settles_fewer_cells(seed):
    # the first query after a refresh aims the search (A*) at a robot far from the goal; the
    # robot's later queries, 1 m further on and beside walls (blocked cells, labels x 1000),
    # resume it: every label asked for is the definition's, exactly
    memory = ScanMemory((0.0, 0.0), (12.0, 9.0), 0.25, 1.0, 40000)
    rng = np.random.default_rng(seed)
    memory.hits = np.where(rng.random(memory.shape) < 0.005, 4, 0).astype(np.int16)
    memory.hits[20:22, 5:40] = 4  # a wall between the robot and the goal
    memory.hits[:4, :10] = 0  # (the robot's first query is clear of walls)
    memory.penalty = np.where(rng.random(memory.shape) < 0.05, 3.0, 0.0)
    memory.dirty = True
    memory.refresh(0.0, 1.0, 2, 0.3, 0.35)
    plain = ref_wavefront.field(memory, 2, 0.3, 0.35)
    angles = np.linspace(-np.pi, np.pi, 24)
    for k, robot in enumerate(([1.0, 0.5], [1.8, 1.0], [5.0, 5.25])):
        xy = np.vstack((robot, np.asarray(robot) + 0.6 * np.c_[np.cos(angles), np.sin(angles)]))
        i, j, ok = memory.cells(xy)
        assert ok.all()
        assert np.array_equal(memory.distance_to_goal(xy), plain[i, j])
        if k == 0:  # Dijkstra would settle every cell with a lower label than the robot's
            assert memory._wave[4].sum() < 0.8 * np.sum(plain < plain[i[0], j[0]])
    assert np.isinf(plain).sum() == 0 and (plain > 500.0).any()  # some labels are a wall's
    assert np.array_equal(memory.field, plain)
