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
First start of the installed planner, and how fast it obeys SIGINT / SIGTERM at any moment.

    PYTHONPATH=. .venv/bin/python benchmarks/bench_first_start.py [--install DIR]

Builds the package with colcon into a fresh temporary workspace (unless --install names an
install prefix), then starts `lib/mld_nav/planner` with the TurtleBot3 profile while this
process publishes a TB3's topics (odometry in base_footprint, a 5 Hz scan, a goal 2 m ahead):

- with the kernels the install compiled: time to the first answer (cmd_vel) and to the
  first non-zero command;
- with the numba cache emptied (what an install without it, or a new numba, does): the same,
  the node answering zero Twist while it compiles in the background;
- SIGINT and SIGTERM sent at chosen moments after the start, compiling or not: the time to
  exit and the exit status.
Budgets: first answer <= 10 s on a fresh install; a signal honoured within 1 s.
"""

from __future__ import annotations

import argparse
import math
import os
import pathlib
import signal
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
os.environ.setdefault('FASTRTPS_DEFAULT_PROFILES_FILE',
                      str(ROOT / 'config' / 'dds' / 'fastdds_shm_only.xml'))
os.environ.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')
os.environ.setdefault('ROS_DOMAIN_ID', str(150 + os.getpid() % 80))

from geometry_msgs.msg import PoseStamped, Twist  # noqa: E402
from mld_nav.nodes.probe import Probe, spin_until  # noqa: E402
from mld_nav.types import Goal, Pose2D, Scan, Twist2D  # noqa: E402
from msg_adapters import goal_to_msg, odometry_to_msg, scan_to_msg  # noqa: E402
from nav_msgs.msg import Odometry  # noqa: E402
import numpy as np  # noqa: E402
import rclpy  # noqa: E402
from rclpy.executors import SingleThreadedExecutor  # noqa: E402
from rclpy.qos import qos_profile_sensor_data  # noqa: E402
from sensor_msgs.msg import LaserScan  # noqa: E402

BIN = pathlib.Path(sys.executable).parent


def build(ws: pathlib.Path) -> tuple[pathlib.Path, float]:
    env = dict(os.environ, PATH=f'{BIN}{os.pathsep}{os.environ.get("PATH", "")}')
    t0 = time.perf_counter()
    out = subprocess.run(['colcon', 'build', '--base-paths', str(ROOT), '--build-base',
                          str(ws / 'build'), '--install-base', str(ws / 'install')],
                         cwd=ws, env=env, capture_output=True, text=True)
    if out.returncode != 0:
        raise SystemExit(out.stdout + out.stderr)
    return ws / 'install' / 'mld_nav', time.perf_counter() - t0


def installed_env(prefix: pathlib.Path) -> dict:
    site = next((prefix / 'lib').glob('python3*/site-packages'))
    return dict(os.environ, AMENT_PREFIX_PATH=str(prefix), PYTHONPATH=str(site))


def start(prefix: pathlib.Path, ns: str) -> tuple[subprocess.Popen, float]:
    cmd = [str(prefix / 'lib/mld_nav/planner'), '--ros-args', '--params-file',
           str(prefix / 'share/mld_nav/config/mld_turtlebot3.yaml'), '-r', f'__ns:={ns}']
    t0 = time.perf_counter()
    return subprocess.Popen(cmd, env=installed_env(prefix), stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL), t0


def first_answers(prefix: pathlib.Path, ns: str, limit: float = 180.0) -> tuple[float, float]:
    """[s] From the process start to the first cmd_vel, and to the first non-zero one."""
    proc, t0 = start(prefix, ns)
    probe = Probe('first_start_probe', namespace=ns)
    ex = SingleThreadedExecutor()
    ex.add_node(probe)
    scan_pub = probe.publisher(LaserScan, 'scan', qos_profile_sensor_data)
    odom_pub = probe.publisher(Odometry, 'odom')
    goal_pub = probe.publisher(PoseStamped, 'goal_pose')
    cmds = probe.collect(Twist, 'cmd_vel')
    first = moving = math.nan
    k = 0
    try:
        while time.perf_counter() - t0 < limit and math.isnan(moving):
            t = time.time()  # stamps judged against the node's clock (stamp_tolerance)
            odom_pub.publish(odometry_to_msg(Pose2D(), Twist2D(), t,
                                             child_frame_id='base_footprint'))
            scan_pub.publish(scan_to_msg(Scan(np.full(360, 2.5), 0.0, math.pi / 180, 0.12,
                                              3.5, stamp=t), 'base_scan'))
            if k % 5 == 0:
                goal_pub.publish(goal_to_msg(Goal(2.0, 0.0)))
            n = len(cmds)
            spin_until(ex, lambda: False, timeout=0.2)
            now = time.perf_counter() - t0
            if math.isnan(first) and len(cmds) > 0:
                first = now
            if any(abs(m.linear.x) > 1e-6 for m in cmds[n:]):
                moving = now
            k += 1
    finally:
        proc.send_signal(signal.SIGINT)
        proc.wait(timeout=30)
        probe.destroy_node()
    return first, moving


def signal_delay(prefix: pathlib.Path, ns: str, sig: int, after: float) -> tuple[float, int]:
    """[s] From `sig`, sent `after` seconds past the start, to the process's exit; status."""
    proc, t0 = start(prefix, ns)
    time.sleep(max(0.0, after - (time.perf_counter() - t0)))
    sent = time.perf_counter()
    proc.send_signal(sig)
    try:
        rc = proc.wait(timeout=30)
    except subprocess.TimeoutExpired:
        proc.kill()
        return math.inf, -9
    return time.perf_counter() - sent, rc


