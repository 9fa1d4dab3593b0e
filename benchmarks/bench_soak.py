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
Soak: the planner node (MLD) through an hour of simulated time, lock-step, goals re-issued.

The planner node runs in its own process on sim time (the bring-up's parameters for the
scenario), and with `--record` a recorder process beside it; this process owns the world
(`sim_world.world.World`) and steps it once per command, as the simulator node's lock-step
mode does: /clock, /odom, /scan out, /cmd_vel (TwistStamped, the scan's stamp) back. When the
planner reports `reached` (or `failed`, or a goal takes longer than --goal-timeout of sim
time) the other end of the scenario becomes the goal; a collision starts the world again from
its start with the next seed (the node sees an odometry jump). The clock runs on across
worlds. Every --sample of sim time: the processes' RSS and the scan -> cmd_vel latency (wall
time, through DDS). Verdicts: RSS growth after --warmup <= 5 %, latency p50 and p99 of the
last window against the first after warm-up.

    PYTHONPATH=. .venv/bin/python benchmarks/bench_soak.py [--sim-hours 1] [--record]
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import os
import pathlib
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
os.environ.setdefault('FASTRTPS_DEFAULT_PROFILES_FILE',
                      str(ROOT / 'config' / 'dds' / 'fastdds_shm_only.xml'))
os.environ.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')
os.environ.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 80))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from geometry_msgs.msg import PoseStamped, TwistStamped  # noqa: E402
from mld_nav.nodes.probe import Probe, spin_until  # noqa: E402
from mld_nav.nodes.scenario_params import planner_overrides, recorder_overrides  # noqa: E402
from mld_nav.types import Goal, Status, Twist2D  # noqa: E402
from msg_adapters import (clock_to_msg, goal_to_msg, odometry_to_msg, scan_to_msg,  # noqa: E402
                          stamp_to_ns, status_from_msg)
from nav_msgs.msg import Odometry  # noqa: E402
import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.parameter import Parameter  # noqa: E402
from rclpy.qos import qos_profile_sensor_data, QoSDurabilityPolicy, QoSProfile  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import LaserScan  # noqa: E402
from sim_world.scenario import load_scenario  # noqa: E402
from sim_world.world import World  # noqa: E402
import yaml  # noqa: E402

STATUS_QOS = QoSProfile(depth=1, durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)
RSS_BUDGET = 0.05  # RSS growth after warm-up


def rss_mib(pid: int) -> float:
    """Resident set size [MiB] of a process (Linux)."""
    for line in pathlib.Path(f'/proc/{pid}/status').read_text().splitlines():
        if line.startswith('VmRSS:'):
            return int(line.split()[1]) / 1024.0
    return math.nan


