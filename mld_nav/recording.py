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
What the recorder node keeps, without ROS: the run's trajectory and end, metrics files, the bag.

`RunRecorder` applies the headless harness's end rules in the harness's order (collision,
reached, timeout, stuck; a planner failure ends the run at the step it was declared), so that
a lock-step run through ROS and `mld_nav.harness.run_episode` give the same metrics.
`BagWriter` writes a rosbag2 directory (metadata.yaml + MCAP, format version 9 as ros2 bag of
Jazzy writes it) from serialized CDR bytes, handing the data to the operating system at least
every `flush_period`, so that a recorder killed with SIGKILL loses at most that much (the bag
then lacks metadata.yaml and the MCAP summary: `mld_nav replay reindex` rebuilds them).
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
import json
import math
import os
from pathlib import Path
import time

from mld_nav.metrics import compute_metrics, RunMetrics, Trajectory
from mld_nav.types import Goal, Pose2D, Twist2D
from rosbags.interfaces import Qos
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import get_typestore, Stores

__all__ = ['RunRecorder', 'BagWriter', 'write_metrics', 'write_metrics_json', 'is_stuck',
           'METRICS_JSON', 'METRICS_CSV']

METRICS_JSON = 'metrics.json'
METRICS_CSV = 'metrics.csv'


def is_stuck(traj: Trajectory) -> bool:
    """
    Tell whether the run is stuck, by the harness's rule.

    Stuck: moved less than STUCK_DISTANCE over the last STUCK_WINDOW.
    """
    from mld_nav.harness import STUCK_DISTANCE, STUCK_WINDOW  # the harness pulls in the sim

    if not traj.t or traj.t[-1] - traj.t[0] < STUCK_WINDOW:
        return False
    t_now = traj.t[-1]
    i = len(traj.t) - 1
    while i > 0 and t_now - traj.t[i] < STUCK_WINDOW:
        i -= 1
    xs, ys = traj.x[i:], traj.y[i:]
    return max(math.hypot(x - xs[-1], y - ys[-1]) for x, y in zip(xs, ys)) < STUCK_DISTANCE


@dataclass
class RunRecorder:
    """One run's samples and its end; `add_sample` returns the end reason once it is known."""

    time_limit: float = math.inf  # [s] from the first sample
    goal: Goal | None = None
    labels: dict = field(default_factory=dict)  # scenario, category, planner, seed, dynamic
    optimal_length: float = math.nan  # [m]
    traj: Trajectory = field(default_factory=Trajectory)
    step_times: dict = field(default_factory=dict)  # stamp [ns] -> planner step time [s]
    reason: str | None = None  # set when the run has ended
    _collided: bool = False

    def add_sample(self, t: float, pose: Pose2D, vel: Twist2D, clearance: float = math.inf,
                   collision: bool = False) -> str | None:
        """
        Record the state at time `t` [s]; return why the run ended, or None.

        `collision` is the contact produced by the step that led here; like the harness, the
        sample is recorded with it and the run then ends with 'collision'.
        """
        if self.reason is not None:
            return self.reason
        before = len(self.traj)
        self.traj.add(t, pose.x, pose.y, pose.theta, vel.v, vel.omega, clearance, collision)
        if len(self.traj) == before:
            return None  # a repeated stamp (re-sent observation)
        self._collided = self._collided or collision
        if self._collided:
            self.reason = 'collision'
        elif self.goal is not None and pose.distance_to(self.goal.x, self.goal.y) \
                <= self.goal.tolerance:
            self.reason = 'reached'
        elif t - self.traj.t[0] >= self.time_limit - 1e-9:
            self.reason = 'timeout'
        elif is_stuck(self.traj):
            self.reason = 'stuck'
        return self.reason

    def add_step_time(self, stamp_ns: int, seconds: float) -> None:
        """Planner compute time of the step decided at `stamp_ns` (one per step, last wins)."""
        if math.isfinite(seconds) and self.reason is None:
            self.step_times[stamp_ns] = seconds

    def planner_failed(self, t: float, why: str) -> str:
        """End the run at the step the planner declared failure (later samples are dropped)."""
        if self.reason is None:
            self._truncate(t)
            self.reason = f'planner_failed: {why}'
        return self.reason

    def stop(self, reason: str = 'interrupted') -> str:
        """End the run from outside (node stopped, run time exceeded)."""
        if self.reason is None:
            self.reason = reason
        return self.reason

    def _truncate(self, t: float) -> None:
        keep = sum(1 for ti in self.traj.t if ti <= t + 1e-9)
        for name in ('t', 'x', 'y', 'theta', 'v', 'omega', 'clearance', 'collision'):
            del getattr(self.traj, name)[keep:]

    def metrics(self, runtime_total: float = 0.0, reason: str | None = None) -> RunMetrics:
        """
        Return the run's metrics, the one definition (`mld_nav.metrics.compute_metrics`).

        `reason` overrides the run's (e.g. 'running' for the run so far).
        """
        goal = (self.goal.x, self.goal.y) if self.goal else (math.nan, math.nan)
        tol = self.goal.tolerance if self.goal else 0.0
        t_end = self.traj.t[-1] if self.traj.t else math.inf
        steps = [s for ns, s in sorted(self.step_times.items()) if ns * 1e-9 <= t_end + 1e-6]
        return compute_metrics(self.traj, goal, tol,
                               reason=reason or self.reason or 'interrupted',
                               optimal_length=self.optimal_length, step_times=steps,
                               runtime_total=runtime_total, **self.labels)


