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

"""docs/design.md rules 1 and 2: only msg_adapters/ and nodes import ROS; cores stay apart."""

import pathlib
import re
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
ROS_MODULES = ('rclpy', 'sensor_msgs', 'nav_msgs', 'geometry_msgs', 'std_msgs',
               'visualization_msgs', 'rosgraph_msgs', 'builtin_interfaces', 'rosidl_runtime_py',
               'diagnostic_msgs', 'rcl_interfaces', 'ament_index_python')
NODE_FILE = re.compile(r'(^|/)(nodes?/|node_[a-z_]+\.py$|[a-z_]+_node\.py$)')


def core_modules():
    """Every module of the three packages that is neither an adapter nor a node."""
    mods = []
    for pkg in ('mld_nav', 'sim_world'):
        for path in sorted((ROOT / pkg).rglob('*.py')):
            rel = path.relative_to(ROOT).as_posix()
            if NODE_FILE.search(rel):
                continue
            mods.append(rel[:-3].replace('/', '.').removesuffix('.__init__'))
    return mods


BLOCKER = """
import importlib.abc, sys
BLOCKED = {blocked!r}
class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name.split('.')[0] in BLOCKED:
            raise ImportError('ROS import blocked: ' + name)
        return None
sys.meta_path.insert(0, Block())
import importlib
failed = []
for mod in {mods!r}:
    try:
        importlib.import_module(mod)
    except ImportError as exc:
        if 'ROS import blocked' in str(exc):
            failed.append((mod, str(exc)))
    bad = [m for m in sys.modules if m.split('.')[0] in BLOCKED]
    if bad:
        failed.append((mod, 'imported ' + ', '.join(bad)))
print(repr(failed))
"""


def _run_blocked(mods, blocked):
    code = BLOCKER.format(blocked=tuple(blocked), mods=mods)
    out = subprocess.run([sys.executable, '-c', code], cwd=ROOT, capture_output=True,
                         text=True, timeout=300)
    assert out.returncode == 0, out.stderr
    return eval(out.stdout.strip().splitlines()[-1])  # noqa: S307 - our own repr


def test_core_modules_import_without_ros():
    mods = core_modules()
    assert 'mld_nav.types' in mods and 'sim_world.spec' in mods
    assert _run_blocked(mods, ROS_MODULES) == []


def test_planner_core_never_imports_the_simulator():
    mods = [m for m in core_modules() if m.startswith('mld_nav.')
            and m.split('.')[1] in ('types', 'planner_base', 'metrics', 'mld', 'baselines',
                                    'sampling')]
    assert 'mld_nav.planner_base' in mods
    assert _run_blocked(mods, ('sim_world',)) == []


def test_simulator_never_imports_a_planner():
    # sim_world may use mld_nav.types (the shared core types) and nothing else of mld_nav
    offenders = []
    for path in (ROOT / 'sim_world').rglob('*.py'):
        for line in path.read_text().splitlines():
            m = re.match(r'\s*(?:from|import)\s+(mld_nav[\w.]*)', line)
            if m and m.group(1) != 'mld_nav.types':
                offenders.append(f'{path.name}: {line.strip()}')
    assert offenders == []
