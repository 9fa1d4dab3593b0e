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
msg_adapters: the only code that converts ROS messages to and from the core types.

Pure functions both ways; a message that cannot be converted raises `AdapterError` with the
reason, and the node that called answers with a zero Twist. Names are imported lazily
(PEP 562), so a ROS-free submodule (e.g. `msg_adapters.rosbags_adapters`) can be imported
without loading rclpy's message packages.
"""

from __future__ import annotations

import importlib

# public name -> submodule that defines it
_EXPORTS = {
    'AdapterError': 'errors',
    'MAX_BEAMS': 'laser', 'scan_from_msg': 'laser', 'scan_to_msg': 'laser',
    'debug_to_markers': 'markers', 'obstacles_to_markers': 'markers',
    'command_arc': 'planner_view', 'planner_markers': 'planner_view',
    'goal_from_msg': 'motion', 'goal_to_msg': 'motion', 'odometry_from_msg': 'motion',
    'odometry_to_msg': 'motion', 'quaternion_from_yaw': 'motion', 'twist_from_msg': 'motion',
    'twist_stamped_to_msg': 'motion', 'twist_to_msg': 'motion',
    'yaw_from_quaternion': 'motion',
    'PlannerStatus': 'sim_state', 'clock_to_msg': 'sim_state', 'safety_from_msg': 'sim_state',
    'safety_to_msg': 'sim_state', 'status_from_msg': 'sim_state', 'status_to_msg': 'sim_state',
    'compose': 'transforms', 'pose_from_transform': 'transforms',
    'transform_to_msg': 'transforms',
    'sec_to_stamp': 'stamps', 'stamp_to_ns': 'stamps', 'stamp_to_sec': 'stamps',
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str):
    if name not in _EXPORTS:
        raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
    value = getattr(importlib.import_module(f'{__name__}.{_EXPORTS[name]}'), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return __all__
