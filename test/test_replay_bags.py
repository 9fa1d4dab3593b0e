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

"""Bag reading in both storage formats, and every bad input the replay documents."""

from __future__ import annotations

import math
import shutil
import tracemalloc

from mld_nav.planner_base import Planner
from mld_nav.replay import ReplayError
from mld_nav.replay.bag_metrics import metrics_from_bag
from mld_nav.replay.cli import main as replay_main
from mld_nav.replay.offline import replay_bag, ReplayConfig
from mld_nav.replay.reader import BagReader, TopicNames
from mld_nav.replay.synth import BagWriter, synthetic_run, write_synthetic_bag
from mld_nav.types import Decision, Goal, Twist2D
from msg_adapters.rosbags_adapters import TYPESTORE
import numpy as np
import pytest

GOAL = Goal(-3.0, 0.0, 0.3)


class Echo(Planner):
    """Answers each step with a command made of its inputs, so any pairing error shows."""

    name = 'echo'

    def __init__(self, limits=None, seed: int = 0) -> None:
        self.n = 0

    def reset(self, goal, static_map=None):
        self.n = 0

    def step(self, scan, pose, velocity, t):
        self.n += 1
        return Decision(Twist2D(pose.x + 1e-3 * float(np.nanmin(scan.ranges)), t))


def collect(bag, **config):
    steps = []

    class Sink:
        on_message = close = (lambda self, x: None)

        def on_step(self, s):
            steps.append(s)
    result = replay_bag(bag, ReplayConfig(goal=GOAL, **config), [Sink()], planner=Echo())
    return result, steps


@pytest.fixture(scope='module', params=['mcap', 'sqlite3'])
def good_bag(request, tmp_path_factory):
    path = tmp_path_factory.mktemp(request.param) / 'bag'
    return write_synthetic_bag(path, 60, storage=request.param, beams=72, goal=GOAL)


def test_both_storages_and_a_single_file_give_the_same_steps(good_bag, tmp_path):
    result, steps = collect(good_bag)
    assert result.steps == 60 and result.dropped == {}
    assert [s.t for s in steps] == pytest.approx([0.1 * (k + 1) for k in range(60)])
    assert all(s.odom_t == s.t for s in steps)
    single = next(good_bag.glob('*.mcap'), None) or next(good_bag.glob('*.db3'))
    _, steps_file = collect(single)
    assert [s.decision.cmd for s in steps_file] == [s.decision.cmd for s in steps]
    # a directory without metadata.yaml (recorder killed before closing): read its file
    bare = tmp_path / 'killed'
    bare.mkdir()
    shutil.copy(single, bare / single.name)
    _, steps_bare = collect(bare)
    assert [s.decision.cmd for s in steps_bare] == [s.decision.cmd for s in steps]


def test_missing_path_and_foreign_files(tmp_path):
    with pytest.raises(ReplayError, match='no such file'):
        BagReader(tmp_path / 'nope').open()
    (tmp_path / 'notes.txt').write_text('hello')
    with pytest.raises(ReplayError, match=r'notes.txt: not a rosbag2 directory'):
        BagReader(tmp_path / 'notes.txt').open()


