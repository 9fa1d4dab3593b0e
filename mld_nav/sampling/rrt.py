"""
Rapidly-exploring random trees (LaValle 1998, "Rapidly-exploring random trees: a new tool for
path planning"), single tree grown from the start with a goal bias.
"""

from __future__ import annotations

import time

import numpy as np
from scipy.spatial import cKDTree

from mld_nav.sampling.base import PlanResult, SamplingPlanner
from mld_nav.sampling.collision import InflatedMap
from mld_nav.sampling.prm import uniform_configurations
from mld_nav.sampling.roadmap import shortcut_path

__all__ = ['RRTPlanner', 'RandomTree']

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
        self.xy = np.zeros((capacity + 2, 2))
        self.parent = np.full(capacity + 2, -1, dtype=np.int64)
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


class RRTPlanner(SamplingPlanner):
    """RRT: EXTEND towards random states (goal with probability rrt_goal_bias), then shortcut."""

    name = 'rrt'
    map_based = True

    def plan(self, start: np.ndarray, goal: np.ndarray, cmap: InflatedMap,
             temporary=None) -> PlanResult:
        """Grow a tree from start until a vertex sees the goal, or the bounds are spent."""
        t0 = time.perf_counter()
        cfg = self.config
        if cmap.segment_free(start, goal):
            return PlanResult(np.array([start, goal]), '', 1, time.perf_counter() - t0)
        tree = RandomTree(start, cfg.rrt_max_iterations)
        for it in range(cfg.rrt_max_iterations):
            if it % _BATCH == 0:
                states = uniform_configurations(self.rng, cmap, _BATCH)
                biased = self.rng.random(_BATCH) < cfg.rrt_goal_bias
                states[biased] = goal
            if it % _TIME_CHECK == 0 and time.perf_counter() - t0 > cfg.time_budget:
                return PlanResult(None, f'no path: the tree did not reach the goal within the '
                                  f'time budget of {cfg.time_budget:g} s ({tree.size} vertices)',
                                  tree.size)
            reached = self.extend(tree, states[it % _BATCH], goal, cmap)
            if reached is not None:
                path = tree.path_to(reached)
                path = np.vstack([path, goal]) if np.any(path[-1] != goal) else path
                if cfg.shortcut:
                    path = shortcut_path(path, cmap)
                return PlanResult(path, '', tree.size, time.perf_counter() - t0)
        return PlanResult(None, f'no path: the tree did not reach the goal in '
                          f'{cfg.rrt_max_iterations} iterations ({tree.size} vertices)',
                          tree.size)

    def extend(self, tree: RandomTree, q_rand: np.ndarray, goal: np.ndarray,
               cmap: InflatedMap) -> int | None:
        """
        EXTEND(T, x): step from the nearest vertex towards q_rand if the segment is free.

        Returns the new vertex's index when it can see the goal within one step, else None.
        """
        i_near = tree.nearest_neighbor(q_rand)
        q_new = new_state(tree.xy[i_near], q_rand, self.config.rrt_step)
        if not cmap.segment_free(tree.xy[i_near], q_new):
            return None
        i_new = tree.add_vertex(q_new, i_near)
        if (np.hypot(*(goal - q_new)) <= self.config.rrt_step
                and cmap.segment_free(q_new, goal)):
            return i_new
        return None