def clear_cache(prefix: pathlib.Path) -> int:
    pattern = 'python3*/site-packages/mld_nav/mld/kernels/__pycache__/*'
    files = [f for f in (prefix / 'lib').glob(pattern) if f.suffix in ('.nbi', '.nbc')]
    for f in files:
        f.unlink()
    return len(files)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--install', default='', help='an install prefix (install/mld_nav)')
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        if args.install:
            prefix, took = pathlib.Path(args.install), math.nan
        else:
            prefix, took = build(pathlib.Path(tmp))
        print(f'colcon build (kernels compiled at install): {took:.0f} s')
        rclpy.init()
        try:
            ns = f'/first{os.getpid()}'
            first, moving = first_answers(prefix, ns + 'a')
            print(f'compiled at install: first answer {first:.2f} s, first motion '
                  f'{moving:.2f} s after the process start')
            rows = []
            for sig in (signal.SIGINT, signal.SIGTERM):
                for after in (0.05, 0.3, 1.0, 3.0):
                    rows.append(('cached', sig, after, *signal_delay(prefix, ns, sig, after)))
            print(f'numba cache emptied: {clear_cache(prefix)} files')
            for sig in (signal.SIGINT, signal.SIGTERM):
                for after in (1.0, 5.0, 20.0):
                    rows.append(('compiling', sig, after, *signal_delay(prefix, ns, sig, after)))
                    clear_cache(prefix)
            first, moving = first_answers(prefix, ns + 'b', limit=400.0)
            print(f'empty cache: first answer {first:.2f} s (zero Twist while compiling), '
                  f'first motion {moving:.2f} s')
        finally:
            rclpy.try_shutdown()
        print(f'{"kernels":<10} {"signal":<8} {"sent after s":>12} {"exit after s":>12} '
              f'{"status":>6}')
        for kind, sig, after, delay, rc in rows:
            print(f'{kind:<10} {signal.Signals(sig).name:<8} {after:>12.2f} {delay:>12.3f} '
                  f'{rc:>6}')
        worst = max(r[3] for r in rows)
        # status 0: the node's handler ran; -signal: the signal came before Python installed
        # any handler and ended the process by its default action (also honoured)
        clean = all(r[4] in (0, -r[1]) for r in rows)
        print(f'budgets: first answer <= 10 s; signals within 1 s: worst {worst:.3f} s, '
              f'every exit clean (status 0, or ended by the signal itself): {clean}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
