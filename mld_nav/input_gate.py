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
What the planner node does with a scan or an odometry message before a planner sees it.

ROS-free, so that the node, the replay and the tests share one set of rules.

Stamps are judged against the node's clock (`now`: sim time with `use_sim_time`) with one
tolerance (the node's `stamp_tolerance`), and against the last message used:

| stamp                                         | scan                | odometry            |
|-----------------------------------------------|---------------------|---------------------|
| 0 while the clock is past the tolerance       | used, timed by its arrival; logged once  |
| more than the tolerance ahead of the clock    | dropped             | dropped             |
| more than the tolerance behind the clock      | dropped (stale)     | dropped (stale)     |
| equal to the last one used                    | dropped (duplicate) | dropped (duplicate) |
| earlier than the last one used                | dropped             | dropped             |
| the clock itself went back by the tolerance   | everything reset (the planner too), logged  |

Dropped messages are logged (throttled) by the node and do not feed its watchdog: the watchdog
counts from the last message *used*, so data that arrives but cannot be used stops the robot.
An odometry pose farther from the last one than `max_v` allows (plus `jump_allowance`) is used,
but resets the planner's run (tracks, memory): an odometry reset or a teleport.

Scans: `coverage` sorts a converted scan's beams into returns (finite, in range), free (+inf:
nothing within range, REP-117) and unknown (NaN: invalid, below range_min, beyond range_max).
A scan with no return and no free beam is blind: the node stops (zero Twist) and says why. A
scan whose known share is below `min_known` slows the command in proportion (`speed_factor`).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from mld_nav.types import Pose2D, Scan, Twist2D
import numpy as np

__all__ = ['GateConfig', 'Verdict', 'Coverage', 'InputGate', 'coverage', 'speed_factor',
           'blind_reason', 'scaled']


@dataclass(frozen=True)
class GateConfig:
    """The gate's limits."""

    tolerance: float = 0.5  # [s] how far a stamp may lead or trail the clock
    max_v: float = 2.0  # [m/s] the robot's top speed, for odometry jumps
    jump_allowance: float = 0.5  # [m] odometry may move this much beyond max_v * dt
    min_known: float = 0.5  # share of known beams below which the speed is scaled down


@dataclass(frozen=True)
class Verdict:
    """What to do with one message: use it (at `stamp`) or drop it; `kind` says why."""

    use: bool
    stamp: float = math.nan  # [s] the stamp to plan with
    kind: str = ''  # '' | 'unstamped' | 'jump' (used) | 'future' | 'stale' | 'duplicate' | ...
    reason: str = ''  # one line for the log
    reset: bool = False  # the planner must forget its run before using this message


@dataclass(frozen=True)
class Coverage:
    """How a scan's beams split into returns, free beams (+inf) and unknown ones."""

    beams: int
    returns: int  # finite, within [range_min, range_max]
    free: int  # +inf: nothing within range_max

    @property
    def unknown(self) -> int:
        """NaN, or finite outside [range_min, range_max]."""
        return self.beams - self.returns - self.free

    @property
    def known_fraction(self) -> float:
        """Share of the beams that say something (a return or free space)."""
        return (self.returns + self.free) / self.beams if self.beams else 0.0

    @property
    def blind(self) -> bool:
        """No beam is a return or free space."""
        return self.returns + self.free == 0


def coverage(scan: Scan) -> Coverage:
    """Count a scan's returns, free beams and (by difference) unknown beams."""
    r = np.asarray(scan.ranges, dtype=float)
    with np.errstate(invalid='ignore'):
        returns = np.isfinite(r) & (r >= scan.range_min) & (r <= scan.range_max)
    return Coverage(int(r.size), int(np.count_nonzero(returns)),
                    int(np.count_nonzero(np.isposinf(r))))


def speed_factor(cov: Coverage, min_known: float) -> float:
    """0 for a blind scan; below `min_known` known, the share of it (1 otherwise)."""
    if cov.blind:
        return 0.0
    if min_known <= 0.0 or cov.known_fraction >= min_known:
        return 1.0
    return cov.known_fraction / min_known


