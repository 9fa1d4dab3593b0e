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
Parameters the bring-up gives each node for one scenario, as the headless harness would.

The planner gets the scenario's robot (`limits_for`), goal tolerance, scan rate and mount, the
world's seed; the recorder the labels, time limit, goal and optimal length of the run.
"""

from __future__ import annotations

import math
from pathlib import Path

from mld_nav.nodes.params import ParameterError
from rclpy.parameter import Parameter
import yaml

__all__ = ['read_params_file', 'planner_overrides', 'sim_overrides', 'recorder_overrides']


def read_params_file(path: str | Path, node: str = 'planner') -> dict:
    """
    Return the `<node>: ros__parameters:` dict of a ROS 2 parameter file.

    Errors name the file.
    """
    try:
        data = yaml.safe_load(Path(path).read_text()) or {}
    except (OSError, yaml.YAMLError) as exc:
        raise ParameterError(f'{path}: cannot read: {exc}') from None
    for key in (node, f'/{node}', '/**', '**'):
        inner = data.get(key) if isinstance(data, dict) else None
        if isinstance(inner, dict) and isinstance(inner.get('ros__parameters'), dict):
            return dict(inner['ros__parameters'])
    raise ParameterError(f'{path}: no "{node}: ros__parameters:" section')


def _params(values: dict) -> list[Parameter]:
    return [Parameter(k, value=v) for k, v in values.items()]


def planner_overrides(spec, planner: str, params: dict) -> list[Parameter]:
    """Return the planner node's parameters for `spec`: the file's, then the scenario's."""
    r, li = spec.robot, spec.lidar
    values = dict(params)
    for key in ('robot_radius', 'footprint'):
        values.pop(key, None)  # the scenario's square robot wins
    values.update(planner=planner, seed=int(spec.seed), footprint_side=float(r.side),
                  max_vel_x=float(r.max_v), min_vel_x=float(r.min_v),
                  max_vel_theta=float(r.max_omega), acc_lim_x=float(r.acc_v),
                  acc_lim_theta=float(r.acc_omega), controller_frequency=float(li.rate),
                  control_delay=float(r.control_delay),
                  xy_goal_tolerance=float(spec.goal_tolerance),
                  scan_mount=[float(li.mount.x), float(li.mount.y), float(li.mount.theta)],
                  sync_odom=True, use_sim_time=True)  # sim odometry has the scan's stamps
    return _params(values)


def sim_overrides(spec, mode: str) -> list[Parameter]:
    """Return the simulator's parameters (the world itself is passed as a WorldSpec)."""
    return _params({'scenario': spec.name, 'seed': int(spec.seed), 'mode': mode,
                    'min_recorders': 1})


def recorder_overrides(spec, out_dir, planner: str, optimal_length: float, dynamic: bool,
                       record_bag: bool) -> list[Parameter]:
    """Return the recorder's parameters: where to write, the labels and how to judge the run."""
    return _params({
        'out_dir': str(out_dir), 'record_bag': bool(record_bag),
        'xy_goal_tolerance': float(spec.goal_tolerance),
        'goal_x': float(spec.goal[0]), 'goal_y': float(spec.goal[1]),
        'time_limit': float(spec.time_limit), 'scenario': spec.name,
        'category': spec.category, 'planner_name': planner, 'seed': int(spec.seed),
        'dynamic': bool(dynamic),
        'optimal_length': float(optimal_length) if math.isfinite(optimal_length) else math.nan,
        'use_sim_time': True})
