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
The randomized bridge builder: a roadmap sampled with the bridge test.

Hsu, Jiang, Reif & Sun 2003, "The bridge test for sampling narrow passages with probabilistic
roadmap planners".
"""

from __future__ import annotations

from mld_nav.sampling.collision import InflatedMap
from mld_nav.sampling.prm import draw_free, RoadmapPlanner, uniform_configurations
import numpy as np

__all__ = ['RBBPlanner', 'bridge_test']


def bridge_test(rng: np.random.Generator, cmap: InflatedMap, m: int,
                sigma: float) -> np.ndarray:
    """
    Draw samples with Hsu et al.'s bridge test on m candidate bridges.

    Draw x uniformly and y ~ N(x, sigma^2 I); when both ends are in collision and the midpoint is
    free, the midpoint is a sample. Accepted points sit in the middle of narrow passages, where a
    short bridge spans the gap.
    """
    x = uniform_configurations(rng, cmap, m)
    y = x + rng.normal(0.0, sigma, size=(m, 2))
    mid = 0.5 * (x + y)
    ok = ~cmap.points_free(x) & ~cmap.points_free(y)
    if ok.any():
        ok[ok] = cmap.points_free(mid[ok])
    return mid[ok]


class RBBPlanner(RoadmapPlanner):
    """
    Roadmap over bridge-test samples, hybrid with uniform ones.

    Hsu et al. combine the bridge test with uniform sampling (their hybrid sampler) so that
    open space is covered too; a share `uniform_fraction` of the nodes is uniform.
    """

    name = 'rbb'
    map_based = True

    def sample(self, n: int, cmap: InflatedMap) -> np.ndarray:
        """Sample n free nodes: bridge-test midpoints, with `uniform_fraction` uniform ones."""
        n_uniform = int(round(self.config.uniform_fraction * n))
        sigma = self.config.bridge_sigma
        bridges = draw_free(lambda m: bridge_test(self.rng, cmap, m, sigma), n - n_uniform)
        return np.vstack([bridges, super().sample(n - len(bridges), cmap)])
