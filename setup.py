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

"""ament_python build of mld_nav: the MLD planner, the simulated world and the evaluation tools."""

import glob
import os
import subprocess
import sys

from setuptools import find_packages, setup
from setuptools.command.install import install


class InstallCompiled(install):
    """
    Install, then compile the planner's numba kernels into the installed package's cache.

    The first start of the installed planner then loads them (about a second) instead of compiling
    them (a minute and more on 2 cores). MLD_NAV_NO_PRECOMPILE=1 skips it; a failure only warns
    (the node then compiles in the background at its first start).
    """

    def run(self):
        super().run()
        if os.environ.get('MLD_NAV_NO_PRECOMPILE', '') not in ('', '0'):
            return
        env = dict(os.environ, PYTHONPATH=os.path.abspath(self.install_lib))
        code = 'from mld_nav.mld import kernels; kernels.warm_up()'
        if subprocess.call([sys.executable, '-c', code], env=env, cwd='/') != 0:
            print('warning: the planner kernels were not compiled at install', file=sys.stderr)


package_name = 'mld_nav'


def config_files(sub):
    """Return data files under config/<sub>, for share/mld_nav/config/<sub>."""
    return [f for f in glob.glob(os.path.join('config', sub, '*')) if os.path.isfile(f)]


setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*', 'benchmarks']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', config_files('')),
        ('share/' + package_name + '/config/scenarios', config_files('scenarios')),
        ('share/' + package_name + '/config/dds', config_files('dds')),
        ('share/' + package_name + '/config/rviz', config_files('rviz')),
        ('share/' + package_name + '/config/foxglove', config_files('foxglove')),
        ('share/' + package_name + '/launch', glob.glob(os.path.join('launch', '*.launch.py'))),
    ],
    cmdclass={'install': InstallCompiled},
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='mld_nav authors',
    maintainer_email='mld_nav@example.com',
    description='MLD (multilayer decision) local planner for dynamic environments '
                '(Kamil et al. 2017), with a simulated world, recorder and benchmark.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'planner = mld_nav.nodes.entry:planner',
            'managed_planner = mld_nav.nodes.entry:managed_planner',
            'sim_world = sim_world.sim_world_node:main',
            'recorder = mld_nav.nodes.recorder_node:main',
            'bringup = mld_nav.nodes.bringup:main',
            'replay = mld_nav.replay.cli:main',
            'mld_nav = mld_nav.cli:main',
        ],
    },
)
