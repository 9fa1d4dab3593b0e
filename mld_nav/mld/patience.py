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
Patience with moving obstacles: held back by their predictions, the robot takes them as they are.

The paper's Fig. 6 waits when no new position is off the predicted paths, and our evasion
gives way to every mover predicted to come near. Both read the prediction as the movers' plan:
each keeps its velocity for the whole horizon, whatever the robot does. People do not: they
make room for a robot that moves on. In a crowd the constant-velocity paths of twenty walkers
cover the hall, so the robot waits, backs off and waits again until its time runs out; taken
as obstacles at their present places (the way a reactive planner sees them) the same walkers
let it through.

A decision is *held* by the movers when the ranking's first move among those the static
obstacles leave fails the dynamic test (eq. 16), or when the robot evades. `Patience` counts
the time held since the distance to the goal last fell by `stall_progress`; at `patience`
seconds the robot is impatient for `patience_hold` seconds: the decision layers see each mover
where it will be one prediction step ahead and not moving (`reactive_frame`), so a gap that is
open now counts as open. The stopping shield still keeps the footprint clear of every point in
view, moving ones included, and the margins to the movers stay. A spell's start restarts the
count, and the time held during a spell counts toward the next, so a robot held all through a
spell goes on into the next one. A robot stalled among static obstacles alone is never held and
stays patient.

Only among movers that make way: where they keep their paths whatever the robot does
(vehicles, swinging doors, the paper's random walkers) an impatient robot that enters their
lanes is hit. So the robot becomes impatient only once it has seen, in this run, three movers
make way for it (`GiveWay`): while the robot stood, each closing in on a collision course
turned so that its straight path came to pass clear of the robot. A mover that keeps its
velocity keeps its closest approach to a standing robot; one that makes way opens it. Movers
that turn at random (the paper's walkers) sometimes pass that test too: spurious ones only let
the robot be impatient, the held time must still be there.
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ['GiveWay', 'Patience', 'reactive_frame']

CLOSING_SPEED = 0.2  # [m/s] a mover slower than this has no straight path to judge


class Patience:
    """The clock of time held by moving obstacles without progress, and the spells it starts."""

    def __init__(self, patience: float, hold: float, progress: float):
        self.patience = patience  # [s] held this long without progress: impatient
        self.hold = hold  # [s] how long an impatient spell lasts
        self.progress = progress  # [m] distance-to-goal gain that counts as progress
        self.reset()

    def reset(self) -> None:
        """Forget the run."""
        self._best: float | None = None
        self._held = 0.0  # [s] held by movers since the last progress or spell
        self._last: float | None = None  # time of the last `count`
        self._until = -np.inf  # the current spell's end

    def gained(self, distance: float, t: float) -> None:
        """Record the distance to the goal [m] at time t (the measure the ranking uses)."""
        if self._best is None or distance < self._best - self.progress:
            self._best, self._held = distance, 0.0

    def count(self, t: float, held: bool) -> None:
        """Count the time since the last call as held when the decision then was held."""
        if held and self._last is not None and t > self._last:
            self._held += t - self._last
        self._last = t

    def impatient(self, t: float) -> bool:
        """Return whether the robot is impatient at time t (a spell starts or goes on)."""
        if t < self._until:
            return True
        if 0.0 < self.patience <= self._held:
            self._until, self._held = t + self.hold, 0.0
            return True
        return False


def reactive_frame(frame):
    """Return the tracker's frame with every mover one prediction step ahead, standing still."""
    k = min(1, frame.times.size)
    return dataclasses.replace(frame, dyn_future=frame.dyn_future[:, :k], times=frame.times[:k],
                               dyn_velocity=np.zeros_like(frame.dyn_velocity))


class GiveWay:
    """
    Whether movers have been seen making way for the robot in this run (`seen`).

    At each scan, for every mover closing in (faster than `CLOSING_SPEED`, towards the robot)
    within `reach` [m] of the robot's body: the closest approach [m] of its straight
    constant-velocity path to the body (negative where the path runs through it). While the
    robot stands (moves slower than `still` m/s), each change of a mover's closest approach
    from a scan on a collision course (closest approach below `course` m) to the next is
    summed per track with the time between the scans; a track whose sum reaches `rate` m/s
    over at least `time` s has made way. Once `movers` tracks
    have, `seen` holds until the run is reset (one mover that turned away may have turned at
    random; three are a crowd that makes way). Defaults from the train split (crowd,
    crossing, corridor) and the paper's mix_4 (docs/mld.md, departure 34).
    """

    def __init__(self, rate: float = 0.5, time: float = 0.3, movers: int = 3,
                 reach: float = 3.0, course: float = 0.5, still: float = 0.15):
        self.rate, self.time, self.movers = rate, time, movers
        self.reach, self.course, self.still = reach, course, still
        self.reset()

    def reset(self) -> None:
        """Forget the run."""
        self._last: tuple | None = None  # the robot's position [m] and time [s] at the last scan
        self._approach: dict[int, float] = {}  # track id: closest approach [m] at the last scan
        self._opened: dict[int, list[float]] = {}  # track id: [opening (m), time (s)] summed
        self._made_way: set[int] = set()  # the tracks that made way
        self.seen = False  # `movers` movers have made way in this run

    def observe(self, frame, xy: np.ndarray, radius: float, t: float) -> None:
        """Take one scan's movers (`frame`) with the robot at `xy` [m] of body radius [m]."""
        if self.seen:
            return
        last, self._last = self._last, (xy.copy(), t)
        previous, self._approach = self._approach, _closest_approach(frame, xy, radius,
                                                                     self.reach)
        dt = t - last[1] if last is not None else 0.0
        if not (dt > 0.0 and np.hypot(*(xy - last[0])) <= self.still * dt):
            return  # the robot moved (or the first scan): no evidence
        for i, q in self._approach.items():
            if previous.get(i, np.inf) < self.course:
                acc = self._opened.setdefault(i, [0.0, 0.0])
                acc[0] += q - previous[i]
                acc[1] += dt
                if acc[1] >= self.time and acc[0] >= self.rate * acc[1]:
                    self._made_way.add(i)
        self.seen = len(self._made_way) >= self.movers


def _closest_approach(frame, xy: np.ndarray, radius: float, reach: float) -> dict[int, float]:
    """Return {track id: closest approach [m] of its straight path} for movers closing in."""
    d = frame.dyn_centre - xy
    v = frame.dyn_velocity
    speed = np.hypot(v[:, 0], v[:, 1])
    gap = np.hypot(d[:, 0], d[:, 1]) - frame.dyn_radius - radius
    with np.errstate(divide='ignore', invalid='ignore'):
        miss = np.abs(d[:, 0] * v[:, 1] - d[:, 1] * v[:, 0]) / speed - frame.dyn_radius - radius
    on = (speed > CLOSING_SPEED) & (np.einsum('ij,ij->i', d, v) < 0.0) & (gap < reach)
    return dict(zip(frame.dyn_id[on].tolist(), miss[on].tolist()))
