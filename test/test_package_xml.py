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

"""package.xml: every dependency a rosdep key, every third-party import declared, none unused."""

import ast
import pathlib
import sys
import xml.etree.ElementTree as ET

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]

# Keys of ros/rosdistro rosdep/python.yaml (each read there, with its Ubuntu / Debian rule).
# python3-numba maps to a Debian package everywhere but on Ubuntu only for bionic and focal,
# so `rosdep install` on Ubuntu noble needs numba from pip (requirements.txt).
ROSDEP_PYTHON_KEYS = frozenset({
    'python3-hypothesis', 'python3-matplotlib', 'python3-numba', 'python3-numpy',
    'python3-pil', 'python3-pytest', 'python3-scipy', 'python3-shapely', 'python3-tqdm',
    'python3-yaml',
})
# A pip key (rosdep's `<name>-pip` convention for a PyPI package) that the stored copy of
# python.yaml read for this list does not have yet; `rosdep install --skip-keys
# python3-rosbags-pip` where the local rosdep database lacks it too, then pip install rosbags.
ROSDEP_PIP_KEYS = frozenset({'python3-rosbags-pip'})
# ROS 2 Jazzy package names (ros/rosdistro jazzy/distribution.yaml: the repositories rclpy,
# rcl_interfaces, common_interfaces, geometry2, launch, launch_ros, ament_index, ament_lint).
ROS_PACKAGES = frozenset({
    'rclpy', 'builtin_interfaces', 'rcl_interfaces', 'rosgraph_msgs', 'std_msgs',
    'geometry_msgs', 'sensor_msgs', 'nav_msgs', 'visualization_msgs', 'diagnostic_msgs',
    'tf2_msgs', 'tf2_ros_py', 'launch', 'launch_ros', 'ament_index_python',
    'ament_copyright', 'ament_flake8', 'ament_pep257',
})
KNOWN_KEYS = ROSDEP_PYTHON_KEYS | ROSDEP_PIP_KEYS | ROS_PACKAGES

# Python module -> the key that provides it (a ROS package's module has the package's name,
# except the Python tf2_ros, which is the package tf2_ros_py).
MODULE_KEY = {
    'numpy': 'python3-numpy', 'scipy': 'python3-scipy', 'numba': 'python3-numba',
    'shapely': 'python3-shapely', 'yaml': 'python3-yaml', 'matplotlib': 'python3-matplotlib',
    'tqdm': 'python3-tqdm', 'rosbags': 'python3-rosbags-pip', 'PIL': 'python3-pil',
    'pytest': 'python3-pytest', 'hypothesis': 'python3-hypothesis', 'tf2_ros': 'tf2_ros_py',
}
# Installed code (exec_depend) and code run only by developers (test_depend will do).
INSTALLED = ('mld_nav', 'sim_world', 'msg_adapters', 'launch')
DEVELOPMENT = ('test', 'benchmarks')
DEPEND_TAGS = ('depend', 'exec_depend', 'build_depend', 'buildtool_depend', 'test_depend')


def declared() -> dict[str, set[str]]:
    """Return the keys of package.xml by tag."""
    root = ET.parse(ROOT / 'package.xml').getroot()
    return {tag: {e.text.strip() for e in root.findall(tag)} for tag in DEPEND_TAGS}


def local_names() -> set[str]:
    """Top-level names that are this repository's own modules (never dependencies)."""
    names = {p.stem for d in ('',) + DEVELOPMENT for p in (ROOT / d).glob('*.py')}
    return names | {p.name for p in ROOT.iterdir() if (p / '__init__.py').is_file()}


def imported(dirs) -> dict[str, str]:
    """Top-level third-party modules imported under `dirs`: module -> one file importing it."""
    skip = set(sys.stdlib_module_names) | local_names() | {'__future__'}
    found = {}
    for d in dirs:
        for path in sorted((ROOT / d).rglob('*.py')):
            for node in ast.walk(ast.parse(path.read_text(), str(path))):
                if isinstance(node, ast.Import):
                    mods = [a.name for a in node.names]
                elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                    mods = [node.module]
                else:
                    continue
                for mod in mods:
                    top = mod.split('.')[0]
                    if top not in skip:
                        found.setdefault(top, path.relative_to(ROOT).as_posix())
    return found


def key_of(module: str) -> str:
    """Return the dependency key that provides `module`."""
    return MODULE_KEY.get(module, module)


def test_every_dependency_is_a_known_rosdep_key():
    unknown = {tag: sorted(keys - KNOWN_KEYS) for tag, keys in declared().items()
               if keys - KNOWN_KEYS}
    assert not unknown, f'not rosdep keys / ROS packages: {unknown}'


def test_no_dependency_is_declared_twice_or_empty():
    root = ET.parse(ROOT / 'package.xml').getroot()
    keys = [(e.tag, (e.text or '').strip()) for t in DEPEND_TAGS for e in root.findall(t)]
    assert all(k for _, k in keys)
    assert len(keys) == len(set(keys))


@pytest.mark.parametrize('where, tags', [(INSTALLED, ('depend', 'exec_depend')),
                                         (DEVELOPMENT, DEPEND_TAGS)])
def test_every_third_party_import_is_declared(where, tags):
    keys = set().union(*(declared()[t] for t in tags))
    missing = {m: f for m, f in imported(where).items() if key_of(m) not in keys}
    assert not missing, f'imported but not declared in {tags}: {missing}'


def test_every_declared_python_dependency_is_imported():
    deps = declared()
    used = {key_of(m) for m in imported(INSTALLED + DEVELOPMENT)}
    python_keys = {k for keys in deps.values() for k in keys if k.startswith('python3-')}
    assert not python_keys - used, f'declared, imported nowhere: {sorted(python_keys - used)}'
    installed_used = {key_of(m) for m in imported(INSTALLED)}
    exec_only = {k for k in deps['exec_depend'] if k.startswith('python3-')}
    assert not exec_only - installed_used, (
        f'exec_depend on what only tests import: {sorted(exec_only - installed_used)}')


def test_the_maintainer_is_the_projects_identity():
    root = ET.parse(ROOT / 'package.xml').getroot()
    maintainer = root.find('maintainer')
    assert maintainer.text.strip() == 'mld_nav maintainers'
    assert maintainer.get('email') == 'maintainers@users.noreply.mldnav.example'
    assert root.find('license').text.strip() == 'Apache-2.0'
