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
What the planner reports about one step (DebugInfo): mode, tracks, candidates, heading.

The records (one TrackedObstacle per track with its predicted positions, one Candidate per
heading, the sensing circles' reading) do not enter the decision, and building them took
about a tenth of a step (0.17 ms at 360 beams). They are `Deferred`: built
from a snapshot of the step's arrays the first time they are read, so the command goes out
without them (the planner node publishes cmd_vel before it reads the debug for its markers)
and a run nobody looks into never builds them.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
import math

from mld_nav.types import Candidate, DebugInfo

__all__ = ['Deferred', 'build_debug']


class Deferred(Sequence):
    """
    A tuple built on first use by `build()`.

    `build` takes no arguments; it must read only a snapshot of the step, never state that later
    steps change. It compares, hashes and pickles as the tuple.
    """

    __slots__ = ('_build', '_items')

    def __init__(self, build: Callable[[], Sequence]):
        self._build, self._items = build, None

    def _tuple(self) -> tuple:
        if self._items is None:
            self._items, self._build = tuple(self._build()), None
        return self._items

    def __getitem__(self, index):
        return self._tuple()[index]

    def __len__(self) -> int:
        return len(self._tuple())

    def __iter__(self):
        return iter(self._tuple())

    def __eq__(self, other) -> bool:
        if isinstance(other, Deferred):
            other = other._tuple()
        return self._tuple() == other if isinstance(other, tuple) else NotImplemented

    def __hash__(self) -> int:
        return hash(self._tuple())

    def __repr__(self) -> str:
        return repr(self._tuple())

    def __reduce__(self):
        return tuple, (self._tuple(),)


def build_debug(levels: int, mode: str, frame, cands, admissible, score, best,
                reading: Callable | None = None) -> DebugInfo:
    """
    Circle reading and candidates of a step, built when read.

    One Candidate per heading (its fastest step), the chosen heading, the circle verdict
    (`reading()`: a sensing_circles.CircleReading); the first and the last built when read.
    """
    chosen = float(cands.heading[best]) if best is not None else None
    step = slice(0, cands.heading.size - 1, levels)
    snapshot = (cands.heading[step].copy(), admissible[step].copy(), cands.static_ok[step].copy(),
                score[step].copy() if score is not None else None)
    extra = Deferred(lambda: _circle_extra(reading())) if reading is not None else ()
    return DebugInfo(mode, frame.tracks, Deferred(lambda: _candidates(*snapshot)), chosen, (),
                     extra)


def _candidates(heading, admissible, static, score) -> list[Candidate]:
    ok = admissible.tolist()
    value = score.tolist() if score is not None else [math.inf] * len(ok)
    return [Candidate(h, a, s if a else math.inf, '' if a else ('static' if not st else 'dynamic'))
            for h, a, s, st in zip(heading.tolist(), ok, value, static.tolist())]


def _circle_extra(reading) -> tuple:
    return (('circles_' + reading.verdict, 1.0), ('inside_r1', float(reading.inside_r1)),
            ('circles_changed_areas', float(len(reading.changed_areas))))
