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
What a replay writes, as it goes: the per-step CSV, the annotated bag and the picture.

Each is a sink with `on_message(BagMessage)`, `on_step(StepRecord)` and `close(ReplayResult)`
(see `offline.replay_bag`). The picture keeps a bounded, evenly thinned sample of the run, so
memory does not grow with the length of the bag.
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

from msg_adapters.rosbags_adapters import (markers_from_decision, status_to_rosbags,
                                           twist_to_rosbags, TYPESTORE)
from rosbags.rosbag2 import StoragePlugin, Writer

__all__ = ['CsvSink', 'AnnotatedBagSink', 'PictureSink', 'CSV_COLUMNS', 'write_json']

CSV_COLUMNS = ('step', 't', 'log_time_ns', 'odom_t', 'x', 'y', 'theta', 'v_meas',
               'omega_meas', 'status', 'reason', 'mode', 'cmd_v', 'cmd_omega', 'planner_v',
               'planner_omega', 'chosen_heading', 'recorded_v', 'recorded_omega',
               'step_time_ms', 'n_tracks', 'n_dynamic', 'tracks')


def _tracks_cell(tracks) -> str:
    """'id:x:y:vx:vy:dynamic' per tracked obstacle, '|'-separated ([m], [m/s])."""
    return '|'.join(f'{o.id}:{o.x:.4f}:{o.y:.4f}:{o.vx:.4f}:{o.vy:.4f}:{int(o.dynamic)}'
                    for o in tracks)


def _num(value) -> str:
    return '' if value is None else repr(float(value))


class CsvSink:
    """One CSV row per planner step (columns CSV_COLUMNS; docs/replay.md)."""

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._file = self.path.open('w', newline='')
        self._csv = csv.writer(self._file)
        self._csv.writerow(CSV_COLUMNS)

    def on_message(self, m) -> None:
        """Raw messages are not written to the CSV."""

    def on_step(self, s) -> None:
        """Write the row of one step."""
        d, rec = s.decision, s.recorded
        tracks = d.debug.tracks
        self._csv.writerow([
            s.index, _num(s.t), s.log_ns, _num(s.odom_t), _num(s.pose.x), _num(s.pose.y),
            _num(s.pose.theta), _num(s.velocity.v), _num(s.velocity.omega), d.status.value,
            d.reason, d.debug.mode, _num(s.command.v), _num(s.command.omega), _num(d.cmd.v),
            _num(d.cmd.omega),
            _num(d.debug.chosen_heading), _num(rec.v if rec else None),
            _num(rec.omega if rec else None), f'{s.step_time * 1e3:.4f}', len(tracks),
            sum(1 for o in tracks if o.dynamic), _tracks_cell(tracks)])

    def close(self, result) -> None:
        """Flush and close the file."""
        self._file.close()

    def abort(self) -> None:
        """Close the file after a failed replay (the rows so far stay, for diagnosis)."""
        self._file.close()


