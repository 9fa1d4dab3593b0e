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
The MLD planner on a robot: `ros2 launch mld_nav robot.launch.py profile:=turtlebot3`.

Arguments: `profile` (turtlebot3 | jackal | paper: config/mld_<profile>.yaml) or
`params_file` (a parameter file of your own, which wins), the topics to remap (`scan_topic`,
`odom_topic`, `cmd_vel_topic`, `goal_topic`), `namespace`, `use_sim_time`, and `managed`
(true: the lifecycle node, to be brought up by a lifecycle manager).
"""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.conditions import IfCondition, UnlessCondition
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node

SHARE = get_package_share_directory('mld_nav')
PROFILES = ('turtlebot3', 'jackal', 'paper')


def generate_launch_description():
    """Return the planner node with a profile and the robot's topics."""
    arg = LaunchConfiguration
    args = [
        DeclareLaunchArgument('profile', default_value='turtlebot3',
                              description=f'one of {PROFILES}: config/mld_<profile>.yaml',
                              choices=list(PROFILES)),
        DeclareLaunchArgument('params_file', default_value=[
            os.path.join(SHARE, 'config', 'mld_'), arg('profile'), '.yaml'],
            description='a parameter file of your own (replaces profile)'),
        DeclareLaunchArgument('namespace', default_value=''),
        DeclareLaunchArgument('use_sim_time', default_value='false'),
        DeclareLaunchArgument('managed', default_value='false',
                              description='true: the lifecycle (managed) planner node'),
        DeclareLaunchArgument('scan_topic', default_value='scan'),
        DeclareLaunchArgument('odom_topic', default_value='odom'),
        DeclareLaunchArgument('cmd_vel_topic', default_value='cmd_vel'),
        DeclareLaunchArgument('goal_topic', default_value='goal_pose'),
    ]
    remappings = [('scan', arg('scan_topic')), ('odom', arg('odom_topic')),
                  ('cmd_vel', arg('cmd_vel_topic')), ('goal_pose', arg('goal_topic'))]
    common = {'package': 'mld_nav', 'name': 'planner', 'namespace': arg('namespace'),
              'output': 'screen', 'remappings': remappings,
              'parameters': [arg('params_file'), {'use_sim_time': arg('use_sim_time')}]}
    return LaunchDescription(args + [
        Node(executable='planner', condition=UnlessCondition(arg('managed')), **common),
        Node(executable='managed_planner', condition=IfCondition(arg('managed')), **common),
    ])
