"""
The one interface every planner implements: MLD and each baseline (DESIGN.md, rule 4).

A planner is reset with a goal (and, for map-based planners only, the static map), then
stepped once per scan. `step` never raises: bad input gives a defined, safe `Decision`.
"""

from __future__ import annotations

import abc
import importlib
import importlib.util
import math
from dataclasses import dataclass

from mld_nav.types import Decision, Goal, Pose2D, Scan, StaticMap, Twist2D

__all__ = ['RobotLimits', 'Planner', 'PLANNERS', 'make_planner', 'planner_names']


@dataclass(frozen=True)
class RobotLimits:
    """What every planner knows about the robot it drives (Nav2 parameter names in comments)."""

    footprint_side: float = 0.3  # [m] square footprint side
    max_v: float = 2.0  # [m/s] max_vel_x
    min_v: float = 0.0  # [m/s] min_vel_x (<= 0)
    max_omega: float = 3.0  # [rad/s] max_vel_theta
    acc_v: float = 3.0  # [m/s^2] acc_lim_x
    acc_omega: float = 6.0  # [rad/s^2] acc_lim_theta
    control_period: float = 0.1  # [s] 1 / controller_frequency (the scan period)

    @property
    def radius(self) -> float:
        """Circumradius [m] of the footprint (robot_radius)."""
        return self.footprint_side * math.sqrt(0.5)


class Planner(abc.ABC):
    """A local planner: reset with a goal, then one `step` per scan."""

    name: str = 'planner'
    map_based: bool = False  # True for planners that need the static map (PRM, RRT, ...)

    @abc.abstractmethod
    def reset(self, goal: Goal, static_map: StaticMap | None = None) -> None:
        """Forget the previous run and aim for `goal`."""

    @abc.abstractmethod
    def step(self, scan: Scan, pose: Pose2D, velocity: Twist2D, t: float) -> Decision:
        """
        Decide the next command.

        Parameters
        ----------
        scan : the latest laser scan (sensor frame, LaserScan conventions)
        pose : the robot's pose in the odometry frame
        velocity : the robot's measured velocity (odometry twist, robot frame)
        t : time [s] of this step (sim or ROS time)

        """


# name -> 'module:ClassName'; classes take (limits: RobotLimits, **params).
PLANNERS = {
    'mld': 'mld_nav.mld.planner:MLDPlanner',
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
