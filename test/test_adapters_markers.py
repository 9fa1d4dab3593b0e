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

"""Markers, ground truth and planner status adapters."""

from dataclasses import dataclass
import math

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus
from mld_nav.types import DebugInfo, Pose2D, Status, TrackedObstacle
from msg_adapters import (AdapterError, clock_to_msg, debug_to_markers, obstacles_to_markers,
                          safety_from_msg, safety_to_msg, status_from_msg, status_to_msg)
import pytest
from shapely.geometry import Polygon
from std_msgs.msg import Float64MultiArray
from visualization_msgs.msg import Marker


def test_debug_markers_show_tracks_velocities_predictions_and_heading():
    moving = TrackedObstacle(1, 2.0, 1.0, 0.3, vx=0.5, vy=0.0, dynamic=True,
                             predicted=((0.5, 2.25, 1.0), (1.0, 2.5, 1.0)))
    still = TrackedObstacle(2, -1.0, 0.0, 0.2)
    debug = DebugInfo(mode='priority', tracks=(moving, still), chosen_heading=math.pi / 2)
    markers = debug_to_markers(debug, Pose2D(1.0, 1.0, 0.0), 4.0).markers
    assert markers[0].action == Marker.DELETEALL
    by_ns = {}
    for m in markers[1:]:
        by_ns.setdefault(m.ns, []).append(m)
    assert [m.scale.x for m in by_ns['tracks']] == pytest.approx([0.6, 0.4])
    (arrow,) = by_ns['velocities']  # only the moving one
    assert (arrow.points[1].x, arrow.points[1].y) == (2.5, 1.0)
    (line,) = by_ns['predictions']
    assert [(p.x, p.y) for p in line.points] == [(2.0, 1.0), (2.25, 1.0), (2.5, 1.0)]
    (heading,) = by_ns['heading']
    assert heading.points[1].x == pytest.approx(1.0)
    assert heading.points[1].y == pytest.approx(2.0)


@dataclass
class FakeObstacle:
    name: str
    polygon: Polygon
    vx: float
    vy: float
    dynamic: bool


def test_obstacle_markers_outline_each_obstacle():
    box = Polygon([(0, 0), (1, 0), (1, 1), (0, 1)])
    markers = obstacles_to_markers([FakeObstacle('box', box, 0.0, 0.0, False),
                                    FakeObstacle('car', box, 1.0, -1.0, True)], 2.0).markers
    outlines = [m for m in markers if m.ns == 'obstacles']
    assert [m.text for m in outlines] == ['box', 'car']
    assert len(outlines[0].points) == 5  # closed ring
    (arrow,) = [m for m in markers if m.ns == 'obstacle_velocities']
    assert (arrow.points[1].x, arrow.points[1].y) == (1.5, -0.5)


def test_safety_round_trip_and_wrong_layout():
    assert safety_from_msg(safety_to_msg(1.5, 0.25, True)) == (1.5, 0.25, True)
    with pytest.raises(AdapterError, match='safety message has layout'):
        safety_from_msg(Float64MultiArray(data=[1.0, 2.0]))


@pytest.mark.parametrize('status, reason', [(Status.RUNNING, ''), (Status.REACHED, ''),
                                            (Status.FAILED, 'no admissible heading'),
                                            (None, 'no goal')])
def test_status_round_trip(status, reason):
    msg = status_to_msg(status, reason, 3.5, mode='goal_seeking', step_time=0.00125)
    assert status_from_msg(msg) == (status, reason, 3.5, 'goal_seeking', 0.00125)
    assert (msg.status[0].level == DiagnosticStatus.ERROR) == (status is Status.FAILED)


def test_status_without_planner_entry_raises():
    with pytest.raises(AdapterError, match='no .mld_nav/planner. entry'):
        status_from_msg(DiagnosticArray())


def test_clock_carries_sim_time():
    c = clock_to_msg(2.25).clock
    assert (c.sec, c.nanosec) == (2, 250_000_000)
