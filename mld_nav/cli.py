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
The `mld_nav` command: one entry point, one subcommand per tool.

Each subcommand lives in its own module with its own argparse (`main(argv)`); this file only
dispatches, so `mld_nav --help` stays fast and a missing optional tool names itself.
"""

from __future__ import annotations

import importlib
import sys

# subcommand -> ('module:function', one-line help)
COMMANDS = {
    'demo': ('mld_nav.nodes.bringup:demo_main',
             'closed-loop demo through DDS: sim_world + planner + recorder (metrics, bag, PNG)'),
    'run': ('mld_nav.run_cli:main', 'one headless run of a planner in a scenario'),
    'render': ('sim_world.render:main', 'draw a scenario for a seed to PNG'),
    'contact-sheet': ('sim_world.render:contact_sheet_main',
                      'draw all scenarios of a folder on one PNG'),
    'optimal': ('sim_world.optimal:main', 'print the optimal path length of scenarios'),
    'benchmark': ('mld_nav.benchmark.cli:main',
                  'planners x environments x seeds, headless; Table 1, figures, report'),
    'replay': ('mld_nav.replay.cli:main', 'evaluate a planner on a recorded rosbag2'),
}


def main(argv: list[str] | None = None) -> int:
    """Dispatch `mld_nav <command> [args]`."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ('-h', '--help'):
        print('usage: mld_nav <command> [options]\n\ncommands:')
        for name, (_, help_text) in COMMANDS.items():
            print(f'  {name:<14} {help_text}')
        return 0 if argv else 2
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        print(f'mld_nav: unknown command {name!r}; valid: {", ".join(COMMANDS)}',
              file=sys.stderr)
        return 2
    module_name, func_name = COMMANDS[name][0].split(':')
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        print(f'mld_nav: command {name!r} is not available ({exc})', file=sys.stderr)
        return 2
    return int(getattr(module, func_name)(rest) or 0)


if __name__ == '__main__':
    sys.exit(main())
