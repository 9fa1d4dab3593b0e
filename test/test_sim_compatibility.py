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

"""Scenario files that use none of the optional realism fields run exactly as they always have."""

from __future__ import annotations

import hashlib
import math

from mld_nav.types import Twist2D
import numpy as np
import pytest
from sim_world.scenario import load_scenario
from sim_world.world import World

# sha256 (first 16 hex digits) of 120 ticks of scans, poses, clearances and moving obstacles
# under the command program below; a change to what the simulator does with such a file (the
# defaults of every optional field) changes these
DIGESTS = {
    ('convex_1', 0): 'c7d290e82306e6a0', ('convex_1', 7): 'fc4036617f02d365',
    ('concave_2', 0): '3a6ba586f32294dd', ('concave_2', 7): '0a745d6a1e00c463',
    ('maze_3', 0): '8420098f5ee18de0', ('maze_3', 7): '65d3f3cc49ca16fb',
    ('narrow_4', 0): 'abc1264bda754eb5', ('narrow_4', 7): 'e6e87f04c68104e9',
    ('mix_4', 0): 'b1099d73b0e257f7', ('mix_4', 7): '0a3ea9ce81704e6e',
}


def program(k: int) -> Twist2D:
    return Twist2D(1.5 * (0.5 + 0.5 * math.sin(0.07 * k)), 1.2 * math.sin(0.13 * k))


def digest(env: str, seed: int, steps: int = 120) -> str:
    spec = load_scenario(env).instantiate(seed)
    w = World(spec)
    h = hashlib.sha256()
    for k in range(steps):
        h.update(np.asarray(w.scan().ranges).tobytes())
        h.update(np.array([w.pose.x, w.pose.y, w.pose.theta, w.velocity.v, w.velocity.omega,
                           w.clearance()]).tobytes())
        for o in w.obstacle_states():
            if o.dynamic:
                h.update(np.array(o.polygon.exterior.coords).tobytes())
        if w.step(program(k), 1.0 / spec.lidar.rate):
            h.update(b'collided')
            break
    return h.hexdigest()[:16]


@pytest.mark.parametrize('env, seed', sorted(DIGESTS))
def test_a_paper_world_runs_bit_for_bit_as_before(env, seed):
    assert digest(env, seed) == DIGESTS[env, seed]
