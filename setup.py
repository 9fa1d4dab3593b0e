"""ament_python build of mld_nav: the MLD planner, the simulated world and the evaluation tools."""

import glob
import os

from setuptools import find_packages, setup

package_name = 'mld_nav'


def config_files(sub):
    """Data files under config/<sub>, for share/mld_nav/config/<sub>."""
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
    ],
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
            'planner = mld_nav.nodes.planner_node:main',
            'sim_world = sim_world.sim_world_node:main',
            'recorder = mld_nav.nodes.recorder_node:main',
            'bringup = mld_nav.nodes.bringup:main',
            'replay = mld_nav.replay.cli:main',
            'mld_nav = mld_nav.cli:main',
        ],
    },
)