def blind_reason(cov: Coverage) -> str:
    """Return the status reason for a blind scan."""
    return (f'blind scan: none of its {cov.beams} beams is a return or +inf '
            '(NaN, below range_min or beyond range_max)')


def scaled(cmd: Twist2D, factor: float) -> Twist2D:
    """Return the command slowed by `factor` (the same path, at a fraction of the speed)."""
    return cmd if factor >= 1.0 else Twist2D(cmd.v * factor, cmd.omega * factor)


class InputGate:
    """The stamp rules of the module docstring, with the state they need."""

    def __init__(self, config: GateConfig) -> None:
        self.config = config
        self.used_at: dict[str, float] = {}  # 'scan' / 'odom' -> clock [s] of the last use
        self.unstamped: set[str] = set()  # streams found with zero stamps (logged once)
        self._now: float | None = None
        self._last_scan = -math.inf  # [s] stamp of the last scan stepped on
        self._last_odom: tuple[Pose2D, float] | None = None  # pose and stamp last used

    def reset(self, now: float) -> None:
        """Forget every stamp and pose (the clock went back to `now`); the watchdog waits anew."""
        self.used_at = {k: now for k in self.used_at}
        self._now = now
        self._last_scan = -math.inf
        self._last_odom = None

    def clock(self, now: float) -> bool:
        """Note the clock; True when it went back by more than the tolerance (state reset)."""
        back = self._now is not None and now < self._now - self.config.tolerance
        if back:
            self.reset(now)
        self._now = now if self._now is None else max(self._now, now)
        return back

    def new_goal(self) -> None:
        """Take a new goal: the last scan may be planned again."""
        self._last_scan = -math.inf

    def _stamp(self, what: str, stamp: float, now: float, last: float) -> Verdict:
        tol = self.config.tolerance
        kind = ''
        if stamp == 0.0 and abs(now) > tol:
            stamp, kind = now, 'unstamped'
            self.unstamped.add(what)
        elif stamp > now + tol:
            return Verdict(False, stamp, 'future',
                           f'{what} stamped {stamp - now:.3f} s ahead of the clock')
        elif stamp < now - tol:
            return Verdict(False, stamp, 'stale', f'{what} stamped {now - stamp:.3f} s before '
                           'the clock (late data, or a clock that differs: use_sim_time?)')
        if stamp == last:
            return Verdict(False, stamp, 'duplicate', f'{what} stamp {stamp:.9f} seen already')
        if stamp < last:
            return Verdict(False, stamp, 'out_of_order',
                           f'{what} stamped {last - stamp:.3f} s before the last one used')
        return Verdict(True, stamp, kind)

    def scan(self, stamp: float, now: float) -> Verdict:
        """Judge a scan's stamp [s] at clock `now` [s]; a used scan feeds the watchdog."""
        v = self._stamp('scan', stamp, now, self._last_scan)
        if v.use:
            self.used_at['scan'] = now
        return v

    def stepped(self, stamp: float) -> None:
        """Note that the planner stepped on the scan of `stamp`: later scans must be newer."""
        self._last_scan = stamp

    def odom(self, pose: Pose2D, stamp: float, now: float) -> Verdict:
        """Judge an odometry message; a jump of the pose is used, with `reset`."""
        last = self._last_odom
        v = self._stamp('odometry', stamp, now, last[1] if last else -math.inf)
        if not v.use:
            return v
        self.used_at['odom'] = now
        self._last_odom = (pose, v.stamp)
        if last is not None:
            moved = math.hypot(pose.x - last[0].x, pose.y - last[0].y)
            reach = self.config.max_v * (v.stamp - last[1]) * 1.5 + self.config.jump_allowance
            if not moved <= reach:
                return Verdict(True, v.stamp, 'jump', f'odometry jumped {moved:.3f} m in '
                               f'{v.stamp - last[1]:.3f} s (at most {reach:.3f} m expected)',
                               reset=True)
        return v

    def age(self, now: float) -> float:
        """Clock time [s] since the older of the last used scan and odometry (inf if none)."""
        if len(self.used_at) < 2:
            return math.inf
        return now - min(self.used_at.values())
