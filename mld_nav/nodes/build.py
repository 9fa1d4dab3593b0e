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
Building the planner node's planner: at once, or in a thread while the node already answers.

The MLD planner compiles its numba kernels when it is first built in a process (a minute and
more on a 2-core machine when numba's cache is empty: `setup.py install` fills it, so that a
colcon install starts in about a second, docs/ros.md). Built in the background, the node spins
meanwhile: it answers each scan with a zero Twist and a 'starting' status, and Ctrl-C or
SIGTERM end it at once (the runner does not wait for the build thread: `abandon_builds`).
The parameters are validated before the thread starts, so a bad one still stops the node at
start with its name.
"""

from __future__ import annotations

import gc
import os
import sys
import threading
import time

from mld_nav.nodes.params import ParameterError
from mld_nav.planner_base import planner_names
from mld_nav.types import Goal

__all__ = ['PlannerBuild', 'same_goal', 'abandon_builds', 'settle_heap', 'THREAD_NAME']

THREAD_NAME = 'mld_nav-build'


class PlannerBuild:
    """`factory(cfg)`, now or in a daemon thread; `result()` is the planner or None."""

    def __init__(self, factory, cfg, background: bool) -> None:
        self._factory, self._cfg = factory, cfg
        self._planner = None
        self._error: Exception | None = None
        self._t0 = time.perf_counter()
        self.seconds = 0.0
        if not background:
            try:
                self._planner = factory(cfg)
            except ValueError as exc:
                raise ParameterError(str(exc)) from None
            settle_heap()
            self.seconds = time.perf_counter() - self._t0
            return
        validate(cfg)
        self._thread = threading.Thread(target=self._run, name=THREAD_NAME, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        try:
            self._planner = self._factory(self._cfg)
            settle_heap()
        except Exception as exc:  # noqa: BLE001 - reported by `result` in the node's thread
            self._error = exc if isinstance(exc, ValueError) else ValueError(
                f'{type(exc).__name__}: {exc}')
        self.seconds = time.perf_counter() - self._t0

    def result(self):
        """
        Return the planner, None while it is being built.

        A failed build raises its ValueError.
        """
        if self._error is not None:
            raise self._error
        return self._planner


def settle_heap() -> None:
    """
    Collect once, then freeze what exists: the start-up heap leaves the garbage collector.

    Once the planner is built, the process holds the imported modules, numba's compiled
    kernels and the planner: about 140 000 objects the collector tracks, whose full collection
    takes 50-280 ms on a 2-core machine, a stall of the control loop whenever the collector
    gets to its oldest generation. Frozen (`gc.freeze`), they are never traversed again (and
    still freed when their last reference goes); what is made later is collected as before.
    Once per process: a planner built again (lifecycle cleanup, then configure) is not frozen.
    """
    if gc.get_freeze_count() == 0:
        gc.collect()
        gc.freeze()


def validate(cfg) -> None:
    """Check what the factory would refuse, without building: raise ParameterError."""
    if cfg.planner not in planner_names():
        raise ParameterError(f'planner: unknown {cfg.planner!r}; valid: '
                             f'{", ".join(planner_names())}')
    if cfg.planner == 'mld':
        from mld_nav.mld.config import MLDConfig
        try:
            MLDConfig(**cfg.core_params)
        except ValueError as exc:
            raise ParameterError(str(exc)) from None


def same_goal(a: Goal, b: Goal) -> bool:
    """
    Tell whether `a` and `b` are the same goal (a repeated one).

    The same within 0.1 mm and with the same tolerance.
    """
    return abs(a.x - b.x) < 1e-4 and abs(a.y - b.y) < 1e-4 and a.tolerance == b.tolerance


def abandon_builds(status: int) -> None:
    """
    End the process now with `status` if a build thread still runs.

    Numba cannot be interrupted, and an interpreter shutting down around a compiling thread may not
    end.
    """
    if any(t.name == THREAD_NAME and t.is_alive() for t in threading.enumerate()):
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(status)
