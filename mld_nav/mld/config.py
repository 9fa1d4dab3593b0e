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
MLDConfig: every parameter of the MLD planner in one frozen dataclass.

Defaults are the paper's values where the paper gives them (the four sensing-circle radii keep
the paper's ratios 0.2 : 0.3 : 0.4 : 0.5 as fractions of `sensing_radius`), and values tuned for
the paper profile (0.3 m square robot, 2 m/s, 6 m lidar at 10 Hz) elsewhere. Each field carries
`metadata={'description': ..., 'range': (lo, hi)}` so the planner node can declare it as a ROS
parameter. Profiles live in `config/mld_*.yaml` in ROS 2 parameter-file form
(`planner: ros__parameters: {...}`).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
import math
import pathlib

import yaml

__all__ = ['MLDConfig', 'ConfigError', 'ROBOT_LIMIT_KEYS', 'robot_limits_from_dict']

# Nav2-style robot keys that may sit in the same parameter file (they feed RobotLimits).
ROBOT_LIMIT_KEYS = {
    'footprint_side': 'footprint_side', 'max_vel_x': 'max_v', 'min_vel_x': 'min_v',
    'max_vel_theta': 'max_omega', 'acc_lim_x': 'acc_v', 'acc_lim_theta': 'acc_omega',
    'controller_frequency': 'control_period', 'robot_radius': 'robot_radius',
    'footprint': 'footprint', 'control_delay': 'control_delay',
}
# The planner node's own keys that a profile may hold beside them (skipped here too).
NODE_KEYS = frozenset({
    'planner', 'seed', 'xy_goal_tolerance', 'watchdog_timeout', 'cmd_vel_stamped',
    'enable_stamped_cmd_vel', 'base_frame', 'odom_frame', 'scan_frame', 'scan_mount',
    'goal_frames', 'goal_x', 'goal_y', 'sync_odom', 'publish_markers'})


class ConfigError(ValueError):
    """A parameter file or dict that does not describe a valid MLDConfig."""


def _f(default, lo, hi, description):
    """Return a config field with its description and valid range."""
    return field(default=default, metadata={'description': description, 'range': (lo, hi)})


