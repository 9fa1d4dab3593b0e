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
Writing rosbag2 recordings from core types, without ROS.

For tests, benchmarks and users who want a bag to try the replay on.

`BagWriter` writes /scan, /odom, /cmd_vel, /clock and /goal_pose in MCAP or sqlite3 storage
(rosbags serializes its own message objects to CDR). `synthetic_run` generates a long,
deterministic recording: a robot circling a walled room past a moving disc, scans by exact
ray casting (numpy), so a bag of any length can be made in seconds.
"""

from __future__ import annotations

from collections.abc import Iterator
import math
from pathlib import Path

from mld_nav.planner_base import Planner, RobotLimits
from mld_nav.replay.reader import TopicNames
from mld_nav.types import Decision, Goal, Pose2D, Scan, StaticMap, Twist2D
from msg_adapters.rosbags_adapters import (clock_to_rosbags, goal_to_rosbags,
                                           odometry_from_rosbags, odometry_to_rosbags,
                                           safety_to_rosbags, scan_from_rosbags, scan_to_rosbags,
                                           twist_to_rosbags, TYPESTORE)
import numpy as np
from rosbags.rosbag2 import StoragePlugin, Writer

__all__ = ['BagWriter', 'room_ranges', 'synthetic_run', 'write_synthetic_bag', 'WireFaithful',
           'write_recorded_steps', 'ROOM_HALF']

ROOM_HALF = 6.0  # [m] the synthetic room is [-6, 6]^2


class BagWriter:
    """A rosbag2 writer for the replay's topics (context manager)."""

    def __init__(self, path: str | Path, storage: str = 'mcap',
                 topics: TopicNames | None = None) -> None:
        plugin = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}[storage]
        self.topics = topics or TopicNames()
        self._writer = Writer(Path(path), version=9, storage_plugin=plugin)
        self._conns: dict[tuple[str, str], object] = {}

    def __enter__(self) -> BagWriter:
        self._writer.open()
        return self

    def __exit__(self, *exc) -> None:
        self._writer.close()

    def connection(self, topic: str, msgtype: str):
        """Return the connection of (topic, type), added on first use."""
        key = (topic, msgtype)
        if key not in self._conns:
            self._conns[key] = self._writer.add_connection(topic, msgtype, typestore=TYPESTORE)
        return self._conns[key]

    def write_msg(self, topic: str, msg, log_ns: int) -> None:
        """Serialize a rosbags message object and write it."""
        msgtype = msg.__msgtype__
        self.write_raw(topic, msgtype, log_ns, TYPESTORE.serialize_cdr(msg, msgtype))

    def write_raw(self, topic: str, msgtype: str, log_ns: int, data: bytes) -> None:
        """Write bytes as they are (for corrupt-message tests)."""
        self._writer.write(self.connection(topic, msgtype), int(log_ns), data)

    def scan(self, scan: Scan, stamp_ns: int, log_ns: int | None = None) -> None:
        """Return a LaserScan at `stamp_ns`, logged at `log_ns` (default: the stamp)."""
        self.write_msg(self.topics.scan, scan_to_rosbags(scan, stamp_ns),
                       stamp_ns if log_ns is None else log_ns)

    def odom(self, pose: Pose2D, velocity: Twist2D, stamp_ns: int,
             log_ns: int | None = None) -> None:
        """Return an Odometry at `stamp_ns`."""
        self.write_msg(self.topics.odom, odometry_to_rosbags(pose, velocity, stamp_ns),
                       stamp_ns if log_ns is None else log_ns)

    def cmd_vel(self, cmd: Twist2D, log_ns: int) -> None:
        """Return a Twist logged at `log_ns`."""
        self.write_msg(self.topics.cmd_vel, twist_to_rosbags(cmd), log_ns)

    def clock(self, ns: int) -> None:
        """Return a Clock message."""
        self.write_msg(self.topics.clock, clock_to_rosbags(ns), ns)

    def goal(self, goal: Goal, ns: int = 0) -> None:
        """Return a PoseStamped goal."""
        self.write_msg(self.topics.goal, goal_to_rosbags(goal, ns), ns)


def room_ranges(origin: tuple[float, float], angles: np.ndarray, discs, range_max: float):
    """Ranges [m] from origin along world angles to the room walls and the discs."""
    ox, oy = origin
    c, s = np.cos(angles), np.sin(angles)
    with np.errstate(divide='ignore', invalid='ignore'):
        tx = np.where(c > 0, (ROOM_HALF - ox) / c, np.where(c < 0, (-ROOM_HALF - ox) / c, np.inf))
        ty = np.where(s > 0, (ROOM_HALF - oy) / s, np.where(s < 0, (-ROOM_HALF - oy) / s, np.inf))
    r = np.minimum(tx, ty)
    for cx, cy, rad in discs:
        dx, dy = ox - cx, oy - cy
        b = dx * c + dy * s
        disc = b * b - (dx * dx + dy * dy - rad * rad)
        with np.errstate(invalid='ignore'):
            t = -b - np.sqrt(disc)
        r = np.where((disc >= 0) & (t > 0), np.minimum(r, t), r)
    return np.where(r <= range_max, r, np.inf)


