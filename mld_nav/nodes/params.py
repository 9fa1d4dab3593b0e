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
Parameter tables of the nodes: declared once, with descriptions and ranges, then validated.

A table is a tuple of `ParamSpec`; `declare_table` declares every entry on a node (so
`ros2 param describe` shows the description and range) and returns the values. An override
outside its range is refused by rclpy at declaration, with the parameter's name; the node's
`main` turns that into a one-line error and exit status 2.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
import math

from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor, ParameterType
from rclpy.node import Node

__all__ = ['ParamSpec', 'declare_table', 'mld_param_table', 'ParameterError']

_TYPES = {bool: ParameterType.PARAMETER_BOOL, int: ParameterType.PARAMETER_INTEGER,
          float: ParameterType.PARAMETER_DOUBLE, str: ParameterType.PARAMETER_STRING}


class ParameterError(ValueError):
    """A parameter value that the node cannot run with; the message names it."""


@dataclass(frozen=True)
class ParamSpec:
    """One ROS parameter: name, default (its type is the parameter's), description, bounds."""

    name: str
    default: object
    description: str
    bounds: tuple[float, float] | None = None
    dynamic: bool = False  # may change at run time

    def descriptor(self) -> ParameterDescriptor:
        """Return the descriptor declared with the parameter."""
        d = ParameterDescriptor(name=self.name, description=self.description,
                                read_only=not self.dynamic)
        if isinstance(self.default, list):
            d.type = ParameterType.PARAMETER_DOUBLE_ARRAY
        else:
            d.type = _TYPES[type(self.default)]
        if self.bounds is not None and isinstance(self.default, float):
            d.floating_point_range = [FloatingPointRange(
                from_value=float(self.bounds[0]), to_value=float(self.bounds[1]), step=0.0)]
        elif self.bounds is not None and isinstance(self.default, int) \
                and not isinstance(self.default, bool):
            d.integer_range = [IntegerRange(from_value=int(self.bounds[0]),
                                            to_value=int(self.bounds[1]), step=0)]
        return d


def _coerce_int_overrides(node: Node, table: tuple[ParamSpec, ...]) -> None:
    """Accept `max_vel_x: 1` for a double parameter, as Nav2 users write it."""
    from rclpy.parameter import Parameter

    overrides = node._parameter_overrides  # rclpy keeps the file/CLI values here
    for spec in table:
        p = overrides.get(spec.name)
        if p is not None and isinstance(spec.default, float) \
                and p.type_ == Parameter.Type.INTEGER:
            overrides[spec.name] = Parameter(spec.name, Parameter.Type.DOUBLE, float(p.value))


def declare_table(node: Node, table: tuple[ParamSpec, ...]) -> dict:
    """
    Declare every parameter of `table` on `node`; return name -> value.

    Those declared already keep their value: a managed node configured again.
    """
    _coerce_int_overrides(node, table)
    values = {}
    for spec in table:
        if node.has_parameter(spec.name):
            values[spec.name] = node.get_parameter(spec.name).value
            continue
        p = node.declare_parameter(spec.name, spec.default, spec.descriptor())
        values[spec.name] = p.value
    return values


def in_range(spec: ParamSpec, value) -> str:
    """'' when `value` fits `spec`, else the reason."""
    if spec.bounds is None or isinstance(value, (bool, str, list)):
        return ''
    lo, hi = spec.bounds
    if not (math.isfinite(value) and lo <= value <= hi):
        return f'{spec.name}={value!r} is outside [{lo}, {hi}]'
    return ''


def mld_param_table() -> tuple[ParamSpec, ...]:
    """Return the MLD planner's parameters, from MLDConfig's field metadata (read-only)."""
    from mld_nav.mld.config import MLDConfig

    table = []
    for f in dataclasses.fields(MLDConfig):
        lo, hi = f.metadata['range']
        kind = int if f.type in ('int', int) else float
        table.append(ParamSpec(f.name, kind(f.default), f.metadata['description'],
                               (lo, hi)))
    return tuple(table)
