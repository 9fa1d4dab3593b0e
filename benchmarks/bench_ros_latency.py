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
Scan -> cmd_vel latency of the planner node through DDS, and whether it keeps up at 40 Hz.

The planner node runs in its own process (`mld_nav.nodes.planner_node:main`, MLD, TwistStamped
so each command carries the stamp of the scan it answers); this process replays scans and
odometry recorded from a headless run and times each answer. A minimal echo node (a scan
in, its stamp out, same QoS and DDS profile) runs the same replay after it: the planner's
target is p50 <= echo p50 + offline step p50 + 0.5 ms, with a verdict per case, and beside it
the node's own overhead (latency minus the step) against the echo's latency. Budgets
(DESIGN.md): p99 <= 5 ms scan -> cmd_vel; the node keeps up with a 40 Hz, 1081-beam scan.
Figures are noisy on a shared machine: run it on an idle one, and read the medians.
"offline step p50" is the planner's step on the same scans in this process before the node
starts (the recorded run):
beside it, "step p50" (in the node, with this process and the DDS threads busy on the other
core) shows what sharing the machine costs (docs/mld.md: on a machine whose two vCPUs share a
core, about twice the time); the step is also timed idle between steps, as the node runs it.
Beside each node's latency: its CPU time per scan and how often its main thread was preempted
(wall time it waited for a CPU), with the load average: on a loaded machine a node that
computes for milliseconds per scan is preempted where a node that only echoes is not.

    PYTHONPATH=. .venv/bin/python benchmarks/bench_ros_latency.py [--seconds 10] [--cases 0,1]
