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
The simulator's ground truth and the planner's status on standard messages.

- `/sim/safety`, std_msgs/Float64MultiArray: data = [t [s], clearance [m], collision (0/1)],
  its single layout dimension labelled 't,clearance,collision' (the true pose itself goes on
  `/sim/ground_truth` as nav_msgs/Odometry, same stamp);
- `/planner_status`, diagnostic_msgs/DiagnosticArray with one DiagnosticStatus named
  'mld_nav/planner': message 'idle' | 'running' | 'reached' | 'failed', level OK / OK / OK /
  ERROR, values 'reason', 'mode' and 'step_time' (planner compute time [s]); header.stamp
  is the stamp of the scan decided on.
"""

from __future__ import annotations

import math
from typing import NamedTuple

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from mld_nav.types import Status
from msg_adapters.errors import AdapterError
from msg_adapters.rules import SAFETY_LABEL, safety_values
from msg_adapters.stamps import sec_to_stamp, stamp_to_sec
from rosgraph_msgs.msg import Clock
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

__all__ = ['PlannerStatus', 'safety_to_msg', 'safety_from_msg', 'status_to_msg', 'status_from_msg',
           'clock_to_msg', 'SAFETY_LABEL', 'STATUS_NAME', 'IDLE']

STATUS_NAME = 'mld_nav/planner'
IDLE = 'idle'  # the status text before any goal


class PlannerStatus(NamedTuple):
    """The planner's status as read back from its message."""

    status: Status | None  # None: idle, no goal yet
    reason: str
    t: float  # [s] stamp of the scan decided on
    mode: str = ''
    step_time: float = math.nan  # [s]


def safety_to_msg(t: float, clearance: float, collision: bool) -> Float64MultiArray:
    """Pack the simulator's safety ground truth at time `t` [s]."""
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label=SAFETY_LABEL, size=3, stride=3)]
    msg.data = [float(t), float(clearance), 1.0 if collision else 0.0]
    return msg


def safety_from_msg(msg: Float64MultiArray) -> tuple[float, float, bool]:
    """Return (t [s], clearance [m], collision); a message of another layout raises."""
    return safety_values(msg)


def status_to_msg(status: Status | None, reason: str, t: float, mode: str = '',
                  step_time: float = math.nan, hardware_id: str = '') -> DiagnosticArray:
    """Return the planner's status; `None` means idle (no goal yet)."""
    text = IDLE if status is None else status.value
    level = DiagnosticStatus.ERROR if status is Status.FAILED else DiagnosticStatus.OK
    st = DiagnosticStatus(level=level, name=STATUS_NAME, message=text,
                          hardware_id=hardware_id,
                          values=[KeyValue(key='reason', value=reason),
                                  KeyValue(key='mode', value=mode),
                                  KeyValue(key='step_time', value=repr(float(step_time)))])
    msg = DiagnosticArray(status=[st])
    msg.header.stamp = sec_to_stamp(t)
    return msg


def status_from_msg(msg: DiagnosticArray) -> PlannerStatus:
    """Read the planner's entry of a status message; a message without one raises."""
    for st in msg.status:
        if st.name != STATUS_NAME:
            continue
        values = {kv.key: kv.value for kv in st.values}
        status = None
        if st.message != IDLE:
            try:
                status = Status(st.message)
            except ValueError:
                raise AdapterError(f'unknown planner status {st.message!r}') from None
        try:
            step_time = float(values.get('step_time', 'nan'))
        except ValueError:
            step_time = math.nan
        return PlannerStatus(status, values.get('reason', ''), stamp_to_sec(msg.header.stamp),
                             values.get('mode', ''), step_time)
    raise AdapterError(f'no {STATUS_NAME!r} entry in the status message')


def clock_to_msg(t: float) -> Clock:
    """Return a /clock message for sim time `t` [s]."""
    return Clock(clock=sec_to_stamp(t))
