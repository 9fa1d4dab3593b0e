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
The run metrics of a recorded bag, from its /odom, by the recorder's rules.

The samples go through `mld_nav.recording.RunRecorder`, the recorder node's own bookkeeping,
so a bag gets the numbers the recorder would have written: the run ends at the first
collision, arrival within the goal tolerance, timeout (with a time limit) or stuck, in the
harness's order, and `mld_nav.metrics.compute_metrics` computes the metrics. A bag that ends
before any of these gives reason 'bag_end'; without a goal, success is unknown.

Clearance and contact at each odometry sample: from the simulator's ground truth
(/sim/safety) when the bag has it; otherwise from the scan nearest at or before the sample
(distance from the square footprint to the nearest valid return; contact when <= 0); +inf and
no contact when the bag has neither. Samples are kept in compact arrays while streaming.
"""

from __future__ import annotations

from array import array
import math

from mld_nav.metrics import RunMetrics
from mld_nav.types import Goal, Pose2D, Scan, Twist2D
import numpy as np

__all__ = ['scan_clearance', 'RunTrace', 'metrics_from_bag', 'first_goal', 'feed_trace',
           'message_stamp']

ODOM_FIELDS = ('t', 'x', 'y', 'theta', 'v', 'omega')


def scan_clearance(scan: Scan, footprint_side: float) -> float:
    """Distance [m] from the square footprint (centred on the base) to the nearest return."""
    r = scan.ranges
    valid = np.isfinite(r) & (r >= scan.range_min) & (r < scan.range_max)
    if not np.any(valid):
        return math.inf
    a = scan.angles[valid] + scan.mount.theta
    rv = r[valid]
    px = scan.mount.x + rv * np.cos(a)
    py = scan.mount.y + rv * np.sin(a)
    half = 0.5 * footprint_side
    d = np.hypot(np.maximum(np.abs(px) - half, 0.0), np.maximum(np.abs(py) - half, 0.0))
    return float(np.min(d))


class _Series:
    """Increasing-time samples (t [s], values...) in arrays of doubles."""

    def __init__(self, names: tuple[str, ...]) -> None:
        self.cols = {k: array('d') for k in names}
        self.t = self.cols[names[0]]

    def add(self, *values: float) -> None:
        if self.t and values[0] <= self.t[-1]:
            return  # a repeated or late stamp: the first one counts
        for col, value in zip(self.cols.values(), values):
            col.append(float(value))

    def np(self, name: str) -> np.ndarray:
        return np.frombuffer(self.cols[name], dtype=float) if self.t else np.zeros(0)

    def at_or_before(self, t: np.ndarray, name: str, default: float) -> np.ndarray:
        """Value of `name` of the latest sample at or before each time of `t`."""
        if not self.t:
            return np.full(t.size, default)
        i = np.searchsorted(self.np('t'), t, side='right') - 1
        return np.where(i >= 0, self.np(name)[np.maximum(i, 0)], default)


class RunTrace:
    """Odometry, scan clearance and ground-truth samples of a run (8 bytes a value)."""

    def __init__(self, footprint_side: float) -> None:
        self.footprint_side = footprint_side
        self.odom = _Series(ODOM_FIELDS)
        self.scan = _Series(('t', 'clearance'))
        self.safety = _Series(('t', 'clearance', 'collision'))

    def add_odom(self, stamp_ns: int, pose: Pose2D, velocity: Twist2D) -> None:
        """One odometry sample."""
        self.odom.add(stamp_ns * 1e-9, pose.x, pose.y, pose.theta, velocity.v, velocity.omega)

    def add_scan(self, stamp_ns: int, scan: Scan) -> None:
        """One scan, reduced to its clearance."""
        self.scan.add(stamp_ns * 1e-9, scan_clearance(scan, self.footprint_side))

    def add_safety(self, t: float, clearance: float, collision: bool) -> None:
        """One ground-truth sample of the simulator (its t [s] rounded to the ns, as stamps)."""
        self.safety.add(round(t * 1e9) * 1e-9, clearance, 1.0 if collision else 0.0)

    def __len__(self) -> int:
        return len(self.odom.t)

    def safety_at_odom(self) -> tuple[np.ndarray, np.ndarray]:
        """(clearance [m], contact) at each odometry sample (module docstring)."""
        t = self.odom.np('t')
        if self.safety.t:
            return (self.safety.at_or_before(t, 'clearance', math.inf),
                    self.safety.at_or_before(t, 'collision', 0.0) > 0.5)
        clear = self.scan.at_or_before(t, 'clearance', math.inf)
        return clear, clear <= 0.0

    def metrics(self, goal: Goal | None, *, time_limit: float = math.inf,
                step_stamps=(), step_times=(), **labels) -> RunMetrics:
        """
        Return the run's metrics by the recorder's rules.

        Step stamps [ns] and times [s] pair up.
        """
        from mld_nav.recording import RunRecorder
        rec = RunRecorder(time_limit=time_limit, goal=goal, labels=labels)
        clear, contact = self.safety_at_odom()
        cols = [self.odom.np(k) for k in ODOM_FIELDS]
        for i in range(len(self)):
            t, x, y, theta, v, omega = (float(c[i]) for c in cols)
            if rec.add_sample(t, Pose2D(x, y, theta), Twist2D(v, omega), float(clear[i]),
                              bool(contact[i])) is not None:
                break
        rec.stop('bag_end' if goal is not None else 'no_goal')
        # the steps of the run only (the recorder keeps those too): bounded by the run
        t_end = rec.traj.t[-1] if rec.traj.t else -math.inf
        rec.step_times = {int(ns): float(s) for ns, s in zip(step_stamps, step_times)
                          if ns * 1e-9 <= t_end + 1e-6}
        return rec.metrics()


def first_goal(reader, tolerance: float = 0.2) -> Goal | None:
    """Return the first valid goal recorded on the bag's goal topic (PoseStamped), or None."""
    from msg_adapters.errors import AdapterError
    from msg_adapters.rosbags_adapters import goal_from_rosbags
    if 'goal' not in reader.roles:
        return None
    for m in reader.messages(roles=('goal',)):
        try:
            return goal_from_rosbags(m.msg, tolerance)
        except AdapterError:
            continue
    return None


