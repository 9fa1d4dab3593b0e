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
Field-by-field checking of scenario files, with errors that name the file, the field and why.

A `Where` is the place being read (`convex_1.yaml`, `dynamic_obstacles[2].motion.speed`);
`check_mapping` reads one YAML mapping against a table of `Field`s: unknown keys are errors,
missing required keys are errors, every value is type- and range-checked.

Hostile values are bounded here: every number finite and within +-MAX_ABS, every integer at
most MAX_INT unless its field says otherwise, every list at most MAX_ITEMS long, every string
at most MAX_STRING characters; values shown in messages are shortened. The text itself (size,
encoding, aliases, nesting) is bounded by `sim_world.scenario_yaml`, whose `load_yaml` and
`decode_text` can be imported from here too.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
import math
import re
import reprlib
from typing import Any

# load_yaml and decode_text come from the module __getattr__ below (scenario_yaml imports this
# module, so they cannot be imported at the top): pyflakes cannot see them.
__all__ = ['ScenarioError', 'Where', 'Field', 'check_mapping', 'check_value',  # noqa: F822
           'load_yaml', 'decode_text', 'show', 'file_stem', 'MAX_ABS', 'MAX_INT', 'MAX_ITEMS',
           'MAX_STRING', 'MAX_NAME', 'MAX_BEAMS']

MAX_ABS = 1e6  # |number| (m, s, deg, m/s, ...): anything larger is a mistake
MAX_INT = 1000  # integers (segments, sides, attempts) unless their field sets `le`
MAX_ITEMS = 1000  # items of one list (obstacles, points, keyframes, shapes)
MAX_STRING = 10_000  # characters of one string (a name: MAX_NAME)
MAX_NAME = 200
MAX_BEAMS = 10_000  # lidar beams (a planar lidar has a few thousand at most)
_SHOW = reprlib.Repr()  # (keyword arguments only from Python 3.12)
_SHOW.maxlevel, _SHOW.maxlist, _SHOW.maxdict, _SHOW.maxtuple = 2, 4, 4, 4
_SHOW.maxstring = _SHOW.maxother = 60


class ScenarioError(ValueError):
    """A scenario file is malformed; the message reads `file: field: reason`."""


def show(v: Any) -> str:
    """Return a value for an error message, shortened (a huge or deeply nested one stays short)."""
    return _SHOW.repr(v)


def file_stem(name: str) -> str:
    """`name` made safe as a file name: runs of anything but letters, digits, '-' become '_'."""
    stem = re.sub(r'[^A-Za-z0-9-]+', '_', name).strip('_')[:MAX_NAME]
    return stem or 'scenario'


@dataclass(frozen=True)
class Where:
    """A position inside a scenario file: the file and the dotted field path."""

    source: str
    path: str = ''

    def key(self, name: str) -> Where:
        """Return the field `name` of this mapping."""
        return Where(self.source, f'{self.path}.{name}' if self.path else name)

    def index(self, i: int) -> Where:
        """Item `i` of this list."""
        return Where(self.source, f'{self.path}[{i}]')

    def error(self, reason: str) -> ScenarioError:
        """Return a ScenarioError for this place."""
        return ScenarioError(f'{self.source}: {self.path or "<top level>"}: {reason}')


@dataclass(frozen=True)
class Field:
    """
    One allowed key of a mapping.

    kind: 'number', 'int', 'str', 'bool', 'point' ([x, y]), 'points' (list of points),
    'range' ([lo, hi] with lo <= hi), 'number_or_range', 'mapping', 'list' (checked later).
    `ge` / `gt` / `le` bound numbers (and both ends of ranges; an int without `le` is at most
    MAX_INT); `choices` bounds strings, `max_len` their length (MAX_STRING) and `one_line`
    their newlines; `min_items` / `max_items` (MAX_ITEMS) bound lists.
    """

    kind: str
    required: bool = False
    default: Any = None
    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    choices: tuple = ()
    min_items: int = 0
    max_items: int = MAX_ITEMS
    max_len: int = MAX_STRING
    one_line: bool = False


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _number(v: Any, where: Where, f: Field) -> float:
    if not _is_number(v):
        raise where.error(f'must be a number, got {show(v)}')
    x = float(v)
    if not math.isfinite(x):
        raise where.error(f'must be finite, got {v!r}')
    if f.ge is not None and x < f.ge:
        raise where.error(f'must be >= {f.ge:g}, got {v!r}')
    if f.gt is not None and x <= f.gt:
        raise where.error(f'must be > {f.gt:g}, got {v!r}')
    if f.le is not None and x > f.le:
        raise where.error(f'must be <= {f.le:g}, got {v!r}')
    if abs(x) > MAX_ABS:
        raise where.error(f'must be within +-{MAX_ABS:g}, got {v!r}')
    return x