"""

from __future__ import annotations

import argparse
import bisect
import dataclasses
import math
import os
import pathlib
import subprocess
import sys
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
os.environ.setdefault('FASTRTPS_DEFAULT_PROFILES_FILE',
                      str(ROOT / 'config' / 'dds' / 'fastdds_shm_only.xml'))
os.environ.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')
os.environ.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 80))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'

# the DDS settings above must be in the environment before rclpy loads: the imports follow them
# (E402)
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from geometry_msgs.msg import PoseStamped, TwistStamped  # noqa: E402
from mld_nav.harness import limits_for  # noqa: E402
from mld_nav.nodes.probe import Probe, spin_until  # noqa: E402
from mld_nav.planner_base import make_planner  # noqa: E402
from mld_nav.types import Goal, Scan  # noqa: E402
from msg_adapters import (goal_to_msg, odometry_to_msg, scan_to_msg,  # noqa: E402
                          stamp_to_ns, status_from_msg)
from nav_msgs.msg import Odometry  # noqa: E402
import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import (qos_profile_sensor_data, QoSDurabilityPolicy,  # noqa: E402
                       QoSProfile)
from sensor_msgs.msg import LaserScan  # noqa: E402
from sim_world.scenario import load_scenario  # noqa: E402
from sim_world.world import World  # noqa: E402

BUDGET_P99 = 0.005  # [s]
NAN_FIGURES = ('p50', 'step_p50', 'overhead_p50', 'overhead_p99', 'p99', 'max',
               'first_half_p50', 'second_half_p50')


def _match(ns: int, keys: list[int]) -> int | None:
    """
    Find the sent stamp [ns] an answer's stamp belongs to (`keys` sorted), or None.

    Wall-clock stamps (1.8e9 s) pass through the node as float seconds, which keep them to
    ~250 ns.
    """
    i = bisect.bisect_left(keys, ns)
    near = [k for k in keys[max(i - 1, 0):i + 1] if abs(k - ns) < 1000]
    return near[0] if near else None


def recorded_inputs(scenario: str, beams: int, fov: float, rate: float, n: int,
                    step_times: list | None = None):
    """
    Record (scan, pose, velocity) of a headless MLD run with the lidar changed, n steps.

    The planner's step times [s] (thread CPU time) are appended to `step_times` when given.
    """
    sc = load_scenario(scenario)
    spec = sc.instantiate(0)
    lidar = dataclasses.replace(spec.lidar, beams=beams, fov=fov, angle_min=-fov / 2
                                if fov < 2 * math.pi else -math.pi, rate=rate)
    spec = dataclasses.replace(spec, lidar=lidar)
    world = World(spec)
    planner = make_planner('mld', limits_for(spec), seed=0)
    planner.reset(Goal(*spec.goal, spec.goal_tolerance))
    out = []
    for _ in range(n):
        scan = world.scan()
        out.append((scan, world.pose, world.velocity))
        t0 = time.thread_time()
        decision = planner.step(scan, world.pose, world.velocity, world.t)
        if step_times is not None:
            step_times.append(time.thread_time() - t0)
        if world.step(decision.cmd, 1.0 / rate):
            world = World(spec)
            planner.reset(Goal(*spec.goal, spec.goal_tolerance))
    return spec, out


def idle_step_times(spec, inputs, rate: float, n: int = 50) -> list[float]:
    """
    Time the step (thread CPU time [s]) on the first n inputs, idle between steps as in the node.

    After an idle period the step runs on cold caches: beside the back-to-back figure, this is
    what the node's step can be expected to cost.
    """
    planner = make_planner('mld', limits_for(spec), seed=0)
    planner.reset(Goal(*spec.goal, spec.goal_tolerance))
    times = []
    next_t = time.perf_counter()
    for scan, pose, velocity in inputs[:n]:
        next_t += 1.0 / rate
        time.sleep(max(0.0, next_t - time.perf_counter()))
        t0 = time.thread_time()
        planner.step(scan, pose, velocity, scan.stamp)
        times.append(time.thread_time() - t0)
    return times


def process_cpu(pid: int) -> tuple[float, int]:
    """
    (CPU time [s] of all threads, involuntary context switches of the main thread) of `pid`.

    Read from /proc (Linux); (nan, -1) elsewhere. A switch the thread did not ask for is a
    preemption: wall time that the node waited for a CPU while it had work to do.
    """
    try:
        stat = pathlib.Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()
        status = pathlib.Path(f'/proc/{pid}/status').read_text()
    except OSError:
        return math.nan, -1
    ticks = int(stat[11]) + int(stat[12])  # utime, stime (all threads)
    switches = next((int(line.split()[1]) for line in status.splitlines()
                     if line.startswith('nonvoluntary_ctxt_switches')), -1)
    return ticks / os.sysconf('SC_CLK_TCK'), switches


def start_planner(rate: float, markers: bool = False) -> subprocess.Popen:
    args = ['--ros-args', '-p', 'cmd_vel_stamped:=true', '-p', f'controller_frequency:={rate}',
            '-p', f'publish_markers:={str(markers).lower()}']
    code = f'from mld_nav.nodes.planner_node import main; import sys; sys.exit(main({args!r}))'
    return subprocess.Popen([sys.executable, '-c', code], cwd=ROOT,
                            env=dict(os.environ, PYTHONPATH=str(ROOT)),
                            stderr=subprocess.DEVNULL, stdout=subprocess.DEVNULL)


ECHO = """
import rclpy
from geometry_msgs.msg import PoseStamped, TwistStamped
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import LaserScan
from nav_msgs.msg import Odometry


class Echo(Node):
    def __init__(self):
        super().__init__('planner')
        self.pub = self.create_publisher(TwistStamped, 'cmd_vel', 10)
        self.create_subscription(LaserScan, 'scan', self.on_scan, qos_profile_sensor_data)
        self.create_subscription(Odometry, 'odom', lambda m: None, qos_profile_sensor_data)
        self.create_subscription(PoseStamped, 'goal_pose', lambda m: None, 10)

    def on_scan(self, msg):
        out = TwistStamped()
        out.header.stamp = msg.header.stamp
        self.pub.publish(out)


rclpy.init()
try:
    rclpy.spin(Echo())
except BaseException:
    pass
