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
The planner node's input rules in one place.

Stamps, drops, restarts and blind scans, with their logs (the rules themselves are
`mld_nav.input_gate`'s; docs/ros.md, "Safe behaviours").

`NodeInputs` is given the node's logger (anything with `info` / `warning` taking
`throttle_duration_sec`, as rclpy's); it imports no ROS.
"""

from __future__ import annotations

from collections import Counter, deque
import dataclasses

from mld_nav.input_gate import (blind_reason, Coverage, coverage, GateConfig, InputGate, scaled,
                                speed_factor, Verdict)
from mld_nav.types import Pose2D, Scan, Twist2D

__all__ = ['NodeInputs']

THROTTLE = 2.0  # [s] between two logs of dropped input


class NodeInputs:
    """Judge scans and odometry for the planner node; count and log what is dropped."""

    def __init__(self, cfg, logger) -> None:
        self.cfg = cfg
        self.log = logger
        self.gate = InputGate(GateConfig(tolerance=cfg.stamp_tolerance, max_v=cfg.limits.max_v,
                                         min_known=cfg.min_known_fraction))
        self.dropped: Counter[str] = Counter()  # '<stream>_<kind>' -> messages
        self.restarts = 0  # odometry jumps and clock jumps back
        self.arrived = False  # a scan or odometry message arrived (used or not)
        self.last_drop = ''  # reason of the last drop, for the watchdog's log
        self._goal_keys: deque = deque(maxlen=16)
        self._unstamped_logged: set[str] = set()

    def _admit(self, what: str, v: Verdict) -> bool:
        self.arrived = True
        if v.kind == 'unstamped' and what not in self._unstamped_logged:
            self.log.warning(f'{what} messages have zero stamps: timed by their arrival')
            self._unstamped_logged.add(what)
        if v.use:
            return True
        self.dropped[f'{what}_{v.kind}'] += 1
        self.last_drop = v.reason
        self.log.warning(f'dropped: {v.reason}', throttle_duration_sec=THROTTLE)
        return False

    def clock(self, now: float) -> str:
        """Return the clock's reading; a reason when it went back (the planner must start over)."""
        return 'the clock went back' if self.gate.clock(now) else ''

    def scan(self, scan: Scan, now: float) -> Scan | None:
        """Return the scan to plan with (re-stamped when unstamped), or None when it is dropped."""
        v = self.gate.scan(scan.stamp, now)
        if not self._admit('scan', v):
            return None
        return scan if v.stamp == scan.stamp else dataclasses.replace(scan, stamp=v.stamp)

    def odom(self, pose: Pose2D, stamp: float, now: float) -> Verdict:
        """Return the verdict on an odometry message (`reset`: the planner must start over)."""
        v = self.gate.odom(pose, stamp, now)
        self._admit('odometry', v)
        return v

    def restarted(self, why: str) -> None:
        """Log a restart of the planner's run (odometry jump, clock back)."""
        self.restarts += 1
        self.log.warning(f'{why}: the planner starts over (same goal); zero Twist',
                         throttle_duration_sec=1.0)

    def new_goal(self, info: dict | None) -> bool:
        """
        Return False for a goal already received (a reliable publisher reaches both subscriptions).

        The key is the DDS source timestamp and sequence number of the message.
        """
        info = info or {}
        key = (info.get('source_timestamp'), info.get('publication_sequence_number'))
        if None not in key:
            if key in self._goal_keys:
                return False
            self._goal_keys.append(key)
        self.gate.new_goal()
        return True

    def pairs(self, scan: Scan, odom_t: float) -> bool:
        """Tell whether the odometry of stamp `odom_t` may go with the scan (else it waits)."""
        lag = 1e-6 if self.cfg.sync_odom else self.cfg.stamp_tolerance
        return odom_t >= scan.stamp - lag

    def stale(self, now: float) -> float:
        """Seconds since the older stream was last used, when beyond the watchdog (else 0)."""
        age = self.gate.age(now)
        return age if age > self.cfg.watchdog_timeout else 0.0

    def coverage(self, scan: Scan) -> tuple[Coverage, float]:
        """Return the scan's beam coverage and the speed factor it allows (0: blind)."""
        cov = coverage(scan)
        factor = speed_factor(cov, self.cfg.min_known_fraction)
        if cov.blind:
            self.dropped['scan_blind'] += 1
            self.log.warning(f'{blind_reason(cov)}: zero Twist', throttle_duration_sec=THROTTLE)
        elif factor < 1.0:
            self.log.warning(f'{cov.unknown} of {cov.beams} beams unknown: speed scaled to '
                             f'{factor:.0%}', throttle_duration_sec=THROTTLE)
        return cov, factor

    @staticmethod
    def slowed(cmd: Twist2D, reason: str, cov: Coverage, factor: float) -> tuple[Twist2D, str]:
        """Return the command and status reason for a scan that allows `factor` of the speed."""
        if factor >= 1.0:
            return cmd, reason
        note = f'slowed to {factor:.0%}: {cov.unknown} of {cov.beams} beams unknown'
        return scaled(cmd, factor), f'{reason}; {note}' if reason else note