class AnnotatedBagSink:
    """
    A copy of the bag plus the planner's view, for RViz or Foxglove.

    Every input message is copied as recorded (same topic, type and log time); each step adds
    `<prefix>/cmd_vel` (geometry_msgs/Twist), `<prefix>/markers` (visualization_msgs/MarkerArray)
    and `<prefix>/status` (std_msgs/String 'status|mode|reason') at the scan's log time.
    """

    def __init__(self, path: str | Path, *, prefix: str = '/replay', frame_id: str = 'odom',
                 storage: str = 'mcap') -> None:
        plugin = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}[storage]
        self.path = Path(path)
        self.frame_id = frame_id
        self.skipped_topics: set[str] = set()
        self._writer = Writer(self.path, version=9, storage_plugin=plugin)
        self._writer.open()
        self._copies: dict[tuple, object] = {}
        self._ours = {
            name: self._writer.add_connection(f'{prefix}/{name}', msgtype, typestore=TYPESTORE)
            for name, msgtype in (('cmd_vel', 'geometry_msgs/msg/Twist'),
                                  ('markers', 'visualization_msgs/msg/MarkerArray'),
                                  ('status', 'std_msgs/msg/String'))}

    def _copy_connection(self, conn):
        key = (conn.topic, conn.msgtype)
        if key not in self._copies:
            qos = list(getattr(conn.ext, 'offered_qos_profiles', []) or [])
            try:
                if conn.msgdef.data and conn.digest:
                    out = self._writer.add_connection(conn.topic, conn.msgtype,
                                                      msgdef=conn.msgdef.data,
                                                      rihs01=conn.digest,
                                                      offered_qos_profiles=qos)
                else:
                    out = self._writer.add_connection(conn.topic, conn.msgtype,
                                                      typestore=TYPESTORE,
                                                      offered_qos_profiles=qos)
            except Exception:  # noqa: BLE001 - a type we cannot describe is left out
                out = None
                self.skipped_topics.add(conn.topic)
            self._copies[key] = out
        return self._copies[key]

    def on_message(self, m) -> None:
        """Copy one recorded message."""
        conn = self._copy_connection(m.connection)
        if conn is not None:
            self._writer.write(conn, m.log_ns, m.raw)

    def on_step(self, s) -> None:
        """Write the planner's command, markers and status of one step."""
        d = s.decision
        msgs = {'cmd_vel': twist_to_rosbags(s.command),
                'markers': markers_from_decision(d, s.pose, s.scan_ns, self.frame_id),
                'status': status_to_rosbags(d)}
        for name, msg in msgs.items():
            conn = self._ours[name]
            self._writer.write(conn, s.log_ns, TYPESTORE.serialize_cdr(msg, conn.msgtype))

    def close(self, result) -> None:
        """Write the index and metadata.yaml."""
        self._writer.close()

    def abort(self) -> None:
        """Remove the partial bag after a failed replay."""
        import shutil
        self._writer.abort()
        shutil.rmtree(self.path, ignore_errors=True)


class PictureSink:
    """The recorded path and the moving obstacles the planner detected, as a PNG."""

    def __init__(self, path: str | Path, max_samples: int = 4000,
                 scan_every: int = 10) -> None:
        self.path = Path(path)
        self.max_samples = max_samples
        self.scan_every = scan_every  # kept samples between two scans drawn as context
        self._stride = 1
        self._n = 0
        self._path: list[tuple[float, float]] = []
        self._tracks: list[tuple[float, float, float, float, float]] = []  # t, x, y, vx, vy
        self._points: list = []  # world-frame scan points of some steps, for context

    def on_message(self, m) -> None:
        """Raw messages are not drawn."""

    def on_step(self, s) -> None:
        """Keep every `stride`-th step; halve the sample when it is full."""
        self._n += 1
        if (self._n - 1) % self._stride:
            return
        self._path.append((s.pose.x, s.pose.y))
        self._tracks.extend((s.t, o.x, o.y, o.vx, o.vy) for o in s.decision.debug.tracks
                            if o.dynamic)
        if s.scan is not None and len(self._path) % self.scan_every == 1:
            self._points.append(_world_points(s.scan, s.pose))
        if len(self._path) >= self.max_samples:
            self._path = self._path[::2]
            self._tracks = self._tracks[::2]
            self._points = self._points[::2]
            self._stride *= 2

    def close(self, result) -> None:
        """Draw and save the picture."""
        from mld_nav.replay.picture import draw_replay
        draw_replay(self.path, self._path, self._tracks, result, self._points)


def _world_points(scan, pose):
    """Return the valid returns of a scan in the odometry frame, as float32 (x, y) rows."""
    import numpy as np
    r = scan.ranges
    ok = np.isfinite(r)
    sensor = pose.compose(scan.mount)
    a = sensor.theta + scan.angles[ok]
    return np.stack([sensor.x + r[ok] * np.cos(a), sensor.y + r[ok] * np.sin(a)],
                    axis=1).astype(np.float32)


def write_json(path: str | Path, data: dict) -> None:
    """Write a summary as JSON (non-finite floats as null)."""
    import json

    def clean(v):
        if isinstance(v, float) and not math.isfinite(v):
            return None
        if isinstance(v, dict):
            return {k: clean(x) for k, x in v.items()}
        if isinstance(v, (list, tuple)):
            return [clean(x) for x in v]
        return v
    Path(path).write_text(json.dumps(clean(data), indent=2, sort_keys=True) + '\n')
