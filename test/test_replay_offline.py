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

"""Offline replay on bags the tests write: same decisions as the recorded closed loop."""

from __future__ import annotations

import csv
import importlib.metadata
import json
import math

from mld_nav.metrics import compute_metrics, Trajectory
from mld_nav.planner_base import Planner, RobotLimits
from mld_nav.replay.bag_metrics import metrics_from_bag, scan_clearance
from mld_nav.replay.cli import main as replay_main
from mld_nav.replay.offline import published_command, replay_bag, ReplayConfig
from mld_nav.replay.outputs import AnnotatedBagSink, CSV_COLUMNS, CsvSink, PictureSink
from mld_nav.replay.synth import (room_ranges, WireFaithful, write_recorded_steps,
                                  write_synthetic_bag)
from mld_nav.types import (DebugInfo, Decision, Goal, Pose2D, Scan, Status, TrackedObstacle,
                           Twist2D, wrap_angle)
import numpy as np
import pytest
from rosbags.highlevel import AnyReader

GOAL = Goal(-3.0, 2.0, 0.3)
DT = 0.1  # [s]


class ToyAvoider(Planner):
    """A stateful stand-in planner: goal seeking, repelled by the nearest return, smoothed."""

    name = 'toy'

    def __init__(self, limits=None, seed: int = 0) -> None:
        self.goal = None
        self.omega = 0.0
        self.last = None  # (t, x, y) of the nearest return, for a velocity estimate

    def reset(self, goal, static_map=None):
        self.goal, self.omega, self.last = goal, 0.0, None

    def step(self, scan, pose, velocity, t):
        r = np.where(np.isfinite(scan.ranges), scan.ranges, np.inf)
        i = int(np.argmin(r))
        a = pose.theta + scan.angles[i]
        ox, oy = pose.x + r[i] * math.cos(a), pose.y + r[i] * math.sin(a)
        vx = vy = 0.0
        if self.last is not None and t > self.last[0]:
            dt = t - self.last[0]
            vx, vy = (ox - self.last[1]) / dt, (oy - self.last[2]) / dt
        self.last = (t, ox, oy)
        dist = pose.distance_to(self.goal.x, self.goal.y)
        if dist <= self.goal.tolerance:
            return Decision.stop(Status.REACHED, 'at goal')
        heading = math.atan2(self.goal.y - pose.y, self.goal.x - pose.x)
        if r[i] < 1.0:
            heading += 0.8 * math.copysign(1.0, wrap_angle(a - heading) * -1.0 or 1.0)
        self.omega = 0.7 * self.omega + 0.3 * 2.0 * wrap_angle(heading - pose.theta)
        track = TrackedObstacle(1, ox, oy, 0.1, vx, vy, math.hypot(vx, vy) > 0.2)
        return Decision(Twist2D(min(0.6, dist), self.omega),
                        debug=DebugInfo(mode='toy', tracks=(track,), chosen_heading=heading))


def closed_loop(steps: int = 150) -> WireFaithful:
    """Run a lock-step closed loop: unicycle robot in the synthetic room, scans by ray casting."""
    run = WireFaithful(ToyAvoider())
    run.reset(GOAL)
    pose, vel = Pose2D(2.5, -2.5, 2.0), Twist2D()
    inc = 2.0 * math.pi / 180
    angles = -math.pi + inc * np.arange(180)
    for k in range(steps):
        t = round((k + 1) * DT, 9)
        disc = (2.0 * math.sin(0.5 * t), 0.0, 0.4)
        scan = Scan(room_ranges((pose.x, pose.y), angles + pose.theta, [disc], 6.0),
                    -math.pi, inc, 0.05, 6.0, t)
        d = run.step(scan, pose, vel, t)
        if d.status is not Status.RUNNING:
            break
        vel = d.cmd
        th = pose.theta + vel.omega * DT / 2
        pose = Pose2D(pose.x + vel.v * DT * math.cos(th), pose.y + vel.v * DT * math.sin(th),
                      wrap_angle(pose.theta + vel.omega * DT))
    return run


@pytest.fixture(scope='module')
def loop():
    return closed_loop()


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_replay_gives_the_recorded_decisions_step_for_step(tmp_path, loop, storage):
    bag = write_recorded_steps(tmp_path / 'run', loop, storage)
    steps = []

    class Collect:
        on_message = close = (lambda self, x: None)

        def on_step(self, s):
            steps.append(s)

    result = replay_bag(bag, ReplayConfig(goal_tolerance=GOAL.tolerance), [Collect()],
                        planner=ToyAvoider())
    assert result.steps == len(loop.steps) > 50
    assert loop.steps[-1][4].status is Status.REACHED  # the loop ended at the goal
    for s, (ns, _, pose, _, decision) in zip(steps, loop.steps):
        assert s.scan_ns == ns and s.odom_t == s.t  # paired with the odometry of its stamp
        assert s.decision.cmd == decision.cmd and s.decision.status is decision.status
        assert s.decision.debug.chosen_heading == decision.debug.chosen_heading
        assert s.decision.debug.tracks == decision.debug.tracks
        assert s.recorded == s.command == published_command(decision, RobotLimits())
    assert result.divergence['agree_fraction'] == 1.0
    assert result.divergence['max_abs_dv'] == 0.0 and result.divergence['max_abs_domega'] == 0.0
    assert result.metrics.reason == 'reached' and result.metrics.success


