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
`mld_nav replay reindex BAG`: make a bag whole again after its recorder was killed.

As `ros2 bag reindex` does, the bag's metadata.yaml is rebuilt from its storage file; since
rosbags (and so the replay) also needs an MCAP's summary and footer, which a killed writer
never wrote, the MCAP is rewritten too: every whole message of the original (read with
`mcap_recover.RecoveredMcap`, damaged stretches skipped) is copied, with its topic, type,
message definition, QoS and log time, into a fresh file by `rosbags.rosbag2.Writer`. The
original file is kept beside it as `<name>.mcap.orig`.
"""

from __future__ import annotations

from dataclasses import dataclass
import os
from pathlib import Path
import shutil

from mld_nav.replay.errors import ReplayError
from mld_nav.replay.mcap_recover import RecoveredMcap
from rosbags.rosbag2 import StoragePlugin, Writer

__all__ = ['ReindexResult', 'reindex_bag']


@dataclass(frozen=True)
class ReindexResult:
    """What `reindex_bag` did."""

    bag: Path  # the rosbag2 directory, whole again
    messages: int
    topics: dict  # topic -> messages
    original: Path | None  # where the original storage file was kept (None: nothing to do)
    damage: str  # '' or what the walk found besides the missing footer


def _storage_file(bag: Path) -> Path:
    if not bag.is_dir():
        raise ReplayError(f'bag {bag}: reindex needs a rosbag2 directory')
    files = sorted(f for f in bag.iterdir() if f.suffix == '.mcap')
    if len(files) != 1:
        raise ReplayError(f'bag {bag}: reindex needs one .mcap file in the directory, found '
                          f'{[f.name for f in files] or "none"}')
    return files[0]


def reindex_bag(path: str | Path, force: bool = False) -> ReindexResult:
    """Rebuild metadata.yaml (and a whole MCAP) of a bag left without them."""
    bag = Path(path)
    if not bag.exists():
        raise ReplayError(f'bag {bag}: no such file or directory')
    source = _storage_file(bag)
    try:
        reader = RecoveredMcap(source)
    except (OSError, ValueError) as exc:
        raise ReplayError(f'bag {bag}: cannot read {source.name}: {exc}') from exc
    ig = reader.integrity
    if ig.complete and not ig.damaged and (bag / 'metadata.yaml').exists() and not force:
        return ReindexResult(bag, sum(ig.messages.values()), {}, None, '')
    if not reader.connections:
        raise ReplayError(f'bag {bag}: {source.name} has no whole channel record; nothing '
                          'to recover')
    tmp = bag.parent / f'.{bag.name}.reindex-{os.getpid()}'
    shutil.rmtree(tmp, ignore_errors=True)
    tmp.mkdir()
    try:
        counts = _copy(reader, tmp / bag.name)
        kept = source.with_name(source.name + '.orig')
        os.replace(source, kept)
        for f in (tmp / bag.name).iterdir():
            os.replace(f, bag / f.name)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    damage = '' if not ig.damaged else ig.describe()
    return ReindexResult(bag, sum(counts.values()), counts, kept, damage)


def _copy(reader: RecoveredMcap, target: Path) -> dict:
    """Copy every message of `reader` into a new bag at `target`; messages per topic."""
    writer = Writer(target, version=9, storage_plugin=StoragePlugin.MCAP)
    writer.open()
    out, counts = {}, {}
    try:
        made = {}
        for c in reader.connections:
            key = (c.topic, c.msgtype, repr(c.ext))
            if key not in made:  # two channels alike (two recorders' ids): one connection
                made[key] = writer.add_connection(
                    c.topic, c.msgtype, msgdef=c.msgdef.data or None,
                    rihs01=_hash(reader, c.msgtype) if c.msgdef.data else None,
                    typestore=reader.typestore,
                    serialization_format=c.ext.serialization_format,
                    offered_qos_profiles=c.ext.offered_qos_profiles)
            out[c.id] = made[key]
            counts[c.topic] = 0
        for conn, log_ns, raw in reader.messages():
            writer.write(out[conn.id], log_ns, raw)
            counts[conn.topic] += 1
    except BaseException:
        writer.close()
        raise
    writer.close()
    return counts


def _hash(reader: RecoveredMcap, msgtype: str) -> str | None:
    try:
        return reader.typestore.hash_rihs01(msgtype)
    except Exception:  # noqa: BLE001 - a type the typestore cannot hash: the writer derives it
        return None
