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
Procedural world families: seeded generators of solvable worlds (docs/generalisation.md).

`FAMILIES` maps a name to its `Family`; `get_family(name)` looks one up. A family is used like
a scenario file: `get_family('crossing').instantiate(seed, dynamic=True) -> WorldSpec`. The
suite `generalisation` is the six families; `SPLITS` and `split_pairs` give its train,
validation and test seeds (`sim_world.families.suite`).
"""

from __future__ import annotations

from sim_world.families import cluttered_room, corridor, crossing, crowd, doors, obstacle_field
from sim_world.families.base import Family, FamilyError, LEVELS, name_parts
from sim_world.families.profiles import ARENA_SCALE, LIDAR_PROFILES, ROBOT_PROFILES
from sim_world.families.suite import split_pairs, split_seeds, SPLITS, SUITES

__all__ = ['FAMILIES', 'get_family', 'Family', 'FamilyError', 'LEVELS', 'name_parts',
           'ROBOT_PROFILES', 'LIDAR_PROFILES', 'ARENA_SCALE', 'SUITES', 'SPLITS', 'split_pairs',
           'split_seeds']

FAMILIES: dict[str, Family] = {m.FAMILY.name: m.FAMILY for m in (
    obstacle_field, crossing, corridor, doors, crowd, cluttered_room)}


def get_family(name: str) -> Family:
    """Return the family called `name`; FamilyError listing the valid names otherwise."""
    try:
        return FAMILIES[name]
    except (KeyError, TypeError):
        raise FamilyError(f'{name!r}: no such family (families: {", ".join(FAMILIES)})') from None
