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
The planner node's parameter table (Nav2 names) and the frozen config built from it.

Robot geometry: `footprint` (Nav2 polygon string) wins over `robot_radius` (> 0), which wins
over `footprint_side`; the planner gets the shape itself (RobotLimits: a polygon keeps its
offset from base_link), and `footprint_side` becomes the side of the square around it for
the planners that read only that.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from mld_nav.footprint import FootprintError, parse_footprint
from mld_nav.nodes.params import in_range, mld_param_table, ParameterError, ParamSpec
from mld_nav.planner_base import RobotLimits

__all__ = ['PLANNER_TABLE', 'PlannerNodeConfig', 'planner_table', 'config_from_values',
           'footprint_side_from', 'DYNAMIC_NAMES']

PLANNER_TABLE = (
    ParamSpec('planner', 'mld', 'planner from the registry: mld, bug2, dwa, vfh, vo, ...'),
    ParamSpec('seed', 0, "seed of the planner's random generator", (0, 2**31 - 1)),
    ParamSpec('max_vel_x', 2.0, '[m/s] max forward speed (lowered at run time: a cap)',
              (0.01, 20.0), dynamic=True),
    ParamSpec('min_vel_x', 0.0, '[m/s] min forward speed (<= 0: reverse allowed)', (-20.0, 0.0)),
    ParamSpec('max_vel_theta', 3.0, '[rad/s] max yaw rate (lowered at run time: a cap)',
              (0.01, 20.0), dynamic=True),
    ParamSpec('acc_lim_x', 3.0, '[m/s^2] forward acceleration limit', (0.01, 100.0)),
    ParamSpec('acc_lim_theta', 6.0, '[rad/s^2] yaw acceleration limit', (0.01, 200.0)),
    ParamSpec('footprint_side', 0.3, '[m] side of the square footprint', (0.01, 5.0)),
    ParamSpec('robot_radius', 0.0, '[m] > 0: circular robot, replaces footprint_side',
              (0.0, 5.0)),
    ParamSpec('footprint', '', 'Nav2 polygon "[[x, y], ...]" [m]; replaces the others'),
    ParamSpec('xy_goal_tolerance', 0.2, '[m] goal reached within this distance (next goal)',
              (0.01, 10.0), dynamic=True),
    ParamSpec('controller_frequency', 10.0, '[Hz] control rate the planner plans for '
              '(the scan rate; one step per scan)', (0.5, 200.0)),
    ParamSpec('control_delay', 0.0, '[s] the base applies each command this long after it is '
              'sent (driver and controller latency)', (0.0, 10.0)),
    ParamSpec('watchdog_timeout', 0.3, '[s] no fresh scan or odometry this long: zero Twist',
              (0.01, 10.0), dynamic=True),
    ParamSpec('cmd_vel_stamped', False, 'publish geometry_msgs/TwistStamped instead of Twist'),
    ParamSpec('enable_stamped_cmd_vel', False, "Nav2's name for cmd_vel_stamped (either one "
              'set: TwistStamped)'),
    ParamSpec('base_frame', '', 'robot base frame, the odometry child frame ("": the first '
              "odometry message's, e.g. base_footprint or base_link)"),
    ParamSpec('odom_frame', 'odom', 'odometry frame, the frame goals must be given in'),
    ParamSpec('scan_frame', '', 'accepted LaserScan frame_id ("" accepts any)'),
    ParamSpec('scan_mount', [0.0, 0.0, 0.0], '[m, m, rad] pose of the scan frame in the base '
              'frame (x, y, yaw) when tf2 is not importable (with tf2: /tf_static)'),
    ParamSpec('goal_frames', 'odom', 'without tf2: comma-separated frames a goal may be given '
              'in, taken as the odometry frame (e.g. "odom,map" when map == odom); with tf2 '
              'any frame with a transform to odom'),
    ParamSpec('goal_x', math.nan, '[m] goal at start-up (NaN: wait for /goal_pose)'),
    ParamSpec('goal_y', math.nan, '[m] goal at start-up (NaN: wait for /goal_pose)'),
    ParamSpec('sync_odom', False, 'wait for odometry stamped at or after each scan before '
              'planning (lock-step simulation)'),
    ParamSpec('publish_markers', True, "publish the planner's view as a MarkerArray",
              dynamic=True),
    ParamSpec('stamp_tolerance', 0.5, '[s] a scan or odometry stamped farther than this from '
              'the clock (ahead or behind) is dropped', (0.01, 1e6)),
    ParamSpec('min_known_fraction', 0.5, 'share of known beams (returns or +inf) below which '
              'the command is slowed in proportion (0: never)', (0.0, 1.0)),
)

