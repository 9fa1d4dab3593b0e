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
Matching recorded messages to planner steps, in a single streaming pass.

Rules (docs/replay.md):
- a scan is stepped at its header stamp; a scan whose stamp is not later than the previous
  accepted scan's is dropped and counted ('duplicate' when equal, 'out_of_order' when earlier);
  the same holds for odometry;
- each scan gets the odometry sample nearest in time at or before its stamp (so in a lock-step
  bag, the odometry of the same stamp). A scan waits until an odometry sample at or after its
  stamp has been read, or until the log time has moved `lookahead` past it; a scan with no
  odometry at or before it is dropped and counted ('no_odom');
- the recorded command of a scan is the last /cmd_vel logged in [its log time, the next scan's
  log time): the command the running planner answered it with.

Memory is bounded: only the messages inside the look-ahead window are held.
"""

from __future__ import annotations

import bisect
from collections import Counter, deque
from dataclasses import dataclass

from mld_nav.types import Pose2D, Scan, Twist2D

__all__ = ['OdomSample', 'PairedScan', 'ScanOdomPairer', 'CommandWindows', 'LOOKAHEAD_NS']

LOOKAHEAD_NS = 1_000_000_000  # [ns] how long a scan may wait for its odometry (log time)


@dataclass(frozen=True)
class OdomSample:
    """One odometry message as core types."""

    stamp_ns: int  # [ns] header stamp
    pose: Pose2D
    velocity: Twist2D


@dataclass(frozen=True)
class PairedScan:
    """A scan ready to step: the scan, its odometry, and where it was in the bag."""

    scan: Scan
    scan_ns: int  # [ns] header stamp: the planner's t
    log_ns: int  # [ns] log time of the scan
    odom: OdomSample


class ScanOdomPairer:
    """Pair scans with the odometry at or before their stamp; see the module rules."""

    def __init__(self, lookahead_ns: int = LOOKAHEAD_NS) -> None:
        self.lookahead_ns = lookahead_ns
        self.dropped: Counter = Counter()  # 'scan_duplicate', 'odom_out_of_order', ...
        self._odom: list[OdomSample] = []
        self._odom_ns: list[int] = []
        self._pending: deque[tuple[int, int, Scan]] = deque()  # (stamp, log, scan)
        self._last_scan_ns: int | None = None

    def add_odom(self, sample: OdomSample, log_ns: int) -> list[PairedScan]:
        """Take one odometry sample; return the scans it makes ready."""
        if self._odom_ns and sample.stamp_ns <= self._odom_ns[-1]:
            kind = 'duplicate' if sample.stamp_ns == self._odom_ns[-1] else 'out_of_order'
            self.dropped[f'odom_{kind}'] += 1
            return self._expire(log_ns)
        self._odom.append(sample)
        self._odom_ns.append(sample.stamp_ns)
        return self._release(log_ns)

    def accepts_scan(self, stamp_ns: int) -> bool:
        """Return True when a scan at `stamp_ns` is later than the last accepted one."""
        return self._last_scan_ns is None or stamp_ns > self._last_scan_ns

    def add_scan(self, scan: Scan, stamp_ns: int, log_ns: int) -> list[PairedScan]:
        """Take one scan; return the scans now ready (possibly this one)."""
        if not self.accepts_scan(stamp_ns):
            kind = 'duplicate' if stamp_ns == self._last_scan_ns else 'out_of_order'
            self.dropped[f'scan_{kind}'] += 1
            return self._expire(log_ns)
        self._last_scan_ns = stamp_ns
        self._pending.append((stamp_ns, log_ns, scan))
        return self._release(log_ns)

    def tick(self, log_ns: int) -> list[PairedScan]:
        """Any other message: time has moved on, release the scans that waited too long."""
        return self._expire(log_ns)

    def flush(self) -> list[PairedScan]:
        """End of the bag: pair every waiting scan with what there is."""
        out = []
        while self._pending:
            out.extend(self._pair(*self._pending.popleft()))
        return out

    def _release(self, log_ns: int) -> list[PairedScan]:
        out = []
        newest = self._odom_ns[-1] if self._odom_ns else None
        while self._pending and newest is not None and newest >= self._pending[0][0]:
            out.extend(self._pair(*self._pending.popleft()))
        return out + self._expire(log_ns)

    def _expire(self, log_ns: int) -> list[PairedScan]:
        out = []
        while self._pending and log_ns - self._pending[0][1] > self.lookahead_ns:
            out.extend(self._pair(*self._pending.popleft()))
        return out

    def _pair(self, stamp_ns: int, log_ns: int, scan: Scan) -> list[PairedScan]:
        i = bisect.bisect_right(self._odom_ns, stamp_ns) - 1
        if i < 0:
            self.dropped['scan_no_odom'] += 1
            return []
        odom = self._odom[i]
        # later scans have later stamps: samples before i are never needed again
        del self._odom[:i]
        del self._odom_ns[:i]
        return [PairedScan(scan, stamp_ns, log_ns, odom)]


class CommandWindows:
    """The recorded /cmd_vel for each scan: the last one logged before the next scan."""

    def __init__(self) -> None:
        self._cmds: deque[tuple[int, Twist2D]] = deque()  # (log_ns, cmd)
        self._open: deque[int] = deque()  # log times of scans whose window is open

    def add_cmd(self, cmd: Twist2D, log_ns: int) -> None:
        """Take one recorded command."""
        self._cmds.append((log_ns, cmd))

    def add_scan(self, log_ns: int) -> list[tuple[int, Twist2D | None]]:
        """Take a scan logged at `log_ns`: it closes the window of the previous one, returned."""
        closed = self._close(log_ns) if self._open else []
        self._open.append(log_ns)
        return closed

    def flush(self) -> list[tuple[int, Twist2D | None]]:
        """End of the bag: close the last window."""
        return self._close(None) if self._open else []

    def _close(self, end_ns: int | None) -> list[tuple[int, Twist2D | None]]:
        start = self._open.popleft()
        chosen = None
        while self._cmds and (end_ns is None or self._cmds[0][0] < end_ns):
            t, cmd = self._cmds.popleft()
            if t >= start:
                chosen = cmd
        return [(start, chosen)]
