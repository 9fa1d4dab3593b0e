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
The simulated world, the planner and the recorder as three processes.

`ros2 launch mld_nav simulation.launch.py scenario:=mix_1 out_dir:=results/sim`

The world runs in real time (its `mode: realtime`) and publishes /clock; the planner and the
recorder use it. For a lock-step run that equals the headless harness's, use
`ros2 run mld_nav bringup --scenario mix_1` instead.
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

SHARE = get_package_share_directory('mld_nav')


def config(name):
    """Return a parameter file shipped in share/mld_nav/config."""
    return os.path.join(SHARE, 'config', name)


def generate_launch_description():
    """sim_world + planner + recorder, on sim time."""
    arg = LaunchConfiguration
    sim_time = {'use_sim_time': True}
    return LaunchDescription([
        DeclareLaunchArgument('scenario', default_value='mix_1'),
        DeclareLaunchArgument('seed', default_value='0'),
        DeclareLaunchArgument('out_dir', default_value='results/sim'),
        Node(package='mld_nav', executable='sim_world', name='sim_world', output='screen',
             parameters=[config('sim_world.yaml'),
                         {'scenario': arg('scenario'), 'seed': arg('seed'),
                          'mode': 'realtime', 'min_recorders': 1}]),
        Node(package='mld_nav', executable='planner', name='planner', output='screen',
             parameters=[config('planner.yaml'), sim_time]),
        Node(package='mld_nav', executable='recorder', name='recorder', output='screen',
             parameters=[config('recorder.yaml'), sim_time, {'out_dir': arg('out_dir')}]),
    ])
