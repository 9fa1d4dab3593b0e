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
The base's command delay: where the robot will be when the command sent now takes effect.

A base that applies each command `RobotLimits.control_delay` seconds after it is sent (a
configured value, as a robot's configuration states it: bus, driver and motor-controller
latency) is still driving the commands sent in the last `control_delay` seconds when a new
one is decided. A planner that decides from the measured pose plans a command that acts
from a pose the robot has already left, and a stopping rule that assumes braking starts now
is late by the delay. `CommandForecast` keeps the commands sent, and `forecast` rolls the
base forward over the delay on them (the velocity following each command within the
acceleration limits, exact arcs), from the measured pose and velocity: the state the
decision layers plan from. `shifted_frame` brings the tracker's predictions to the same
instant. With no delay the forecast is the measurement itself.
"""

from __future__ import annotations

from collections import deque
import dataclasses
import math

from mld_nav.planner_base import RobotLimits
from mld_nav.types import Pose2D, Twist2D, wrap_angle
import numpy as np

__all__ = ['CommandForecast', 'arc', 'shifted_frame']

TIME_EPS = 1e-6  # [s] a command due this close to a time is in force at it


def arc(pose: Pose2D, v: float, omega: float, h: float) -> Pose2D:
    """Pose after `h` [s] at constant (v, omega) from `pose` (eqs. 1-3 solved exactly)."""
    dphi = omega * h
    if abs(dphi) < 1e-9:
        return Pose2D(pose.x + v * h * math.cos(pose.theta), pose.y + v * h * math.sin(
            pose.theta), wrap_angle(pose.theta + dphi))
    chord = 2.0 * v / omega * math.sin(0.5 * dphi)
    mid = pose.theta + 0.5 * dphi
    return Pose2D(pose.x + chord * math.cos(mid), pose.y + chord * math.sin(mid),
                  wrap_angle(pose.theta + dphi))


def _follow(target: Twist2D, current: Twist2D, lim: RobotLimits, h: float) -> Twist2D:
    """Return the velocity the base holds over `h` [s] when asked for `target` (its limits)."""
    v = min(max(target.v, lim.min_v), lim.max_v)
    w = min(max(target.omega, -lim.max_omega), lim.max_omega)
    dv, dw = lim.acc_v * h, lim.acc_omega * h
    return Twist2D(min(max(v, current.v - dv), current.v + dv),
                   min(max(w, current.omega - dw), current.omega + dw))


class CommandForecast:
    """The commands sent in the last `control_delay` seconds, and the state they lead to."""

    def __init__(self, limits: RobotLimits):
        self.limits = limits
        self.delay = float(limits.control_delay)
        self._sent: deque[tuple[float, Twist2D]] = deque()  # (time sent [s], command)

    def reset(self) -> None:
        """Forget the commands sent (a new run, a clock that jumped)."""
        self._sent.clear()

    def record(self, t: float, cmd: Twist2D) -> None:
        """Keep the command sent at `t` [s]; a second one at the same `t` replaces the first."""
        if self.delay <= 0.0:
            return
        if self._sent and t == self._sent[-1][0]:
            self._sent.pop()  # the same step: what was really sent (`MLDPlanner.sent`)
        elif self._sent and t < self._sent[-1][0]:
            self._sent.clear()  # the clock went back: the old queue means nothing
        self._sent.append((float(t), cmd))

    def forecast(self, pose: Pose2D, velocity: Twist2D, t: float) -> tuple[Pose2D, Twist2D]:
        """
        Return the pose and velocity at t + `control_delay`, from the measured ones at `t`.

        Over the delay the base follows the command in force at each instant (the last sent at
        least `control_delay` before it; before any, the velocity measured).
        """
        if self.delay <= 0.0:
            return pose, velocity
        d = self.delay
        while len(self._sent) > 1 and self._sent[1][0] + d <= t + TIME_EPS:
            self._sent.popleft()  # superseded before now
        # (start of its effect [s from now], command); the one in force now first
        pieces: list[tuple[float, Twist2D]] = [(0.0, velocity)]
        for sent, cmd in self._sent:
            due = sent + d - t
            if due <= TIME_EPS:
                pieces = [(0.0, cmd)]
            elif due < d - TIME_EPS:
                pieces.append((due, cmd))
        vel = velocity
        for k, (start, cmd) in enumerate(pieces):
            end = pieces[k + 1][0] if k + 1 < len(pieces) else d
            h = end - start
            if h <= 0.0:
                continue
            vel = _follow(cmd, vel, self.limits, h)
            pose = arc(pose, vel.v, vel.omega, h)
        return pose, vel


def shifted_frame(frame, lead: float):
    """
    Return the tracker's frame seen `lead` [s] later.

    Every predicted track's centre is where its prediction puts it then, and its predicted
    centres are those at `lead` + the frame's times (interpolated; beyond the horizon on the
    last predicted velocity). Velocities, radii, times and the scan are the frame's.
    """
    future = frame.dyn_future
    if lead <= 0.0 or future.shape[0] == 0:
        return frame
    times = np.concatenate(([0.0], frame.times))
    path = np.concatenate((frame.dyn_centre[:, None, :], future), axis=1)  # (d, K + 1, 2)
    want = np.concatenate(([lead], frame.times + lead))
    k = np.clip(np.searchsorted(times, want, side='right') - 1, 0, times.size - 2)
    w = ((want - times[k]) / (times[k + 1] - times[k]))[None, :, None]
    at = path[:, k] + w * (path[:, k + 1] - path[:, k])
    return dataclasses.replace(frame, dyn_centre=at[:, 0], dyn_future=np.ascontiguousarray(
        at[:, 1:]))
