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
The planner node's MarkerArray: `debug_to_markers` plus what Nav2's controllers show.

Added namespaces: 'footprint' (the robot's outline at its pose, LINE_STRIP, closed),
'candidates' (one LINE_LIST: a segment per candidate heading, as long as its step's 1 m scale,
green when admissible, red when not) and 'command' (LINE_STRIP: the arc the chosen (v, omega)
drives in 1 s, the base's dynamics aside).
"""

from __future__ import annotations

import math

from geometry_msgs.msg import Point
from mld_nav.footprint import outline
from mld_nav.types import Decision, Pose2D
from msg_adapters.markers import _marker, debug_to_markers
import numpy as np
from std_msgs.msg import ColorRGBA
from visualization_msgs.msg import Marker, MarkerArray

__all__ = ['planner_markers', 'command_arc']

FOOTPRINT_COLOUR = ColorRGBA(r=0.95, g=0.75, b=0.1, a=1.0)
ADMISSIBLE_COLOUR = ColorRGBA(r=0.2, g=0.8, b=0.3, a=0.7)
REFUSED_COLOUR = ColorRGBA(r=0.8, g=0.2, b=0.2, a=0.4)
COMMAND_COLOUR = ColorRGBA(r=0.1, g=0.9, b=0.9, a=1.0)
CANDIDATE_LENGTH = 0.6  # [m] drawn length of a candidate heading


def command_arc(pose: Pose2D, v: float, omega: float, seconds: float = 1.0,
                n: int = 11) -> np.ndarray:
    """(n, 2) points [m] of the arc a constant (v, omega) drives from `pose` in `seconds`."""
    t = np.linspace(0.0, seconds, n)
    th = pose.theta + omega * t
    if abs(omega) < 1e-9:
        return np.column_stack((pose.x + v * t * math.cos(pose.theta),
                                pose.y + v * t * math.sin(pose.theta)))
    r = v / omega
    return np.column_stack((pose.x + r * (np.sin(th) - math.sin(pose.theta)),
                            pose.y - r * (np.cos(th) - math.cos(pose.theta))))


def planner_markers(decision: Decision, pose: Pose2D, t: float, limits,
                    frame_id: str = 'odom') -> MarkerArray:
    """Return the planner's view at `pose` (odometry frame) for one decision."""
    out = debug_to_markers(decision.debug, pose, t, frame_id)
    c, s = math.cos(pose.theta), math.sin(pose.theta)
    body = outline(limits)
    ring = _marker('footprint', 0, Marker.LINE_STRIP, t, frame_id, FOOTPRINT_COLOUR)
    ring.points = [Point(x=float(pose.x + c * x - s * y), y=float(pose.y + s * x + c * y))
                   for x, y in np.vstack((body, body[:1]))]
    ring.scale.x = 0.02
    out.markers.append(ring)
    cands = list(decision.debug.candidates)
    if cands:
        fan = _marker('candidates', 0, Marker.LINE_LIST, t, frame_id, ADMISSIBLE_COLOUR)
        fan.scale.x = 0.01
        for cand in cands:
            colour = ADMISSIBLE_COLOUR if cand.admissible else REFUSED_COLOUR
            tip = (pose.x + CANDIDATE_LENGTH * math.cos(cand.heading),
                   pose.y + CANDIDATE_LENGTH * math.sin(cand.heading))
            fan.points += [Point(x=float(pose.x), y=float(pose.y)),
                           Point(x=float(tip[0]), y=float(tip[1]))]
            fan.colors += [colour, colour]
        out.markers.append(fan)
    arc = _marker('command', 0, Marker.LINE_STRIP, t, frame_id, COMMAND_COLOUR)
    arc.points = [Point(x=float(x), y=float(y))
                  for x, y in command_arc(pose, decision.cmd.v, decision.cmd.omega)]
    arc.scale.x = 0.03
    out.markers.append(arc)
    return out