def message_stamp(m, use_log_time: bool = False) -> int:
    """Return the time [ns] of a stamped message: its header stamp, or its log time if asked."""
    from msg_adapters.rosbags_adapters import stamp_to_ns
    return m.log_ns if use_log_time else stamp_to_ns(m.msg.header.stamp)


def feed_trace(trace: RunTrace, m, use_log_time: bool = False) -> None:
    """Put one decoded bag message into `trace` (AdapterError for an invalid one)."""
    from msg_adapters.rosbags_adapters import (odometry_from_rosbags, safety_from_rosbags,
                                               scan_from_rosbags)
    if m.role == 'safety':
        trace.add_safety(*safety_from_rosbags(m.msg))
        return
    stamp = message_stamp(m, use_log_time)
    if m.role == 'odom':
        trace.add_odom(stamp, *odometry_from_rosbags(m.msg))
    elif m.role == 'scan':
        trace.add_scan(stamp, scan_from_rosbags(m.msg, stamp))


def metrics_from_bag(path, *, topics=None, goal: Goal | None = None,
                     goal_tolerance: float = 0.2, footprint_side: float = 0.3,
                     time_limit: float = math.inf, use_scan: bool = True,
                     use_log_time: bool = False, recover: bool = False,
                     **labels) -> RunMetrics:
    """
    Return the recorder's metrics from a bag's /odom (clearance from /sim/safety or /scan).

    `goal` defaults to the first message on the goal topic; invalid messages are skipped
    (as the replay skips them). `use_log_time` times messages by the bag's log time instead
    of their header stamps (for drivers that leave stamps at zero); `recover` reads a
    truncated MCAP file up to its last complete record.
    """
    from mld_nav.replay.reader import BagReader
    from msg_adapters.errors import AdapterError
    trace = RunTrace(footprint_side)
    with BagReader(path, topics, required=('odom',), recover=recover) as reader:
        goal = goal or first_goal(reader, goal_tolerance)
        roles = ('odom', 'safety', 'scan') if use_scan else ('odom', 'safety')
        for m in reader.messages(roles=roles):
            try:
                feed_trace(trace, m, use_log_time)
            except AdapterError:
                continue
    return trace.metrics(goal, time_limit=time_limit, **labels)
