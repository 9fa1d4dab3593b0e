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

"""A real recorder process killed with SIGKILL: at most one flush period of data is lost."""

import json
import os
import signal
import subprocess
import sys
import time

from mld_nav.nodes.probe import Probe, spin_until
from mld_nav.replay.cli import main as replay_main
from mld_nav.replay.reader import BagReader, TopicNames
from mld_nav.types import Pose2D, Twist2D
from msg_adapters import odometry_to_msg, stamp_to_ns
from nav_msgs.msg import Odometry
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor

pytestmark = pytest.mark.ros
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
NS = f'/kill{os.getpid()}'
FLUSH = 0.5  # [s] the recorder's default flush_period
RATE = 20.0  # [Hz] odometry


def start_recorder(out_dir):
    args = ['--ros-args', '-r', f'__ns:={NS}', '-p', f'out_dir:={out_dir}',
            '-p', 'use_ground_truth:=false', '-p', f'flush_period:={FLUSH}']
    code = ('import sys; from mld_nav.nodes.recorder_node import main; '
            f'sys.exit(main({args!r}))')
    return subprocess.Popen([sys.executable, '-c', code], cwd=ROOT,
                            env=dict(os.environ, PYTHONPATH=ROOT),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def publish_then_kill(probe, ex, proc, seconds, idle):
    """
    Publish odometry for `seconds`, stay silent for `idle` s, then SIGKILL the recorder.

    The odometry is stamped with the wall clock. Sent on /odom (best effort for the recorder:
    its metrics) and, to count what the bag keeps, on sim/ground_truth (reliable: DDS itself
    drops nothing).
    """
    pubs = [probe.publisher(Odometry, 'odom'), probe.publisher(Odometry, 'sim/ground_truth')]
    assert spin_until(ex, lambda: all(p.get_subscription_count() > 0 for p in pubs),
                      timeout=60.0)
    sent = []
    t0 = time.time()
    k = 0
    while time.time() < t0 + seconds:
        msg = odometry_to_msg(Pose2D(0.05 * k, 0.0), Twist2D(1.0, 0.0), time.time())
        for pub in pubs:
            pub.publish(msg)
        sent.append(stamp_to_ns(msg.header.stamp))
        k += 1
        ex.spin_once(timeout_sec=1.0 / RATE)
    spin_until(ex, lambda: False, timeout=idle)
    proc.send_signal(signal.SIGKILL)
    proc.wait(timeout=10)
    return sent


def bag_stamps(bag):
    topics = TopicNames(odom=f'{NS}/sim/ground_truth')
    with BagReader(bag, topics, required=('odom',)) as reader:
        return [stamp_to_ns(m.msg.header.stamp) for m in reader.messages(roles=('odom',))]


@pytest.mark.parametrize('idle', [0.0, 2.0 * FLUSH])
def test_a_killed_recorder_loses_at_most_one_flush_period(tmp_path, idle):
    out = tmp_path / 'run'
    proc = start_recorder(out)
    rclpy.init()
    try:
        probe = Probe(namespace=NS)
        ex = SingleThreadedExecutor()
        ex.add_node(probe)
        sent = publish_then_kill(probe, ex, proc, 3.0, idle)
        probe.destroy_node()
    finally:
        if proc.poll() is None:
            proc.kill()
        rclpy.try_shutdown()
    bag = out / 'bag'
    assert proc.returncode == -signal.SIGKILL
    assert not (bag / 'metadata.yaml').exists() and (bag / 'bag.mcap').stat().st_size > 0
    progress = json.loads((out / 'metrics.json').read_text())  # the run so far
    assert progress['reason'] == 'running' and progress['path_length'] > 0.0
    assert replay_main(['reindex', str(bag)]) == 0
    assert (bag / 'metadata.yaml').exists() and (bag / 'bag.mcap.orig').exists()
    got = bag_stamps(bag)
    assert got == sent[:len(got)]  # in order, nothing missing before the last one kept
    lost = (sent[-1] - got[-1]) * 1e-9  # [s] of messages sent but not kept
    assert lost <= 1.0  # the bound; the flush period is half of it
    if idle:
        assert got[-1] == sent[-1]  # silent two flush periods before the kill: all kept
    assert progress['sim_time'] >= (got[-1] - got[0]) * 1e-9 - 1.0  # at most 1 s behind
