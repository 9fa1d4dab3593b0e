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

Off by default (`patience` 0): where the movers keep their paths whatever the robot does
(vehicles, swinging doors, the paper's random walkers) an impatient robot that enters their
lanes is hit (docs/mld.md, departure 34).
"""

from __future__ import annotations

import dataclasses

import numpy as np

__all__ = ['Patience', 'reactive_frame']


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
