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
Conversions between rosbags message objects and the core types, for the rosbag replay.

rosbags deserializes CDR into its own typestore classes (no rclpy needed), with the same field
names as the ROS messages. These pure functions turn them into `Scan`, `Pose2D` and `Twist2D`,
and build rosbags-typed `Twist` and `MarkerArray` messages from a planner's `Decision`, which
`typestore.serialize_cdr` writes to an output bag without DDS.
"""

from __future__ import annotations

import math

from mld_nav.types import Decision, Goal, Pose2D, Scan, Twist2D
from msg_adapters.errors import AdapterError
from msg_adapters.rules import (check_scan_fields, clean_ranges, SAFETY_LABEL, safety_values,
                                twist_values, yaw_from_quaternion)
import numpy as np
from rosbags.typesys import get_typestore, Stores

__all__ = ['TYPESTORE', 'stamp_to_ns', 'ns_to_stamp', 'yaw_from_quaternion',
           'scan_from_rosbags', 'odometry_from_rosbags', 'twist_from_rosbags',
           'goal_from_rosbags', 'twist_to_rosbags', 'status_to_rosbags', 'clock_to_rosbags',
           'markers_from_decision', 'scan_to_rosbags', 'odometry_to_rosbags', 'goal_to_rosbags',
           'safety_from_rosbags', 'safety_to_rosbags']

TYPESTORE = get_typestore(Stores.ROS2_JAZZY)
_T = TYPESTORE.types


def stamp_to_ns(stamp) -> int:
    """Return a builtin_interfaces/Time as integer nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def ns_to_stamp(ns: int):
    """Integer nanoseconds as a builtin_interfaces/Time."""
    sec, nanosec = divmod(int(ns), 1_000_000_000)
    return _T['builtin_interfaces/msg/Time'](sec=sec, nanosec=nanosec)


def scan_from_rosbags(msg, stamp_ns: int | None = None, mount: Pose2D | None = None) -> Scan:
    """
    Convert a sensor_msgs/LaserScan to a `Scan`, by the rules of `msg_adapters.laser`.

    The geometry comes from the message's own angle fields. `stamp_ns` overrides the header
    stamp (the replay passes the log time when a driver left the stamp at zero); `mount` is
    the sensor pose in the base frame (a bag has no static transform we could read).
    Raises AdapterError for a scan the planner node would reject.
    """
    check_scan_fields(msg)
    ns = stamp_to_ns(msg.header.stamp) if stamp_ns is None else stamp_ns
    r_min, r_max = float(msg.range_min), float(msg.range_max)
    ranges = clean_ranges(msg.ranges, r_min, r_max)
    return Scan(ranges=ranges, angle_min=float(msg.angle_min),
                angle_increment=float(msg.angle_increment), range_min=r_min,
                range_max=r_max, stamp=ns * 1e-9, mount=mount or Pose2D())


def _twist2d(twist, name: str) -> Twist2D:
    return Twist2D(*twist_values(twist, name))


def odometry_from_rosbags(msg) -> tuple[Pose2D, Twist2D]:
    """Convert a nav_msgs/Odometry to (pose in its frame, velocity in the child frame)."""
    p = msg.pose.pose
    x, y = float(p.position.x), float(p.position.y)
    if not (math.isfinite(x) and math.isfinite(y)):
        raise AdapterError(f'odometry position has non-finite values: ({x}, {y})')
    pose = Pose2D(x, y, yaw_from_quaternion(p.orientation))
    return pose, _twist2d(msg.twist.twist, 'odometry twist')


def twist_from_rosbags(msg) -> Twist2D:
    """Convert a geometry_msgs/Twist or TwistStamped to a `Twist2D`."""
    return _twist2d(msg.twist if hasattr(msg, 'header') else msg, 'twist')


def goal_from_rosbags(msg, tolerance: float = 0.2) -> Goal:
    """
    Return a Goal from a geometry_msgs/PoseStamped.

    Its frame is taken to be the odometry frame.
    """
    x, y = float(msg.pose.position.x), float(msg.pose.position.y)
    if not (math.isfinite(x) and math.isfinite(y)):
        raise AdapterError(f'goal position has non-finite values: ({x}, {y})')
    return Goal(x, y, float(tolerance))


def twist_to_rosbags(cmd: Twist2D):
    """Return a geometry_msgs/Twist carrying a planner command."""
    vec = _T['geometry_msgs/msg/Vector3']
    return _T['geometry_msgs/msg/Twist'](linear=vec(x=float(cmd.v), y=0.0, z=0.0),
                                         angular=vec(x=0.0, y=0.0, z=float(cmd.omega)))


