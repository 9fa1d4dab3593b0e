"""The one exception class of the replay."""

from __future__ import annotations

__all__ = ['ReplayError']


class ReplayError(ValueError):
    """A bag that cannot be replayed; the message names the file, the topic and the reason."""
