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
odometry recorded from a headless run and times each answer. A minimal echo node (a scan in,
its stamp out, same QoS and DDS profile) runs the same replay after it: the planner's target
is p50 <= echo p50 + offline step p50 + 0.5 ms. Budgets (docs/design.md): p99 <= 5 ms
scan -> cmd_vel; the node keeps up with a 40 Hz, 1081-beam scan. Figures are noisy on a
shared machine: run it on an idle one, and read the medians. "offline step p50" is the
planner's step on the same scans in this process before the node starts (the recorded run):
beside it, "step p50" (in the node, with this process and the DDS threads busy on the other
core) shows what sharing the machine costs (docs/mld.md: on a machine whose two vCPUs share a
core, about twice the time).

    PYTHONPATH=. .venv/bin/python benchmarks/bench_ros_latency.py [--seconds 10]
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

from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from geometry_msgs.msg import PoseStamped, TwistStamped  # noqa: E402
from mld_nav.harness import limits_for  # noqa: E402
from mld_nav.nodes.probe import Probe, spin_until  # noqa: E402
from mld_nav.planner_base import make_planner  # noqa: E402
from mld_nav.types import Goal, Scan  # noqa: E402
from msg_adapters import (goal_to_msg, odometry_to_msg, scan_to_msg, stamp_to_ns,  # noqa: E402
                          status_from_msg)
from nav_msgs.msg import Odometry  # noqa: E402
import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import qos_profile_sensor_data, QoSDurabilityPolicy, QoSProfile  # noqa: E402
from sensor_msgs.msg import LaserScan  # noqa: E402
from sim_world.scenario import load_scenario  # noqa: E402
from sim_world.world import World  # noqa: E402

BUDGET_P99 = 0.005  # [s]


def _match(ns: int, keys: list[int]) -> int | None:
    """
    Return the sent stamp [ns] an answer's stamp belongs to (`keys` sorted), or None.

    Wall-clock stamps (1.8e9 s) pass through the node as float seconds, which keep them to
    ~250 ns.
    """
    i = bisect.bisect_left(keys, ns)
    near = [k for k in keys[max(i - 1, 0):i + 1] if abs(k - ns) < 1000]
    return near[0] if near else None


def recorded_inputs(scenario: str, beams: int, fov: float, rate: float, n: int,
                    step_times: list | None = None):
    """
    Return (scan, pose, velocity) of a headless MLD run of n steps with the lidar changed.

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


def replay(probe, ex, inputs, rate: float, seconds: float, goal) -> dict:
    """Publish at `rate` for `seconds`; return latency figures (only answered scans)."""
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
    for k in range(n):
        scan, pose, vel = inputs[k % len(inputs)]
        t = t_wall + k * period  # stamps advance at the replay rate
        msg = scan_to_msg(Scan(scan.ranges, scan.angle_min, scan.angle_increment,
                               scan.range_min, scan.range_max, stamp=t))
        if k % len(inputs) == 0:
            probe.pubs['goal_pose'].publish(goal)  # a new lap: reset the planner's memory
        odom_pub.publish(odometry_to_msg(pose, vel, t))
        sent[stamp_to_ns(msg.header.stamp)] = time.perf_counter()
        scan_pub.publish(msg)
        deadline = t_start + (k + 1) * period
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

    def watchdog_zero(m) -> bool:  # not the answer to the scan (stamped t), a later zero
        return m.twist.linear.x == 0.0 and m.twist.angular.z == 0.0 and \
            abs(stamp_to_ns(m.header.stamp) - t * 1e9) > 1000
    spin_until(ex, lambda: any(watchdog_zero(m) for m in cmds[n:]), timeout=5.0)
    for m, rx in zip(cmds[n:], probe.rx_time['cmd_vel'][n:]):
        if watchdog_zero(m):
            return rx - last
    return math.nan


def bench(name, scenario, beams, fov, rate, seconds, node: str = 'planner') -> dict:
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
        result = replay(probe, ex, inputs, rate, seconds, goal)
        last = (int(seconds * rate) - 1) % len(inputs)
        result['watchdog'] = watchdog_delay(probe, ex, inputs, last) if node != 'echo' \
            else math.nan
        probe.destroy_node()
    finally:
        rclpy.try_shutdown()
        proc.terminate()
        proc.wait(timeout=10)
    result['name'] = name if node == 'planner' else f'{name}, {node}'
    result['offline_step_p50'] = float(np.percentile(offline, 50))
    return result


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--seconds', type=float, default=10.0)
    ap.add_argument('--scenario', default='convex_1')
    args = ap.parse_args(argv)
    rows = [bench('360 beams @ 10 Hz', args.scenario, 360, 2 * math.pi, 10.0, args.seconds),
            bench('1081 beams / 270 deg @ 40 Hz', args.scenario, 1081, math.radians(270),
                  40.0, args.seconds)]
    echoes = [bench('360 beams @ 10 Hz', args.scenario, 360, 2 * math.pi, 10.0, args.seconds,
                    'echo'),
              bench('1081 beams / 270 deg @ 40 Hz', args.scenario, 1081, math.radians(270),
                    40.0, args.seconds, 'echo')]
    print(f'{"case":<30} {"sent":>5} {"answered":>8} {"p50 ms":>7} {"p99 ms":>7} '
          f'{"max ms":>7} {"step p50":>8} {"DDS+node p50/p99 ms":>20} {"p50 1st/2nd half":>17} '
          f'{"offline step p50":>16}')
    for r in rows + echoes:
        print(f'{r["name"]:<30} {r["sent"]:>5} {r["answered"]:>8} {1e3 * r["p50"]:>7.2f} '
              f'{1e3 * r["p99"]:>7.2f} {1e3 * r["max"]:>7.2f} {1e3 * r["step_p50"]:>8.2f} '
              f'{1e3 * r["overhead_p50"]:>10.2f}/{1e3 * r["overhead_p99"]:<9.2f} '
              f'{1e3 * r["first_half_p50"]:>8.2f}/{1e3 * r["second_half_p50"]:<8.2f} '
              f'{1e3 * r["offline_step_p50"]:>16.2f}')
    ok = rows[1]['answered'] >= 0.98 * rows[1]['sent'] and \
        rows[1]['second_half_p50'] < 2.0 * rows[1]['first_half_p50'] + 0.005
    for r in rows:
        print(f'watchdog ({r["name"]}): zero Twist {1e3 * r["watchdog"]:.0f} ms after the last '
              f'scan (timeout 300 ms + one control period)')
    for r, e in zip(rows, echoes):
        target = e['p50'] + r['offline_step_p50'] + 0.0005
        print(f'target ({r["name"]}): p50 {1e3 * r["p50"]:.2f} ms <= echo p50 '
              f'{1e3 * e["p50"]:.2f} + offline step p50 {1e3 * r["offline_step_p50"]:.2f} + '
              f'0.5 = {1e3 * target:.2f} ms: {"met" if r["p50"] <= target else "NOT met"}')
    print(f'budget p99 <= {1e3 * BUDGET_P99:.0f} ms (scan -> cmd_vel, planner step included): '
          f'{"met" if all(r["p99"] <= BUDGET_P99 for r in rows) else "NOT met"}')
    print(f'keeps up with 40 Hz x 1081 beams (>= 98 % answered, no growing lag): '
          f'{"yes" if ok else "NO"}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