def test_replay_is_deterministic_and_writes_csv_bag_and_picture(tmp_path, loop):
    bag = write_recorded_steps(tmp_path / 'run', loop, 'mcap')
    rows = []
    for i in range(2):
        out = tmp_path / f'out{i}'
        out.mkdir()
        sinks = [CsvSink(out / 'steps.csv'), AnnotatedBagSink(out / 'annotated'),
                 PictureSink(out / 'replay.png')]
        replay_bag(bag, ReplayConfig(goal=GOAL, copy_all=True), sinks, planner=ToyAvoider())
        with (out / 'steps.csv').open() as f:
            table = list(csv.DictReader(f))
        rows.append([{k: v for k, v in r.items() if k != 'step_time_ms'} for r in table])
    assert rows[0] == rows[1] and len(rows[0]) == len(loop.steps)
    assert list(rows[0][0]) == [c for c in CSV_COLUMNS if c != 'step_time_ms']
    assert rows[0][0]['n_tracks'] == '1' and rows[0][0]['tracks'].startswith('1:')
    assert float(rows[0][3]['planner_v']) == loop.steps[3][4].cmd.v
    with AnyReader([tmp_path / 'out0' / 'annotated']) as r:
        counts = {k: v.msgcount for k, v in r.topics.items()}
        conn = next(c for c in r.connections if c.topic == '/replay/markers')
        _, _, raw = next(r.messages([conn]))
        markers = r.deserialize(raw, conn.msgtype).markers
    n = len(loop.steps)
    assert counts['/replay/cmd_vel'] == counts['/replay/markers'] == n
    assert counts['/scan'] == counts['/odom'] == counts['/cmd_vel'] == n  # copied through
    assert markers[0].action == 3 and markers[1].type == 3  # DELETEALL, then a cylinder
    png = (tmp_path / 'out0' / 'replay.png').read_bytes()
    assert png[:8] == b'\x89PNG\r\n\x1a\n'


def test_bag_metrics_equal_compute_metrics_of_the_recorded_odometry(tmp_path, loop):
    bag = write_recorded_steps(tmp_path / 'run', loop, 'sqlite3')
    m = metrics_from_bag(bag, footprint_side=0.3, goal_tolerance=GOAL.tolerance)
    traj = Trajectory()
    for ns, scan, pose, vel, _ in loop.steps:
        traj.add(ns * 1e-9, pose.x, pose.y, pose.theta, vel.v, vel.omega,
                 scan_clearance(scan, 0.3), False)
    # the recorder's rule: the run ends at the first sample within the goal tolerance
    end = next(i for i in range(len(traj)) if math.hypot(traj.x[i] - GOAL.x,
                                                         traj.y[i] - GOAL.y) <= GOAL.tolerance)
    for name in ('t', 'x', 'y', 'theta', 'v', 'omega', 'clearance', 'collision'):
        del getattr(traj, name)[end + 1:]
    ref = compute_metrics(traj, (GOAL.x, GOAL.y), GOAL.tolerance, reason='reached')
    assert m.reason == 'reached' and m.success
    assert m.path_length == pytest.approx(ref.path_length, abs=1e-9)
    assert m.arrival_time == pytest.approx(ref.arrival_time, abs=1e-9)
    assert m.min_clearance == pytest.approx(ref.min_clearance, abs=1e-5)  # float32 ranges
    assert m.time_near == pytest.approx(ref.time_near, abs=1e-9)


def test_scan_clearance_is_the_footprint_distance():
    # one return 1 m ahead of a 0.3 m square footprint: 1 - 0.15 m
    ranges = np.full(4, np.inf)
    ranges[0] = 1.0
    scan = Scan(ranges, 0.0, math.pi / 2, 0.05, 6.0)
    assert scan_clearance(scan, 0.3) == pytest.approx(0.85)
    # a return 1 m along the diagonal: distance to the corner
    ranges = np.array([1.0])
    scan = Scan(ranges, math.pi / 4, 0.1, 0.05, 6.0)
    c = math.sqrt(0.5)
    assert scan_clearance(scan, 0.3) == pytest.approx(math.hypot(c - 0.15, c - 0.15))


def test_cli_run_and_metrics_on_a_synthetic_bag(tmp_path, capsys, monkeypatch):
    bag = write_synthetic_bag(tmp_path / 'syn', 200, storage='sqlite3', beams=90)
    out = tmp_path / 'out'
    # a planner of one's own, installed under the entry points
    toy = importlib.metadata.EntryPoint('toy', f'{ToyAvoider.__module__}:ToyAvoider',
                                        'mld_nav.planners')
    monkeypatch.setattr(importlib.metadata, 'entry_points',
                        lambda group=None: [toy] if group == 'mld_nav.planners' else [])
    assert replay_main([str(bag), '--planner', 'toy', '--out', str(out)]) == 0
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['steps'] == 200 and summary['cmd_divergence']['steps_compared'] == 200
    assert set(summary['step_time_s']) == {'p50', 'p90', 'p99', 'max'}
    assert (out / 'annotated' / 'metadata.yaml').exists() and (out / 'replay.png').exists()
    capsys.readouterr()
    assert replay_main(['metrics', str(bag), '--goal', '-3', '0']) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed['reason'] == 'reached' and printed['arrival_time'] == pytest.approx(18.4)
