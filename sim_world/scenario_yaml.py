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
Reading a scenario file's YAML as untrusted text, in bounded time and memory.

At most MAX_FILE_BYTES of UTF-8 (`decode_text`); at most MAX_YAML_NODES values, counted on the
event stream before the document is composed and again with every alias expanded before it is
constructed (a "billion laughs" file is refused before it is built); MAX_DEPTH levels of
nesting, and [ and { at most MAX_FLOW_DEPTH deep in the text (PyYAML's scanner is quadratic in
it, so that is counted first). A key given twice in one mapping is an error, not the last one.
PyYAML's libyaml loader is used when PyYAML has it (ten times faster than the pure one).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from sim_world.scenario_schema import ScenarioError, show
import yaml

__all__ = ['load_yaml', 'decode_text', 'MAX_FILE_BYTES', 'MAX_YAML_NODES', 'MAX_DEPTH',
           'MAX_FLOW_DEPTH']

MAX_FILE_BYTES = 1 << 20  # [B] a scenario file (the shipped ones are under 8 KB)
MAX_YAML_NODES = 100_000  # nodes of the document with every alias expanded
MAX_DEPTH = 30  # nesting levels of mappings and lists
MAX_FLOW_DEPTH = 100  # [ and { nested in the text, counted before parsing


def _children(node) -> list:
    if isinstance(node, yaml.MappingNode):
        return [c for pair in node.value for c in pair]
    return list(node.value) if isinstance(node, yaml.SequenceNode) else []


def _expanded_size(root) -> int:
    """Nodes of the document with every alias expanded (memoised: aliases share nodes)."""
    size: dict[int, int] = {}
    open_nodes: set[int] = set()  # visited, children not done yet: meeting one is a cycle
    stack = [(root, 0, False)]
    while stack:
        node, depth, done = stack.pop()
        if done:
            open_nodes.discard(id(node))
            size[id(node)] = min(1 + sum(size[id(c)] for c in _children(node)),
                                 MAX_YAML_NODES + 1)
            continue
        if id(node) in size:
            continue
        if id(node) in open_nodes:
            raise yaml.YAMLError('an alias refers to a node that contains it')
        if depth > MAX_DEPTH:
            raise yaml.YAMLError(f'nested more than {MAX_DEPTH} levels deep')
        open_nodes.add(id(node))
        stack.append((node, depth, True))
        stack.extend((c, depth + 1, False) for c in _children(node))
    return size[id(root)]


class _StrictLoader(getattr(yaml, 'CSafeLoader', yaml.SafeLoader)):
    """
    PyYAML's safe loader, refusing duplicate keys and oversized documents.

    It runs on libyaml when PyYAML has it (ten times faster). A key given twice in one mapping
    is an error, not the last; a document larger than MAX_YAML_NODES with its aliases expanded
    is refused before it is built.
    """

    def get_single_data(self):
        node = self.get_single_node()
        if node is None:
            return None
        if _expanded_size(node) > MAX_YAML_NODES:
            raise yaml.YAMLError(f'more than {MAX_YAML_NODES} values with every alias '
                                 'expanded (an alias bomb?)')
        return self.construct_document(node)

    def construct_mapping(self, node, deep=False):
        seen = set()
        for key_node, _ in node.value:
            key = self.construct_object(key_node, deep=deep)
            try:
                duplicate = key in seen
            except TypeError:
                raise yaml.constructor.ConstructorError(
                    None, None, f'a key must be a plain value, got {show(key)}',
                    key_node.start_mark) from None
            if duplicate:
                raise yaml.constructor.ConstructorError(
                    None, None, f'duplicate key {show(key)}', key_node.start_mark)
            seen.add(key)
        return super().construct_mapping(node, deep=deep)

    def construct_yaml_int(self, node):
        """Integers beyond float range become +-inf (refused as not finite, never an error)."""
        value = super().construct_yaml_int(node)
        if abs(value) > 2 ** 53:
            return float(value) if abs(value) < 1e308 else math.inf if value > 0 else -math.inf
        return value


_StrictLoader.add_constructor('tag:yaml.org,2002:int', _StrictLoader.construct_yaml_int)


def decode_text(data: bytes, source: str) -> str:
    """Decode a scenario file's bytes: at most MAX_FILE_BYTES of UTF-8, else a ScenarioError."""
    if len(data) > MAX_FILE_BYTES:
        raise ScenarioError(f'{source}: <top level>: the file has {len(data)} bytes, more than '
                            f'the {MAX_FILE_BYTES} a scenario may have')
    try:
        return data.decode('utf-8')
    except UnicodeDecodeError as exc:
        raise ScenarioError(f'{source}: <top level>: not UTF-8 text: byte '
                            f'{data[exc.start]:#04x} at offset {exc.start}') from None


def _flow_depth(text: str) -> int:
    """Return the deepest nesting of [ and { (an over-estimate: brackets in strings count too)."""
    b = np.frombuffer(text.encode('utf-8', 'replace'), dtype=np.uint8)
    steps = (b == ord('[')).astype(np.int32) + (b == ord('{')) - (b == ord(']')) - (b == ord('}'))
    return int(np.cumsum(steps).max(initial=0))


def _count_events(text: str) -> None:
    """Refuse a document of more than MAX_YAML_NODES values before composing it (costly)."""
    for n, _ in enumerate(yaml.parse(text, Loader=_StrictLoader)):
        if n > 2 * MAX_YAML_NODES:  # (a collection is two events: start and end)
            raise yaml.YAMLError(f'more than {MAX_YAML_NODES} values')


def load_yaml(text: str, source: str) -> Any:
    """Parse YAML text; a syntax error or duplicate key is a ScenarioError with line/column."""
    if len(text) > MAX_FILE_BYTES:
        raise ScenarioError(f'{source}: <top level>: the text has {len(text)} characters, '
                            f'more than the {MAX_FILE_BYTES} a scenario may have')
    if _flow_depth(text) > MAX_FLOW_DEPTH:  # the parser is quadratic in it: refuse first
        raise ScenarioError(f'{source}: malformed YAML: brackets nested more than '
                            f'{MAX_FLOW_DEPTH} deep')
    try:
        _count_events(text)
        return yaml.load(text, Loader=_StrictLoader)  # noqa: S506 (a SafeLoader subclass)
    except RecursionError:
        raise ScenarioError(f'{source}: malformed YAML: nested too deeply') from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        at = f'line {mark.line + 1}, column {mark.column + 1}: ' if mark else ''
        why = ' '.join(str(getattr(exc, 'problem', None) or exc).split())
        raise ScenarioError(f'{source}: malformed YAML: {at}{why}') from None
