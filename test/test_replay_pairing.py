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

"""The pairing rules of the replay (docs/replay.md), on hand-made message sequences."""

from __future__ import annotations

from mld_nav.replay.pairing import CommandWindows, OdomSample, ScanOdomPairer
from mld_nav.types import Pose2D, Scan, Twist2D
import numpy as np

MS = 1_000_000  # [ns]


def _scan(ns: int) -> Scan:
    return Scan(np.ones(4), 0.0, 0.1, 0.05, 6.0, ns * 1e-9)


def _odom(ns: int) -> OdomSample:
    return OdomSample(ns, Pose2D(ns / MS, 0.0, 0.0), Twist2D())


def test_scan_waits_for_odometry_at_or_after_its_stamp():
    p = ScanOdomPairer(lookahead_ns=500 * MS)
    assert p.add_odom(_odom(90 * MS), 90 * MS) == []
    assert p.add_scan(_scan(100 * MS), 100 * MS, 101 * MS) == []  # odometry of 100 ms may come
    out = p.add_odom(_odom(110 * MS), 111 * MS)
    assert [(r.scan_ns, r.odom.stamp_ns) for r in out] == [(100 * MS, 90 * MS)]
    # the same stamp is released at once and paired with it
    p.add_odom(_odom(200 * MS), 200 * MS)
    out = p.add_scan(_scan(200 * MS), 200 * MS, 201 * MS)
    assert [(r.scan_ns, r.odom.stamp_ns) for r in out] == [(200 * MS, 200 * MS)]


def test_stalled_odometry_releases_after_the_lookahead():
    p = ScanOdomPairer(lookahead_ns=300 * MS)
    p.add_odom(_odom(0), 0)
    assert p.add_scan(_scan(100 * MS), 100 * MS, 100 * MS) == []
    assert p.tick(399 * MS) == []
    out = p.tick(401 * MS)
    assert [(r.scan_ns, r.odom.stamp_ns) for r in out] == [(100 * MS, 0)]
    assert p.add_scan(_scan(150 * MS), 150 * MS, 450 * MS) == []
    assert [r.scan_ns for r in p.flush()] == [150 * MS]


def test_scans_before_any_odometry_are_dropped_and_counted():
    p = ScanOdomPairer()
    p.add_scan(_scan(50 * MS), 50 * MS, 50 * MS)
    assert p.add_odom(_odom(60 * MS), 60 * MS) == []
    assert p.dropped == {'scan_no_odom': 1}


def test_old_odometry_is_forgotten():
    p = ScanOdomPairer()
    for k in range(1000):
        p.add_odom(_odom(k * MS), k * MS)
        p.add_scan(_scan(k * MS), k * MS, k * MS)
    assert len(p._odom) <= 2 and not p._pending


def test_command_windows_take_the_last_command_before_the_next_scan():
    w = CommandWindows()
    assert w.add_scan(100) == []
    w.add_cmd(Twist2D(1.0, 0.0), 100)  # same log time as its scan: in its window
    w.add_cmd(Twist2D(2.0, 0.0), 150)
    w.add_cmd(Twist2D(3.0, 0.0), 200)  # same log time as the next scan: the next window
    assert w.add_scan(200) == [(100, Twist2D(2.0, 0.0))]
    assert w.add_scan(300) == [(200, Twist2D(3.0, 0.0))]
    assert w.flush() == [(300, None)]  # no answer to the last scan