def _point(v: Any, where: Where) -> tuple[float, float]:
    if not isinstance(v, (list, tuple)) or len(v) != 2 or not all(map(_is_number, v)):
        raise where.error(f'must be a point [x, y] of two numbers, got {show(v)}')
    if not all(math.isfinite(float(c)) for c in v):
        raise where.error(f'must be finite, got {v!r}')
    if not all(abs(float(c)) <= MAX_ABS for c in v):
        raise where.error(f'must be within +-{MAX_ABS:g}, got {v!r}')
    return float(v[0]), float(v[1])


def _range(v: Any, where: Where, f: Field) -> tuple[float, float]:
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise where.error(f'must be a range [lo, hi], got {show(v)}')
    lo, hi = (_number(c, where, f) for c in v)
    if lo > hi:
        raise where.error(f'range must have lo <= hi, got {show(v)}')
    return lo, hi


def check_value(v: Any, where: Where, f: Field) -> Any:
    """Check one value against its Field and return it normalised (floats, tuples)."""
    kind = f.kind
    if kind == 'number':
        return _number(v, where, f)
    if kind == 'int':
        if not isinstance(v, int) or isinstance(v, bool):
            raise where.error(f'must be an integer, got {show(v)}')
        return int(_number(v, where, f if f.le is not None else
                           dataclasses.replace(f, le=MAX_INT)))
    if kind == 'str':
        return _string(v, where, f)
    if kind == 'bool':
        if not isinstance(v, bool):
            raise where.error(f'must be true or false, got {show(v)}')
        return v
    if kind == 'point':
        return _point(v, where)
    if kind == 'points':
        if not isinstance(v, (list, tuple)) or len(v) < f.min_items:
            raise where.error(f'must be a list of at least {f.min_items} points, got {show(v)}')
        _check_items(v, where, f)
        return tuple(_point(p, where.index(i)) for i, p in enumerate(v))
    if kind == 'range':
        return _range(v, where, f)
    if kind == 'number_or_range':
        return _range(v, where, f) if isinstance(v, (list, tuple)) else _number(v, where, f)
    if kind == 'mapping':
        if not isinstance(v, dict):
            raise where.error(f'must be a mapping, got {show(v)}')
        return v
    if kind == 'list':
        if not isinstance(v, list) or len(v) < f.min_items:
            raise where.error(f'must be a list of at least {f.min_items} items, got {show(v)}')
        _check_items(v, where, f)
        return v
    raise AssertionError(f'unknown field kind {kind}')


def _check_items(v: list, where: Where, f: Field) -> None:
    if len(v) > f.max_items:
        raise where.error(f'must have at most {f.max_items} items, got {len(v)}')


def _string(v: Any, where: Where, f: Field) -> str:
    if not isinstance(v, str):
        raise where.error(f'must be a string, got {show(v)}')
    if f.choices and v not in f.choices:
        raise where.error(f'must be one of {", ".join(f.choices)}; got {show(v)}')
    if len(v) > f.max_len:
        raise where.error(f'must have at most {f.max_len} characters, got {len(v)}')
    if f.one_line and ('\n' in v or '\r' in v):
        raise where.error(f'must be one line, got {show(v)}')
    return v


def check_mapping(data: Any, where: Where, fields: dict[str, Field]) -> dict[str, Any]:
    """Read a mapping: reject unknown keys, require required keys, check and default values."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise where.error(f'must be a mapping, got {show(data)}')
    for key in data:
        if key not in fields:
            allowed = ', '.join(sorted(fields))
            raise where.key(show(key) if not isinstance(key, str) else key[:MAX_NAME]).error(
                f'unknown field (allowed here: {allowed})')
    out = {}
    for name, f in fields.items():
        if name in data and data[name] is not None:
            out[name] = check_value(data[name], where.key(name), f)
        elif f.required:
            raise where.key(name).error('missing required field')
        else:
            out[name] = f.default
    return out


def __getattr__(name: str):
    """`load_yaml` and `decode_text` (sim_world.scenario_yaml) from here too."""
    if name in ('load_yaml', 'decode_text'):
        from sim_world import scenario_yaml
        return getattr(scenario_yaml, name)
    raise AttributeError(f'module {__name__!r} has no attribute {name!r}')
