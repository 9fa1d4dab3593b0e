"""
The `main()` of every node (STYLE.md's Jazzy pattern) with a clean Ctrl-C.

rclpy's own SIGINT handler shuts the context down before our `finally` runs, and a node could
then not publish its last zero Twist; so rclpy is initialised without signal handlers,
SIGINT arrives as KeyboardInterrupt (SIGTERM is mapped to it), the node's `stop()` publishes its
last words, and the process exits 0 without a traceback. A bad parameter exits 2 with one line.
"""

from __future__ import annotations

import signal
import sys
from collections.abc import Callable

import rclpy
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions

from mld_nav.nodes.params import ParameterError

__all__ = ['run_node', 'spin_interruptibly', 'interrupt_on_sigterm', 'CONFIG_ERRORS']

CONFIG_ERRORS = (ParameterError, ParameterException, ValueError)


def interrupt_on_sigterm() -> None:
    """
    Turn SIGTERM (and SIGINT) into KeyboardInterrupt, so `finally` blocks run.

    SIGINT is set explicitly: a process started in the background inherits it ignored.
    """
    def handler(signum, frame):
        raise KeyboardInterrupt
    signal.signal(signal.SIGTERM, handler)
    signal.signal(signal.SIGINT, signal.default_int_handler)


def spin_interruptibly(node) -> None:
    """Spin with a bounded wait, so a signal is seen even by a node without timers."""
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
    finally:
        executor.shutdown(timeout_sec=0.5)


def run_node(factory: Callable[..., object], args: list[str] | None = None) -> int:
    """Init, build the node, spin until Ctrl-C, say last words, shut down; return the status."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    interrupt_on_sigterm()
    node = None
    status = 0
    try:
        # a Ctrl-C while the node is being built is held back until `node` exists, so that
        # it always gets to say its last words
        signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT, signal.SIGTERM})
        try:
            node = factory()
        finally:
            signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT, signal.SIGTERM})
        spin_interruptibly(node)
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
    return status


def _last_words(node) -> None:
    try:
        node.stop()
    except Exception as exc:  # noqa: BLE001 - last words must not turn into a traceback
        print(f'could not send the last command: {exc}', file=sys.stderr)
    node.destroy_node()
