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
The one interface every planner implements: MLD and each baseline (docs/design.md, rule 4).

A planner is reset with a goal (and, for map-based planners only, the static map), then
stepped once per scan. `step` never raises: bad input gives a defined, safe `Decision`.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
import functools
import importlib
import importlib.util
import math

from mld_nav.footprint import check_polygon, enclosing_disc, FootprintError
from mld_nav.types import Decision, Goal, Pose2D, Scan, StaticMap, Twist2D

__all__ = ['RobotLimits', 'Planner', 'PLANNERS', 'make_planner', 'planner_names']


@dataclass(frozen=True)
class RobotLimits:
    """
    What every planner knows about the robot it drives (Nav2 parameter names in comments).

    The footprint is the square of `footprint_side` centred on base_link, unless
    `robot_radius` (> 0: a circle centred on base_link) or `footprint` (a polygon in
    base_link, Nav2's `footprint`, which may lie off centre) is given; `footprint` wins.
    `footprint_side` stays what a planner that models a square reads (the side of a square
    about the same size); `radius` holds the whole robot about base_link for every shape.
    `control_delay` is the configured time from sending a command to the base applying it
    (driver and controller latency, as the robot's configuration states it; a planner cannot
    tell it from odometry alone): MLD plans from the state the base reaches by then.
    """

    footprint_side: float = 0.3  # [m] square footprint side
    max_v: float = 2.0  # [m/s] max_vel_x
    min_v: float = 0.0  # [m/s] min_vel_x (<= 0)
    max_omega: float = 3.0  # [rad/s] max_vel_theta
    acc_v: float = 3.0  # [m/s^2] acc_lim_x
    acc_omega: float = 6.0  # [rad/s^2] acc_lim_theta
    control_period: float = 0.1  # [s] 1 / controller_frequency (the scan period)
    robot_radius: float = 0.0  # [m] robot_radius (> 0: a circular robot)
    footprint: tuple[tuple[float, float], ...] = ()  # [m] footprint polygon in base_link
    control_delay: float = 0.0  # [s] a command takes effect this long after it is sent

    def __post_init__(self) -> None:
        if not (math.isfinite(self.control_delay) and 0.0 <= self.control_delay <= 10.0):
            raise ValueError(f'control_delay must be in [0, 10] s, got {self.control_delay}')
        if self.footprint:
            pts = tuple((float(x), float(y)) for x, y in self.footprint)
            check_polygon(pts)
            object.__setattr__(self, 'footprint', pts)
        elif not (math.isfinite(self.robot_radius) and self.robot_radius >= 0.0):
            raise FootprintError(f'robot_radius must be >= 0, got {self.robot_radius}')

    @property
    def shape(self) -> str:
        """'polygon', 'circle' or 'square'."""
        if self.footprint:
            return 'polygon'
        return 'circle' if self.robot_radius > 0.0 else 'square'

    @property
    def polygon(self) -> tuple[tuple[float, float], ...]:
        """
        Return the footprint's vertices in base_link [m].

        The square's corners; () for a circle.
        """
        if self.footprint:
            return self.footprint
        if self.robot_radius > 0.0:
            return ()
        h = 0.5 * self.footprint_side
        return ((h, h), (h, -h), (-h, -h), (-h, h))

    @property
    def radius(self) -> float:
        """Radius [m] of the disc about base_link that holds the footprint (robot_radius)."""
        if self.footprint:
            return float(max(math.hypot(x, y) for x, y in self.footprint))
        if self.robot_radius > 0.0:
            return self.robot_radius
        return self.footprint_side * math.sqrt(0.5)

    @functools.cached_property
    def disc_centre(self) -> tuple[float, float]:
        """[m] Centre, in base_link, of the smallest disc `disc_radius` about the footprint."""
        return enclosing_disc(self.footprint)[:2] if self.footprint else (0.0, 0.0)

    @functools.cached_property
    def disc_radius(self) -> float:
        """[m] Radius of the disc about `disc_centre` that holds the footprint."""
        return enclosing_disc(self.footprint)[2] if self.footprint else self.radius


class Planner(abc.ABC):
    """A local planner: reset with a goal, then one `step` per scan."""

    name: str = 'planner'
    map_based: bool = False  # True for planners that need the static map (PRM, RRT, ...)

    @abc.abstractmethod
    def reset(self, goal: Goal, static_map: StaticMap | None = None) -> None:
        """Forget the previous run and aim for `goal`."""

    def sent(self, cmd: Twist2D, t: float) -> None:
        """
        Take note of the command the base was sent for the step at `t` [s].

        The node calls it after its run-time caps (`max_vel_x`, a slowdown, a stop on a blind
        scan); a planner that models its own commands takes that one instead of its own.
        """

    @abc.abstractmethod
    def step(self, scan: Scan, pose: Pose2D, velocity: Twist2D, t: float) -> Decision:
        """
        Decide the next command.

        Parameters
        ----------
        scan : Scan
            the latest laser scan (sensor frame, LaserScan conventions)
        pose : Pose2D
            the robot's pose in the odometry frame
        velocity : Twist2D
            the robot's measured velocity (odometry twist, robot frame)
        t : float
            time [s] of this step (sim or ROS time): the time of `pose`; the scan was taken at
            `scan.stamp`, earlier by the sensor's latency when it has one

        """


# name -> 'module:ClassName'; classes take (limits: RobotLimits, **params).
PLANNERS = {
    'mld': 'mld_nav.mld.planner:MLDPlanner',
    'mld_paper': 'mld_nav.mld.paper:PaperMLDPlanner',
    'bug2': 'mld_nav.baselines.bug2:Bug2Planner',
    'dwa': 'mld_nav.baselines.dwa:DWAPlanner',
    'vfh': 'mld_nav.baselines.vfh:VFHPlanner',
    'vo': 'mld_nav.baselines.vo:VOPlanner',
    'prm': 'mld_nav.sampling.prm:PRMPlanner',
    'rrt': 'mld_nav.sampling.rrt:RRTPlanner',
    'rbb': 'mld_nav.sampling.rbb:RBBPlanner',
    'gs': 'mld_nav.sampling.gs:GSPlanner',
}


def planner_names() -> list[str]:
    """Names of the planners whose module is present in this installation."""
    names = []
    for name, target in PLANNERS.items():
        module = target.split(':')[0]
        try:
            found = importlib.util.find_spec(module) is not None
        except ModuleNotFoundError:  # its parent package is absent
            found = False
        if found:
            names.append(name)
    return names


def make_planner(name: str, limits: RobotLimits, seed: int = 0, **params) -> Planner:
    """Build planner `name`; an unknown name raises ValueError listing the valid ones."""
    if name not in PLANNERS or name not in planner_names():
        raise ValueError(f'unknown planner {name!r}; valid: {", ".join(planner_names())}')
    module_name, cls_name = PLANNERS[name].split(':')
    cls = getattr(importlib.import_module(module_name), cls_name)
    return cls(limits, seed=seed, **params)