def start_node(module: str, node: str, params, folder: pathlib.Path) -> subprocess.Popen:
    """Start a node's `main` in its own process, with `params` (rclpy Parameters) in a file."""
    values = {p.name: p.value for p in params}
    path = folder / f'{node}.yaml'
    path.write_text(yaml.safe_dump({node: {'ros__parameters': values}}))
    code = (f'import sys; from {module} import main; '
            f'sys.exit(main(["--ros-args", "--params-file", {str(path)!r}]))')
    return subprocess.Popen([sys.executable, '-c', code], cwd=ROOT,
                            env=dict(os.environ, PYTHONPATH=str(ROOT)),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


@dataclasses.dataclass
class Tally:
    """What happened over the soak."""

    steps: int = 0
    reached: int = 0
    failed: int = 0
    goal_timeouts: int = 0
    collisions: int = 0
    resent: int = 0
    unanswered: int = 0


class Soak:
    """The lock-step world in this process, talking to the planner node through DDS."""

    def __init__(self, scenario: str, seed: int, probe: Probe, ex) -> None:
        self.sc, self.seed = load_scenario(scenario), seed
        self.spec = self.sc.instantiate(seed)
        self.world = World(self.spec)
        self.dt = 1.0 / self.spec.lidar.rate
        self.offset = 0.0  # [s] sim time of the worlds before this one
        self.probe, self.ex = probe, ex
        self.goals = [self.spec.goal, (self.spec.start.x, self.spec.start.y)]
        self.goal_index, self.goal_since = 0, 0.0
        self.tally = Tally()
        self.latency: list[float] = []  # [s] of this window
        self.step_time: list[float] = []  # [s] the planner's own, from its status

    @property
    def t(self) -> float:
        """[s] sim time, on across worlds."""
        return round(self.offset + self.world.t, 9)

    def set_goal(self) -> None:
        """Publish the current goal until the planner runs for it."""
        x, y = self.goals[self.goal_index]
        statuses = self.probe.got['planner_status']
        for _ in range(10):
            n = len(statuses)
            self.probe.pubs['goal_pose'].publish(goal_to_msg(Goal(x, y), self.t))
            if spin_until(self.ex, lambda: any(status_from_msg(m).status is Status.RUNNING
                                               for m in statuses[n:]), timeout=2.0):
                break
        else:
            raise RuntimeError('the planner does not take goals')
        self.goal_since = self.t

    def _observe(self, t: float) -> None:
        w, pubs = self.world, self.probe.pubs
        pubs['/clock'].publish(clock_to_msg(t))
        pubs['odom'].publish(odometry_to_msg(w.pose, w.velocity, t))
        pubs['scan'].publish(scan_to_msg(dataclasses.replace(w.scan(), stamp=t)))

    def step(self) -> None:
        """One observation, its answer, one world step."""
        t, cmds = self.t, self.probe.got['cmd_vel']
        ns = stamp_to_ns(clock_to_msg(t).clock)
        n = len(cmds)
        sent = time.perf_counter()
        self._observe(t)
        answer = None
        for attempt in range(10):
            if spin_until(self.ex, lambda: any(stamp_to_ns(m.header.stamp) == ns
                                               for m in cmds[n:]), timeout=0.5):
                answer = next(m for m in cmds[n:] if stamp_to_ns(m.header.stamp) == ns)
                break
            self.tally.resent += 1  # a best-effort scan may be lost: send it again
            self._observe(t)
        if answer is None:
            self.tally.unanswered += 1
            cmd = Twist2D()
        else:
            self.latency.append(self.probe.rx_time['cmd_vel'][cmds.index(answer)] - sent)
            cmd = Twist2D(answer.twist.linear.x, answer.twist.angular.z)
        self._follow_status(ns)
        self.tally.steps += 1
        if self.world.step(cmd, self.dt):
            self.tally.collisions += 1
            self.offset += self.world.t
            self.world = World(self.sc.instantiate(self.seed + self.tally.collisions))
        del cmds[:-5], self.probe.rx_time['cmd_vel'][:-5]  # bounded: this process is measured

    def _follow_status(self, ns: int) -> None:
        statuses = self.probe.got['planner_status']
        spin_until(self.ex, lambda: any(round(status_from_msg(m).t * 1e9) == ns
                                        for m in statuses), timeout=1.0)
        mine = [status_from_msg(m) for m in statuses if round(status_from_msg(m).t * 1e9) == ns]
        del statuses[:-2]
        status = mine[-1] if mine else None
        if status is not None and math.isfinite(status.step_time):
            self.step_time.append(status.step_time)
        over = status is not None and status.status in (Status.REACHED, Status.FAILED)
        late = self.t - self.goal_since > self.goal_timeout
        if over or late:
            self.tally.reached += status is not None and status.status is Status.REACHED
            self.tally.failed += status is not None and status.status is Status.FAILED
            self.tally.goal_timeouts += late and not over
            self.goal_index = 1 - self.goal_index
            self.set_goal()

    goal_timeout = 90.0  # [s] sim time


def window_row(soak: Soak, wall0: float, pids: dict) -> dict:
    lat = np.array(soak.latency) if soak.latency else np.array([math.nan])
    row = {'sim_min': soak.t / 60.0, 'wall_s': time.perf_counter() - wall0,
           'steps': soak.tally.steps, 'p50': float(np.percentile(lat, 50)),
           'p99': float(np.percentile(lat, 99)),
           'step_p50': float(np.percentile(soak.step_time, 50)) if soak.step_time else math.nan,
           **{name: rss_mib(pid) for name, pid in pids.items()}}
    soak.latency.clear()
    soak.step_time.clear()
    return row


def verdicts(rows: list[dict], warmup_min: float, names: list[str]) -> list[str]:
    after = [r for r in rows if r['sim_min'] > warmup_min + 1e-9]
    if len(after) < 2:
        return ['too short for a verdict: run longer than the warm-up']
    base = max((r for r in rows if r['sim_min'] <= warmup_min + 1e-9),
               key=lambda r: r['sim_min'], default=rows[0])
    out = []
    for name in names:
        growth = (max(r[name] for r in after) - base[name]) / base[name]
        out.append(f'RSS {name}: {base[name]:.1f} MiB at {base["sim_min"]:.0f} min -> max '
                   f'{max(r[name] for r in after):.1f}, end {after[-1][name]:.1f} MiB: growth '
                   f'{100 * growth:+.1f} % (budget {100 * RSS_BUDGET:.0f} %): '
                   f'{"met" if growth <= RSS_BUDGET else "NOT met"}')
    first, last = after[0], after[-1]
    for q in ('p50', 'p99'):
        out.append(f'latency {q}: first window after warm-up {1e3 * first[q]:.2f} ms, last '
                   f'{1e3 * last[q]:.2f} ms (ratio {last[q] / first[q]:.2f})')
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--sim-hours', type=float, default=1.0)
    ap.add_argument('--scenario', default='convex_1')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--sample', type=float, default=300.0, help='[s] sim time per window')
    ap.add_argument('--warmup', type=float, default=300.0, help='[s] sim time')
    ap.add_argument('--goal-timeout', type=float, default=90.0, help='[s] sim time')
    ap.add_argument('--record', action='store_true', help='run a recorder process too')
    args = ap.parse_args(argv)
    Soak.goal_timeout = args.goal_timeout
    folder = pathlib.Path(tempfile.mkdtemp(prefix='soak_'))
    spec = load_scenario(args.scenario).instantiate(args.seed)
    params = planner_overrides(spec, 'mld', {'cmd_vel_stamped': True})
    procs = {'planner': start_node('mld_nav.nodes.planner_node', 'planner', params, folder)}
    if args.record:
        rec = recorder_overrides(spec, folder / 'run', 'mld', math.nan, True, True)
        rec += [Parameter('use_ground_truth', value=False),  # samples from /odom
                Parameter('cmd_vel_stamped', value=True)]
        procs['recorder'] = start_node('mld_nav.nodes.recorder_node', 'recorder', rec, folder)
    rclpy.init()
    rows: list[dict] = []
    try:
        probe = Probe('soak_probe')
        ex = SingleThreadedExecutor()
        ex.add_node(probe)
        probe.publisher(Clock, '/clock')
        probe.publisher(LaserScan, 'scan', qos_profile_sensor_data)
        probe.publisher(Odometry, 'odom')
        probe.publisher(PoseStamped, 'goal_pose')
        probe.collect(TwistStamped, 'cmd_vel')
        probe.collect(DiagnosticArray, 'planner_status', STATUS_QOS)
        # every node subscribed (a first start compiles the kernels), the planner's status out
        ready = spin_until(ex, lambda: all(probe.pubs[t].get_subscription_count() >= len(procs)
                                           for t in ('scan', 'odom', 'goal_pose')) and
                           probe.got['planner_status'] and probe.wait_matched(ex, 0.0),
                           timeout=180.0)
        if not ready:
            raise RuntimeError('planner node not discovered')
        pids = {name: p.pid for name, p in procs.items()}
        pids['driver'] = os.getpid()
        soak = Soak(args.scenario, args.seed, probe, ex)
        soak.set_goal()
        wall0 = time.perf_counter()
        rows.append(window_row(soak, wall0, pids))
        next_sample = args.sample
        while soak.t < args.sim_hours * 3600.0 - 1e-9:
            soak.step()
            if soak.t >= next_sample - 1e-9:
                rows.append(window_row(soak, wall0, pids))
                next_sample += args.sample
                r = rows[-1]
                print(f'{r["sim_min"]:6.1f} min sim  {r["wall_s"]:7.1f} s wall  '
                      f'p50 {1e3 * r["p50"]:6.2f} ms  p99 {1e3 * r["p99"]:6.2f} ms  step p50 '
                      f'{1e3 * r["step_p50"]:5.2f} ms  ' +
                      '  '.join(f'{n} {r[n]:.1f} MiB' for n in pids), flush=True)
        probe.destroy_node()
    finally:
        rclpy.try_shutdown()
        for p in procs.values():
            p.terminate()
            p.wait(timeout=20)
    wall = rows[-1]['wall_s']
    t = soak.tally
    print(f'\n{args.scenario}: {soak.t / 3600.0:.2f} h of sim time in {wall:.0f} s of wall time '
          f'({soak.t / wall:.1f}x real time), {t.steps} steps; goals reached {t.reached}, '
          f'failed {t.failed}, timed out {t.goal_timeouts}; collisions {t.collisions} (world '
          f'restarted); scans re-sent {t.resent}, unanswered {t.unanswered}')
    for line in verdicts(rows, args.warmup / 60.0, list(pids)):
        print(line)
    return 0


if __name__ == '__main__':
    sys.exit(main())
