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
A logger front that judges throttled messages itself, before rclpy's logger sees them.

rclpy's logger finds its caller (`inspect.getframeinfo`, `os.path.realpath`) before it applies
the throttle filter, so a throttled warning costs about 0.4 ms of CPU per call on a 2-core
machine even when it is not printed, more with the caches cold after a planner step. The node
calls some warnings on every scan while a condition lasts (too few known beams, dropped stamps,
malformed input), on the way to the command it answers with. `QuickThrottle` drops a message
still within its throttle interval in about a microsecond and passes the others to rclpy
without the filter. Intervals are per call site, as rclpy's, on the steady clock. It imports no
ROS.
"""

from __future__ import annotations

from collections.abc import Callable
import sys
import time

__all__ = ['QuickThrottle']


class QuickThrottle:
    """Wrap a logger (rclpy's): `throttle_duration_sec` is applied here, per call site."""

    def __init__(self, logger, clock: Callable[[], float] = time.monotonic) -> None:
        self.logger = logger
        self._clock = clock
        self._last: dict[tuple, float] = {}  # (code, instruction) of a call site -> logged at

    def _log(self, method, message: str, throttle_duration_sec: float | None = None,
             **kwargs) -> bool:
        if throttle_duration_sec is None:
            return method(message, **kwargs)
        site = sys._getframe(2)  # the caller of info / warning / error
        key = (site.f_code, site.f_lasti)
        now = self._clock()
        last = self._last.get(key)
        if last is not None and now < last + throttle_duration_sec:
            return False
        logged = method(message, **kwargs)
        if logged is not False:  # rclpy returns False for a severity below the logger's level
            self._last[key] = now
        return logged

    def debug(self, message: str, **kwargs) -> bool:
        """Log at DEBUG severity."""
        return self._log(self.logger.debug, message, **kwargs)

    def info(self, message: str, **kwargs) -> bool:
        """Log at INFO severity."""
        return self._log(self.logger.info, message, **kwargs)

    def warning(self, message: str, **kwargs) -> bool:
        """Log at WARN severity."""
        return self._log(self.logger.warning, message, **kwargs)

    def error(self, message: str, **kwargs) -> bool:
        """Log at ERROR severity."""
        return self._log(self.logger.error, message, **kwargs)
