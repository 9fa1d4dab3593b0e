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
The recorder node: the run's metrics (docs/design.md, "Metrics") and a rosbag2 of its topics.

Samples come from the simulator's ground truth (sim/ground_truth + sim/safety, joined by
stamp) or, on a real robot (`use_ground_truth: false`), from /odom with unknown clearance.
The end rules are the headless harness's (`mld_nav.recording.RunRecorder`). When the run ends
(goal, collision, timeout, stuck, planner failure) or the node is stopped, the metrics go to
`<out_dir>/metrics.json` and a row of `<out_dir>/metrics.csv`; the bag is closed when the node
stops (so it also holds the planner's answer to the last observation).
Bag: `<out_dir>/bag` (metadata.yaml + MCAP), every topic of `bag_topics.recorded_topics`,
receive time (wall clock) as the bag timestamp, the publishers' QoS recorded.
Crash safety: every `flush_period` of wall time the bag's pending chunk goes to the disk and
`metrics.json` is rewritten (atomically) with the run so far, reason `running`; a recorder
killed with SIGKILL loses at most that much (`mld_nav replay reindex` completes its bag).
"""

from __future__ import annotations

from collections.abc import Callable
import math
from pathlib import Path
import time

from mld_nav.metrics import RunMetrics
from mld_nav.nodes.bag_topics import msgtype_name, recorded_topics, to_bag_qos
from mld_nav.nodes.params import ParameterError
from mld_nav.nodes.runner import run_node
from mld_nav.recording import BagWriter, RunRecorder, write_metrics, write_metrics_json
from mld_nav.types import Goal, Status
from msg_adapters import (AdapterError, goal_from_msg, odometry_from_msg, safety_from_msg,
                          stamp_to_ns, status_from_msg)
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.serialization import serialize_message

__all__ = ['RecorderNode', 'main', 'RECORDER_PARAMETERS']

RECORDER_PARAMETERS = {
    'out_dir': ('results/run', 'folder for metrics.json, metrics.csv and bag/'),
    'record_bag': (True, 'write a rosbag2 (MCAP) of the run'),
    'use_ground_truth': (True, 'samples from sim/ground_truth + sim/safety (else /odom)'),
    'xy_goal_tolerance': (0.2, '[m] goal tolerance the run is judged with'),
    'goal_x': (math.nan, '[m] the goal (NaN: the first /goal_pose)'),
    'goal_y': (math.nan, '[m]'),
    'time_limit': (0.0, '[s] run time limit from the first sample (0: none)'),
    'scenario': ('', 'label: scenario name'),
    'category': ('', 'label: scenario category'),
    'planner_name': ('mld', 'label: planner'),
    'seed': (0, 'label: seed'),
    'dynamic': (True, 'label: moving obstacles moving'),
    'optimal_length': (math.nan, '[m] optimal path length, for optimality'),
    'cmd_vel_stamped': (False, 'record /cmd_vel as TwistStamped'),
    'flush_period': (0.5, '[s] wall time between flushes of the bag and metrics.json (what a '
                     'killed recorder loses at most)'),
}


class RecorderNode(Node):
    """Accumulate one run, then write its metrics; record the bag meanwhile."""

    def __init__(self, on_finished: Callable[[RunMetrics], None] | None = None,
                 **node_kwargs) -> None:
        super().__init__('recorder', **node_kwargs)
        p = {name: self.declare_parameter(name, default).value
             for name, (default, _) in RECORDER_PARAMETERS.items()}
        self.p = p
        if not 0.0 < p['flush_period'] <= 60.0:
            raise ParameterError(f'flush_period={p["flush_period"]} is outside (0, 60] s')
        self.out_dir = Path(p['out_dir'])
        labels = {'scenario': p['scenario'], 'category': p['category'],
                  'planner': p['planner_name'], 'seed': int(p['seed']), 'dynamic': p['dynamic']}
        limit = p['time_limit'] if p['time_limit'] > 0 else math.inf
        self.run = RunRecorder(time_limit=limit, labels=labels,
                               optimal_length=p['optimal_length'])
        if math.isfinite(p['goal_x']) and math.isfinite(p['goal_y']):
            self.run.goal = Goal(p['goal_x'], p['goal_y'], p['xy_goal_tolerance'])
        self.on_finished = on_finished
        self.result: RunMetrics | None = None
        self.bag: BagWriter | None = None
        if p['record_bag']:
            self.out_dir.mkdir(parents=True, exist_ok=True)
            self.bag = BagWriter(self.out_dir / 'bag', flush_period=p['flush_period'])
        self._progress = 0  # samples in the last metrics.json of the run so far
        self.create_timer(p['flush_period'], self._flush,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))  # wall time, sim or not
        self.received = 0  # messages, all topics
        self._joins: dict[int, dict] = {}  # stamp [ns] -> partial ground-truth sample
        self._wall_start: float | None = None
        self._topics = recorded_topics(bool(p['cmd_vel_stamped']))
        self._handlers = {'goal_pose': self._on_goal, 'planner_status': self._on_status,
                          'sim/ground_truth': self._on_truth, 'sim/safety': self._on_safety,
                          'odom': self._on_odom}
        self._resolved: dict[str, str] = {}  # topic -> its full name, as the bag holds it
        for topic, (cls, qos) in self._topics.items():
            sub = self.create_subscription(cls, topic,
                                           lambda m, t=topic: self._on_message(t, m), qos)
            self._resolved[topic] = sub.topic_name
        self.get_logger().info(f'recording to {self.out_dir}')

    def all_matched(self) -> bool:
        """Every recorded topic has a publisher (the bring-up starts the world after this)."""
        return all(sub.get_publisher_count() > 0 for sub in self.subscriptions)

    # -- every message: into the bag, then to its handler --
    def _on_message(self, topic: str, msg) -> None:
        self.received += 1
        if self.bag is not None and self.bag.is_open:  # until the node stops: last answers too
            name = self._resolved[topic]
            if name not in self.bag.counts:
                self.bag.add_topic(name, msgtype_name(type(msg)), self._offered_qos(name, topic))
            self.bag.write(name, time.time_ns(), serialize_message(msg))
        handler = self._handlers.get(topic)
        if handler is None or self.result is not None:
            return
        try:
            handler(msg)
        except AdapterError as exc:
            self.get_logger().warning(f'ignored a malformed {topic} message: {exc}',
                                      throttle_duration_sec=1.0)

    def _offered_qos(self, name: str, topic: str):
        infos = self.get_publishers_info_by_topic(name)
        return to_bag_qos(infos[0].qos_profile if infos else self._topics[topic][1])

    def _on_goal(self, msg) -> None:
        if self.run.goal is None:
            self.run.goal = goal_from_msg(msg, self.p['xy_goal_tolerance'],
                                          (msg.header.frame_id or 'odom',))

    def _on_status(self, msg) -> None:
        st = status_from_msg(msg)
        if st.status is None:
            return
        self.run.add_step_time(round(st.t * 1e9), st.step_time)
        if st.status is Status.FAILED:
            self.finish(self.run.planner_failed(st.t, st.reason))

    def _on_truth(self, msg) -> None:
        if self.p['use_ground_truth']:
            pose, vel, t = odometry_from_msg(msg)
            self._join(stamp_to_ns(msg.header.stamp), pose=pose, vel=vel, t=t)

    def _on_safety(self, msg) -> None:
        if self.p['use_ground_truth']:
            t, clearance, collision = safety_from_msg(msg)
            self._join(round(t * 1e9), clearance=clearance, collision=collision)

    def _on_odom(self, msg) -> None:
        if not self.p['use_ground_truth']:
            pose, vel, t = odometry_from_msg(msg)
            self._sample(t, pose, vel, math.inf, False)

    def _join(self, ns: int, **part) -> None:
        entry = self._joins.setdefault(ns, {})
        entry.update(part)
        if len(entry) == 5:
            del self._joins[ns]
            self._sample(entry['t'], entry['pose'], entry['vel'], entry['clearance'],
                         entry['collision'])

    def _sample(self, t, pose, vel, clearance, collision) -> None:
        if self._wall_start is None:
            self._wall_start = time.perf_counter()
        reason = self.run.add_sample(t, pose, vel, clearance, collision)
        if reason is not None:
            self.finish(reason)

    def _flush(self) -> None:
        """Write the bag's pending messages and the run so far to the disk."""
        if self.bag is not None and self.bag.is_open:
            self.bag.flush_pending()
        if self.result is None and len(self.run.traj) != self._progress:
            self._progress = len(self.run.traj)
            write_metrics_json(self.run.metrics(runtime_total=self._wall(), reason='running'),
                               self.out_dir)

    def _wall(self) -> float:
        return time.perf_counter() - self._wall_start if self._wall_start else 0.0

    # -- the end --
    def finish(self, reason: str) -> None:
        """End the run now (if it has not ended) and write its metrics."""
        if self.result is not None:
            return
        self.run.stop(reason)
        self.result = self.run.metrics(runtime_total=self._wall())
        json_path, _ = write_metrics(self.result, self.out_dir)
        m = self.result
        self.get_logger().info(
            f'run over: {m.reason}, success {m.success}, path {m.path_length:.3f} m, '
            f'arrival {m.arrival_time:.2f} s, collisions {m.collisions}; wrote {json_path}')
        if self.on_finished is not None:
            self.on_finished(self.result)

    def stop(self) -> None:
        """Ctrl-C or the end: write what there is (reason 'interrupted'), close the bag."""
        self.finish('interrupted')
        if self.bag is not None:
            self.bag.close()
            self.get_logger().info(f'bag {self.bag.path}: {self.bag.counts}')


def main(args: list[str] | None = None) -> int:
    """`ros2 run mld_nav recorder`."""
    return run_node(RecorderNode, args)
