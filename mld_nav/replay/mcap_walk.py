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
A record-by-record walk through an MCAP file that survives damage.

And the integrity report it gives (`check_mcap`).

MCAP is a sequence of records (opcode u8, length u64, content); messages live in chunks. The
walk checks what a reader that trusts the summary does not: every opcode is a known one, every
length fits, every chunk decompresses (and matches its CRC when it has one) and holds whole
records, and the message counts match the summary's statistics. After a damaged stretch it
resynchronises on the next well-formed chunk header, so what follows the damage is still read;
a chunk cut off by the end of the file (a writer that was killed) is read up to its last whole
record when it is uncompressed.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
import struct
import zlib

from rosbags.rosbag2.storage_mcap import decompress

__all__ = ['MAGIC', 'OP_SCHEMA', 'OP_CHANNEL', 'OP_MESSAGE', 'OP_CHUNK', 'Integrity',
           'McapWalk', 'check_mcap', 'read_string']

MAGIC = b'\x89MCAP0\r\n'
OP_FOOTER, OP_SCHEMA, OP_CHANNEL, OP_MESSAGE, OP_CHUNK, OP_STATISTICS = 2, 3, 4, 5, 6, 11
TOP_OPS = frozenset(range(0x01, 0x10))  # header .. data end: every record of the spec
CHUNK_OPS = frozenset((OP_SCHEMA, OP_CHANNEL, OP_MESSAGE))
COMPRESSIONS = ('', 'zstd', 'lz4')
MAX_PROBLEMS = 10  # problems kept verbatim in the report
_WINDOW = 1 << 20  # [B] read ahead while looking for the next chunk


def read_string(buf: bytes, at: int) -> tuple[str, int]:
    """Return a u32-length-prefixed UTF-8 string at `at` and the offset after it."""
    (n,) = struct.unpack_from('<I', buf, at)
    if at + 4 + n > len(buf):
        raise ValueError(f'string of {n} bytes runs past its record')
    return buf[at + 4:at + 4 + n].decode(), at + 4 + n


@dataclass
class Integrity:
    """What a walk through an MCAP file found."""

    path: str
    size: int = 0  # [B]
    complete: bool = False  # the footer and closing magic were found
    records: int = 0
    messages: Counter = field(default_factory=Counter)  # channel id -> messages read
    expected: dict | None = None  # channel id -> messages, from the summary's statistics
    crc_errors: int = 0
    record_errors: int = 0
    skipped_bytes: int = 0  # [B] passed over while resynchronising
    problems: list = field(default_factory=list)

    def problem(self, text: str, crc: bool = False) -> None:
        """Count a damaged record (or a CRC mismatch) and keep the first few reasons."""
        if crc:
            self.crc_errors += 1
        else:
            self.record_errors += 1
        if len(self.problems) < MAX_PROBLEMS:
            self.problems.append(text)

    @property
    def missing(self) -> int:
        """Messages the summary counts that the walk could not read (0 without a summary)."""
        if not self.expected:
            return 0
        return sum(max(0, n - self.messages.get(cid, 0)) for cid, n in self.expected.items())

    @property
    def damaged(self) -> bool:
        """Any CRC or record error, or messages missing against the summary."""
        return bool(self.crc_errors or self.record_errors or self.missing)

    def summary(self) -> dict:
        """Return a JSON-ready dict."""
        return {'file': self.path, 'bytes': self.size, 'complete': self.complete,
                'damaged': self.damaged, 'records': self.records,
                'messages': sum(self.messages.values()), 'missing_messages': self.missing,
                'crc_errors': self.crc_errors, 'record_errors': self.record_errors,
                'skipped_bytes': self.skipped_bytes, 'problems': list(self.problems)}

    def describe(self) -> str:
        """One line for the console."""
        parts = [f'{self.crc_errors} CRC errors'] if self.crc_errors else []
        parts += [f'{self.record_errors} damaged records'] if self.record_errors else []
        parts += [f'{self.missing} messages missing'] if self.missing else []
        parts += [] if self.complete else ['no footer (not closed)']
        first = f' (first: {self.problems[0]})' if self.problems else ''
        return f'{self.path}: ' + (', '.join(parts) or 'intact') + first


