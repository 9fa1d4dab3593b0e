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

"""The parameters of the sampling planners, validated once at construction."""

from __future__ import annotations

from dataclasses import dataclass, fields
import math

__all__ = ['SamplingConfig', 'config_from_params']


@dataclass(frozen=True)
class SamplingConfig:
    """Parameters shared by PRM, RRT, RBB and GS; every planner reads the ones it needs."""

    # collision checking
    margin: float = 0.04  # [m] clearance added to the circumradius when planning
    # roadmap planners (PRM, RBB, GS)
    n_samples: int = 600  # first batch of roadmap nodes (Kavraki's construction step)
    batch_samples: int = 600  # nodes added per further round while the query fails
    max_samples: int = 12000  # bound on roadmap nodes: more and the query fails
    k_neighbours: int = 12  # k-nearest connection
    max_edge: float = 6.0  # [m] longest edge the local planner tries
    expansion_fraction: float = 0.3  # share of later rounds spent on Kavraki's expansion step
    expansion_spread: float = 0.6  # [m] std dev of the expansion step's random walk
    # bridge test (Hsu 2003) and Gaussian sampling (Boor 1999)
    bridge_sigma: float = 0.3  # [m] std dev of the bridge's second end
    gaussian_sigma: float = 0.3  # [m] std dev of the Gaussian pair's second sample
    uniform_fraction: float = 0.25  # share of plain uniform nodes in RBB/GS (hybrid sampling)
    # RRT (LaValle 1998; RRT-Connect, LaValle & Kuffner 2000)
    rrt_bidirectional: bool = True  # RRT-Connect; False: one goal-biased tree (LaValle 1998)
    rrt_step: float = 0.6  # [m] EXTEND step (epsilon)
    rrt_goal_bias: float = 0.05  # probability of sampling the goal (single tree)
    rrt_max_iterations: int = 20000  # bound on iterations and on each tree's vertices
    # every planner
    time_budget: float = 2.0  # [s] wall-clock cap on one plan (a safety net, see docs)
    shortcut: bool = True  # greedy visibility shortcutting of the found path
    # following and replanning
    lookahead: float = 0.35  # [m] pure-pursuit carrot distance along the current segment
    rotate_threshold: float = 0.35  # [rad] heading error above which the robot turns in place
    block_horizon: float = 3.0  # [m] stretch of path ahead checked against the scan
    block_clearance: float = 0.12  # [m] scan point nearer the path than radius + this blocks it
    known_tolerance: float = 0.12  # [m] scan points this near a known obstacle are explained
    wait_time: float = 1.0  # [s] wait for a blocking obstacle to pass before replanning
    danger_distance: float = 0.5  # [m] a blocking point this near (beyond radius): replan now
    replan_interval: float = 0.5  # [s] least time between two replans
    replan_samples: int = 2000  # bound on roadmap growth / RRT iterations of one replan
    temporary_radius: float = 6.0  # [m] scan points within this become temporary obstacles

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool):
                continue
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise ValueError(f'sampling parameter {f.name}={value!r}: must be a finite '
                                 f'number >= 0')
        for name in ('n_samples', 'max_samples', 'k_neighbours', 'rrt_max_iterations',
                     'replan_samples'):
            if getattr(self, name) < 1:
                raise ValueError(f'sampling parameter {name}: must be >= 1')
        for name in ('expansion_fraction', 'uniform_fraction', 'rrt_goal_bias'):
            if getattr(self, name) > 1:
                raise ValueError(f'sampling parameter {name}: must be in [0, 1]')
        for name in ('rrt_step', 'max_edge', 'time_budget', 'bridge_sigma', 'gaussian_sigma'):
            if getattr(self, name) <= 0:
                raise ValueError(f'sampling parameter {name}: must be > 0')


def config_from_params(params: dict) -> SamplingConfig:
    """Build a SamplingConfig from keyword parameters; an unknown name raises ValueError."""
    known = {f.name for f in fields(SamplingConfig)}
    unknown = sorted(set(params) - known)
    if unknown:
        raise ValueError(f'unknown sampling parameter(s) {", ".join(unknown)}; '
                         f'valid: {", ".join(sorted(known))}')
    return SamplingConfig(**params)