def _remove_old_bag(path: Path) -> None:
    if not path.exists():
        return
    files = list(path.iterdir()) if path.is_dir() else [path]
    if not path.is_dir() or not all(f.name == 'metadata.yaml' or f.suffix == '.mcap'
                                    for f in files):
        raise FileExistsError(f'{path} exists and is not a bag of ours; not overwriting')
    for f in files:
        f.unlink()
    path.rmdir()


def write_metrics_json(metrics: RunMetrics, out_dir: str | Path) -> Path:
    """Write `metrics.json` in `out_dir` atomically (a reader never sees half a file)."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    json_path = out / METRICS_JSON
    tmp = json_path.with_suffix('.json.tmp')
    tmp.write_text(json.dumps(metrics.to_dict(), indent=2) + '\n')
    os.replace(tmp, json_path)
    return json_path


def write_metrics(metrics: RunMetrics, out_dir: str | Path) -> tuple[Path, Path]:
    """Write `metrics.json` (atomically) and append a row to `metrics.csv` in `out_dir`."""
    out = Path(out_dir)
    json_path = write_metrics_json(metrics, out)
    row = metrics.to_dict()
    csv_path = out / METRICS_CSV
    cells = {k: '' if v is None else v for k, v in row.items()}
    header = _csv_header(csv_path)
    if header is not None and header != list(row):
        _rewrite_csv(csv_path, header, cells)
        return json_path, csv_path
    with csv_path.open('a', newline='') as f:
        writer = csv.DictWriter(f, fieldnames=list(row))
        if header is None:
            writer.writeheader()
        writer.writerow(cells)
        f.flush()
        os.fsync(f.fileno())
    return json_path, csv_path


def _csv_header(path: Path) -> list[str] | None:
    """Return the column names of an existing, non-empty CSV file (None: no such file or empty)."""
    if not path.exists() or path.stat().st_size == 0:
        return None
    with path.open(newline='') as f:
        return next(csv.reader(f), None)


def _rewrite_csv(path: Path, header: list[str], cells: dict) -> None:
    """
    Append `cells` to a CSV written with other columns (an older version's metrics).

    The file is rewritten (atomically) with the old columns, then the new ones, the old rows blank
    in the new ones and the new row blank in the columns it lacks. Appending under the old header
    would shift every cell after the first new column.
    """
    with path.open(newline='') as f:
        rows = list(csv.DictReader(f))
    fields = header + [k for k in cells if k not in header]
    tmp = path.with_suffix('.csv.tmp')
    with tmp.open('w', newline='') as f:
        writer = csv.DictWriter(f, fieldnames=fields, restval='')
        writer.writeheader()
        writer.writerows(rows)
        writer.writerow(cells)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


class BagWriter:
    """
    A rosbag2 directory (MCAP storage, version 9) written from CDR bytes.

    An earlier bag at `path` (a directory holding only metadata.yaml and .mcap files) is
    replaced, so a results folder can be re-run; anything else there raises FileExistsError.
    A write more than `flush_period` [s] (wall clock) after the last flush flushes (`flush`).
    """

    def __init__(self, path: str | Path, flush_period: float = 0.5) -> None:
        self.path = Path(path)
        _remove_old_bag(self.path)
        self._typestore = get_typestore(Stores.ROS2_JAZZY)
        self._writer = Writer(self.path, version=9, storage_plugin=StoragePlugin.MCAP)
        self._writer.open()
        self._connections: dict[str, object] = {}
        self.counts: dict[str, int] = {}
        self.flush_period = flush_period
        self.flushes = 0
        self.flush()  # the file's header on disk at once

    @property
    def is_open(self) -> bool:
        """Messages can still be written."""
        return self._writer is not None

    def add_topic(self, topic: str, msgtype: str, qos: Qos | None = None) -> None:
        """Declare `topic` of type `pkg/msg/Type` with the QoS it was offered."""
        self._connections[topic] = self._writer.add_connection(
            topic, msgtype, typestore=self._typestore,
            offered_qos_profiles=[qos] if qos is not None else [])
        self.counts[topic] = 0

    def write(self, topic: str, stamp_ns: int, data: bytes) -> None:
        """Append one serialized message received at `stamp_ns` [ns]."""
        if self._writer is None:
            return
        self._writer.write(self._connections[topic], int(stamp_ns), data)
        self.counts[topic] += 1
        if time.monotonic() - self._flushed_at >= self.flush_period:
            self.flush()

    def flush(self) -> None:
        """
        Close the pending MCAP chunk and hand the file's bytes to the operating system.

        rosbags' MCAP writer closes a chunk only at 1 MB and keeps it in memory until then;
        its `close_chunk` (rosbags 0.11, pinned; test_ros_recorder_kill checks it) ends one
        early. A process killed afterwards leaves every flushed message readable with
        `--recover` or after `reindex` (the operating system keeps what was written).
        """
        self._flushed_at = time.monotonic()
        storage = self._writer.storage if self._writer is not None else None
        if storage is None:
            return
        if storage.chunk.msgs:  # (schemas and channels alone wait for their messages)
            storage.close_chunk()
        storage.bio.flush()
        self.flushes += 1

    def flush_pending(self) -> None:
        """Flush if messages wait in memory (a timer calls this every `flush_period`)."""
        if self._writer is not None and self._writer.storage.chunk.msgs:
            self.flush()

    def close(self) -> None:
        """Finish the bag (metadata.yaml); safe to call twice."""
        if self._writer is not None:
            self._writer.close()
            self._writer = None
