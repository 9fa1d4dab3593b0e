# Copyright 2026 mld_nav maintainers  # noqa: A005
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

# (noqa A005 above: the public module name mld_nav.types shadows the standard library's
# "types" only as a submodule name; sim_world, msg_adapters and users import it by this name.)

"""
Core types shared by the planners, the simulated world and the adapters.

Small frozen dataclasses with units in comments (docs/design.md, rule 3); the two records a
planner makes by the dozen every step (TrackedObstacle, Candidate) are named tuples, as
immutable and about six times cheaper to make (as dataclasses they took 0.07 ms of MLD's
step). Nothing here imports ROS or any planner: the simulator produces `Scan` and `Pose2D`,
the planners consume them and answer with a `Decision`, and `msg_adapters` converts them to
and from ROS messages.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
import enum
import math
from typing import NamedTuple

import numpy as np

__all__ = [
    'Pose2D', 'Twist2D', 'Scan', 'Goal', 'Status', 'Decision', 'TrackedObstacle',
    'Candidate', 'DebugInfo', 'StaticMap', 'wrap_angle',
]


def wrap_angle(angle: float) -> float:
    """Wrap an angle [rad] to [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@dataclass(frozen=True)
class Pose2D:
    """A planar pose in a fixed frame (REP-103: x forward, y left, theta counter-clockwise)."""

    x: float = 0.0  # [m]
    y: float = 0.0  # [m]
    theta: float = 0.0  # [rad]

    def compose(self, other: Pose2D) -> Pose2D:
        """Return self * other: `other` expressed in self's frame, brought to the parent frame."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose2D(self.x + c * other.x - s * other.y,
                      self.y + s * other.x + c * other.y,
                      wrap_angle(self.theta + other.theta))

    def inverse(self) -> Pose2D:
        """Return the inverse transform."""
        c, s = math.cos(self.theta), math.sin(self.theta)
        return Pose2D(-c * self.x - s * self.y, s * self.x - c * self.y, wrap_angle(-self.theta))

    def distance_to(self, x: float, y: float) -> float:
        """Euclidean distance [m] from this pose's position to (x, y)."""
        return math.hypot(x - self.x, y - self.y)


@dataclass(frozen=True)
class Twist2D:
    """A differential-drive command or velocity in the robot's own frame."""

    v: float = 0.0  # [m/s] forward speed
    omega: float = 0.0  # [rad/s] yaw rate, counter-clockwise positive


@dataclass(frozen=True, eq=False)
class Scan:
    """
    One planar laser scan, with LaserScan conventions.

    Ranges are ordered counter-clockwise from `angle_min`; a beam with no return is +inf;
    NaN marks an invalid reading. Angles are in the sensor frame, which sits at `mount` in the
    robot's base frame (REP-105 `base_scan` relative to `base_link`).
    """

    ranges: np.ndarray  # [m] float64, shape (n,), read-only
    angle_min: float  # [rad]
    angle_increment: float  # [rad] may be negative for a scanner mounted upside down
    range_min: float  # [m]
    range_max: float  # [m]
    stamp: float = 0.0  # [s] acquisition time of the first beam
    mount: Pose2D = field(default_factory=Pose2D)  # sensor pose in the base frame

    def __post_init__(self) -> None:
        ranges = np.array(self.ranges, dtype=np.float64, copy=True).reshape(-1)
        ranges.setflags(write=False)
        object.__setattr__(self, 'ranges', ranges)

    @property
    def angles(self) -> np.ndarray:
        """Beam angles [rad] in the sensor frame, one per range."""
        return self.angle_min + self.angle_increment * np.arange(self.ranges.size)

    def __len__(self) -> int:
        return int(self.ranges.size)


@dataclass(frozen=True)
class Goal:
    """Where the robot must go, in the odometry frame."""

    x: float  # [m]
    y: float  # [m]
    tolerance: float = 0.2  # [m] xy_goal_tolerance


class Status(enum.Enum):
    """What a planner says about the run after a step."""

    RUNNING = 'running'
    REACHED = 'reached'
    FAILED = 'failed'


class TrackedObstacle(NamedTuple):
    """One obstacle as a planner perceives it, in the odometry frame."""

    id: int  # noqa: A003 - the track id, a public field that sim_world and the tests read
    x: float  # [m] centroid
    y: float  # [m]
    radius: float  # [m] radius of the enclosing circle of its points
    vx: float = 0.0  # [m/s] estimated velocity
    vy: float = 0.0  # [m/s]
    dynamic: bool = False  # classified as moving
    # predicted future centres (t [s] from now, x [m], y [m]) over the planner's horizon: of
    # the obstacle's body, which may lie behind the centroid of the side seen (MLD: docs/mld.md,
    # departure 23)
    predicted: tuple[tuple[float, float, float], ...] = ()


class Candidate(NamedTuple):
    """One candidate heading scored by a planner (paper eqs. 14-16)."""

    heading: float  # [rad] in the odometry frame
    admissible: bool
    score: float  # lower is better; +inf when not admissible
    reason: str = ''  # why it was rejected, when it was


@dataclass(frozen=True)
class DebugInfo:
    """What a planner thinks, for visualisation and for the recorder."""

    mode: str = ''  # behaviour in force, e.g. 'goal_seeking', 'priority', 'boundary_following'
    # tuples, or sequences built when first read (MLD: mld_nav.mld.debug.Deferred)
    tracks: Sequence[TrackedObstacle] = ()
    candidates: Sequence[Candidate] = ()
    chosen_heading: float | None = None  # [rad] in the odometry frame
    path: tuple[tuple[float, float], ...] = ()  # planned path (map-based planners) [m]
    extra: Sequence[tuple[str, float]] = ()  # named scalars (timings, counters)


@dataclass(frozen=True)
class Decision:
    """A planner's answer to one step: the command, the run's status and debug data."""

    cmd: Twist2D
    status: Status = Status.RUNNING
    reason: str = ''  # why it failed, or why it stopped
    debug: DebugInfo = field(default_factory=DebugInfo)

    @staticmethod
    def stop(status: Status, reason: str, debug: DebugInfo | None = None) -> Decision:
        """Return a zero-velocity decision with the given status and reason."""
        return Decision(Twist2D(0.0, 0.0), status, reason, debug or DebugInfo())


@dataclass(frozen=True, eq=False)
class StaticMap:
    """
    The static obstacles known before the run, for map-based planners only.

    `obstacles` are shapely geometries (polygons) in the odometry frame; `bounds` is the walled
    rectangle (xmin, ymin, xmax, ymax) [m].
    """

    bounds: tuple[float, float, float, float]
    obstacles: tuple  # tuple[shapely.geometry.base.BaseGeometry, ...]
