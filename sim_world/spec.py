"""
Concrete world descriptions: what one run of the simulated world is made of.

A scenario file (`sim_world.scenario`) describes an *arbitrary environment*: a world plus a
randomisation block. `Scenario.instantiate(seed)` draws one concrete `WorldSpec` from it; the
`World` (`sim_world.world`) simulates a `WorldSpec`. Same file + same seed -> same `WorldSpec`
-> same run, bit for bit.

Units: metres, seconds, radians. The world frame is the odometry frame (REP-105 `odom`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from shapely.geometry import Polygon

from mld_nav.types import Pose2D

__all__ = ['RobotSpec', 'LidarSpec', 'MotionSpec', 'DynamicObstacleSpec', 'WorldSpec',
           'MOTION_KINDS']

MOTION_KINDS = ('bounce', 'patrol', 'random_walk', 'keyframes', 'static')


@dataclass(frozen=True)
class RobotSpec:
    """A square differential-drive robot (paper eqs. 1-8)."""

    side: float = 0.3  # [m] side of the square footprint
    max_v: float = 2.0  # [m/s] forward speed limit (max_vel_x)
    min_v: float = 0.0  # [m/s] reverse speed limit, <= 0 (min_vel_x)
    max_omega: float = 3.0  # [rad/s] yaw-rate limit (max_vel_theta)
    acc_v: float = 3.0  # [m/s^2] (acc_lim_x)
    acc_omega: float = 6.0  # [rad/s^2] (acc_lim_theta)
    wheel_separation: float = 0.26  # [m] L in eq. 6

    @property
    def circumradius(self) -> float:
        """Radius [m] of the circle that encloses the square footprint."""
        return self.side * math.sqrt(0.5)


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
    rate: float = 10.0  # [Hz] scans per second; also the control period of the closed loop
    mount: Pose2D = field(default_factory=Pose2D)  # sensor pose in the robot's base frame

    @property
    def angle_increment(self) -> float:
        """Angle [rad] between consecutive beams."""
        full = math.isclose(self.fov, 2.0 * math.pi)
        return self.fov / self.beams if full else self.fov / max(self.beams - 1, 1)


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
