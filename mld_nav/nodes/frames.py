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
The planner node's frames (REP-105).

Which base frame the odometry names, and what a goal or a scan frame means, through tf2 when it is
importable and the parameters otherwise.

`BaseFrame`: with `base_frame: ''` (the default) the node adopts the odometry's child frame,
`base_footprint` (TurtleBot3) or `base_link` (most others) alike, and then holds it: a later
odometry message naming another child frame is malformed. `Transforms`: the scan's pose in
the base frame (a static transform, looked up once per scan frame) and a goal's position in
the odometry frame (map -> odom included), from a tf2 buffer; without tf2 the scan pose is the
`scan_mount` parameter and a goal must be in one of `goal_frames`, taken as the odometry frame.
"""

from __future__ import annotations

from mld_nav.types import Pose2D

__all__ = ['BaseFrame', 'Transforms', 'TransformError', 'COMMON_BASES']

COMMON_BASES = ('base_footprint', 'base_link')


class TransformError(ValueError):
    """A transform the node needs and cannot get; the message says which and why."""


class BaseFrame:
    """The robot's base frame: the configured one, else the first odometry child frame."""

    def __init__(self, configured: str = '') -> None:
        self.configured = configured or None
        self.adopted: str | None = None

    @property
    def name(self) -> str:
        """Return the base frame in use ('base_link' until odometry names one)."""
        return self.configured or self.adopted or 'base_link'

    @property
    def known(self) -> bool:
        """Tell whether the base frame is configured or adopted from the odometry."""
        return (self.configured or self.adopted) is not None

    def check(self, child_frame_id: str) -> str:
        """'' when an odometry message's child frame is the base frame, else the reason."""
        expected = self.configured or self.adopted
        if expected is None:
            if not child_frame_id:
                return 'odometry has no child_frame_id (set base_frame)'
            self.adopted = child_frame_id
            return ''
        if child_frame_id != expected:
            how = 'base_frame' if self.configured else 'the first odometry message'
            return (f'odometry child frame is {child_frame_id!r}, expected {expected!r} '
                    f'(from {how})')
        return ''


class Transforms:
    """
    Frame lookups for the planner node.

    Parameters
    ----------
    odom_frame : the odometry frame, where the planner works
    scan_mount : the fallback pose of the scanner in the base frame [m, m, rad]
    goal_frames : the fallback frames a goal may name (taken as the odometry frame)
    buffer : a tf2 buffer (anything with `lookup_transform(target, source, time)` returning a
        geometry_msgs/TransformStamped), or None: the parameters alone
    latest : the time argument that asks the buffer for the latest transform

    """

    def __init__(self, odom_frame: str, scan_mount: tuple[float, float, float],
                 goal_frames: tuple[str, ...], buffer=None, latest=None) -> None:
        self.odom_frame = odom_frame
        self.mount = Pose2D(*scan_mount)
        self.goal_frames = goal_frames
        self.buffer = buffer
        self._latest = latest
        self._mounts: dict[tuple[str, str], Pose2D] = {}

    @property
    def source(self) -> str:
        """'tf2' or 'parameters'."""
        return 'parameters' if self.buffer is None else 'tf2'

    def _lookup(self, target: str, source: str) -> Pose2D:
        from msg_adapters.transforms import pose_from_transform
        try:
            msg = self.buffer.lookup_transform(target, source, self._latest)
        except Exception as exc:  # noqa: BLE001 - tf2's exceptions differ by version
            raise TransformError(f'no transform {target} <- {source}: '
                                 f'{type(exc).__name__}: {exc}') from None
        return pose_from_transform(msg)

    def scan_mount(self, scan_frame: str, base_frame: str) -> Pose2D:
        """Return the scan frame's pose in the base frame (cached: a mount does not move)."""
        if self.buffer is None or not scan_frame or scan_frame == base_frame:
            return self.mount if self.buffer is None else Pose2D()
        key = (base_frame, scan_frame)
        if key not in self._mounts:
            self._mounts[key] = self._lookup(base_frame, scan_frame)
        return self._mounts[key]

    def goal_in_odom(self, frame: str, x: float, y: float) -> tuple[float, float]:
        """Return a goal position given in `frame`, in the odometry frame."""
        frame = frame or self.odom_frame
        if frame == self.odom_frame:
            return x, y
        if self.buffer is None:
            if frame in self.goal_frames:
                return x, y
            raise TransformError(f'goal frame is {frame!r}: without tf2 a goal must be in one '
                                 f'of {list(self.goal_frames)} (goal_frames)')
        from msg_adapters.transforms import compose
        p = compose(self._lookup(self.odom_frame, frame), Pose2D(x, y))
        return p.x, p.y


def tf2_buffer(node):
    """
    Return a tf2 buffer with a listener on `node`, and the 'latest' time argument.

    The listener takes /tf and /tf_static; (None, None) when tf2_ros is not importable (the
    parameters stand in).
    """
    try:
        from rclpy.time import Time
        import tf2_ros
    except ImportError:
        return None, None
    buffer = tf2_ros.Buffer()
    node._tf_listener = tf2_ros.TransformListener(buffer, node)  # kept alive with the node
    return buffer, Time()
