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
Core debug data and obstacle states -> visualization_msgs/MarkerArray (RViz, Foxglove).

Each array starts with a DELETEALL marker, so tracks that disappeared vanish from the display.
Namespaces: 'tracks' (cylinders), 'velocities' (arrows, 1 s of motion), 'predictions'
(line strips through the predicted centroids), 'heading' (the chosen heading, 1 m long),
'obstacles' (outlines of the simulator's obstacles) and 'obstacle_velocities'.
"""

from __future__ import annotations

from collections.abc import Iterable
import math

from geometry_msgs.msg import Point
from mld_nav.types import DebugInfo, Pose2D
from msg_adapters.stamps import sec_to_stamp
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

__all__ = ['debug_to_markers', 'obstacles_to_markers']

STATIC_COLOUR = ColorRGBA(r=0.5, g=0.5, b=0.5, a=0.8)
DYNAMIC_COLOUR = ColorRGBA(r=0.9, g=0.2, b=0.1, a=0.8)
PATH_COLOUR = ColorRGBA(r=0.1, g=0.4, b=0.9, a=0.9)
HEADING_COLOUR = ColorRGBA(r=0.1, g=0.8, b=0.2, a=1.0)


def _marker(ns: str, mid: int, kind: int, t: float, frame_id: str,
            colour: ColorRGBA) -> Marker:
    m = Marker()
    m.header.stamp = sec_to_stamp(t)
    m.header.frame_id = frame_id
    m.ns, m.id, m.type, m.action = ns, mid, kind, Marker.ADD
    m.pose.orientation.w = 1.0
    m.color = colour
    return m


def _arrow(ns: str, mid: int, t: float, frame_id: str, colour: ColorRGBA,
           start: tuple[float, float], end: tuple[float, float]) -> Marker:
    m = _marker(ns, mid, Marker.ARROW, t, frame_id, colour)
    m.points = [Point(x=float(start[0]), y=float(start[1])),
                Point(x=float(end[0]), y=float(end[1]))]
    m.scale.x, m.scale.y, m.scale.z = 0.03, 0.08, 0.1  # [m] shaft, head diameter, head length
    return m


def _delete_all(t: float, frame_id: str) -> Marker:
    m = _marker('', 0, Marker.ARROW, t, frame_id, ColorRGBA())
    m.action = Marker.DELETEALL
    return m


def debug_to_markers(debug: DebugInfo, pose: Pose2D, t: float,
                     frame_id: str = 'odom') -> MarkerArray:
    """
    Return the planner's view as markers.

    Tracked obstacles, their velocities and predictions, the heading.
    """
    out = [_delete_all(t, frame_id)]
    for k, tr in enumerate(debug.tracks):
        colour = DYNAMIC_COLOUR if tr.dynamic else STATIC_COLOUR
        cyl = _marker('tracks', k, Marker.CYLINDER, t, frame_id, colour)
        cyl.pose.position.x, cyl.pose.position.y = float(tr.x), float(tr.y)
        cyl.scale.x = cyl.scale.y = max(2.0 * float(tr.radius), 0.01)
        cyl.scale.z = 0.1
        out.append(cyl)
        if tr.dynamic:
            out.append(_arrow('velocities', k, t, frame_id, colour, (tr.x, tr.y),
                              (tr.x + tr.vx, tr.y + tr.vy)))
        if tr.predicted:
            line = _marker('predictions', k, Marker.LINE_STRIP, t, frame_id, colour)
            line.points = [Point(x=float(tr.x), y=float(tr.y))] + [
                Point(x=float(px), y=float(py)) for _, px, py in tr.predicted]
            line.scale.x = 0.02
            out.append(line)
    if debug.path:
        line = _marker('path', 0, Marker.LINE_STRIP, t, frame_id, PATH_COLOUR)
        line.points = [Point(x=float(px), y=float(py)) for px, py in debug.path]
        line.scale.x = 0.03
        out.append(line)
    if debug.chosen_heading is not None and math.isfinite(debug.chosen_heading):
        h = float(debug.chosen_heading)
        out.append(_arrow('heading', 0, t, frame_id, HEADING_COLOUR, (pose.x, pose.y),
                          (pose.x + math.cos(h), pose.y + math.sin(h))))
    return MarkerArray(markers=out)


def obstacles_to_markers(states: Iterable, t: float, frame_id: str = 'odom') -> MarkerArray:
    """
    Return the simulator's obstacles as outlines (and velocity arrows for moving ones).

    `states` are objects with `name`, `polygon` (shapely), `vx`, `vy` [m/s] and `dynamic`
    (sim_world's ObstacleState); the marker text holds the name.
    """
    out = [_delete_all(t, frame_id)]
    for k, s in enumerate(states):
        colour = DYNAMIC_COLOUR if s.dynamic else STATIC_COLOUR
        line = _marker('obstacles', k, Marker.LINE_STRIP, t, frame_id, colour)
        line.points = [Point(x=float(x), y=float(y)) for x, y in s.polygon.exterior.coords]
        line.scale.x = 0.03
        line.text = str(s.name)
        out.append(line)
        if s.dynamic:
            c = s.polygon.centroid
            out.append(_arrow('obstacle_velocities', k, t, frame_id, colour, (c.x, c.y),
                              (c.x + s.vx, c.y + s.vy)))
    return MarkerArray(markers=out)
