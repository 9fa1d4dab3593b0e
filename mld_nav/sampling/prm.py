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
Probabilistic roadmaps (Kavraki, Svestka, Latombe & Overmars 1996).

And the planner shared by the roadmap variants (RBB, GS), which differ only in how they sample
configurations.
"""

from __future__ import annotations

import time

from mld_nav.sampling.base import PlanResult, SamplingPlanner
from mld_nav.sampling.collision import InflatedMap
from mld_nav.sampling.roadmap import Roadmap, shortcut_path
import numpy as np

__all__ = ['RoadmapPlanner', 'PRMPlanner', 'uniform_configurations', 'draw_free']

_MAX_DRAWS_PER_NODE = 200  # bound on candidate draws per wanted node (a slow sampler stops)


def uniform_configurations(rng: np.random.Generator, cmap: InflatedMap, n: int) -> np.ndarray:
    """Draw n configurations uniformly over the free box (free or not) [m]."""
    x0, y0, x1, y1 = cmap.sample_box
    return np.stack([rng.uniform(x0, x1, n), rng.uniform(y0, y1, n)], axis=1)


def draw_free(draw, n: int) -> np.ndarray:
    """
    Call `draw(m) -> accepted points` in batches until n points are accepted.

    Or until the draw bound (_MAX_DRAWS_PER_NODE * n candidates) is spent; return at most n points.
    """
    out, drawn, total = [], 0, 0
    batch = max(4 * n, 64)
    while total < n and drawn < _MAX_DRAWS_PER_NODE * n:
        pts = draw(batch)
        drawn += batch
        out.append(pts)
        total += len(pts)
    return np.vstack(out)[:n] if out else np.zeros((0, 2))


class RoadmapPlanner(SamplingPlanner):
    """
    Learning phase on the static map at the first plan, then queries on the same roadmap.

    While a query fails the roadmap grows by `batch_samples` nodes per round, a share
    `expansion_fraction` of them from Kavraki's expansion step, up to `max_samples` nodes
    (a replan: `replan_samples` more nodes) or `time_budget` seconds; then the query fails
    with its reason.
    """

    def on_reset(self) -> None:
        self._roadmap: Roadmap | None = None

    def sample(self, n: int, cmap: InflatedMap) -> np.ndarray:
        """Sample n free configurations [m] for the construct step (uniform for PRM)."""
        def draw(m: int) -> np.ndarray:
            pts = uniform_configurations(self.rng, cmap, m)
            return pts[cmap.points_free(pts)]
        return draw_free(draw, n)

    def expand(self, n: int, roadmap: Roadmap, cmap: InflatedMap) -> np.ndarray:
        """
        Expand the roadmap (Kavraki 1996).

        Free configurations near nodes chosen with probability proportional to their failure ratio,
        i.e. near the "difficult" regions.

        Departure: one Gaussian step of std `expansion_spread` instead of the paper's
        random-bounce walk.
        """
        if not len(roadmap) or n <= 0:
            return np.zeros((0, 2))
        weights = roadmap.expansion_weights()
        spread = self.config.expansion_spread

        def draw(m: int) -> np.ndarray:
            base = roadmap.nodes[self.rng.choice(len(roadmap), size=m, p=weights)]
            pts = base + self.rng.normal(0.0, spread, size=(m, 2))
            return pts[cmap.points_free(pts)]
        return draw_free(draw, n)

    def plan(self, start: np.ndarray, goal: np.ndarray, cmap: InflatedMap,
             temporary=None) -> PlanResult:
        """Query the roadmap; grow it (construction + expansion) while the query fails."""
        t0 = time.perf_counter()
        cfg = self.config
        static = self._cmap  # the roadmap lives on the static map; cmap may add scan obstacles
        if self._roadmap is None:
            self._roadmap = Roadmap(static, cfg.k_neighbours, cfg.max_edge)
            self._roadmap.add_nodes(self.sample(min(cfg.n_samples, cfg.max_samples), static))
        roadmap = self._roadmap
        # a replan around scan obstacles grows the roadmap by at most replan_samples nodes
        limit = cfg.max_samples if temporary is None else \
            min(cfg.max_samples, len(roadmap) + cfg.replan_samples)
        while True:
            path, reason = roadmap.query(start, goal, cmap, temporary)
            if path is not None:
                if cfg.shortcut:
                    path = shortcut_path(path, cmap)
                return PlanResult(path, '', len(roadmap), time.perf_counter() - t0)
            if len(roadmap) >= limit:
                return PlanResult(None, f'no path: {reason} after {len(roadmap)} samples '
                                  f'({"max_samples" if temporary is None else "replan_samples"})',
                                  len(roadmap))
            if time.perf_counter() - t0 > cfg.time_budget:
                return PlanResult(None, f'no path: {reason} within the time budget of '
                                  f'{cfg.time_budget:g} s ({len(roadmap)} samples)', len(roadmap))
            batch = min(cfg.batch_samples, limit - len(roadmap))
            n_exp = int(round(cfg.expansion_fraction * batch))
            before = len(roadmap)
            roadmap.add_nodes(np.vstack([self.sample(batch - n_exp, static),
                                         self.expand(n_exp, roadmap, static)]))
            if len(roadmap) == before:
                return PlanResult(None, f'no path: {reason}; the sampler finds no more free '
                                  f'configurations ({len(roadmap)} samples)', len(roadmap))


class PRMPlanner(RoadmapPlanner):
    """PRM: uniform sampling, k-nearest straight-line connections, Dijkstra, shortcutting."""

    name = 'prm'
    map_based = True
