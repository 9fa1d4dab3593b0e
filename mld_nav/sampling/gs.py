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
Gaussian sampling: a roadmap whose nodes lie near obstacle boundaries.

Boor, Overmars & van der Stappen 1999, "The Gaussian sampling strategy for probabilistic roadmap
planners".
"""

from __future__ import annotations

from mld_nav.sampling.collision import InflatedMap
from mld_nav.sampling.prm import draw_free, RoadmapPlanner, uniform_configurations
import numpy as np

__all__ = ['GSPlanner', 'gaussian_pairs']


def gaussian_pairs(rng: np.random.Generator, cmap: InflatedMap, m: int,
                   sigma: float) -> np.ndarray:
    """
    Draw samples with Boor et al.'s Gaussian sampler on m pairs.

    c1 uniform, c2 ~ N(c1, sigma^2 I); when exactly one of the two is free, it is a sample.
    Accepted points lie within about sigma of the boundary of the free space.
    """
    c1 = uniform_configurations(rng, cmap, m)
    c2 = c1 + rng.normal(0.0, sigma, size=(m, 2))
    f1, f2 = cmap.points_free(c1), cmap.points_free(c2)
    return np.vstack([c1[f1 & ~f2], c2[f2 & ~f1]])


class GSPlanner(RoadmapPlanner):
    """
    Roadmap over Gaussian samples, with `uniform_fraction` uniform nodes.

    Departure: Boor et al. use Gaussian samples alone; without a few uniform nodes the middle
    of wide open rooms (20-40 m worlds) stays unconnected, so a share is uniform.
    """

    name = 'gs'
    map_based = True

    def sample(self, n: int, cmap: InflatedMap) -> np.ndarray:
        """Sample n free nodes near obstacle boundaries, with `uniform_fraction` uniform ones."""
        n_uniform = int(round(self.config.uniform_fraction * n))
        sigma = self.config.gaussian_sigma
        near = draw_free(lambda m: gaussian_pairs(self.rng, cmap, m, sigma), n - n_uniform)
        return np.vstack([near, super().sample(n - len(near), cmap)])