DYNAMIC_NAMES = frozenset(s.name for s in PLANNER_TABLE if s.dynamic)


def planner_table(planner: str = 'mld') -> tuple[ParamSpec, ...]:
    """Return the node's table: the Nav2-style entries, plus MLD's when the planner is MLD."""
    return PLANNER_TABLE + (mld_param_table() if planner == 'mld' else ())


@dataclass(frozen=True)
class PlannerNodeConfig:
    """Everything the planner node runs with, validated once."""

    planner: str
    seed: int
    limits: RobotLimits
    xy_goal_tolerance: float  # [m]
    watchdog_timeout: float  # [s]
    cmd_vel_stamped: bool
    base_frame: str
    odom_frame: str
    scan_frame: str | None  # None: any
    scan_mount: tuple[float, float, float]  # [m, m, rad]
    goal_frames: tuple[str, ...]
    goal: tuple[float, float] | None  # [m]
    sync_odom: bool
    publish_markers: bool
    core_params: dict  # MLD parameters (field name -> value)
    stamp_tolerance: float = 0.5  # [s]
    min_known_fraction: float = 0.5


def footprint_side_from(values: dict) -> float:
    """
    Return the side [m] of the square about the footprint.

    Its larger bounding-box side, 2 r for a circle, else footprint_side (what the planners that
    model a square read).
    """
    try:
        pts = parse_footprint(values.get('footprint', ''))
    except FootprintError as exc:
        raise ParameterError(str(exc)) from None
    if pts:
        xs, ys = [p[0] for p in pts], [p[1] for p in pts]
        return max(max(xs) - min(xs), max(ys) - min(ys))
    if values.get('robot_radius', 0.0) > 0.0:
        return 2.0 * values['robot_radius']
    return float(values['footprint_side'])


def config_from_values(values: dict) -> PlannerNodeConfig:
    """Validate the declared values and build the config; a bad one raises ParameterError."""
    for spec in planner_table(values.get('planner', 'mld')):
        why = in_range(spec, values.get(spec.name, spec.default))
        if why:
            raise ParameterError(why)
    mount = tuple(float(v) for v in values['scan_mount'])
    if len(mount) != 3 or not all(math.isfinite(v) for v in mount):
        raise ParameterError(f'scan_mount: expected [x, y, yaw], got {list(mount)}')
    gx, gy = float(values['goal_x']), float(values['goal_y'])
    if math.isfinite(gx) != math.isfinite(gy) or math.isinf(gx) or math.isinf(gy):
        raise ParameterError(f'goal_x, goal_y: give both (finite) or neither, got {gx}, {gy}')
    limits = RobotLimits(footprint_side=footprint_side_from(values),
                         robot_radius=float(values.get('robot_radius', 0.0)),
                         footprint=parse_footprint(values.get('footprint', '')),
                         max_v=float(values['max_vel_x']), min_v=float(values['min_vel_x']),
                         max_omega=float(values['max_vel_theta']),
                         acc_v=float(values['acc_lim_x']),
                         acc_omega=float(values['acc_lim_theta']),
                         control_period=1.0 / float(values['controller_frequency']),
                         control_delay=float(values['control_delay']))
    core = {s.name: values[s.name] for s in mld_param_table()} \
        if values['planner'] == 'mld' else {}
    frames = tuple(f.strip() for f in str(values['goal_frames']).split(',') if f.strip())
    return PlannerNodeConfig(
        planner=str(values['planner']), seed=int(values['seed']), limits=limits,
        xy_goal_tolerance=float(values['xy_goal_tolerance']),
        watchdog_timeout=float(values['watchdog_timeout']),
        cmd_vel_stamped=bool(values['cmd_vel_stamped'] or values['enable_stamped_cmd_vel']),
        base_frame=str(values['base_frame']), odom_frame=str(values['odom_frame']),
        scan_frame=str(values['scan_frame']) or None, scan_mount=mount,
        goal_frames=frames or (str(values['odom_frame']),),
        goal=(gx, gy) if math.isfinite(gx) else None,
        sync_odom=bool(values['sync_odom']),
        publish_markers=bool(values['publish_markers']), core_params=core,
        stamp_tolerance=float(values['stamp_tolerance']),
        min_known_fraction=float(values['min_known_fraction']))