def test_truncated_mcap_gives_a_clear_error(tmp_path):
    bag = write_synthetic_bag(tmp_path / 'bag', 40, beams=72)
    mcap = next(bag.glob('*.mcap'))
    data = mcap.read_bytes()
    mcap.write_bytes(data[:len(data) // 2])
    with pytest.raises(ReplayError, match=r'bag .*bag: cannot open: .*truncated or corrupted'):
        collect(bag)


def test_truncated_mcap_is_read_up_to_its_last_record_with_recover(tmp_path):
    bag = write_synthetic_bag(tmp_path / 'bag', 1500, beams=360)  # 3.5 MB: 1 MB chunks
    _, full = collect(bag)
    killed = tmp_path / 'killed'  # a recording killed mid-run: no metadata.yaml, no footer
    killed.mkdir()
    data = next(bag.glob('*.mcap')).read_bytes()
    (killed / 'killed.mcap').write_bytes(data[:int(len(data) * 0.6)])
    with pytest.raises(ReplayError, match=r'cannot open: .*truncated.*--recover'):
        collect(killed)
    _, steps = collect(killed, recover=True)
    assert 300 < len(steps) < len(full)  # the complete chunks
    # every recovered step is the step of the complete bag (the last may lack its answer)
    assert [s.decision.cmd for s in steps] == [s.decision.cmd for s in full[:len(steps)]]
    assert [s.recorded for s in steps[:-1]] == [s.recorded for s in full[:len(steps) - 1]]
    m = metrics_from_bag(killed, goal=GOAL, recover=True)
    assert m.reason == 'reached' and m.path_length > 9.0


def test_corrupted_sqlite_gives_a_clear_error(tmp_path):
    bag = write_synthetic_bag(tmp_path / 'bag', 40, storage='sqlite3', beams=72)
    db = next(bag.glob('*.db3'))
    data = bytearray(db.read_bytes())
    data[:100] = b'\xff' * 100  # the SQLite header
    db.write_bytes(bytes(data))
    with pytest.raises(ReplayError, match=r'bag .*bag: cannot open: .*'):
        collect(bag)


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_undecodable_message_names_topic_and_position(tmp_path, storage):
    with BagWriter(tmp_path / 'bag', storage) as w:
        for t_ns, scan, pose, vel in synthetic_run(5, beams=72):
            w.odom(pose, vel, t_ns)
            w.scan(scan, t_ns)
        w.write_raw('/scan', 'sensor_msgs/msg/LaserScan', 10**9, b'\x00\x01\x00\x00\x07')
    with pytest.raises(ReplayError, match=r'unreadable at message 11 \(/scan, log time '
                                          r'1000000000 ns\)'):
        collect(tmp_path / 'bag')


def test_missing_topic_and_wrong_type(tmp_path):
    with BagWriter(tmp_path / 'no_scan') as w:
        for t_ns, _, pose, vel in synthetic_run(3, beams=8):
            w.odom(pose, vel, t_ns)
    with pytest.raises(ReplayError, match=r"missing topic '/scan' \(sensor_msgs/msg/LaserScan\)"
                                          r' for the scan; topics in the bag: /odom'):
        collect(tmp_path / 'no_scan')
    with BagWriter(tmp_path / 'wrong') as w:
        w.write_msg('/scan', TYPESTORE.types['std_msgs/msg/String'](data='x'), 1)
        w.write_msg('/odom', TYPESTORE.types['std_msgs/msg/String'](data='x'), 1)
    with pytest.raises(ReplayError, match=r"topic '/scan' has type std_msgs/msg/String, "
                                          r'expected sensor_msgs/msg/LaserScan'):
        collect(tmp_path / 'wrong')
    # through the command: exit status 2, and no partial output bag
    out = tmp_path / 'out'
    assert replay_main([str(tmp_path / 'no_scan'), '--scan-topic', '/odom', '--out', str(out)]) \
        == 2
    assert not (out / 'annotated').exists()  # the partial output bag is removed


def test_no_goal_is_an_error_naming_the_option(tmp_path):
    with BagWriter(tmp_path / 'bag') as w:
        for t_ns, scan, pose, vel in synthetic_run(3, beams=8):
            w.odom(pose, vel, t_ns)
            w.scan(scan, t_ns)
    with pytest.raises(ReplayError, match=r"no goal: .*'/goal_pose'.*--goal X Y"):
        replay_bag(tmp_path / 'bag', ReplayConfig(), planner=Echo())


def test_duplicates_and_out_of_order_stamps_are_dropped_and_counted(tmp_path, good_bag):
    _, clean = collect(good_bag)
    with BagWriter(tmp_path / 'bag', 'sqlite3') as w:
        for k, (t_ns, scan, pose, vel) in enumerate(synthetic_run(60, beams=72)):
            w.odom(pose, vel, t_ns)
            w.odom(pose, vel, t_ns)  # duplicate odometry
            w.scan(scan, t_ns)
            w.scan(scan, t_ns, log_ns=t_ns + 1)  # re-sent scan
            if k % 10 == 5:
                w.scan(scan, t_ns - 50_000_000, log_ns=t_ns + 2)  # a stale scan, late
    result, steps = collect(tmp_path / 'bag')
    assert result.dropped == {'odom_duplicate': 60, 'scan_duplicate': 60,
                              'scan_out_of_order': 6}
    assert [s.decision.cmd for s in steps] == [s.decision.cmd for s in clean]


def test_log_order_differs_from_stamp_order(tmp_path, good_bag):
    # odometry logged 30 ms after the scan of the same stamp: the scan waits for it
    _, clean = collect(good_bag)
    with BagWriter(tmp_path / 'bag') as w:
        for t_ns, scan, pose, vel in synthetic_run(60, beams=72):
            w.scan(scan, t_ns)
            w.odom(pose, vel, t_ns, log_ns=t_ns + 30_000_000)
    result, steps = collect(tmp_path / 'bag')
    assert result.dropped == {}
    assert [s.decision.cmd for s in steps] == [s.decision.cmd for s in clean]


def test_pairing_uses_the_odometry_at_or_before_the_scan(tmp_path):
    # odometry at 50 Hz, scans at 10 Hz between odometry samples; first scan has no odometry
    with BagWriter(tmp_path / 'bag') as w:
        for k in range(100):
            t_ns = 13_000_000 + k * 20_000_000
            w.odom(*_pose_vel(k), t_ns)
        for t_ns, scan, _, _ in synthetic_run(19, beams=8):
            w.scan(scan, t_ns)
    result, steps = collect(tmp_path / 'bag')
    assert result.dropped == {}
    for s in steps:
        assert s.odom_t <= s.t < s.odom_t + 0.02 + 1e-9
        assert s.pose.x == pytest.approx(round((s.odom_t - 0.013) / 0.02))


def _pose_vel(k):
    from mld_nav.types import Pose2D
    return Pose2D(float(k), 0.0, 0.0), Twist2D()


def test_invalid_messages_are_skipped_and_counted(tmp_path):
    with BagWriter(tmp_path / 'bag') as w:
        for k, (t_ns, scan, pose, vel) in enumerate(synthetic_run(20, beams=8)):
            w.odom(pose, vel, t_ns)
            if k == 7:
                msg = w_scan_msg(scan, t_ns)
                msg.angle_increment = math.nan
                w.write_msg('/scan', msg, t_ns)
            else:
                w.scan(scan, t_ns)
    result, _ = collect(tmp_path / 'bag')
    assert result.steps == 19 and result.dropped == {'scan_invalid': 1}
    m = metrics_from_bag(tmp_path / 'bag', goal=GOAL)
    assert m.reason == 'bag_end' and math.isfinite(m.min_clearance)


def w_scan_msg(scan, t_ns):
    from msg_adapters.rosbags_adapters import scan_to_rosbags
    return scan_to_rosbags(scan, t_ns)


def test_memory_does_not_grow_with_bag_length(tmp_path):
    warm = write_synthetic_bag(tmp_path / 'warm', 10, beams=180)
    replay_bag(warm, ReplayConfig(goal=GOAL), planner=Echo())  # first-time imports
    peaks = []
    for n in (1100, 3300):
        bag = write_synthetic_bag(tmp_path / f'bag{n}', n, beams=360, cmd=False)
        tracemalloc.start()
        replay_bag(bag, ReplayConfig(goal=GOAL), planner=Echo())
        peaks.append(tracemalloc.get_traced_memory()[1])
        tracemalloc.stop()
    # 3x the scans (2 -> 6 MB of bag, in 1 MB MCAP chunks; the peak is at a chunk change):
    # only the compact trajectory and step times grow (8 B a value, 10 values a step)
    assert peaks[1] - peaks[0] < 2200 * 100, peaks


def test_topic_names_are_configurable(tmp_path):
    topics = TopicNames(scan='/robot/laser', odom='/robot/odom', cmd_vel='/robot/cmd')
    with BagWriter(tmp_path / 'bag', topics=topics) as w:
        for t_ns, scan, pose, vel in synthetic_run(10, beams=8):
            w.odom(pose, vel, t_ns)
            w.scan(scan, t_ns)
            w.cmd_vel(vel, t_ns + 1)
    result, _ = collect(tmp_path / 'bag', topics=topics)
    assert result.steps == 10 and result.divergence['steps_compared'] == 10
