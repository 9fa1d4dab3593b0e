"""The one exception of msg_adapters."""

from __future__ import annotations

__all__ = ['AdapterError']


class AdapterError(ValueError):
    """A ROS message that cannot be turned into a core type; the message says why."""