class McapWalk:
    """Iterate the records of an MCAP file (chunks opened), noting damage in `integrity`."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self.integrity = Integrity(str(self.path), self.path.stat().st_size)
        self._channels: set[int] = set()  # channel ids seen, for resynchronising in a chunk

    def records(self) -> Iterator[tuple[int, bytes]]:
        """(opcode, content) of each whole record, those inside chunks included, in file order."""
        ig = self.integrity
        with self.path.open('rb') as f:
            if f.read(8) != MAGIC:
                ig.problem('bad magic at offset 0: not an MCAP file')
                return
            pos = 8
            while pos + 9 <= ig.size:
                f.seek(pos)
                head = f.read(9)
                op, size = head[0], struct.unpack_from('<Q', head, 1)[0]
                end = pos + 9 + size
                cut = end > ig.size
                if op in TOP_OPS and cut and op != OP_CHUNK:
                    return  # cut off by the end of the file: a writer that was killed
                content = f.read(min(size, ig.size - pos - 9)) if op in TOP_OPS else b''
                if op not in TOP_OPS or (op == OP_CHUNK and not _chunk_header(content, cut)):
                    ig.problem(f'invalid record (opcode {op:#04x}, length {size}) at {pos}')
                    pos = self._resync(f, pos + 1)
                    continue
                ig.records += 1
                if op == OP_CHUNK:
                    yield from self._chunk(content, pos, cut)
                    if cut:
                        return
                elif op == OP_FOOTER:
                    ig.complete = f.read(8) == MAGIC
                    if not ig.complete:
                        ig.problem(f'no closing magic after the footer at {pos}')
                    return
                else:
                    if op == OP_CHANNEL and len(content) >= 2:
                        self._channels.add(struct.unpack_from('<H', content)[0])
                    if op == OP_STATISTICS:
                        self._statistics(content)
                    elif op == OP_MESSAGE and len(content) >= 22:
                        ig.messages[struct.unpack_from('<H', content)[0]] += 1
                    yield op, content
                pos = end

    def _chunk(self, content: bytes, pos: int, cut: bool) -> Iterator[tuple[int, bytes]]:
        ig = self.integrity
        size, crc, compression, at, n = _chunk_header(content, cut)
        if cut:
            if compression:
                return  # a compressed chunk cannot be read in part
            raw = content[at:at + n]
        else:
            try:
                raw = decompress(content[at:at + n], compression, size, 0)
            except Exception as exc:  # noqa: BLE001 - every decoder failure is damage
                ig.problem(f'chunk at {pos}: cannot decompress: {exc}')
                return
            if crc and zlib.crc32(raw) != crc:
                ig.problem(f'chunk at {pos}: CRC mismatch', crc=True)
                return
        inner = 0
        while inner + 9 <= len(raw):
            if not self._fits(raw, inner):
                if cut and raw[inner] in CHUNK_OPS:
                    return  # the last record, cut off with the file
                ig.problem(f'chunk at {pos}: invalid record (opcode {raw[inner]:#04x}) at '
                           f'{inner}')
                inner = self._resync_inner(raw, inner + 1)
                continue
            op, length = raw[inner], struct.unpack_from('<Q', raw, inner + 1)[0]
            body = raw[inner + 9:inner + 9 + length]
            if op == OP_MESSAGE and len(body) >= 22:
                ig.messages[struct.unpack_from('<H', body)[0]] += 1
            elif op == OP_CHANNEL and len(body) >= 2:
                self._channels.add(struct.unpack_from('<H', body)[0])
            yield op, body
            inner += 9 + length
        if inner != len(raw) and not cut:
            ig.problem(f'chunk at {pos}: {len(raw) - inner} stray bytes at its end')

    @staticmethod
    def _fits(raw: bytes, at: int) -> bool:
        """Tell whether a record of a chunk's kinds starts at `at` and ends within the chunk."""
        if at + 9 > len(raw) or raw[at] not in CHUNK_OPS:
            return False
        return at + 9 + struct.unpack_from('<Q', raw, at + 1)[0] <= len(raw)

    def _resync_inner(self, raw: bytes, start: int) -> int:
        """Return the next message record of a known channel that a whole record follows."""
        at = raw.find(b'\x05', start)
        while at >= 0:
            if self._fits(raw, at) and struct.unpack_from('<Q', raw, at + 1)[0] >= 22 and \
                    struct.unpack_from('<H', raw, at + 9)[0] in self._channels:
                nxt = at + 9 + struct.unpack_from('<Q', raw, at + 1)[0]
                if nxt == len(raw) or self._fits(raw, nxt):
                    self.integrity.skipped_bytes += at - start + 1
                    return at
            at = raw.find(b'\x05', at + 1)
        self.integrity.skipped_bytes += len(raw) - start + 1
        return len(raw)

    def _statistics(self, content: bytes) -> None:
        try:
            (n,) = struct.unpack_from('<I', content, 42)
            counts = struct.iter_unpack('<HQ', content[46:46 + n])
            self.integrity.expected = dict(counts)
        except struct.error:
            self.integrity.problem('statistics record is malformed')

    def _resync(self, f, start: int) -> int:
        """
        Return the offset of the next well-formed chunk record at or after `start`.

        Or the end.
        """
        size = self.integrity.size
        pos = start
        while pos < size:
            f.seek(pos)
            window = f.read(_WINDOW + 64)
            at = window.find(b'\x06')
            while 0 <= at < _WINDOW:
                if _plausible_chunk(window[at:], pos + at, size):
                    self.integrity.skipped_bytes += pos + at - start + 1
                    return pos + at
                at = window.find(b'\x06', at + 1)
            pos += _WINDOW
        self.integrity.skipped_bytes += size - start + 1
        return size


def _chunk_header(content: bytes, cut: bool):
    """
    Return (uncompressed size, crc, compression, data offset, data length).

    None when malformed; a `cut` chunk's data may end early.
    """
    try:
        _, _, size, crc = struct.unpack_from('<QQQI', content)
        compression, at = read_string(content, 28)
        (n,) = struct.unpack_from('<Q', content, at)
    except (struct.error, ValueError, UnicodeDecodeError):
        return None
    at += 8
    if compression not in COMPRESSIONS or (not cut and at + n != len(content)):
        return None
    if not compression and n != size:
        return None
    return size, crc, compression, at, n


def _plausible_chunk(buf: bytes, pos: int, file_size: int) -> bool:
    """
    Tell whether a chunk record starts at `buf[0]`.

    Its lengths agree with each other and the file.
    """
    if len(buf) < 9 + 40:
        return False
    (length,) = struct.unpack_from('<Q', buf, 1)
    if pos + 9 + length > file_size:
        return False
    header = _chunk_header(buf[9:9 + min(length, 64)], True)
    return header is not None and header[3] + header[4] == length


def check_mcap(path: str | Path) -> Integrity:
    """Walk a whole MCAP file and report its integrity."""
    walk = McapWalk(path)
    for _ in walk.records():
        pass
    return walk.integrity
