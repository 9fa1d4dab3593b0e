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
Rapidly-exploring random trees.

RRT-Connect (LaValle & Kuffner 2000, the reference the paper cites for RRT): one tree from the
start and one from the goal; each iteration EXTENDs one tree towards a random state, then
CONNECTs the other tree greedily towards the new vertex; the trees swap roles. With
`rrt_bidirectional=False`, LaValle 1998's single tree from the start with a goal bias.
"""

from __future__ import annotations

import time

from mld_nav.sampling.base import PlanResult, SamplingPlanner
from mld_nav.sampling.collision import InflatedMap
from mld_nav.sampling.prm import uniform_configurations
from mld_nav.sampling.roadmap import shortcut_path
import numpy as np
from scipy.spatial import cKDTree

__all__ = ['RRTPlanner', 'RandomTree', 'extend', 'connect', 'new_state']

_BATCH = 512  # random states drawn at a time (same stream as one at a time, only faster)
_TIME_CHECK = 256  # iterations between two looks at the clock
_REINDEX = 2048  # vertices added between two k-d tree rebuilds


class RandomTree:
    """
    Vertices (x, y) [m] with parent links, stored in preallocated arrays.

    Nearest-neighbour queries are exact: a k-d tree over the older vertices (rebuilt every
    _REINDEX additions) plus a brute-force look at the newer ones.
    """

    def __init__(self, root: np.ndarray, capacity: int) -> None:
        capacity = max(int(capacity), 1)
        self.xy = np.zeros((capacity, 2))
        self.parent = np.full(capacity, -1, dtype=np.int64)
        self.xy[0] = root
        self.x, self.y = self.xy[:, 0].copy(), self.xy[:, 1].copy()
        self.size = 1
        self._kd: cKDTree | None = None
        self._indexed = 0  # vertices [0, _indexed) are in the k-d tree

    def nearest_neighbor(self, q: np.ndarray) -> int:
        """NEAREST_NEIGHBOR(x, T): index of the vertex closest to q."""
        if self.size - self._indexed > _REINDEX:
            self._kd = cKDTree(self.xy[:self.size])
            self._indexed = self.size
        dx = self.x[self._indexed:self.size] - q[0]
        dy = self.y[self._indexed:self.size] - q[1]
        best, best_d = -1, np.inf
        if len(dx):
            d2 = dx * dx + dy * dy
            j = int(d2.argmin())
            best, best_d = self._indexed + j, float(d2[j])
        if self._kd is not None:
            d, i = self._kd.query(q)
            if d * d <= best_d:
                best = int(i)
        return best

    @property
    def full(self) -> bool:
        """Return True when no vertex can be added any more."""
        return self.size >= len(self.xy)

    def add_vertex(self, q: np.ndarray, parent: int) -> int:
        """Add q as a child of `parent`; return its index."""
        self.xy[self.size] = q
        self.x[self.size], self.y[self.size] = q[0], q[1]
        self.parent[self.size] = parent
        self.size += 1
        return self.size - 1

    def path_to(self, i: int) -> np.ndarray:
        """Root -> vertex i."""
        order = [i]
        while self.parent[order[-1]] >= 0:
            order.append(int(self.parent[order[-1]]))
        return self.xy[order[::-1]].copy()


def new_state(q_near: np.ndarray, q_rand: np.ndarray, step: float) -> np.ndarray:
    """NEW_STATE: move from q_near towards q_rand by at most `step` [m]."""
    d = q_rand - q_near
    dist = float(np.hypot(d[0], d[1]))
    return q_rand.copy() if dist <= step else q_near + d * (step / dist)


TRAPPED, ADVANCED, REACHED = 'trapped', 'advanced', 'reached'


def extend(tree: RandomTree, q: np.ndarray, step: float, cmap: InflatedMap) -> tuple[str, int]:
    """
    EXTEND(T, q): one step from the nearest vertex towards q if the segment is free.

    Returns (REACHED | ADVANCED | TRAPPED, index of the new vertex or -1).
    """
    i_near = tree.nearest_neighbor(q)
    q_new = new_state(tree.xy[i_near], q, step)
    if tree.full or not cmap.segment_free(tree.xy[i_near], q_new):
        return TRAPPED, -1
    i_new = tree.add_vertex(q_new, i_near)
    return (REACHED if q_new[0] == q[0] and q_new[1] == q[1] else ADVANCED), i_new


def connect(tree: RandomTree, q: np.ndarray, step: float, cmap: InflatedMap) -> tuple[str, int]:
    """CONNECT(T, q): EXTEND towards q until it is reached or the way is blocked."""
    while True:
        status, i = extend(tree, q, step, cmap)
        if status != ADVANCED:
            return status, i


class RRTPlanner(SamplingPlanner):
    """RRT-Connect (or the single goal-biased tree), then shortcutting."""

    name = 'rrt'
    map_based = True

    def plan(self, start: np.ndarray, goal: np.ndarray, cmap: InflatedMap,
             temporary=None) -> PlanResult:
        """Grow the tree(s) until start and goal are joined, or the bounds are spent."""
        t0 = time.perf_counter()
        cfg = self.config
        if cmap.segment_free(start, goal):
            return PlanResult(np.array([start, goal]), '', 1, time.perf_counter() - t0)
        grow = self._connect_iteration if cfg.rrt_bidirectional else self._single_iteration
        # a replan around scan obstacles is bounded by replan_samples iterations
        iterations = cfg.rrt_max_iterations if temporary is None else \
            min(cfg.rrt_max_iterations, cfg.replan_samples)
        trees = [RandomTree(start, iterations),
                 RandomTree(goal, iterations if cfg.rrt_bidirectional else 1)]
        for it in range(iterations):
            if it % _BATCH == 0:
                states = uniform_configurations(self.rng, cmap, _BATCH)
                states[self.rng.random(_BATCH) < cfg.rrt_goal_bias] = goal
            size = trees[0].size + trees[1].size
            if it % _TIME_CHECK == 0 and time.perf_counter() - t0 > cfg.time_budget:
                return PlanResult(None, f'no path: the trees did not meet within the time '
                                  f'budget of {cfg.time_budget:g} s ({size} vertices)', size)
            path = grow(trees, states[it % _BATCH], goal, cmap, it)
            if path is not None:
                if cfg.shortcut:
                    path = shortcut_path(path, cmap)
                return PlanResult(path, '', trees[0].size + trees[1].size,
                                  time.perf_counter() - t0)
        size = trees[0].size + trees[1].size
        return PlanResult(None, f'no path: the trees did not meet in {iterations} '
                          f'iterations ({size} vertices)', size)

    def _connect_iteration(self, trees, q_rand, goal, cmap, it) -> np.ndarray | None:
        """RRT-Connect: EXTEND tree a, CONNECT tree b to the new vertex; a and b alternate."""
        step = self.config.rrt_step
        a, b = (trees[0], trees[1]) if it % 2 == 0 else (trees[1], trees[0])
        status, i = extend(a, q_rand, step, cmap)
        if status == TRAPPED:
            return None
        status, j = connect(b, a.xy[i], step, cmap)
        if status != REACHED:
            return None
        half_a, half_b = a.path_to(i), b.path_to(j)[::-1][1:]
        path = np.vstack([half_a, half_b])
        return path if a is trees[0] else path[::-1]

    def _single_iteration(self, trees, q_rand, goal, cmap, it) -> np.ndarray | None:
        """Extend the start tree once (LaValle 1998); done when a new vertex sees the goal."""
        step = self.config.rrt_step
        status, i = extend(trees[0], q_rand, step, cmap)
        if status == TRAPPED:
            return None
        q_new = trees[0].xy[i]
        if np.hypot(*(goal - q_new)) <= step and cmap.segment_free(q_new, goal):
            path = trees[0].path_to(i)
            return path if np.array_equal(path[-1], goal) else np.vstack([path, goal])
        return None
