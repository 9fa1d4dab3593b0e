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

"""Conversions between builtin_interfaces/Time and seconds."""

from __future__ import annotations

import math

from builtin_interfaces.msg import Time
from msg_adapters.errors import AdapterError

__all__ = ['stamp_to_sec', 'sec_to_stamp', 'stamp_to_ns']


def stamp_to_ns(stamp: Time) -> int:
    """Nanoseconds since the clock's epoch."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def stamp_to_sec(stamp: Time) -> float:
    """Seconds [s] since the clock's epoch."""
    return stamp_to_ns(stamp) * 1e-9


def sec_to_stamp(t: float) -> Time:
    """
    Return a Time message for `t` [s] (rounded to the nanosecond).

    Negative or non-finite raises.
    """
    if not math.isfinite(t) or t < 0.0:
        raise AdapterError(f'time must be finite and >= 0, got {t!r}')
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)
