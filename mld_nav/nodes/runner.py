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
The `main()` of every node (STYLE.md's Jazzy pattern) with a clean Ctrl-C.

rclpy's own SIGINT handler shuts the context down before our `finally` runs, and a node could
then not publish its last zero Twist; so rclpy is initialised without signal handlers and
SIGINT / SIGTERM only set a flag (`STOP`). The spin loop waits at most 0.1 s at a time, sees the
flag, and returns between callbacks (an exception raised inside a callback would leave the
executor half shut down); the node's `stop()` then says its last words and the process exits
0 without a traceback. A bad parameter exits 2 with one line.
"""

from __future__ import annotations

from collections.abc import Callable
import signal
import sys
import threading

from mld_nav.nodes.build import abandon_builds
from mld_nav.nodes.lean_spin import LeanLoop
from mld_nav.nodes.params import ParameterError
import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

__all__ = ['run_node', 'spin_until_stopped', 'install_stop_handlers', 'STOP', 'CONFIG_ERRORS']

CONFIG_ERRORS = (ParameterError, ParameterException, ValueError)
STOP = threading.Event()  # set by SIGINT / SIGTERM once `install_stop_handlers` ran
_SIGNALS = {signal.SIGINT, signal.SIGTERM}


def install_stop_handlers() -> None:
    """
    SIGINT and SIGTERM set `STOP` (instead of raising inside whatever code runs).

    Set explicitly: a process started in the background inherits SIGINT ignored.
    """
    STOP.clear()
    for sig in _SIGNALS:
        signal.signal(sig, lambda signum, frame: STOP.set())


def spin_until_stopped(node, lean: bool = False) -> None:
    """
    Spin with a bounded wait until `STOP` is set or the context is shut down.

    With `lean`, on a `LeanLoop` (lean_spin.py) instead of rclpy's executor.
    """
    if lean:
        loop = LeanLoop(node)
        while rclpy.ok() and not STOP.is_set():
            loop.spin_once(0.1)
        return
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while rclpy.ok() and not STOP.is_set():
            executor.spin_once(timeout_sec=0.1)
    finally:
        executor.shutdown(timeout_sec=1.0)


def run_node(factory: Callable[..., object], args: list[str] | None = None,
             lean: bool = False) -> int:
    """
    Init, build the node, spin until Ctrl-C, say last words, shut down; return the status.

    `lean`: spin on a `LeanLoop` (lean_spin.py), for a node that only needs what it serves.
    """
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    install_stop_handlers()
    node = None
    status = 0
    try:
        # a Ctrl-C while the node is being built waits until `node` exists, so that it
        # always gets to say its last words
        signal.pthread_sigmask(signal.SIG_BLOCK, _SIGNALS)
        try:
            node = factory()
        finally:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, _SIGNALS)
        spin_until_stopped(node, lean)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (*CONFIG_ERRORS, ImportError, OSError) as exc:
        if node is not None:
            raise
        kind = 'cannot load a part of mld_nav' if isinstance(exc, ImportError) \
            else 'cannot start' if isinstance(exc, OSError) else 'bad parameter'
        print(f'{kind}: {exc}', file=sys.stderr)
        status = 2
    finally:
        if node is not None:
            _last_words(node)
        rclpy.try_shutdown()
    abandon_builds(status)
    return status


def _last_words(node) -> None:
    try:
        node.stop()
    except Exception as exc:  # noqa: BLE001 - last words must not turn into a traceback
        print(f'could not send the last command: {exc}', file=sys.stderr)
    node.destroy_node()