def _header(ns: int, frame_id: str):
    return _T['std_msgs/msg/Header'](stamp=ns_to_stamp(ns), frame_id=frame_id)


def scan_to_rosbags(scan: Scan, stamp_ns: int, frame_id: str = 'base_scan'):
    """Return a sensor_msgs/LaserScan of a `Scan` (ranges float32, as on the wire)."""
    n = len(scan)
    return _T['sensor_msgs/msg/LaserScan'](
        header=_header(stamp_ns, frame_id), angle_min=float(scan.angle_min),
        angle_max=float(scan.angle_min + scan.angle_increment * (n - 1)),
        angle_increment=float(scan.angle_increment), time_increment=0.0, scan_time=0.0,
        range_min=float(scan.range_min), range_max=float(scan.range_max),
        ranges=np.asarray(scan.ranges, dtype=np.float32),
        intensities=np.zeros(0, dtype=np.float32))


def odometry_to_rosbags(pose: Pose2D, velocity: Twist2D, stamp_ns: int,
                        frame_id: str = 'odom', child_frame_id: str = 'base_link'):
    """Return a nav_msgs/Odometry of a planar pose and body velocity."""
    vec, pt = _T['geometry_msgs/msg/Vector3'], _point
    quat = _T['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=math.sin(pose.theta / 2.0),
                                              w=math.cos(pose.theta / 2.0))
    cov = np.zeros(36, dtype=np.float64)
    pose_msg = _T['geometry_msgs/msg/PoseWithCovariance'](
        pose=_T['geometry_msgs/msg/Pose'](position=pt(pose.x, pose.y), orientation=quat),
        covariance=cov)
    twist = _T['geometry_msgs/msg/Twist'](linear=vec(x=float(velocity.v), y=0.0, z=0.0),
                                          angular=vec(x=0.0, y=0.0, z=float(velocity.omega)))
    return _T['nav_msgs/msg/Odometry'](
        header=_header(stamp_ns, frame_id), child_frame_id=child_frame_id, pose=pose_msg,
        twist=_T['geometry_msgs/msg/TwistWithCovariance'](twist=twist, covariance=cov.copy()))


def goal_to_rosbags(goal: Goal, stamp_ns: int = 0, frame_id: str = 'odom'):
    """Return a geometry_msgs/PoseStamped at the goal (identity orientation)."""
    quat = _T['geometry_msgs/msg/Quaternion'](x=0.0, y=0.0, z=0.0, w=1.0)
    return _T['geometry_msgs/msg/PoseStamped'](
        header=_header(stamp_ns, frame_id),
        pose=_T['geometry_msgs/msg/Pose'](position=_point(goal.x, goal.y), orientation=quat))


def safety_from_rosbags(msg) -> tuple[float, float, bool]:
    """
    Return the simulator's /sim/safety (Float64MultiArray) as a tuple.

    (t [s], clearance [m], collision).
    """
    return safety_values(msg)


def safety_to_rosbags(t: float, clearance: float, collision: bool):
    """Return the simulator's /sim/safety message (Float64MultiArray [t, clearance, collision])."""
    dim = _T['std_msgs/msg/MultiArrayDimension'](label=SAFETY_LABEL, size=3, stride=3)
    return _T['std_msgs/msg/Float64MultiArray'](
        layout=_T['std_msgs/msg/MultiArrayLayout'](dim=[dim], data_offset=0),
        data=np.array([t, clearance, 1.0 if collision else 0.0], dtype=np.float64))


def status_to_rosbags(decision: Decision):
    """Return a std_msgs/String 'status|mode|reason' for one decision."""
    d = decision
    return _T['std_msgs/msg/String'](data=f'{d.status.value}|{d.debug.mode}|{d.reason}')


def clock_to_rosbags(ns: int):
    """Return a rosgraph_msgs/Clock at `ns` nanoseconds."""
    return _T['rosgraph_msgs/msg/Clock'](clock=ns_to_stamp(ns))


def _color(rgba: tuple[float, float, float, float]):
    return _T['std_msgs/msg/ColorRGBA'](r=rgba[0], g=rgba[1], b=rgba[2], a=rgba[3])


def _point(x: float, y: float, z: float = 0.0):
    return _T['geometry_msgs/msg/Point'](x=float(x), y=float(y), z=float(z))


