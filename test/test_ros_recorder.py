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

"""The recorder: the harness's end rules, metrics files, the bag, and Ctrl-C losing nothing."""

import csv
import json
import math
import os

from geometry_msgs.msg import PoseStamped, Twist
from mld_nav.metrics import RunMetrics
from mld_nav.nodes.probe import Probe, spin_until
from mld_nav.nodes.recorder_node import RecorderNode
from mld_nav.recording import RunRecorder, write_metrics
from mld_nav.types import Goal, Pose2D, Twist2D
from msg_adapters import goal_to_msg, odometry_to_msg, safety_to_msg, twist_to_msg
from nav_msgs.msg import Odometry
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rosbags.highlevel import AnyReader
from std_msgs.msg import Float64MultiArray

NS = f'/h4r{os.getpid()}'  # our own topics, even if another test run shares the domain


def straight_run(rec, n, speed=1.0, dt=0.1, collide_at=None):
    reason = None
    for k in range(n):
        reason = rec.add_sample(k * dt, Pose2D(speed * k * dt, 0.0), Twist2D(speed, 0.0),
                                1.0, k == collide_at)
        if reason:
            return k, reason
    return n, reason


def test_reached_ends_the_run_with_eq17_path_length():
    rec = RunRecorder(goal=Goal(2.0, 0.0, 0.25), labels={'scenario': 'line'})
    k, reason = straight_run(rec, 100)
    assert (k, reason) == (18, 'reached')  # x = 1.8 is within 0.25 m of x = 2
    m = rec.metrics()
    assert m.success and m.path_length == pytest.approx(1.8) and m.arrival_time == 1.8
    assert m.scenario == 'line'


def test_collision_wins_over_reaching_and_timeout_counts_from_the_first_sample():
    rec = RunRecorder(goal=Goal(0.45, 0.0, 0.1))  # reached at x = 0.4, the 5th sample
    assert straight_run(rec, 100, collide_at=4) == (4, 'collision')
    assert rec.metrics().collisions == 1
    timed = RunRecorder(goal=Goal(99.0, 0.0), time_limit=1.0)
    assert straight_run(timed, 100) == (10, 'timeout')
    assert not timed.metrics().success


def test_stuck_like_the_harness():
    rec = RunRecorder(goal=Goal(99.0, 0.0))
    k, reason = straight_run(rec, 1000, speed=0.0)
    assert reason == 'stuck' and k == 150  # 15 s without moving 0.1 m


def test_planner_failure_drops_later_samples_and_repeated_stamps_are_ignored():
    rec = RunRecorder(goal=Goal(99.0, 0.0))
    straight_run(rec, 10)
    assert rec.add_sample(0.5, Pose2D(9.0, 0.0), Twist2D()) is None  # a re-sent stamp
    assert rec.planner_failed(0.55, 'no admissible heading') == \
        'planner_failed: no admissible heading'
    assert rec.traj.t[-1] == 0.5 and len(rec.traj) == 6
    assert rec.metrics().reason.startswith('planner_failed')


def test_metrics_files_json_and_appended_csv_rows(tmp_path):
    a = RunMetrics(scenario='a', path_length=1.5, success=True)
    b = RunMetrics(scenario='b', path_length=math.nan)
    write_metrics(a, tmp_path)
    write_metrics(b, tmp_path)
    assert json.loads((tmp_path / 'metrics.json').read_text())['path_length'] is None
    rows = list(csv.DictReader((tmp_path / 'metrics.csv').open()))
    assert [r['scenario'] for r in rows] == ['a', 'b'] and rows[0]['path_length'] == '1.5'
    assert RunMetrics.from_dict(json.loads((tmp_path / 'metrics.json').read_text())).scenario \
        == 'b'


def test_a_csv_of_older_columns_keeps_its_rows_aligned_when_a_new_row_is_added(tmp_path):
    # a metrics.csv written before impact_v / impact_omega existed (and one column fewer)
    old = [k for k in RunMetrics().to_dict() if k not in ('impact_v', 'impact_omega')]
    lines = [','.join(old), ','.join('old' if k == 'scenario' else '7' if k == 'collisions'
                                     else '' for k in old)]
    (tmp_path / 'metrics.csv').write_text('\n'.join(lines) + '\n')
    write_metrics(RunMetrics(scenario='new', collisions=1, impact_v=0.5, impact_omega=0.0),
                  tmp_path)
    rows = list(csv.DictReader((tmp_path / 'metrics.csv').open()))
    assert [(r['scenario'], r['collisions'], r['impact_v']) for r in rows] == [
        ('old', '7', ''), ('new', '1', '0.5')]
    assert not list(tmp_path.glob('*.tmp'))


