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
Checks of a `WorldSpec` before it is simulated: every error is a ValueError naming the field.

The scenario loader checks its files; this is the last line for specs built in code.
"""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import Polygon
from sim_world.geometry import check_polygon
from sim_world.spec import DynamicObstacleSpec, FOOTPRINT_KINDS, MOTION_KINDS, WorldSpec

__all__ = ['validate_spec']


def _finite(value, what: str) -> float:
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise ValueError(f'{what}: must be a number, got {value!r}') from None
    if not math.isfinite(value):
        raise ValueError(f'{what}: must be finite, got {value!r}')
    return value


def _check(cond: bool, what: str, reason: str) -> None:
    if not cond:
        raise ValueError(f'{what}: {reason}')


def _check_robot(spec: WorldSpec) -> None:
    r = spec.robot
    for name in ('side', 'max_v', 'min_v', 'max_omega', 'acc_v', 'acc_omega'):
        _finite(getattr(r, name), f'robot.{name}')
    _check(r.side > 0.0, 'robot.side', f'must be > 0, got {r.side}')
    _check(r.max_v >= 0.0, 'robot.max_v', f'must be >= 0, got {r.max_v}')
    _check(r.min_v <= 0.0, 'robot.min_v', f'must be <= 0, got {r.min_v}')
    _check(r.max_omega >= 0.0, 'robot.max_omega', f'must be >= 0, got {r.max_omega}')
    _check(r.acc_v > 0.0, 'robot.acc_v', f'must be > 0, got {r.acc_v}')
    _check(r.acc_omega > 0.0, 'robot.acc_omega', f'must be > 0, got {r.acc_omega}')
    for name in ('radius', 'control_delay', 'actuator_lag'):
        _check(_finite(getattr(r, name), f'robot.{name}') >= 0.0, f'robot.{name}',
               f'must be >= 0, got {getattr(r, name)}')
    _check(r.footprint in FOOTPRINT_KINDS, 'robot.footprint',
           f'must be one of {", ".join(FOOTPRINT_KINDS)}, got {r.footprint!r}')
    if r.footprint == 'circle':
        _check(r.radius > 0.0, 'robot.radius', f'must be > 0 for a round robot, got {r.radius}')
    if r.footprint == 'polygon':
        pts = np.asarray(r.points, dtype=np.float64) if len(r.points) else np.zeros((0, 2))
        _check(pts.ndim == 2 and pts.shape[1] == 2 and pts.shape[0] >= 3, 'robot.points',
               'must hold at least 3 (x, y) points')
        _check(bool(np.all(np.isfinite(pts))), 'robot.points', 'must be finite')
        check_polygon(Polygon(pts), 'robot.points')


def _check_odometry(spec: WorldSpec) -> None:
    o = spec.odometry
    for name in ('v_scale', 'omega_scale', 'v_noise', 'omega_noise'):
        _finite(getattr(o, name), f'odometry.{name}')
    for name in ('v_noise', 'omega_noise'):
        _check(getattr(o, name) >= 0.0, f'odometry.{name}',
               f'must be >= 0, got {getattr(o, name)}')
    for name in ('v_scale', 'omega_scale'):
        _check(getattr(o, name) > -1.0, f'odometry.{name}',
               f'must be > -1, got {getattr(o, name)}')


def _check_lidar(spec: WorldSpec) -> None:
    li = spec.lidar
    _check(isinstance(li.beams, (int, np.integer)) and li.beams >= 1, 'lidar.beams',
           f'must be an integer >= 1, got {li.beams!r}')
    for name in ('fov', 'angle_min', 'range_min', 'range_max', 'noise_std', 'dropout', 'rate',
                 'latency', 'spurious'):
        _finite(getattr(li, name), f'lidar.{name}')
    _check(0.0 < li.fov <= 2.0 * math.pi + 1e-9, 'lidar.fov',
           f'must be in (0, 2 pi], got {li.fov}')
    _check(li.range_min >= 0.0, 'lidar.range_min', f'must be >= 0, got {li.range_min}')
    _check(li.range_max > li.range_min, 'lidar.range_max',
           f'must be > range_min, got {li.range_max}')
    _check(li.noise_std >= 0.0, 'lidar.noise_std', f'must be >= 0, got {li.noise_std}')
    _check(0.0 <= li.dropout <= 1.0, 'lidar.dropout', f'must be in [0, 1], got {li.dropout}')
    _check(li.rate > 0.0, 'lidar.rate', f'must be > 0, got {li.rate}')
    _check(li.latency >= 0.0, 'lidar.latency', f'must be >= 0, got {li.latency}')
    _check(0.0 <= li.spurious <= 1.0, 'lidar.spurious', f'must be in [0, 1], got {li.spurious}')
    for name in ('x', 'y', 'theta'):
        _finite(getattr(li.mount, name), f'lidar.mount.{name}')


def _check_keyframes(kf, period: float, where: str) -> None:
    arr = np.asarray(kf, dtype=np.float64) if len(kf) else np.zeros((0, 3))
    _check(arr.ndim == 2 and arr.shape[1] == 3 and arr.shape[0] >= 2, f'{where}.keyframes',
           'must hold at least 2 (t, x, y) triples')
    _check(bool(np.all(np.isfinite(arr))), f'{where}.keyframes', 'must be finite (NaN found)')
    _check(bool(np.all(np.diff(arr[:, 0]) > 0.0)), f'{where}.keyframes',
           'times must be strictly increasing')
    span = arr[-1, 0] - arr[0, 0]
    _finite(period, f'{where}.period')
    if period <= 0.0:
        _check(arr.shape[0] >= 3 and np.allclose(arr[-1, 1:], arr[0, 1:]), f'{where}.period',
               'is 0, so the last keyframe must close the loop (same x, y as the first)')
    else:
        _check(period >= span - 1e-9, f'{where}.period',
               f"must be >= the keyframes' time span {span:g}, got {period:g}")


def _check_motion(ob: DynamicObstacleSpec, where: str) -> None:
    m = ob.motion
    _check(m.kind in MOTION_KINDS, f'{where}.kind',
           f'must be one of {", ".join(MOTION_KINDS)}, got {m.kind!r}')
    for name in ('speed', 'heading', 'turn_rate', 'start_time'):
        _finite(getattr(m, name), f'{where}.{name}')
    _check(m.speed >= 0.0, f'{where}.speed', f'must be >= 0, got {m.speed}')
    _check(m.start_time >= 0.0, f'{where}.start_time', f'must be >= 0, got {m.start_time}')
    if m.kind in ('patrol', 'transit', 'social'):
        wp = np.asarray(m.waypoints, dtype=np.float64) if len(m.waypoints) else np.zeros((0, 2))
        _check(wp.ndim == 2 and wp.shape[1] == 2 and wp.shape[0] >= 1, f'{where}.waypoints',
               'must hold at least 1 (x, y) point')
        _check(bool(np.all(np.isfinite(wp))), f'{where}.waypoints', 'must be finite')
    if m.kind == 'keyframes':
        _check_keyframes(m.keyframes, m.period, where)


def validate_spec(spec: WorldSpec) -> None:
    """Raise ValueError naming the field unless `spec` can be simulated."""
    b = [_finite(v, f'bounds[{i}]') for i, v in enumerate(spec.bounds)]
    _check(len(b) == 4 and b[0] < b[2] and b[1] < b[3], 'bounds',
           f'must be (xmin, ymin, xmax, ymax) with xmin < xmax and ymin < ymax, got {b}')
    for name in ('x', 'y', 'theta'):
        _finite(getattr(spec.start, name), f'start.{name}')
    _check(b[0] < spec.start.x < b[2] and b[1] < spec.start.y < b[3], 'start',
           f'must lie inside bounds {tuple(b)}, got ({spec.start.x:g}, {spec.start.y:g})')
    for i, v in enumerate(spec.goal):
        _finite(v, f'goal[{i}]')
    _check(_finite(spec.goal_tolerance, 'goal_tolerance') > 0.0, 'goal_tolerance', 'must be > 0')
    _check(_finite(spec.time_limit, 'time_limit') > 0.0, 'time_limit', 'must be > 0')
    _check(_finite(spec.wall_thickness, 'wall_thickness') > 0.0, 'wall_thickness',
           'must be > 0')
    _check(isinstance(spec.seed, (int, np.integer)) and not isinstance(spec.seed, bool)
           and spec.seed >= 0, 'seed', f'must be an integer >= 0, got {spec.seed!r}')
    _check_robot(spec)
    _check_lidar(spec)
    _check_odometry(spec)
    _check(_finite(spec.control_rate, 'control_rate') >= 0.0, 'control_rate',
           f'must be >= 0 (0: the scan rate), got {spec.control_rate}')
    for i, poly in enumerate(spec.static_obstacles):
        check_polygon(poly, f'static_obstacles[{i}]')
    for i, ob in enumerate(spec.dynamic_obstacles):
        where = f'dynamic_obstacles[{i}]' + (f' ({ob.name})' if ob.name else '')
        check_polygon(ob.shape, f'{where}.shape')
        _finite(ob.x, f'{where}.x')
        _finite(ob.y, f'{where}.y')
        _check_motion(ob, f'{where}.motion')
