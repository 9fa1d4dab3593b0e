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
from rclpy.executors import ExternalShutdownException
from rclpy.signals import SignalHandlerOptions

from mld_nav.nodes.params import ParameterError

__all__ = ['run_node', 'interrupt_on_sigterm', 'CONFIG_ERRORS']

CONFIG_ERRORS = (ParameterError, ParameterException, ValueError)


def interrupt_on_sigterm() -> None:
    """Turn SIGTERM into KeyboardInterrupt, so `finally` blocks run."""
    def handler(signum, frame):
        raise KeyboardInterrupt
    signal.signal(signal.SIGTERM, handler)


def run_node(factory: Callable[..., object], args: list[str] | None = None) -> int:
    """Init, build the node, spin until Ctrl-C, say last words, shut down; return the status."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    interrupt_on_sigterm()
    try:
        node = factory()
    except CONFIG_ERRORS as exc:
        print(f'bad parameter: {exc}', file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    except ImportError as exc:
        print(f'cannot load a part of mld_nav: {exc}', file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    except KeyboardInterrupt:
        rclpy.try_shutdown()
        return 0
    try:
        rclpy.spin(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        try:
            node.stop()
        except Exception as exc:  # noqa: BLE001 - last words must not turn into a traceback
            print(f'could not send the last command: {exc}', file=sys.stderr)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0
