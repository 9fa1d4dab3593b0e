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
The planner a replay runs: a registry name, or one installed under an entry point.

`--planner` never imports a module path given on the command line (that would run any
callable a user names: `os:system`); a planner of one's own is installed as an entry point of
the `mld_nav.planners` group (`my_planner = "my_pkg.planner:MyPlanner"`, a `Planner`).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from mld_nav.planner_base import make_planner, Planner, planner_names
from mld_nav.replay.errors import ReplayError

if TYPE_CHECKING:
    from mld_nav.replay.offline import ReplayConfig

__all__ = ['PLANNER_ENTRY_POINTS', 'build_planner']

PLANNER_ENTRY_POINTS = 'mld_nav.planners'  # entry point group of installed planners


def _installed_planner(name: str):
    """Return the Planner class installed under `name` in PLANNER_ENTRY_POINTS, or None."""
    from importlib.metadata import entry_points
    found = [ep for ep in entry_points(group=PLANNER_ENTRY_POINTS) if ep.name == name]
    if not found:
        return None
    try:
        cls = found[0].load()
    except Exception as exc:  # noqa: BLE001 - a broken plug-in is one error line
        raise ReplayError(f'planner {name!r} ({found[0].value}) cannot be loaded: {exc}') \
            from exc
    if not (isinstance(cls, type) and issubclass(cls, Planner)):
        raise ReplayError(f'planner {name!r} ({found[0].value}) is not a Planner class')
    return cls


def build_planner(config: ReplayConfig) -> Planner:
    """
    Return a planner by registry name, or one installed under the 'mld_nav.planners' entry points.

    Never a module path: a name cannot make the replay import and call arbitrary code.
    """
    name, params = config.planner, config.planner_params
    cls = None if name in planner_names() else _installed_planner(name)
    if cls is None and name not in planner_names():
        raise ReplayError(f'unknown planner {name!r}; valid: {", ".join(planner_names())}, '
                          f'or one installed under the {PLANNER_ENTRY_POINTS!r} entry points')
    try:
        if cls is None:
            return make_planner(name, config.limits, seed=config.seed, **params)
        return cls(config.limits, seed=config.seed, **params)
    except (TypeError, ValueError) as exc:
        raise ReplayError(f'planner {name!r} with parameters {params}: {exc}') from exc
