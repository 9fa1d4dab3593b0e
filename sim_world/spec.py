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
Concrete world descriptions: what one run of the simulated world is made of.

A scenario file (`sim_world.scenario`) describes an *arbitrary environment*: a world plus a
randomisation block. `Scenario.instantiate(seed)` draws one concrete `WorldSpec` from it; the
`World` (`sim_world.world`) simulates a `WorldSpec`. Same file + same seed -> same `WorldSpec`
-> same run, bit for bit.

Units: metres, seconds, radians. The world frame is the odometry frame (REP-105 `odom`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math

from mld_nav.types import Pose2D
from shapely.geometry import Polygon

__all__ = ['RobotSpec', 'LidarSpec', 'OdometrySpec', 'MotionSpec', 'DynamicObstacleSpec',
           'WorldSpec', 'MOTION_KINDS', 'FOOTPRINT_KINDS', 'CIRCLE_SEGMENTS']

MOTION_KINDS = ('bounce', 'patrol', 'random_walk', 'keyframes', 'transit', 'social', 'static')
FOOTPRINT_KINDS = ('square', 'circle', 'polygon')
CIRCLE_SEGMENTS = 64  # a round footprint is this regular polygon, its corners on the circle


@dataclass(frozen=True)
class RobotSpec:
    """
    A differential-drive robot (paper eqs. 1-8) and the base that drives it.

    The footprint is the paper's square of `side` centred on the base frame (kind 'square'),
    a disc of `radius` about it ('circle'), or any simple polygon `points` in the base frame
    ('polygon': a rectangle offset from base_link is a polygon). The base applies a command
    `control_delay` seconds after it is sent and follows it with a first-order lag of time
    constant `actuator_lag` (0: at once), inside the velocity and acceleration limits.
    """

    side: float = 0.3  # [m] side of the square footprint (kind 'square')
    max_v: float = 2.0  # [m/s] forward speed limit (max_vel_x)
    min_v: float = 0.0  # [m/s] reverse speed limit, <= 0 (min_vel_x)
    max_omega: float = 3.0  # [rad/s] yaw-rate limit (max_vel_theta)
    acc_v: float = 3.0  # [m/s^2] (acc_lim_x)
    acc_omega: float = 6.0  # [rad/s^2] (acc_lim_theta)
    wheel_separation: float = 0.26  # [m] L in eq. 6
    footprint: str = 'square'  # square | circle | polygon
    radius: float = 0.0  # [m] kind 'circle'
    points: tuple[tuple[float, float], ...] = ()  # [m] kind 'polygon', base frame
    control_delay: float = 0.0  # [s] a command takes effect this long after it is sent
    actuator_lag: float = 0.0  # [s] time constant of the velocity's first-order response

    @property
    def circumradius(self) -> float:
        """Radius [m] of the smallest circle about the base frame's origin holding the robot."""
        if self.footprint == 'square':
            return self.side * math.sqrt(0.5)
        if self.footprint == 'circle':
            return self.radius
        return max(math.hypot(x, y) for x, y in self.points)

    def outline(self) -> tuple[tuple[float, float], ...]:
        """Return the footprint's corners [m] in the base frame, counter-clockwise."""
        if self.footprint == 'square':
            h = self.side / 2.0
            return ((h, h), (-h, h), (-h, -h), (h, -h))
        if self.footprint == 'circle':
            step = 2.0 * math.pi / CIRCLE_SEGMENTS
            return tuple((self.radius * math.cos(k * step), self.radius * math.sin(k * step))
                         for k in range(CIRCLE_SEGMENTS))
        pts = tuple((float(x), float(y)) for x, y in self.points)
        area2 = sum(xa * yb - xb * ya for (xa, ya), (xb, yb) in zip(pts, pts[1:] + pts[:1]))
        return pts if area2 > 0.0 else pts[::-1]


@dataclass(frozen=True)
class LidarSpec:
    """A planar 2D lidar with LaserScan conventions."""

    beams: int = 360
    fov: float = 2.0 * math.pi  # [rad] angle_max - angle_min + increment for a full circle
    angle_min: float = -math.pi  # [rad]
    range_min: float = 0.05  # [m]
    range_max: float = 6.0  # [m]
    noise_std: float = 0.01  # [m] Gaussian range noise
    dropout: float = 0.0  # probability a beam returns nothing (+inf)
    rate: float = 10.0  # [Hz] scans per second; also the control rate unless one is set
    mount: Pose2D = field(default_factory=Pose2D)  # sensor pose in the robot's base frame
    latency: float = 0.0  # [s] a scan is delivered this long after it was taken
    spurious: float = 0.0  # probability a beam returns a false echo nearer than the truth

    @property
    def angle_increment(self) -> float:
        """Angle [rad] between consecutive beams."""
        full = math.isclose(self.fov, 2.0 * math.pi)
        return self.fov / self.beams if full else self.fov / max(self.beams - 1, 1)


@dataclass(frozen=True)
class OdometrySpec:
    """
    How the robot's odometry errs (all 0: odometry is the true pose).

    Odometry integrates the measured velocity: the true one scaled by (1 + scale error) plus
    white noise drawn every simulation step, so its pose drifts from the truth. The planner
    gets odometry; success and collisions are judged on the truth.
    """

    v_scale: float = 0.0  # relative error of the measured forward speed (0.01: 1 % long)
    omega_scale: float = 0.0  # relative error of the measured yaw rate
    v_noise: float = 0.0  # [m/s] standard deviation of the forward-speed noise
    omega_noise: float = 0.0  # [rad/s] standard deviation of the yaw-rate noise

    @property
    def perfect(self) -> bool:
        """Return True when odometry is the true pose."""
        return not (self.v_scale or self.omega_scale or self.v_noise or self.omega_noise)


@dataclass(frozen=True)
class MotionSpec:
    """
    How a moving obstacle moves.

    kind:
      - 'bounce': constant velocity `speed` along `heading`, reflecting off walls and static
        obstacles (and other moving obstacles' bounding circles are ignored);
      - 'patrol': back and forth along `waypoints` (closed loop if `loop`) at `speed`;
      - 'random_walk': `speed` with a heading that changes at most `turn_rate` [rad/s],
        re-drawn from the world's random generator, bouncing off walls and obstacles;
      - 'keyframes': a closed periodic cubic spline through `keyframes` (t, x, y), t strictly
        increasing, the path repeating with period `period` (>= last t);
      - 'transit': once along `waypoints` at `speed` (a smooth curve through them when
        `smooth`), from `start_time` on; the obstacle is absent before it starts and after it
        arrives (it enters and leaves the arena);
      - 'social': a pedestrian of a crowd (social force model, `sim_world.crowd`) walking at
        the preferred speed `speed` through `waypoints`, avoiding the other pedestrians, the
        robot, walls and static obstacles; present from `start_time`, absent once it reaches
        its last waypoint unless `loop`;
      - 'static': does not move (a moving obstacle frozen for the static comparison).
    """

    kind: str = 'bounce'
    speed: float = 0.5  # [m/s]
    heading: float = 0.0  # [rad] initial direction of motion in the world frame
    waypoints: tuple[tuple[float, float], ...] = ()  # [m]
    loop: bool = True
    turn_rate: float = 0.5  # [rad/s] random walk bound
    keyframes: tuple[tuple[float, float, float], ...] = ()  # (t [s], x [m], y [m])
    period: float = 0.0  # [s]
    start_time: float = 0.0  # [s] transit / social: when it enters
    smooth: bool = False  # transit: a smooth curve through the waypoints, not a polyline


@dataclass(frozen=True, eq=False)
class DynamicObstacleSpec:
    """A moving obstacle: its shape in its own frame, where it starts and how it moves."""

    shape: Polygon  # [m] footprint around the local origin (0, 0)
    x: float  # [m] initial position of the local origin
    y: float  # [m]
    motion: MotionSpec = field(default_factory=MotionSpec)
    name: str = ''


@dataclass(frozen=True, eq=False)
class WorldSpec:
    """One concrete world: everything the simulator needs, nothing random left in it."""

    name: str
    category: str  # convex | concave | maze | narrow | mix | custom
    bounds: tuple[float, float, float, float]  # [m] (xmin, ymin, xmax, ymax), walled
    start: Pose2D
    goal: tuple[float, float]  # [m]
    goal_tolerance: float  # [m]
    time_limit: float  # [s]
    robot: RobotSpec
    lidar: LidarSpec
    static_obstacles: tuple[Polygon, ...]  # [m] world frame
    dynamic_obstacles: tuple[DynamicObstacleSpec, ...]
    seed: int = 0  # the seed this world was drawn with; also seeds sensor noise
    wall_thickness: float = 0.1  # [m] walls are drawn just outside `bounds`
    odometry: OdometrySpec = field(default_factory=OdometrySpec)
    control_rate: float = 0.0  # [Hz] commands and odometry per second; 0: the scan rate

    @property
    def control_period(self) -> float:
        """Seconds [s] between two control ticks of the closed loop."""
        return 1.0 / (self.control_rate if self.control_rate > 0.0 else self.lidar.rate)