@dataclass(frozen=True)
class MLDConfig:
    """Parameters of the MLD planner (units in the descriptions)."""

    # -- predictive behaviour, sensing circles (eqs. 11-13) --
    sensing_radius: float = _f(2.0, 0.2, 30.0, 'R4 [m]: outer sensing circle (paper: max range)')
    circle_r1: float = _f(0.4, 0.05, 1.0, 'R1 / R4 (paper 0.2 / 0.5): min safe threshold')
    circle_r2: float = _f(0.6, 0.05, 1.0, 'R2 / R4 (paper 0.3 / 0.5)')
    circle_r3: float = _f(0.8, 0.05, 1.0, 'R3 / R4 (paper 0.4 / 0.5)')
    circle_samples: int = _f(72, 8, 720, 'samples per sensing circle (eq. 12)')
    circle_change_tolerance: int = _f(1, 0, 20, 'count change per circle still called static')
    # -- segmentation and tracking (our addition) --
    segment_gap: float = _f(0.12, 0.01, 2.0, '[m] fixed part of the point gap that splits')
    segment_gap_ratio: float = _f(3.0, 0.0, 20.0, 'gap allowance in beam spacings (r * dtheta)')
    min_cluster_points: int = _f(2, 1, 50, 'clusters with fewer points are dropped as noise')
    association_gate: float = _f(0.6, 0.05, 5.0, '[m] max centroid distance to join a track')
    icp_iterations: int = _f(3, 1, 10, 'point-to-line alignment iterations per scan')
    icp_gate: float = _f(0.3, 0.02, 2.0, '[m] first-iteration gate for point matches')
    range_noise: float = _f(0.01, 0.0, 0.5, '[m] lidar range noise sigma (measurement model)')
    accel_noise: float = _f(0.3, 0.01, 50.0, '[m/s^2] obstacle acceleration sigma (filter)')
    max_obstacle_speed: float = _f(3.0, 0.1, 20.0, '[m/s] estimates are clipped to this speed')
    dynamic_speed: float = _f(0.15, 0.01, 5.0, '[m/s] speed above which a track is moving')
    static_speed: float = _f(0.08, 0.0, 5.0, '[m/s] speed below which a moving track stops')
    dynamic_confidence: float = _f(0.1, 0.001, 5.0, '[m/s] max velocity sigma to call moving')
    young_speed: float = _f(0.3, 0.0, 20.0, '[m/s] a track seen twice this fast is predicted '
                            '(0: off)')
    max_dynamic_extent: float = _f(2.5, 0.1, 50.0, '[m] larger clusters are static (walls)')
    still_scans: int = _f(5, 1, 100, 'scans agreeing unmoved in a row that make a track static')
    track_max_missed: int = _f(3, 0, 50, 'scans a track coasts unseen before it is dropped')
    track_max_coast: int = _f(15, 0, 200, 'scans a moving track coasts merged into clutter')
    max_pose_jump: float = _f(0.5, 0.01, 100.0, '[m] pose jump beyond max_v*dt that resets')
    # -- prediction (our addition: horizon and extent) --
    prediction_horizon: float = _f(2.0, 0.1, 10.0, '[s] how far ahead obstacles are predicted')
    prediction_dt: float = _f(0.1, 0.02, 1.0, '[s] time step of the predicted positions')
    # -- priority behaviour (eqs. 14-16) --
    n_headings: int = _f(36, 8, 720, 'candidate headings phi_i around the robot')
    step_time: float = _f(0.6, 0.05, 5.0, '[s] step = speed * step_time (eq. 14)')
    speed_levels: int = _f(2, 1, 5, 'speeds per heading: max_v * k / levels, k = 1..levels')
    safety_margin: float = _f(0.12, 0.0, 2.0, '[m] clearance kept to static points')
    min_margin: float = _f(0.03, 0.0, 1.0, '[m] reduced clearance allowed in narrow passages')
    dynamic_margin: float = _f(0.15, 0.0, 2.0, '[m] clearance kept to predicted obstacles')
    prediction_growth: float = _f(0.3, 0.0, 2.0, 'predicted radius grows by this * speed * t')
    obstacle_inflation: float = _f(1.2, 1.0, 3.0, 'factor on a track radius (unseen back side)')
    w_trajectory: float = _f(0.6, 0.0, 100.0, 'priority 2 weight: off predicted trajectories')
    trajectory_sigma: float = _f(0.5, 0.01, 10.0, '[m] length scale of the priority-2 penalty')
    w_path: float = _f(0.01, 0.0, 100.0, 'priority 3 weight: back to the original path')
    w_turn: float = _f(0.03, 0.0, 100.0, '[1/rad] weight on heading change (commitment)')
    w_narrow: float = _f(0.3, 0.0, 100.0, 'penalty for using the reduced margin')
    # -- local minima escape (our addition: scan memory + wavefront) --
    memory_cell: float = _f(0.25, 0.02, 1.0, '[m] cell of the local occupancy memory')
    memory_padding: float = _f(6.0, 0.0, 100.0, '[m] memory square beyond the start-goal box')
    memory_max_cells: int = _f(40000, 1000, 4000000, 'cap on memory cells (cell grows)')
    memory_hits: int = _f(2, 1, 20, 'hits before a cell counts as occupied')
    memory_inflation: float = _f(0.0, 0.0, 2.0, '[m] wall inflation in the wavefront')
    memory_soft: float = _f(0.35, 0.0, 5.0, '[m] distance over which walls add cost')
    stall_time: float = _f(4.0, 0.5, 100.0, '[s] no progress this long marks the place')
    stall_progress: float = _f(0.3, 0.01, 10.0, '[m] distance-to-goal gain that is progress')
    stall_radius: float = _f(0.8, 0.05, 10.0, '[m] radius of the marked place')
    stall_cost: float = _f(3.0, 0.0, 100.0, 'extra cost per cell of a marked place')
    replan_period: float = _f(1.0, 0.0, 10.0, '[s] min time between wavefront updates')
    patience: float = _f(3.0, 0.0, 100.0, '[s] held this long by movers, once some were seen '
                         'making way: take them as they stand (patience.py; 0 = never)')
    patience_hold: float = _f(100.0, 0.0, 1000.0, '[s] how long an impatient spell lasts '
                              '(100: in most runs the rest of the run)')
    # -- evasion and the stopping shield (our addition, evasion.py) --
    evade_horizon: float = _f(1.5, 0.2, 10.0, '[s] horizon of the evasive (v, omega) rollouts')
    evade_trigger: float = _f(1.0, 0.0, 10.0, '[s] chosen move meets an obstacle this soon: evade')
    evade_speeds: int = _f(5, 2, 20, 'speeds in the evasive fan (0 .. max_vel_x)')
    evade_turns: int = _f(13, 3, 61, 'yaw rates in the evasive fan (-max .. max)')
    shield_margin: float = _f(0.05, 0.0, 0.5, '[m] footprint clearance kept when stopping')
    # -- the command --
    heading_gain: float = _f(3.0, 0.1, 50.0, '[1/s] omega = gain * heading error')
    turn_in_place: float = _f(0.9, 0.05, 3.2, '[rad] heading error above which v = 0')
    brake_fraction: float = _f(0.7, 0.1, 1.0, 'share of acc_lim_x used to plan braking')
    stop_distance: float = _f(0.05, 0.0, 1.0, '[m] free distance kept when braking')
    slow_distance: float = _f(0.6, 0.0, 10.0, '[m] clearance under which speed falls')
    min_slow_factor: float = _f(0.35, 0.0, 1.0, 'speed factor at zero clearance margin')
    goal_slowdown: float = _f(1.0, 0.0, 10.0, '[m] distance to goal over which v falls')
    # -- arrival (our addition) --
    arrival_share: float = _f(0.25, 0.01, 1.0, 'share of the goal tolerance within which the '
                              'goal is reached (odometry drifts: aim for the centre)')
    # -- failure (Fig. 6) --
    fail_after: float = _f(12.0, 0.0, 1000.0, '[s] no admissible position this long: failed')
    goal_blocked_after: float = _f(3.0, 0.0, 1000.0, '[s] goal inside static points: failed')
    # -- the robot's scale (our addition, scaling.py) --
    reference_radius: float = _f(0.21, 0.0, 10.0, '[m] circumradius the lengths are tuned for; '
                                 'a smaller robot scales them down (0: off)')
    reference_step: float = _f(1.2, 0.0, 100.0, '[m] top step the score weights in metres are '
                               'tuned for; a shorter one scales them down (0: off)')

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):
            value = getattr(self, f.name)
            lo, hi = f.metadata['range']
            kind = int if f.type in ('int', int) else float
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise ConfigError(f'{f.name}: expected a number, got {value!r}')
            if kind is int and not float(value).is_integer():
                raise ConfigError(f'{f.name}: expected an integer, got {value!r}')
            if not math.isfinite(value) or not lo <= value <= hi:
                raise ConfigError(f'{f.name}: {value!r} is outside [{lo}, {hi}]')
            object.__setattr__(self, f.name, kind(value))
        if not self.circle_r1 < self.circle_r2 < self.circle_r3 < 1.0:
            raise ConfigError('circle_r1 < circle_r2 < circle_r3 < 1 (R1 < R2 < R3 < R4) '
                              f'violated: {self.circle_r1}, {self.circle_r2}, {self.circle_r3}')
        if self.static_speed > self.dynamic_speed:
            raise ConfigError('static_speed must not exceed dynamic_speed')
        if self.min_margin > self.safety_margin:
            raise ConfigError('min_margin must not exceed safety_margin')

    @property
    def circle_radii(self) -> tuple[float, float, float, float]:
        """R1 < R2 < R3 < R4 [m] (eq. 11)."""
        r4 = self.sensing_radius
        return (self.circle_r1 * r4, self.circle_r2 * r4, self.circle_r3 * r4, r4)

    @classmethod
    def field_names(cls) -> tuple[str, ...]:
        """Names of every parameter, in declaration order."""
        return tuple(f.name for f in dataclasses.fields(cls))

    @classmethod
    def from_dict(cls, data: dict, *, source: str = 'dict') -> MLDConfig:
        """
        Build from a flat dict or a ROS parameter-file dict (`planner: ros__parameters:`).

        Robot keys (`ROBOT_LIMIT_KEYS`) and the node's (`NODE_KEYS`) are skipped; any other
        unknown key raises ConfigError
        naming the source and the key.
        """
        params = _unwrap(data, source)
        known = set(cls.field_names())
        unknown = sorted(set(params) - known - set(ROBOT_LIMIT_KEYS) - NODE_KEYS)
        if unknown:
            raise ConfigError(f'{source}: unknown MLD parameter(s) {unknown}; '
                              f'valid: {sorted(known)}')
        try:
            return cls(**{k: v for k, v in params.items() if k in known})
        except ConfigError as exc:
            raise ConfigError(f'{source}: {exc}') from None

    @classmethod
    def from_yaml(cls, path: str | pathlib.Path) -> MLDConfig:
        """Load a profile file; errors name the file and the field."""
        path = pathlib.Path(path)
        try:
            data = yaml.safe_load(path.read_text())
        except (OSError, yaml.YAMLError) as exc:
            raise ConfigError(f'{path}: cannot read: {exc}') from None
        return cls.from_dict(data or {}, source=str(path))

    def replace(self, **changes) -> MLDConfig:
        """Return a copy with some fields changed (validated)."""
        unknown = sorted(set(changes) - set(self.field_names()))
        if unknown:
            raise ConfigError(f'unknown MLD parameter(s) {unknown}')
        return dataclasses.replace(self, **changes)


def _unwrap(data, source: str) -> dict:
    """Return the `ros__parameters` dict of a parameter file, or `data` itself when flat."""
    if not isinstance(data, dict):
        raise ConfigError(f'{source}: expected a mapping, got {type(data).__name__}')
    if len(data) == 1:
        (node, inner), = data.items()
        if isinstance(inner, dict) and 'ros__parameters' in inner:
            params = inner['ros__parameters']
            if not isinstance(params, dict):
                raise ConfigError(f'{source}: {node}.ros__parameters must be a mapping')
            return params
    return data


def robot_limits_from_dict(data: dict, base=None):
    """Return the RobotLimits of the Nav2 robot keys of a parameter dict (others ignored)."""
    from mld_nav.planner_base import RobotLimits

    params = _unwrap(data, 'dict')
    values = dataclasses.asdict(base or RobotLimits())
    for key, name in ROBOT_LIMIT_KEYS.items():
        if key == 'footprint' and key in params:
            from mld_nav.footprint import parse_footprint
            values[name] = parse_footprint(params[key])
        elif key in params:
            value = float(params[key])
            values[name] = 1.0 / value if key == 'controller_frequency' else value
    return RobotLimits(**values)