# the mapping of msg_adapters.markers.debug_to_markers (colours RGBA, scales [m])
STATIC_COLOUR = (0.5, 0.5, 0.5, 0.8)
DYNAMIC_COLOUR = (0.9, 0.2, 0.1, 0.8)
PATH_COLOUR = (0.1, 0.4, 0.9, 0.9)
HEADING_COLOUR = (0.1, 0.8, 0.2, 1.0)
ARROW_SCALE = (0.03, 0.08, 0.1)  # shaft, head diameter, head length


def _marker(header, ns: str, mid: int, kind: int, colour, *, x=0.0, y=0.0,
            scale=(0.0, 0.0, 0.0), points=(), action: int = 0):
    """One visualization_msgs/Marker, every other field at its ROS default."""
    pose = _T['geometry_msgs/msg/Pose'](
        position=_point(x, y), orientation=_T['geometry_msgs/msg/Quaternion'](
            x=0.0, y=0.0, z=0.0, w=1.0))
    empty = _T['std_msgs/msg/Header'](stamp=ns_to_stamp(0), frame_id='')
    return _T['visualization_msgs/msg/Marker'](
        header=header, ns=ns, id=mid, type=kind, action=action, pose=pose,
        scale=_T['geometry_msgs/msg/Vector3'](x=scale[0], y=scale[1], z=scale[2]),
        color=_color(colour),
        lifetime=_T['builtin_interfaces/msg/Duration'](sec=0, nanosec=0),
        frame_locked=False, points=[_point(*p) for p in points], colors=[],
        texture_resource='',
        texture=_T['sensor_msgs/msg/CompressedImage'](
            header=empty, format='', data=np.zeros(0, dtype=np.uint8)),
        uv_coordinates=[], text='', mesh_resource='',
        mesh_file=_T['visualization_msgs/msg/MeshFile'](
            filename='', data=np.zeros(0, dtype=np.uint8)),
        mesh_use_embedded_materials=False)


def markers_from_decision(decision: Decision, pose: Pose2D, stamp_ns: int,
                          frame_id: str = 'odom'):
    """
    Return a visualization_msgs/MarkerArray of the planner's view, as `debug_to_markers` draws it.

    A DELETEALL first; per tracked obstacle (index k) a cylinder in 'tracks' (red: moving,
    grey: static), for moving ones an arrow of 1 s of velocity in 'velocities', its predicted
    centroids as a line strip in 'predictions'; the planned path in 'path'; the chosen
    heading as a 1 m arrow in 'heading'. Same message, built without rclpy.
    """
    M = _T['visualization_msgs/msg/Marker']
    debug = decision.debug
    header = _T['std_msgs/msg/Header'](stamp=ns_to_stamp(stamp_ns), frame_id=frame_id)
    out = [_marker(header, '', 0, M.ARROW, (0.0, 0.0, 0.0, 0.0), action=M.DELETEALL)]
    for k, tr in enumerate(debug.tracks):
        colour = DYNAMIC_COLOUR if tr.dynamic else STATIC_COLOUR
        d = max(2.0 * float(tr.radius), 0.01)
        out.append(_marker(header, 'tracks', k, M.CYLINDER, colour, x=tr.x, y=tr.y,
                           scale=(d, d, 0.1)))
        if tr.dynamic:
            out.append(_marker(header, 'velocities', k, M.ARROW, colour, scale=ARROW_SCALE,
                               points=[(tr.x, tr.y), (tr.x + tr.vx, tr.y + tr.vy)]))
        if tr.predicted:
            pts = [(tr.x, tr.y)] + [(px, py) for _, px, py in tr.predicted]
            out.append(_marker(header, 'predictions', k, M.LINE_STRIP, colour,
                               scale=(0.02, 0.0, 0.0), points=pts))
    if debug.path:
        out.append(_marker(header, 'path', 0, M.LINE_STRIP, PATH_COLOUR,
                           scale=(0.03, 0.0, 0.0), points=list(debug.path)))
    h = debug.chosen_heading
    if h is not None and math.isfinite(h):
        tip = (pose.x + math.cos(h), pose.y + math.sin(h))
        out.append(_marker(header, 'heading', 0, M.ARROW, HEADING_COLOUR, scale=ARROW_SCALE,
                           points=[(pose.x, pose.y), tip]))
    return _T['visualization_msgs/msg/MarkerArray'](markers=out)
