"""
Field-by-field checking of scenario files, with errors that name the file, the field and why.

A `Where` is the place being read (`convex_1.yaml`, `dynamic_obstacles[2].motion.speed`);
`check_mapping` reads one YAML mapping against a table of `Field`s: unknown keys are errors,
missing required keys are errors, every value is type- and range-checked.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import yaml

__all__ = ['ScenarioError', 'Where', 'Field', 'check_mapping', 'check_value', 'load_yaml']


class ScenarioError(ValueError):
    """A scenario file is malformed; the message reads `file: field: reason`."""


class _StrictLoader(yaml.SafeLoader):
    """PyYAML's safe loader, but a key given twice in one mapping is an error, not the last."""

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            if key in seen:
                raise yaml.constructor.ConstructorError(
                    None, None, f'duplicate key {key!r}', key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)


def load_yaml(text: str, source: str) -> Any:
    """Parse YAML text; a syntax error or duplicate key is a ScenarioError with line/column."""
    try:
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 (a SafeLoader subclass)
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        at = f'line {mark.line + 1}, column {mark.column + 1}: ' if mark else ''
        raise ScenarioError(f'{source}: malformed YAML: {at}{getattr(exc, "problem", exc)}') \
            from None


@dataclass(frozen=True)
class Where:
    """A position inside a scenario file: the file and the dotted field path."""

    source: str
    path: str = ''

    def key(self, name: str) -> Where:
        """The field `name` of this mapping."""
        return Where(self.source, f'{self.path}.{name}' if self.path else name)

    def index(self, i: int) -> Where:
        """Item `i` of this list."""
        return Where(self.source, f'{self.path}[{i}]')

    def error(self, reason: str) -> ScenarioError:
        """A ScenarioError for this place."""
        return ScenarioError(f'{self.source}: {self.path or "<top level>"}: {reason}')


@dataclass(frozen=True)
class Field:
    """
    One allowed key of a mapping.

    kind: 'number', 'int', 'str', 'bool', 'point' ([x, y]), 'points' (list of points),
    'range' ([lo, hi] with lo <= hi), 'number_or_range', 'mapping', 'list' (checked later).
    `ge` / `gt` / `le` bound numbers (and both ends of ranges); `choices` bounds strings.
    """

    kind: str
    required: bool = False
    default: Any = None
    ge: float | None = None
    gt: float | None = None
    le: float | None = None
    choices: tuple = ()
    min_items: int = 0


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _number(v: Any, where: Where, f: Field) -> float:
    if not _is_number(v):
        raise where.error(f'must be a number, got {v!r}')
    x = float(v)
    if not math.isfinite(x):
        raise where.error(f'must be finite, got {v!r}')
    if f.ge is not None and x < f.ge:
        raise where.error(f'must be >= {f.ge:g}, got {v!r}')
    if f.gt is not None and x <= f.gt:
        raise where.error(f'must be > {f.gt:g}, got {v!r}')
    if f.le is not None and x > f.le:
        raise where.error(f'must be <= {f.le:g}, got {v!r}')
    return x


def _point(v: Any, where: Where) -> tuple[float, float]:
    if not isinstance(v, (list, tuple)) or len(v) != 2 or not all(map(_is_number, v)):
        raise where.error(f'must be a point [x, y] of two numbers, got {v!r}')
    if not all(math.isfinite(float(c)) for c in v):
        raise where.error(f'must be finite, got {v!r}')
    return float(v[0]), float(v[1])


def _range(v: Any, where: Where, f: Field) -> tuple[float, float]:
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise where.error(f'must be a range [lo, hi], got {v!r}')
    lo, hi = (_number(c, where, f) for c in v)
    if lo > hi:
        raise where.error(f'range must have lo <= hi, got {v!r}')
    return lo, hi


def check_value(v: Any, where: Where, f: Field) -> Any:
    """Check one value against its Field and return it normalised (floats, tuples)."""
    kind = f.kind
    if kind == 'number':
        return _number(v, where, f)
    if kind == 'int':
        if not isinstance(v, int) or isinstance(v, bool):
            raise where.error(f'must be an integer, got {v!r}')
        return int(_number(v, where, f))
    if kind == 'str':
        if not isinstance(v, str):
            raise where.error(f'must be a string, got {v!r}')
        if f.choices and v not in f.choices:
            raise where.error(f'must be one of {", ".join(f.choices)}; got {v!r}')
        return v
    if kind == 'bool':
        if not isinstance(v, bool):
            raise where.error(f'must be true or false, got {v!r}')
        return v
    if kind == 'point':
        return _point(v, where)
    if kind == 'points':
        if not isinstance(v, (list, tuple)) or len(v) < f.min_items:
            raise where.error(f'must be a list of at least {f.min_items} points, got {v!r}')
        return tuple(_point(p, where.index(i)) for i, p in enumerate(v))
    if kind == 'range':
        return _range(v, where, f)
    if kind == 'number_or_range':
        return _range(v, where, f) if isinstance(v, (list, tuple)) else _number(v, where, f)
    if kind == 'mapping':
        if not isinstance(v, dict):
            raise where.error(f'must be a mapping, got {v!r}')
        return v
    if kind == 'list':
        if not isinstance(v, list) or len(v) < f.min_items:
            raise where.error(f'must be a list of at least {f.min_items} items, got {v!r}')
        return v
    raise AssertionError(f'unknown field kind {kind}')


def check_mapping(data: Any, where: Where, fields: dict[str, Field]) -> dict[str, Any]:
    """Read a mapping: reject unknown keys, require required keys, check and default values."""
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise where.error(f'must be a mapping, got {data!r}')
    for key in data:
        if key not in fields:
            allowed = ', '.join(sorted(fields))
            raise where.key(str(key)).error(f'unknown field (allowed here: {allowed})')
    out = {}
    for name, f in fields.items():
        if name in data and data[name] is not None:
            out[name] = check_value(data[name], where.key(name), f)
        elif f.required:
            raise where.key(name).error('missing required field')
        else:
            out[name] = f.default
    return out
