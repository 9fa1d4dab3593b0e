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
The generalisation suite and its splits: fixed seed ranges per family, fixed in code.

- `train`: seeds 0-9999 of each family: tune here, look at anything;
- `validation`: seeds 10000-10099 of each family (100 per family, 600 worlds): measure
  every change here;
- `test`: seeds 20000-20099 of each family (600 worlds): never used while developing; run at
  releases only.
Every family has the same ranges (`SPLITS[split]`); seed k of two families are unrelated
worlds (a family's generator is seeded with its name and the seed). The ranges are disjoint,
so no world of one split is in another.
"""

from __future__ import annotations

__all__ = ['SUITES', 'SPLITS', 'split_pairs', 'split_seeds']

SUITES: dict[str, tuple[str, ...]] = {
    'generalisation': ('obstacle_field', 'crossing', 'corridor', 'doors', 'crowd',
                       'cluttered_room'),
}
SPLITS: dict[str, range] = {'train': range(0, 10_000), 'validation': range(10_000, 10_100),
                            'test': range(20_000, 20_100)}


def split_seeds(split: str, family: str) -> range:
    """Return the seeds of `family` in `split`; ValueError naming the valid splits or families."""
    if split not in SPLITS:
        raise ValueError(f'split: must be one of {", ".join(SPLITS)}, got {split!r}')
    families = SUITES['generalisation']
    if family not in families:
        raise ValueError(f'family: must be one of {", ".join(families)}, got {family!r}')
    return SPLITS[split]


def split_pairs(split: str, suite: str = 'generalisation') -> list[tuple[str, int]]:
    """Return the (family, seed) pairs of a split of a suite, family by family, seeds ascending."""
    if suite not in SUITES:
        raise ValueError(f'suite: must be one of {", ".join(SUITES)}, got {suite!r}')
    return [(family, seed) for family in SUITES[suite] for seed in split_seeds(split, family)]
