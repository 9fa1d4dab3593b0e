"""
Reading an MCAP file that was never closed (a recorder killed mid-run), up to its last
complete record: the replay's `--recover` mode.

rosbags needs an MCAP's footer and summary; a killed `ros2 bag record` (or our recorder)
leaves neither. This reader scans the records in file order instead (MCAP: opcode u8,
length u64, content), decompressing one chunk at a time, and stops at the first record that
is cut off. Messages come in file order (the order they were written), not sorted by log
time; the pairing rules (`pairing`) take care of stamps out of order.
"""

from __future__ import annotations

import struct
from collections.abc import Iterator
from io import BytesIO
from pathlib import Path

from rosbags.interfaces import Connection, ConnectionExtRosbag2, MessageDefinition, \
    MessageDefinitionFormat
from rosbags.rosbag2.storage_mcap import decompress
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

__all__ = ['RecoveredMcap', 'MAGIC']

MAGIC = b'\x89MCAP0\r\n'
OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK, OP_FOOTER = 0x03, 0x04, 0x05, 0x06, 0x02


def _string(buf: bytes, at: int) -> tuple[str, int]:
    (n,) = struct.unpack_from('<I', buf, at)
    return buf[at + 4:at + 4 + n].decode(), at + 4 + n


def _records(stream) -> Iterator[tuple[int, bytes]]:
    """(opcode, content) of each complete record; stops at a cut-off one or the footer."""
    while True:
        head = stream.read(9)
        if len(head) < 9:
            return
        op, size = head[0], struct.unpack('<Q', head[1:])[0]
        content = stream.read(size)
        if len(content) < size or op == OP_FOOTER:
            return
        yield op, content


class RecoveredMcap:
    """An AnyReader-like view of a truncated MCAP file: topics, connections, messages."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.connections: list[Connection] = []
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        self.bytes_read = 0  # [B] up to the end of the last complete record
        with self.path.open('rb') as f:
            if f.read(8) != MAGIC:
                raise ValueError(f'{self.path}: not an MCAP file (bad magic)')
            schemas: dict[int, tuple[str, str]] = {}
            for op, content in self._all_records(f):
                if op == OP_SCHEMA:
                    sid = struct.unpack_from('<H', content)[0]
                    name, at = _string(content, 2)
                    _, at = _string(content, at)  # encoding
                    (n,) = struct.unpack_from('<I', content, at)
                    schemas[sid] = (name, content[at + 4:at + 4 + n].decode())
                elif op == OP_CHANNEL:
                    self._add_channel(content, schemas)
            self.bytes_read = f.tell()
        types = {}
        for c in self.connections:
            if c.msgdef.data:
                types.update(get_types_from_msg(c.msgdef.data, c.msgtype))
        self.typestore.register(types)

    def _add_channel(self, content: bytes, schemas: dict) -> None:
        cid, sid = struct.unpack_from('<HH', content)
        topic, at = _string(content, 4)
        encoding, _ = _string(content, at)
        name, text = schemas.get(sid, ('', ''))
        fmt = MessageDefinitionFormat.MSG if text else MessageDefinitionFormat.NONE
        self.connections.append(Connection(
            cid, topic, name, MessageDefinition(fmt, text), '', 0,
            ConnectionExtRosbag2(encoding, []), self))

    def _all_records(self, f) -> Iterator[tuple[int, bytes]]:
        """Top-level records and the records inside each chunk, in file order."""
        for op, content in _records(f):
            if op != OP_CHUNK:
                yield op, content
                continue
            _, _, size, crc = struct.unpack_from('<QQQI', content)
            compression, at = _string(content, 28)
            (n,) = struct.unpack_from('<Q', content, at)
            raw = decompress(content[at + 8:at + 8 + n], compression, size, crc)
            yield from _records(BytesIO(raw))

    @property
    def topics(self) -> dict:
        """Topic name -> an object with `msgtype` (as AnyReader.topics)."""
        return {c.topic: c for c in self.connections}

    @property
    def message_count(self) -> int:
        """Unknown without a summary: 0."""
        return 0

    def messages(self, connections=()) -> Iterator[tuple[Connection, int, bytes]]:
        """(connection, log time [ns], CDR bytes) of each complete message, in file order."""
        wanted = {c.id: c for c in (connections or self.connections)}
        with self.path.open('rb') as f:
            f.read(8)
            for op, content in self._all_records(f):
                if op == OP_MESSAGE:
                    cid, _, log_ns, _ = struct.unpack_from('<HIQQ', content)
                    if cid in wanted:
                        yield wanted[cid], log_ns, content[22:]

    def deserialize(self, raw: bytes, msgtype: str):
        """Decode CDR bytes with the file's own message definitions."""
        return self.typestore.deserialize_cdr(raw, msgtype)

    def close(self) -> None:
        """Nothing stays open between calls."""
