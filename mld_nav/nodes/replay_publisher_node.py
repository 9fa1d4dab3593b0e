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
The replay's publish mode: a bag's /scan, /odom and /clock (and its goal) put back on DDS.

    ros2 run mld_nav replay publish BAG [--rate 2.0]      (or `mld_nav replay publish`)

Messages go out in the bag's order, paced by their own recorded time (the header stamp of
/scan and /odom, the value of /clock), at `rate` times the recorded speed, so a planner node
with `use_sim_time` runs on the recording as if live. A bag without /clock gets one
synthesized from that time before each message. The first goal on the goal topic is
published first (transient local), unless `--no-goal`. Messages are re-created from their
CDR bytes (`rclpy.serialization.deserialize_message`), unchanged.
"""

from __future__ import annotations

import argparse
import time

from geometry_msgs.msg import PoseStamped
from mld_nav.replay.errors import ReplayError
from mld_nav.replay.reader import BagReader, TopicNames
from msg_adapters.rosbags_adapters import stamp_to_ns
from nav_msgs.msg import Odometry
import rclpy
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data, QoSDurabilityPolicy, QoSProfile
from rclpy.serialization import deserialize_message
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan

__all__ = ['ReplayPublisherNode', 'main']

RELIABLE = QoSProfile(depth=10)
LATCHED = QoSProfile(depth=1, durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)
MSG_CLASSES = {'scan': LaserScan, 'odom': Odometry, 'clock': Clock, 'goal': PoseStamped}


class ReplayPublisherNode(Node):
    """Publish a bag's scans, odometry and clock at a multiple of the recorded rate."""

    def __init__(self, bag: str, *, rate: float = 1.0, topics: TopicNames | None = None,
                 publish_goal: bool = True, recover: bool = False) -> None:
        super().__init__('replay_publisher')
        self.recover = recover
        if not rate > 0.0:
            raise ReplayError(f'--rate must be > 0, got {rate}')
        self.bag, self.rate = bag, rate
        self.topics = topics or TopicNames()
        self.publish_goal = publish_goal
        self.pubs = {
            'scan': self.create_publisher(LaserScan, 'scan', qos_profile_sensor_data),
            'odom': self.create_publisher(Odometry, 'odom', RELIABLE),
            'clock': self.create_publisher(Clock, 'clock', RELIABLE),
            'goal': self.create_publisher(PoseStamped, 'goal_pose', LATCHED),
        }
        self.published = dict.fromkeys(self.pubs, 0)

    def wait_for_subscribers(self, count: int, timeout: float = 10.0) -> bool:
        """Wait until `count` subscribers are matched on /scan, /odom and /clock."""
        deadline = time.monotonic() + timeout
        roles = ('scan', 'odom', 'clock')
        while time.monotonic() < deadline:
            if all(self.pubs[r].get_subscription_count() >= count for r in roles):
                return True
            time.sleep(0.05)
        return False

    def play(self) -> dict:
        """Publish the whole bag; returns the number of messages published per role."""
        with BagReader(self.bag, self.topics, required=('scan', 'odom'),
                       recover=self.recover) as reader:
            has_clock = 'clock' in reader.roles
            if self.publish_goal and 'goal' in reader.roles:
                for m in reader.messages(roles=('goal',), decode=False):
                    self._publish('goal', m.raw)
                    break
            t0_bag = t0_wall = None
            newest = 0
            for m in reader.messages(roles=('scan', 'odom', 'clock'), decode=False):
                if not rclpy.ok():
                    break
                msg = deserialize_message(m.raw, MSG_CLASSES[m.role])
                bag_ns = stamp_to_ns(msg.clock if m.role == 'clock' else msg.header.stamp)
                newest = max(newest, bag_ns)
                if t0_bag is None:
                    t0_bag, t0_wall = newest, time.monotonic()
                delay = t0_wall + (newest - t0_bag) * 1e-9 / self.rate - time.monotonic()
                if delay > 0.0:
                    time.sleep(delay)
                if not has_clock and m.role != 'clock':
                    self.pubs['clock'].publish(_clock(newest))
                    self.published['clock'] += 1
                self.pubs[m.role].publish(msg)
                self.published[m.role] += 1
        return dict(self.published)

    def _publish(self, role: str, raw: bytes) -> None:
        self.pubs[role].publish(deserialize_message(raw, MSG_CLASSES[role]))
        self.published[role] += 1


def _clock(ns: int) -> Clock:
    msg = Clock()
    msg.clock.sec, msg.clock.nanosec = divmod(int(ns), 1_000_000_000)
    return msg


def _parser() -> argparse.ArgumentParser:
    from mld_nav.replay.cli import ArgParser, positive
    d = TopicNames()
    p = ArgParser(prog='mld_nav replay publish',
                  description='replay /scan, /odom, /clock of a bag onto DDS')
    p.add_argument('bag')
    p.add_argument('--rate', type=positive, default=1.0, help='multiple of the recorded speed')
    p.add_argument('--wait-subscribers', type=int, default=1, metavar='N',
                   help='wait (up to 10 s) for N subscribers of each topic (0: no wait)')
    p.add_argument('--no-goal', action='store_true', help="do not publish the bag's goal")
    p.add_argument('--recover', action='store_true',
                   help='read a truncated MCAP up to its last complete record')
    for role in ('scan', 'odom', 'clock', 'goal'):
        p.add_argument(f'--{role}-topic', dest=f'{role}_topic', default=getattr(d, role),
                       help=f'topic of the {role} in the bag (default %(default)s)')
    return p


def main(argv: list[str] | None = None) -> int:
    """Entry point; ROS arguments after `--ros-args` go to rclpy."""
    import sys
    argv = list(sys.argv[1:] if argv is None else argv)
    ros_args = argv[argv.index('--ros-args'):] if '--ros-args' in argv else []
    try:
        a = _parser().parse_args(argv[:len(argv) - len(ros_args)])
    except ReplayError as exc:
        print(f'mld_nav replay publish: error: {exc}', file=sys.stderr)
        return 2
    topics = TopicNames(scan=a.scan_topic, odom=a.odom_topic, clock=a.clock_topic,
                        goal=a.goal_topic)
    rclpy.init(args=['replay_publisher', *ros_args])
    node = None
    try:
        node = ReplayPublisherNode(a.bag, rate=a.rate, topics=topics,
                                   publish_goal=not a.no_goal, recover=a.recover)
        if a.wait_subscribers and not node.wait_for_subscribers(a.wait_subscribers):
            node.get_logger().warning('no subscribers yet; publishing anyway')
        counts = node.play()
        node.get_logger().info(f'replayed {a.bag}: {counts}')
        return 0
    except ReplayError as exc:
        print(f'mld_nav replay publish: error: {exc}', file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 0
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