def synthetic_run(n: int, *, dt: float = 0.1, beams: int = 360, seed: int = 0,
                  range_max: float = 6.0) -> Iterator[tuple[int, Scan, Pose2D, Twist2D]]:
    """
    `n` steps of a robot circling the room (radius 3 m, 0.5 m/s) past a disc moving along x.

    Yields (stamp_ns, scan, pose, velocity); ranges carry Gaussian noise (sigma 0.01 m) from
    a generator seeded with `seed`.
    """
    rng = np.random.default_rng(seed)
    v, radius = 0.5, 3.0  # [m/s], [m]
    omega = v / radius
    inc = 2.0 * math.pi / beams
    angles = -math.pi + inc * np.arange(beams)
    for k in range(n):
        t_ns = (k + 1) * int(round(dt * 1e9))
        t = t_ns * 1e-9
        phi = omega * t
        pose = Pose2D(radius * math.cos(phi), radius * math.sin(phi),
                      math.remainder(phi + math.pi / 2.0, 2.0 * math.pi))
        disc_x = 4.0 * math.sin(0.2 * t)  # [m] moves along x at up to 0.8 m/s
        discs = [(disc_x, 0.0, 0.4), (0.0, 4.5, 0.3)]
        r = room_ranges((pose.x, pose.y), angles + pose.theta, discs, range_max)
        r = r + rng.normal(0.0, 0.01, beams)
        scan = Scan(ranges=r, angle_min=-math.pi, angle_increment=inc, range_min=0.05,
                    range_max=range_max, stamp=t)
        yield t_ns, scan, pose, Twist2D(v, omega)


def write_synthetic_bag(path: str | Path, n: int, *, storage: str = 'mcap', beams: int = 360,
                        seed: int = 0, goal: Goal = Goal(-3.0, 0.0, 0.3),
                        cmd: bool = True) -> Path:
    """
    Return a bag of `n` synthetic steps.

    Goal, then per step /clock, /odom, /scan and /cmd_vel.
    """
    with BagWriter(path, storage) as bag:
        bag.goal(goal, 1)
        for t_ns, scan, pose, vel in synthetic_run(n, beams=beams, seed=seed):
            bag.clock(t_ns)
            bag.odom(pose, vel, t_ns)
            bag.scan(scan, t_ns)
            if cmd:
                bag.cmd_vel(vel, t_ns + 1_000_000)  # answered 1 ms after the scan
    return Path(path)


def _through_cdr(msg):
    """Return the message as a subscriber gets it: serialized and deserialized (float32 fields)."""
    raw = TYPESTORE.serialize_cdr(msg, msg.__msgtype__)
    return TYPESTORE.deserialize_cdr(raw, msg.__msgtype__)


class WireFaithful(Planner):
    """
    A planner fed exactly what it would get from a bag.

    The scan and odometry through CDR (LaserScan's float32 fields) and the adapters, t rounded to
    the nanosecond.

    Keeps every step (stamp, scan, pose, velocity, command), so a closed loop run through it
    (e.g. `mld_nav.harness.run_episode`) can be written to a bag with `write_recorded_steps`
    and replayed step for step.
    """

    def __init__(self, inner: Planner) -> None:
        self.inner = inner
        self.name = inner.name
        self.map_based = inner.map_based
        self.steps: list[tuple[int, Scan, Pose2D, Twist2D, Decision]] = []
        self.goal: Goal | None = None

    def reset(self, goal: Goal, static_map: StaticMap | None = None) -> None:
        """Reset the wrapped planner."""
        self.goal = goal
        self.steps.clear()
        self.inner.reset(goal, static_map)

    def step(self, scan: Scan, pose: Pose2D, velocity: Twist2D, t: float) -> Decision:
        """Step the wrapped planner on the message-quantised inputs."""
        ns = int(round(t * 1e9))
        wire_scan = scan_from_rosbags(_through_cdr(scan_to_rosbags(scan, ns)), ns, scan.mount)
        wire_pose, wire_vel = odometry_from_rosbags(
            _through_cdr(odometry_to_rosbags(pose, velocity, ns)))
        decision = self.inner.step(wire_scan, wire_pose, wire_vel, ns * 1e-9)
        self.steps.append((ns, scan, pose, velocity, decision))
        return decision


def write_recorded_steps(path: str | Path, run: WireFaithful, storage: str = 'mcap',
                         answer_ns: int = 1000, limits: RobotLimits | None = None,
                         trajectory=None) -> Path:
    """
    Write a closed loop's steps as a lock-step recording.

    Per step /clock, /odom, /scan, and `answer_ns` later the command the planner node would
    publish (`offline.published_command`). With the run's `trajectory` (a
    `mld_nav.metrics.Trajectory`), also /sim/safety per sample and /odom for the samples
    after the last step (the final observation), as the simulator node publishes them.
    """
    from mld_nav.replay.offline import published_command
    limits = limits or RobotLimits()
    with BagWriter(path, storage) as bag:
        if run.goal is not None:
            bag.goal(run.goal, 0)
        for ns, scan, pose, velocity, decision in run.steps:
            bag.clock(ns)
            bag.odom(pose, velocity, ns)
            bag.scan(scan, ns)
            bag.cmd_vel(published_command(decision, limits), ns + answer_ns)
        if trajectory is not None:
            _write_truth(bag, trajectory, run.steps[-1][0] if run.steps else -1)
    return Path(path)


def _write_truth(bag: BagWriter, traj, last_step_ns: int) -> None:
    for i in range(len(traj)):
        ns = int(round(traj.t[i] * 1e9))
        bag.write_msg('/sim/safety', safety_to_rosbags(traj.t[i], traj.clearance[i],
                                                       traj.collision[i]), ns)
        if ns > last_step_ns:
            bag.odom(Pose2D(traj.x[i], traj.y[i], traj.theta[i]),
                     Twist2D(traj.v[i], traj.omega[i]), ns)