"""


def start_echo() -> subprocess.Popen:
    """Start a minimal node: each scan answered with a TwistStamped of its stamp (same QoS)."""
    return subprocess.Popen([sys.executable, '-c', ECHO], cwd=ROOT,
                            env=dict(os.environ, PYTHONPATH=str(ROOT)),
                            stderr=subprocess.DEVNULL, stdout=subprocess.DEVNULL)


def replay(probe, ex, inputs, rate: float, seconds: float, goal, first: int = 0) -> dict:
    """
    Publish at `rate` for `seconds` from input `first` on; return latency figures.

    Only answered scans count. A replay that goes on from where the last one ended
    (`first`) starts without an odometry jump (which would restart the planner's run).
    """
    scan_pub, odom_pub = probe.pubs['scan'], probe.pubs['odom']
    cmds = probe.got['cmd_vel']
    cmds.clear()
    probe.rx_time['cmd_vel'].clear()
    probe.got['planner_status'].clear()
    sent: dict[int, float] = {}
    period = 1.0 / rate
    t_start = time.perf_counter()
    t_wall = time.time()  # the planner runs on the wall clock: stamps near it
    n = int(seconds * rate)
    for k in range(first, first + n):
        scan, pose, vel = inputs[k % len(inputs)]
        t = t_wall + (k - first) * period  # stamps advance at the replay rate
        msg = scan_to_msg(Scan(scan.ranges, scan.angle_min, scan.angle_increment,
                               scan.range_min, scan.range_max, stamp=t))
        odom_pub.publish(odometry_to_msg(pose, vel, t))
        if k % len(inputs) == 0:  # a new lap: the odometry jumps back, which restarts the
            # node's run and drops its goal; the goal goes once the node has had the jump
            spin_until(ex, lambda: False, timeout=0.05)
            probe.pubs['goal_pose'].publish(goal)
        sent[stamp_to_ns(msg.header.stamp)] = time.perf_counter()
        scan_pub.publish(msg)
        deadline = t_start + (k + 1 - first) * period
        while time.perf_counter() < deadline:
            ex.spin_once(timeout_sec=max(0.0, deadline - time.perf_counter()))
    spin_until(ex, lambda: False, timeout=0.5)  # collect the stragglers
    keys = sorted(sent)
    step = {}
    for msg in probe.got['planner_status']:
        st = status_from_msg(msg)
        step[_match(round(st.t * 1e9), keys)] = st.step_time
    lat, overhead = [], []
    for msg, rx in zip(cmds, probe.rx_time['cmd_vel']):
        ns = _match(stamp_to_ns(msg.header.stamp), keys)
        if ns in sent:
            lat.append(rx - sent[ns])
            if math.isfinite(step.get(ns, math.nan)):
                overhead.append(lat[-1] - step[ns])
    lat = np.array(lat)
    if not len(lat):
        return {'sent': n, 'answered': 0, **dict.fromkeys(NAN_FIGURES, math.nan)}
    half = len(lat) // 2
    overhead = overhead or [math.nan]
    return {'sent': n, 'answered': len(lat), 'p50': np.percentile(lat, 50),
            'step_p50': np.percentile(lat - np.array(overhead), 50) if len(overhead) ==
            len(lat) else math.nan,
            'overhead_p50': np.percentile(overhead, 50), 'overhead_p99':
            np.percentile(overhead, 99),
            'p99': np.percentile(lat, 99), 'max': lat.max(),
            'first_half_p50': np.percentile(lat[:half], 50),
            'second_half_p50': np.percentile(lat[half:], 50)}


def watchdog_delay(probe, ex, inputs, last: int) -> float:
    """Wall time [s] from the last scan to the first zero Twist after scans stop."""
    cmds = probe.got['cmd_vel']
    scan, pose, vel = inputs[last]  # the last pose sent: no odometry jump
    t = time.time()
    probe.pubs['odom'].publish(odometry_to_msg(pose, vel, t))
    probe.pubs['scan'].publish(scan_to_msg(Scan(scan.ranges, scan.angle_min,
                                                scan.angle_increment, scan.range_min,
                                                scan.range_max, stamp=t)))
    last = time.perf_counter()
    n = len(cmds)

    def is_answer(m) -> bool:  # the answer to the last scan (stamped t)
        return abs(stamp_to_ns(m.header.stamp) - t * 1e9) < 1000

    # zero Twists of the watchdog sent before this scan arrived may come first: count from
    # the answer to the scan on
    spin_until(ex, lambda: any(is_answer(m) for m in cmds[n:]), timeout=5.0)
    n = next((i + 1 for i in range(n, len(cmds)) if is_answer(cmds[i])), len(cmds))

    def watchdog_zero(m) -> bool:
        return m.twist.linear.x == 0.0 and m.twist.angular.z == 0.0 and not is_answer(m)
    spin_until(ex, lambda: any(watchdog_zero(m) for m in cmds[n:]), timeout=5.0)
    for m, rx in zip(cmds[n:], probe.rx_time['cmd_vel'][n:]):
        if watchdog_zero(m):
            return rx - last
    return math.nan


def bench(name, scenario, beams, fov, rate, seconds, node: str = 'planner') -> dict:
    """Run one node (the planner or the echo) through one case; return its figures."""
    offline: list[float] = []
    spec, inputs = recorded_inputs(scenario, beams, fov, rate, int(min(seconds * rate, 400)),
                                   offline)
    proc = start_echo() if node == 'echo' else start_planner(rate)
    rclpy.init()
    try:
        probe = Probe('bench_probe')
        ex = SingleThreadedExecutor()
        ex.add_node(probe)
        probe.publisher(LaserScan, 'scan', qos_profile_sensor_data)
        probe.publisher(Odometry, 'odom')
        probe.publisher(PoseStamped, 'goal_pose')
        probe.collect(TwistStamped, 'cmd_vel')
        if node != 'echo':
            probe.collect(DiagnosticArray, 'planner_status', QoSProfile(
                depth=100, durability=QoSDurabilityPolicy.TRANSIENT_LOCAL))
        else:
            probe.got['planner_status'], probe.rx_time['planner_status'] = [], []
        if not probe.wait_matched(ex, timeout=60):
            raise RuntimeError(f'{node} node not discovered')
        if node != 'echo':  # the node answers once its planner is built
            spin_until(ex, lambda: probe.got['planner_status'] and status_from_msg(
                probe.got['planner_status'][-1]).reason == 'waiting for a goal', timeout=300)
        goal = goal_to_msg(Goal(*spec.goal, spec.goal_tolerance))
        probe.pubs['goal_pose'].publish(goal)
        replay(probe, ex, inputs, rate, 1.0, goal)  # warm-up
        cpu0, switches0 = process_cpu(proc.pid)
        result = replay(probe, ex, inputs, rate, seconds, goal, first=int(rate))
        cpu1, switches1 = process_cpu(proc.pid)
        result['node_cpu'] = (cpu1 - cpu0) / result['sent']
        result['preempted'] = (switches1 - switches0) / result['sent'] \
            if min(switches0, switches1) >= 0 else math.nan
        result['load'] = os.getloadavg()[0]
        last = (int(rate) + int(seconds * rate) - 1) % len(inputs)
        result['watchdog'] = watchdog_delay(probe, ex, inputs, last) if node != 'echo' \
            else math.nan
        probe.destroy_node()
    finally:
        rclpy.try_shutdown()
        proc.terminate()
        try:
            proc.wait(timeout=10)
        except subprocess.TimeoutExpired:  # stuck in its shutdown: its figures are in already
            proc.kill()
            proc.wait()
    result['name'] = name if node == 'planner' else f'{name}, {node}'
    result['offline_step_p50'] = float(np.percentile(offline, 50))
    result['rate'] = rate
    result['idle_step_p50'] = float(np.percentile(idle_step_times(spec, inputs, rate), 50)) \
        if node == 'planner' else math.nan
    return result


CASES = (('360 beams @ 10 Hz', 360, 2 * math.pi, 10.0),
         ('1081 beams / 270 deg @ 40 Hz', 1081, math.radians(270), 40.0))


def print_table(groups) -> None:
    """Print each case's planner rows and its echo row next to each other."""
    print(f'{"case":<36} {"sent":>5} {"answ.":>5} {"p50 ms":>7} {"p99 ms":>7} {"max ms":>7} '
          f'{"step p50":>8} {"DDS+node p50/p99":>17} {"p50 1st/2nd half":>17} '
          f'{"CPU/scan":>8} {"preempt/scan":>12} {"load":>5}')
    for planners, e in groups:
        for x in (*planners, e):
            print(f'{x["name"]:<36} {x["sent"]:>5} {x["answered"]:>5} {1e3 * x["p50"]:>7.2f} '
                  f'{1e3 * x["p99"]:>7.2f} {1e3 * x["max"]:>7.2f} {1e3 * x["step_p50"]:>8.2f} '
                  f'{1e3 * x["overhead_p50"]:>8.2f}/{1e3 * x["overhead_p99"]:<8.2f} '
                  f'{1e3 * x["first_half_p50"]:>8.2f}/{1e3 * x["second_half_p50"]:<8.2f} '
                  f'{1e3 * x["node_cpu"]:>8.2f} {x["preempted"]:>12.1f} {x["load"]:>5.2f}')
    print("(CPU/scan: the node process's CPU time [ms] per scan sent; preempt/scan: involuntary "
          'context switches of its main thread per scan; load: 1-min load average)')


def print_verdicts(groups) -> None:
    """Print the watchdog, the step offline, and the targets, planner row by planner row."""
    rows = [(r, e) for planners, e in groups for r in planners]
    for r, _ in rows:
        print(f'watchdog ({r["name"]}): zero Twist {1e3 * r["watchdog"]:.0f} ms after the last '
              f'scan (timeout 300 ms + one control period)')
    for r, _ in rows:
        print(f'offline step p50 ({r["name"]}, thread CPU time): '
              f'{1e3 * r["offline_step_p50"]:.2f} ms back to back, '
              f'{1e3 * r["idle_step_p50"]:.2f} ms idle between steps as in the node')
    for r, e in rows:
        target = e['p50'] + r['offline_step_p50'] + 0.0005
        print(f'target ({r["name"]}): p50 {1e3 * r["p50"]:.2f} ms <= echo p50 '
              f'{1e3 * e["p50"]:.2f} + offline step p50 {1e3 * r["offline_step_p50"]:.2f} + '
              f'0.5 = {1e3 * target:.2f} ms: {"met" if r["p50"] <= target else "NOT met"}; '
              f'p99 {1e3 * r["p99"]:.2f} <= {1e3 * BUDGET_P99:.0f} ms: '
              f'{"met" if r["p99"] <= BUDGET_P99 else "NOT met"}')
    for r, e in rows:  # the node's own overhead: what is left once the step is taken out
        over = r['overhead_p50'] - e['p50']
        print(f'node overhead ({r["name"]}): latency - step p50 {1e3 * r["overhead_p50"]:.2f} ms'
              f' = echo p50 + {1e3 * over:.2f} ms: {"within" if over <= 0.0005 else "beyond"}'
              f' the 0.5 ms allowance (the step itself: {1e3 * r["step_p50"]:.2f} ms in the '
              f'node, {1e3 * r["idle_step_p50"]:.2f} ms offline idle between steps)')
    for r, _ in rows:
        if r['rate'] == 40.0:
            ok = r['answered'] >= 0.98 * r['sent'] and \
                r['second_half_p50'] < 2.0 * r['first_half_p50'] + 0.005
            print(f'keeps up with 40 Hz x 1081 beams (>= 98 % answered, no growing lag; '
                  f'{r["name"]}): {"yes" if ok else "NO"}')
    print('load average (1, 5, 15 min) at the end: ' +
          ', '.join(f'{v:.2f}' for v in os.getloadavg()))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--seconds', type=float, default=10.0)
    ap.add_argument('--scenario', default='convex_1')
    ap.add_argument('--cases', default=','.join(str(i) for i in range(len(CASES))),
                    help='which cases, by index (0: 360 beams @ 10 Hz, 1: 1081 beams @ 40 Hz)')
    args = ap.parse_args(argv)
    groups = []
    for i in (int(c) for c in args.cases.split(',')):
        name, beams, fov, rate = CASES[i]  # each case's planners and echo close in time
        planners = [bench(name, args.scenario, beams, fov, rate, args.seconds)]
        groups.append((planners, bench(name, args.scenario, beams, fov, rate, args.seconds,
                                       'echo')))
    print_table(groups)
    print_verdicts(groups)
    return 0


if __name__ == '__main__':
    sys.exit(main())
