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
Streaming reader of rosbag2 recordings: a directory (MCAP or sqlite3 storage) or one file.

Messages come one at a time in log-time order from `rosbags.highlevel.AnyReader`; nothing is
loaded whole, so a bag of several GB replays in bounded memory. Every failure of the library
(a truncated MCAP, a corrupted database, bytes that do not deserialize) becomes a
`ReplayError` that names the file, the topic and the reason.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, fields
from pathlib import Path

from mld_nav.replay.errors import ReplayError
from rosbags.highlevel import AnyReader

__all__ = ['TopicNames', 'ROLE_TYPES', 'BagMessage', 'BagReader', 'resolve_bag_path']

# role -> accepted message types (the first is what we write)
ROLE_TYPES = {
    'scan': ('sensor_msgs/msg/LaserScan',),
    'odom': ('nav_msgs/msg/Odometry',),
    'cmd_vel': ('geometry_msgs/msg/Twist', 'geometry_msgs/msg/TwistStamped'),
    'clock': ('rosgraph_msgs/msg/Clock',),
    'goal': ('geometry_msgs/msg/PoseStamped',),
    'safety': ('std_msgs/msg/Float64MultiArray',),
}
STORAGE_SUFFIXES = ('.mcap', '.db3')


@dataclass(frozen=True)
class TopicNames:
    """The topic each role is recorded on (configurable: bags from elsewhere differ)."""

    scan: str = '/scan'
    odom: str = '/odom'
    cmd_vel: str = '/cmd_vel'
    clock: str = '/clock'
    goal: str = '/goal_pose'
    safety: str = '/sim/safety'  # simulator ground truth [t, clearance, collision], if any

    def by_role(self) -> dict[str, str]:
        """Role name -> topic name."""
        return {f.name: getattr(self, f.name) for f in fields(self)}


@dataclass(frozen=True)
class BagMessage:
    """One recorded message: raw CDR bytes, and the decoded message when it has a role."""

    topic: str
    msgtype: str
    log_ns: int  # [ns] time the recorder logged it
    raw: bytes
    connection: object  # rosbags Connection (for copying to an output bag)
    role: str | None = None
    msg: object | None = None  # rosbags message object, for role topics only


def resolve_bag_path(path: str | Path) -> Path:
    """
    Return the path rosbags should open, or a ReplayError saying why there is none.

    A rosbag2 directory needs its metadata.yaml; a directory without one (a recorder that was
    killed before closing) is read through its single storage file instead (documented).
    """
    p = Path(path)
    if not p.exists():
        raise ReplayError(f'bag {p}: no such file or directory')
    if p.is_file():
        if p.suffix not in STORAGE_SUFFIXES:
            raise ReplayError(f'bag {p}: not a rosbag2 directory, .mcap or .db3 file')
        return p
    if (p / 'metadata.yaml').exists():
        return p
    files = sorted(f for f in p.iterdir() if f.suffix in STORAGE_SUFFIXES)
    if len(files) == 1:
        return files[0]
    raise ReplayError(f'bag {p}: directory has no metadata.yaml and {len(files)} storage '
                      f'files (.mcap/.db3); expected one')


def _explain(exc: Exception) -> str:
    text = str(exc) or type(exc).__name__
    if 'magic' in text or 'Truncated' in text or 'footer' in text.lower():
        text += ' (the file is truncated or corrupted; a recording that was killed can be ' \
                'read up to its last complete record with --recover, or made whole with ' \
                '`mld_nav replay reindex`)'
    return text


def _recovered(target: Path):
    from mld_nav.replay.mcap_recover import RecoveredMcap
    files = [target] if target.is_file() else sorted(target.glob('*.mcap'))
    if len(files) != 1 or files[0].suffix != '.mcap':
        raise ReplayError(f'bag {target}: --recover reads one MCAP file; found '
                          f'{[f.name for f in files] or "none"}')
    return RecoveredMcap(files[0])


