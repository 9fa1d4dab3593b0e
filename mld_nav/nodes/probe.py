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
A small test and benchmark helper: a node that publishes and collects on chosen topics.

`spin_until(executor, predicate, timeout)` spins until a condition holds (never a fixed
sleep); `Probe.wait_matched()` waits for discovery of every publisher and subscription.
"""

from __future__ import annotations

from collections.abc import Callable
import time

from rclpy.node import Node

__all__ = ['Probe', 'spin_until']


def spin_until(executor, predicate: Callable[[], bool], timeout: float = 10.0) -> bool:
    """Spin `executor` until `predicate()` is true or `timeout` [s] of wall time passes."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            return False
        executor.spin_once(timeout_sec=0.01)
    return True


class Probe(Node):
    """Publishers and collecting subscriptions by topic; `got[topic]` lists what arrived."""

    def __init__(self, name: str = 'probe', **kwargs) -> None:
        super().__init__(name, **kwargs)
        self.pubs: dict = {}
        self.got: dict[str, list] = {}
        self.rx_time: dict[str, list[float]] = {}

    def publisher(self, msg_type, topic: str, qos=10):
        """Add (or get) a publisher on `topic`."""
        if topic not in self.pubs:
            self.pubs[topic] = self.create_publisher(msg_type, topic, qos)
        return self.pubs[topic]

    def collect(self, msg_type, topic: str, qos=10) -> list:
        """Subscribe to `topic`; messages go to `self.got[topic]` (receipt times beside)."""
        self.got[topic] = []
        self.rx_time[topic] = []

        def store(msg, topic=topic):
            self.got[topic].append(msg)
            self.rx_time[topic].append(time.perf_counter())
        self.create_subscription(msg_type, topic, store, qos)
        return self.got[topic]

    def wait_matched(self, executor, timeout: float = 10.0) -> bool:
        """Wait until every publisher has a subscriber and every subscription a publisher."""
        subs = list(self.subscriptions)

        def matched() -> bool:
            return all(p.get_subscription_count() > 0 for p in self.pubs.values()) and all(
                s.get_publisher_count() > 0 for s in subs)
        return spin_until(executor, matched, timeout)
