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
The planner node's opt-in CPU affinity (`cpu_affinity`): every thread of the process on the CPUs.

With the node's main thread and the DDS threads that hand it each message on one CPU, a scan
wakes the main thread without a wake-up across CPUs (an inter-processor interrupt, costly in a
virtual machine): about 0.4 ms less from publish to the scan callback on a 2-core VM
(docs/ros.md). Opt-in because it takes the process off the other CPUs for good.
"""

from __future__ import annotations

import os
import pathlib

from mld_nav.nodes.params import ParameterError

__all__ = ['parse_cpus', 'pin_process']


def parse_cpus(text: str) -> tuple[int, ...]:
    """
    Return the CPUs of a comma-separated list ('': none, the process stays as started).

    Raises ParameterError naming `cpu_affinity` for a malformed list, a CPU this process may
    not use, or a system without CPU affinity.
    """
    parts = [p.strip() for p in str(text).split(',') if p.strip()]
    if not parts:
        return ()
    if not hasattr(os, 'sched_setaffinity'):
        raise ParameterError('cpu_affinity: CPU affinity is not supported on this system')
    try:
        cpus = tuple(sorted({int(p) for p in parts}))
    except ValueError:
        raise ParameterError(f'cpu_affinity: expected CPU numbers such as "1" or "0,1", '
                             f'got {text!r}') from None
    allowed = os.sched_getaffinity(0)
    missing = [c for c in cpus if c not in allowed]
    if missing:
        have = ', '.join(map(str, sorted(allowed)))
        raise ParameterError(f'cpu_affinity: CPU {", ".join(map(str, missing))} not available '
                             f'to this process (available: {have})')
    return cpus


def pin_process(cpus: tuple[int, ...]) -> None:
    """Put every thread of this process (and the threads they start) on `cpus`; () does nothing."""
    if not cpus:
        return
    for task in pathlib.Path('/proc/self/task').iterdir():
        try:
            os.sched_setaffinity(int(task.name), cpus)
        except ProcessLookupError:
            pass  # a thread that ended meanwhile
