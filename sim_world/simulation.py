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
The closed loop's clock: a `World` ticking at the control rate, with its scan schedule.

The base takes a command and reports odometry every control period (`WorldSpec.control_period`:
1 / `control_rate`, or the scan period when no control rate is set). The lidar takes a scan at
the first tick at or after each of its scan times (k / `lidar.rate`) and delivers it
`lidar.latency` seconds later, at the first tick at or after that; its stamp is the time it was
taken. `observe()` says what the robot knows at a tick: the newest scan delivered (and whether it
is new), and the odometry. The headless harness and the simulated-world node both drive a world
through this class, so the two paths see the same scans at the same ticks.

With the defaults (no control rate, no latency) every tick takes a scan and delivers it at once:
the loop is the lock-step scan -> command -> step of the paper's experiments.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math

from mld_nav.types import Pose2D, Scan, Twist2D
from sim_world.spec import WorldSpec
from sim_world.world import World

__all__ = ['Observation', 'Simulation', 'TICK_EPS']

TICK_EPS = 1e-9  # [s] a scheduled time this close to a tick happens at that tick


@dataclass(frozen=True, eq=False)
class Observation:
    """What the robot knows at one tick."""

    t: float  # [s] now
    scan: Scan | None  # the newest scan delivered by now (None before the first arrives)
    fresh: bool  # the scan arrived since the previous observation
    pose: Pose2D  # odometry, odom frame
    velocity: Twist2D  # odometry, robot frame


class Simulation:
    """A world, its control tick and its lidar's schedule (see the module docstring)."""

    def __init__(self, spec: WorldSpec) -> None:
        self.world = World(spec)
        self.period = spec.control_period  # [s] one tick
        self._scan_period = 1.0 / spec.lidar.rate  # [s]
        self._latency = spec.lidar.latency  # [s]
        self._next_scan = 0.0  # [s] when the next scan is due to be taken
        self._in_flight: deque[tuple[float, Scan]] = deque()  # (delivery time, scan)
        self._latest: Scan | None = None
        self._given: Scan | None = None

    def observe(self) -> Observation:
        """Take the scan due now, deliver those due now; what the robot knows at this tick."""
        w = self.world
        t = w.t
        if t >= self._next_scan - TICK_EPS:
            self._in_flight.append((t + self._latency, w.scan()))
            self._next_scan = (math.floor(t / self._scan_period + 1e-6) + 1) * self._scan_period
        while self._in_flight and self._in_flight[0][0] <= t + TICK_EPS:
            self._latest = self._in_flight.popleft()[1]
        fresh = self._latest is not None and self._latest is not self._given
        self._given = self._latest
        return Observation(t, self._latest, fresh, w.odometry_pose, w.odometry_velocity)

    def step(self, cmd: Twist2D) -> bool:
        """Send `cmd` to the base and advance one tick; True when the robot is in collision."""
        return self.world.step(cmd, self.period)
