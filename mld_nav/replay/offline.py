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
Offline evaluation: a planner stepped over a bag's recorded scans and odometry, no DDS.

One streaming pass over the bag. Each scan is paired with its odometry (`pairing`), the
planner steps at the scan's header stamp, and the step is compared with the command the
running planner recorded on /cmd_vel. Sinks (`outputs`) see every message and every step, so
CSV and annotated bag are written as the replay goes. Steps continue after the planner reports
'reached' or 'failed': the recording goes on, and so does the evaluation.
"""

from __future__ import annotations

from array import array
from collections import deque
from dataclasses import dataclass, field
import math
import time

from mld_nav.input_gate import blind_reason, coverage, scaled, speed_factor
from mld_nav.metrics import RunMetrics
from mld_nav.planner_base import Planner, RobotLimits
from mld_nav.replay.bag_metrics import feed_trace, first_goal, message_stamp, RunTrace
from mld_nav.replay.errors import ReplayError
from mld_nav.replay.integrity import check_bag
from mld_nav.replay.pairing import (CommandWindows, LOOKAHEAD_NS, OdomSample, PairedScan,
                                    ScanOdomPairer)
from mld_nav.replay.planners import build_planner
from mld_nav.replay.reader import BagMessage, BagReader, resolve_bag_path, TopicNames
from mld_nav.types import Decision, Goal, Pose2D, Scan, Status, Twist2D
from msg_adapters.errors import AdapterError
from msg_adapters.rosbags_adapters import (odometry_from_rosbags, scan_from_rosbags,
                                           twist_from_rosbags)
import numpy as np

__all__ = ['ReplayConfig', 'StepRecord', 'ReplayResult', 'replay_bag', 'build_planner',
           'published_command', 'AGREE_V', 'AGREE_OMEGA']

AGREE_V = 0.01  # [m/s] a replayed command agrees with the recorded one within this ...
AGREE_OMEGA = 0.01  # [rad/s] ... and this


@dataclass(frozen=True)
class ReplayConfig:
    """What to replay and how."""

    planner: str = 'mld'
    planner_params: dict = field(default_factory=dict)
    seed: int = 0
    limits: RobotLimits = field(default_factory=RobotLimits)
    goal: Goal | None = None  # None: the first message on the goal topic
    goal_tolerance: float = 0.2  # [m] for a goal read from the bag
    time_limit: float = math.inf  # [s] for the recorded run's metrics (timeout)
    topics: TopicNames = field(default_factory=TopicNames)
    scan_mount: Pose2D = field(default_factory=Pose2D)  # sensor pose in the base frame
    lookahead_ns: int = LOOKAHEAD_NS  # [ns] see pairing
    copy_all: bool = False  # stream every topic to the sinks (for the annotated bag)
    use_log_time: bool = False  # time scans and odometry by log time, not header stamps
    recover: bool = False  # read a truncated MCAP up to its last complete record
    min_known_fraction: float = 0.5  # the planner node's: fewer known beams slow the command


@dataclass(frozen=True)
class StepRecord:
    """One planner step of the replay."""

    index: int
    t: float  # [s] scan header stamp, the planner's t
    scan_ns: int  # [ns]
    log_ns: int  # [ns] log time of the scan
    odom_t: float  # [s] stamp of the paired odometry
    pose: Pose2D
    velocity: Twist2D
    decision: Decision
    step_time: float  # [s] wall-clock time of planner.step
    recorded: Twist2D | None  # the recorded /cmd_vel for this scan, when there is one
    command: Twist2D = Twist2D()  # what the planner node would publish (published_command)
    scan: Scan | None = None  # the scan stepped on


@dataclass
class Divergence:
    """How the replayed commands differ from the recorded ones (streaming sums)."""

    n: int = 0
    agree: int = 0
    sum_dv: float = 0.0
    sum_dw: float = 0.0
    sq_dv: float = 0.0
    sq_dw: float = 0.0
    max_dv: float = 0.0
    max_dw: float = 0.0

    def add(self, cmd: Twist2D, rec: Twist2D) -> None:
        """Take one pair of commands."""
        dv, dw = abs(cmd.v - rec.v), abs(cmd.omega - rec.omega)
        self.n += 1
        self.agree += int(dv <= AGREE_V and dw <= AGREE_OMEGA)
        self.sum_dv, self.sum_dw = self.sum_dv + dv, self.sum_dw + dw
        self.sq_dv, self.sq_dw = self.sq_dv + dv * dv, self.sq_dw + dw * dw
        self.max_dv, self.max_dw = max(self.max_dv, dv), max(self.max_dw, dw)

    def summary(self) -> dict:
        """Means, RMS and maxima of |dv| [m/s] and |domega| [rad/s], and the agreement rate."""
        if not self.n:
            return {'steps_compared': 0}
        return {'steps_compared': self.n, 'agree_fraction': self.agree / self.n,
                'mean_abs_dv': self.sum_dv / self.n, 'mean_abs_domega': self.sum_dw / self.n,
                'rms_dv': math.sqrt(self.sq_dv / self.n),
                'rms_domega': math.sqrt(self.sq_dw / self.n),
                'max_abs_dv': self.max_dv, 'max_abs_domega': self.max_dw}


@dataclass
class ReplayResult:
    """Everything the replay measured."""

    bag: str
    planner: str
    goal: Goal
    steps: int = 0
    statuses: dict = field(default_factory=dict)  # status value -> steps
    step_time: dict = field(default_factory=dict)  # p50/p90/p99/max [s]
    divergence: dict = field(default_factory=dict)
    dropped: dict = field(default_factory=dict)  # what the pairing dropped, by kind
    metrics: RunMetrics = field(default_factory=RunMetrics)  # of the recorded run
    integrity: dict = field(default_factory=dict)  # integrity.BagIntegrity.summary()
    integrity_line: str = ''  # what is damaged, one line ('' when intact)

    def summary(self) -> dict:
        """Return a JSON-ready dict."""
        return {'bag': self.bag, 'planner': self.planner,
                'goal': [self.goal.x, self.goal.y, self.goal.tolerance], 'steps': self.steps,
                'statuses': self.statuses, 'step_time_s': self.step_time,
                'cmd_divergence': self.divergence, 'dropped': self.dropped,
                'metrics': self.metrics.to_dict(), 'bag_integrity': self.integrity}


def published_command(decision: Decision, limits: RobotLimits, factor: float = 1.0) -> Twist2D:
    """
    Return the command the planner node publishes for a decision (docs/ros.md, "Safe behaviours").

    Zero unless the status is 'running'; slowed by the scan's speed `factor`
    (`input_gate.speed_factor`); clamped to [min_v, max_v] and |omega| <= max_omega; zero
    when not finite. This is what the replay compares with the recorded /cmd_vel.
    """
    if decision.status is not Status.RUNNING:
        return Twist2D(0.0, 0.0)
    cmd = scaled(decision.cmd, factor)
    v = min(max(cmd.v, limits.min_v), limits.max_v)
    w = min(max(cmd.omega, -limits.max_omega), limits.max_omega)
    if not (math.isfinite(v) and math.isfinite(w)):
        return Twist2D(0.0, 0.0)
    return Twist2D(v, w)


def _percentiles(times: array) -> dict:
    if not times:
        return {}
    a = np.frombuffer(times, dtype=float)
    p50, p90, p99 = np.percentile(a, [50, 90, 99])
    return {'p50': float(p50), 'p90': float(p90), 'p99': float(p99), 'max': float(a.max())}


class _Replay:
    """The state of one streaming pass."""

    def __init__(self, planner: Planner, config: ReplayConfig, sinks) -> None:
        self.planner, self.config, self.sinks = planner, config, sinks
        self.pairer = ScanOdomPairer(config.lookahead_ns)
        self.windows = CommandWindows()
        self.trace = RunTrace(config.limits.footprint_side)
        self.divergence = Divergence()
        self.step_times = array('d')
        self.step_stamps = array('q')  # [ns] scan stamp of each step
        self.statuses: dict[str, int] = {}
        self.waiting: deque[tuple[PairedScan, Decision, float, float]] = deque()
        self.recorded: dict[int, Twist2D | None] = {}  # scan log time -> recorded command
        self.index = 0

    def on_message(self, m: BagMessage) -> None:
        for sink in self.sinks:
            sink.on_message(m)
        try:
            ready = self._take(m)
        except AdapterError:
            # a message the planner node would reject too (REP-117 rules, NaN pose, ...);
            # the node answers a rejected scan with a zero Twist, so it still bounds a window
            self.pairer.dropped[f'{m.role}_invalid'] += 1
            if m.role == 'scan':
                self._windows_closed(self.windows.add_scan(m.log_ns))
            ready = self.pairer.tick(m.log_ns)
        self._step_all(ready)

    def _take(self, m: BagMessage) -> list[PairedScan]:
        if m.role == 'scan':
            stamp = message_stamp(m, self.config.use_log_time)
            scan = scan_from_rosbags(m.msg, stamp, self.config.scan_mount)
            self.trace.add_scan(stamp, scan)
            if self.pairer.accepts_scan(stamp):
                self._windows_closed(self.windows.add_scan(m.log_ns))
            return self.pairer.add_scan(scan, stamp, m.log_ns)
        if m.role == 'odom':
            stamp = message_stamp(m, self.config.use_log_time)
            pose, vel = odometry_from_rosbags(m.msg)
            self.trace.add_odom(stamp, pose, vel)
            return self.pairer.add_odom(OdomSample(stamp, pose, vel), m.log_ns)
        if m.role == 'cmd_vel':
            self.windows.add_cmd(twist_from_rosbags(m.msg), m.log_ns)
        elif m.role == 'safety':
            feed_trace(self.trace, m)
        return self.pairer.tick(m.log_ns)

    def finish(self) -> None:
        self._step_all(self.pairer.flush())
        self._windows_closed(self.windows.flush())
        self._emit(final=True)

    def _windows_closed(self, closed) -> None:
        for log_ns, cmd in closed:
            self.recorded[log_ns] = cmd
        self._emit()

    def _step_all(self, ready: list[PairedScan]) -> None:
        for p in ready:
            cov = coverage(p.scan)
            factor = speed_factor(cov, self.config.min_known_fraction)
            if cov.blind:  # the planner node stops without stepping its planner
                self.waiting.append((p, Decision(Twist2D(), Status.RUNNING,
                                                 blind_reason(cov)), 0.0, 0.0))
                continue
            t0 = time.perf_counter()
            decision = self.planner.step(p.scan, p.odom.pose, p.odom.velocity, p.scan_ns * 1e-9)
            dt = time.perf_counter() - t0
            self.step_times.append(dt)
            self.step_stamps.append(p.scan_ns)
            self.waiting.append((p, decision, dt, factor))
        self._emit()

    def _emit(self, final: bool = False) -> None:
        """Hand finished steps to the sinks in order, once their recorded command is known."""
        while self.waiting and (final or self.waiting[0][0].log_ns in self.recorded):
            p, decision, dt, factor = self.waiting.popleft()
            rec = self.recorded.pop(p.log_ns, None)
            for stale in [k for k in self.recorded if k < p.log_ns]:
                del self.recorded[stale]  # windows of scans the pairing dropped
            command = published_command(decision, self.config.limits, factor)
            if rec is not None:
                self.divergence.add(command, rec)
            key = decision.status.value
            self.statuses[key] = self.statuses.get(key, 0) + 1
            record = StepRecord(self.index, p.scan_ns * 1e-9, p.scan_ns, p.log_ns,
                                p.odom.stamp_ns * 1e-9, p.odom.pose, p.odom.velocity,
                                decision, dt, rec, command, p.scan)
            self.index += 1
            for sink in self.sinks:
                sink.on_step(record)


def replay_bag(path, config: ReplayConfig | None = None, sinks=(),
               planner: Planner | None = None) -> ReplayResult:
    """
    Run a planner over a bag's recorded scans and odometry at their recorded stamps.

    `planner` overrides `config.planner` (a ready Planner instance). Sinks get
    `on_message(BagMessage)`, `on_step(StepRecord)` and `close(ReplayResult)`.
    """
    config = config or ReplayConfig()
    planner = planner or build_planner(config)
    integrity = check_bag(resolve_bag_path(path))
    with BagReader(path, config.topics, required=('scan', 'odom'),
                   recover=config.recover) as reader:
        goal = config.goal or first_goal(reader, config.goal_tolerance)
        if goal is None:
            raise ReplayError(f'bag {path}: no goal: the bag has no {config.topics.goal!r} '
                              f'topic; give one with --goal X Y')
        planner.reset(goal)
        run = _Replay(planner, config, list(sinks))
        roles = tuple(r for r in ('scan', 'odom', 'cmd_vel', 'safety') if r in reader.roles)
        try:
            for m in reader.messages(roles=roles, everything=config.copy_all):
                run.on_message(m)
        except ReplayError as exc:
            if not integrity.damaged:
                raise
            raise ReplayError(f'{exc}; the bag is damaged ({integrity.describe()}); '
                              '--recover reads around the damage') from exc
        run.finish()
    if run.index == 0:
        raise ReplayError(f'bag {path}: no scan could be paired with odometry '
                          f'(dropped: {dict(run.pairer.dropped) or "none"})')
    result = ReplayResult(
        str(path), getattr(planner, 'name', config.planner), goal, steps=run.index,
        statuses=run.statuses, step_time=_percentiles(run.step_times),
        divergence=run.divergence.summary(), dropped=dict(run.pairer.dropped),
        metrics=run.trace.metrics(goal, time_limit=config.time_limit,
                                  step_stamps=run.step_stamps, step_times=run.step_times,
                                  planner=getattr(planner, 'name', config.planner)),
        integrity=integrity.summary(),
        integrity_line=integrity.describe() if integrity.damaged else '')
    for sink in sinks:
        sink.close(result)
    return result
