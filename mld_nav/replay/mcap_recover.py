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
Reading an MCAP file that was never closed or that is damaged.

A file never closed: a recorder killed mid-run. The replay's `--recover` mode, and what `reindex`
copies.

rosbags needs an MCAP's footer and summary; a killed `ros2 bag record` (or our recorder)
leaves neither. This reader walks the records in file order instead (`mcap_walk.McapWalk`:
one chunk decompressed at a time, resynchronising after a damaged stretch, a cut-off last
chunk read up to its last whole record when uncompressed). Messages come in file order (the
order they were written), not sorted by log time; the pairing rules (`pairing`) take care of
stamps out of order.
"""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path
import struct

from mld_nav.replay.mcap_walk import (Integrity, MAGIC, McapWalk, OP_CHANNEL, OP_MESSAGE,
                                      OP_SCHEMA, read_string)
from rosbags.interfaces import (Connection, ConnectionExtRosbag2, MessageDefinition,
                                MessageDefinitionFormat)
from rosbags.rosbag2.storage_mcap import get_qos
from rosbags.typesys import get_types_from_msg, get_typestore, Stores

__all__ = ['RecoveredMcap', 'MAGIC']


class RecoveredMcap:
    """An AnyReader-like view of a truncated or damaged MCAP: topics, connections, messages."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.connections: list[Connection] = []
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        with self.path.open('rb') as f:
            if f.read(8) != MAGIC:
                raise ValueError(f'{self.path}: not an MCAP file (bad magic)')
        schemas: dict[int, tuple[str, str]] = {}
        walk = McapWalk(self.path)
        for op, content in walk.records():
            try:
                if op == OP_SCHEMA:
                    sid = struct.unpack_from('<H', content)[0]
                    name, at = read_string(content, 2)
                    _, at = read_string(content, at)  # encoding
                    text, _ = read_string(content, at)
                    schemas[sid] = (name, text)
                elif op == OP_CHANNEL:
                    self._add_channel(content, schemas)
            except (struct.error, ValueError) as exc:
                walk.integrity.problem(f'malformed schema or channel record: {exc}')
        self.integrity: Integrity = walk.integrity  # of the first pass
        types = {}
        for c in self.connections:
            if c.msgdef.data:
                types.update(get_types_from_msg(c.msgdef.data, c.msgtype))
        self.typestore.register(types)

    def _add_channel(self, content: bytes, schemas: dict) -> None:
        cid, sid = struct.unpack_from('<HH', content)
        if any(c.id == cid for c in self.connections):
            return  # the summary repeats the channels of the data section
        topic, at = read_string(content, 4)
        encoding, at = read_string(content, at)
        (n,) = struct.unpack_from('<I', content, at)
        qos = get_qos(content[at + 4:at + 4 + n])
        name, text = schemas.get(sid, ('', ''))
        fmt = MessageDefinitionFormat.MSG if text else MessageDefinitionFormat.NONE
        self.connections.append(Connection(
            cid, topic, name, MessageDefinition(fmt, text), '', 0,
            ConnectionExtRosbag2(encoding, qos), self))

    @property
    def topics(self) -> dict:
        """Topic name -> an object with `msgtype` (as AnyReader.topics)."""
        return {c.topic: c for c in self.connections}

    @property
    def message_count(self) -> int:
        """Messages the first pass found."""
        return sum(self.integrity.messages.values())

    def messages(self, connections=()) -> Iterator[tuple[Connection, int, bytes]]:
        """Yield (connection, log time [ns], CDR bytes) of each whole message, in file order."""
        wanted = {c.id: c for c in (connections or self.connections)}
        for op, content in McapWalk(self.path).records():
            if op == OP_MESSAGE and len(content) >= 22:
                cid, _, log_ns, _ = struct.unpack_from('<HIQQ', content)
                if cid in wanted:
                    yield wanted[cid], log_ns, content[22:]

    def deserialize(self, raw: bytes, msgtype: str):
        """Decode CDR bytes with the file's own message definitions."""
        return self.typestore.deserialize_cdr(raw, msgtype)

    def close(self) -> None:
        """Nothing stays open between calls."""