class BagReader:
    """
    Open a bag, check the topics of the roles, stream its messages.

    `required` roles must be present; every role topic that is present must have one of the
    types in ROLE_TYPES. Use as a context manager.
    """

    def __init__(self, path: str | Path, topics: TopicNames | None = None,
                 required: tuple[str, ...] = ('scan', 'odom'), recover: bool = False) -> None:
        self.path = Path(path)
        self.recover = recover  # read a truncated MCAP file record by record
        self.topics = topics or TopicNames()
        self.required = required
        self._reader: AnyReader | None = None
        self.roles: dict[str, str] = {}  # role -> topic, for roles present in the bag
        self.message_count = 0

    def __enter__(self) -> BagReader:
        self.open()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def open(self) -> None:  # noqa: A003 - the open/close pair of a file-like reader
        """Open the bag and check its topics; ReplayError on any problem."""
        from rosbags.typesys import get_typestore, Stores
        target = resolve_bag_path(self.path)
        try:
            if self.recover:
                reader = _recovered(target)
            else:
                reader = AnyReader([target],
                                   default_typestore=get_typestore(Stores.ROS2_JAZZY))
                reader.open()
        except ReplayError:
            raise
        except Exception as exc:  # noqa: BLE001 - every library failure becomes one error
            raise ReplayError(f'bag {self.path}: cannot open: {_explain(exc)}') from exc
        self._reader = reader
        try:
            self.message_count = reader.message_count
            self._check_topics(reader.topics)
        except BaseException:
            self.close()
            raise

    def close(self) -> None:
        """Close the bag (idempotent)."""
        reader, self._reader = self._reader, None
        if reader is not None:
            reader.close()

    def _check_topics(self, present: dict) -> None:
        if self.recover and not present:
            raise ReplayError(f'bag {self.path}: --recover found no whole channel record (the '
                              'file ends, or is damaged, before its first chunk was written)')
        for role, topic in self.topics.by_role().items():
            accepted = ROLE_TYPES[role]
            if topic not in present:
                if role in self.required:
                    listing = ', '.join(f'{t} ({i.msgtype})' for t, i in sorted(present.items()))
                    raise ReplayError(
                        f'bag {self.path}: missing topic {topic!r} ({accepted[0]}) for the '
                        f'{role}; topics in the bag: {listing or "none"}; set '
                        f'--{role.replace("_", "-")}-topic')
                continue
            msgtype = present[topic].msgtype
            if msgtype not in accepted:
                raise ReplayError(
                    f'bag {self.path}: topic {topic!r} has type {msgtype}, expected '
                    f'{" or ".join(accepted)} for the {role}')
            self.roles[role] = topic

    def connections(self, topics: set[str] | None = None) -> list:
        """Return the connections of the bag, all of them or those on `topics`."""
        assert self._reader is not None, 'BagReader is not open'
        return [c for c in self._reader.connections if topics is None or c.topic in topics]

    @property
    def typestore(self):
        """Return the bag's own typestore, of its embedded message definitions."""
        assert self._reader is not None, 'BagReader is not open'
        return self._reader.typestore

    def messages(self, roles: tuple[str, ...] | None = None, everything: bool = False,
                 decode: bool = True) -> Iterator[BagMessage]:
        """
        Stream messages in log-time order (file order with `recover`).

        Messages on the topics of `roles` (all present roles when None) are decoded (unless
        not `decode`); with `everything`, the other topics are streamed too, raw only.
        """
        assert self._reader is not None, 'BagReader is not open'
        wanted = {self.roles[r]: r for r in (roles or self.roles) if r in self.roles}
        conns = self.connections(None if everything else set(wanted))
        if not conns:
            return  # (an empty selection would mean 'every topic' to rosbags)
        count, where = 0, 'at the start'
        try:
            for conn, log_ns, raw in self._reader.messages(connections=conns):
                count += 1
                where = f'at message {count} ({conn.topic}, log time {log_ns} ns)'
                role = wanted.get(conn.topic)
                msg = self._reader.deserialize(raw, conn.msgtype) if role and decode else None
                yield BagMessage(conn.topic, conn.msgtype, log_ns, bytes(raw), conn, role, msg)
        except ReplayError:
            raise
        except Exception as exc:  # noqa: BLE001 - corruption surfaces as many exception types
            raise ReplayError(f'bag {self.path}: unreadable {where}: {_explain(exc)}') from exc