@pytest.mark.ros
def test_stopping_the_recorder_mid_run_writes_metrics_and_a_readable_bag(tmp_path):
    rclpy.init()
    try:
        rec = RecorderNode(parameter_overrides=[Parameter('out_dir', value=str(tmp_path)),
                                                Parameter('goal_x', value=50.0),
                                                Parameter('goal_y', value=0.0),
                                                Parameter('scenario', value='unit')],
                           namespace=NS)
        probe = Probe(namespace=NS)
        ex = SingleThreadedExecutor()
        ex.add_node(rec)
        ex.add_node(probe)
        gt = probe.publisher(Odometry, 'sim/ground_truth')
        safety = probe.publisher(Float64MultiArray, 'sim/safety')
        cmd = probe.publisher(Twist, 'cmd_vel')
        assert probe.wait_matched(ex)
        for k in range(20):
            t = 0.1 * k
            gt.publish(odometry_to_msg(Pose2D(0.5 * t, 0.0), Twist2D(0.5, 0.0), t))
            safety.publish(safety_to_msg(t, 0.7, False))
            cmd.publish(twist_to_msg(Twist2D(0.5, 0.0)))
            assert spin_until(ex, lambda: rec.bag.counts.get(f'{NS}/cmd_vel') == k + 1)
        assert spin_until(ex, lambda: len(rec.run.traj) == 20)
        assert spin_until(ex, lambda: rec.bag.counts.get(f'{NS}/cmd_vel') == 20)
        rec.stop()  # what main() does on Ctrl-C
        m = json.loads((tmp_path / 'metrics.json').read_text())
        assert m['reason'] == 'interrupted' and not m['success'] and m['scenario'] == 'unit'
        assert m['path_length'] == pytest.approx(0.95) and m['min_clearance'] == 0.7
        with AnyReader([tmp_path / 'bag']) as reader:
            counts = {c.topic: (c.msgtype, c.msgcount) for c in reader.connections}
        assert counts == {f'{NS}/sim/ground_truth': ('nav_msgs/msg/Odometry', 20),
                          f'{NS}/sim/safety': ('std_msgs/msg/Float64MultiArray', 20),
                          f'{NS}/cmd_vel': ('geometry_msgs/msg/Twist', 20)}
        rec.destroy_node()
        probe.destroy_node()
    finally:
        rclpy.try_shutdown()


@pytest.mark.ros
def test_on_a_real_robot_samples_come_from_odometry_and_the_goal_topic(tmp_path):
    rclpy.init()
    try:
        rec = RecorderNode(parameter_overrides=[
            Parameter('out_dir', value=str(tmp_path)), Parameter('record_bag', value=False),
            Parameter('use_ground_truth', value=False),
            Parameter('xy_goal_tolerance', value=0.3)], namespace=NS)
        probe = Probe(namespace=NS)
        ex = SingleThreadedExecutor()
        ex.add_node(rec)
        ex.add_node(probe)
        goal = probe.publisher(PoseStamped, 'goal_pose')
        odom = probe.publisher(Odometry, 'odom')
        assert probe.wait_matched(ex)
        goal.publish(goal_to_msg(Goal(1.0, 0.0)))
        assert spin_until(ex, lambda: rec.run.goal is not None)
        for k in range(20):
            odom.publish(odometry_to_msg(Pose2D(0.1 * k, 0.0), Twist2D(1.0, 0.0), 0.1 * k))
            if not spin_until(ex, lambda: len(rec.run.traj) == k + 1 or rec.result,
                              timeout=5.0) or rec.result:
                break
        assert rec.result is not None and rec.result.reason == 'reached'
        assert rec.result.success and rec.result.path_length == pytest.approx(0.7)
        assert math.isinf(rec.result.min_clearance)  # unknown without ground truth
        assert not (tmp_path / 'bag').exists()
        rec.destroy_node()
        probe.destroy_node()
    finally:
        rclpy.try_shutdown()
