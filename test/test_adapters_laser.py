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

"""LaserScan <-> Scan: round trips and malformed messages with defined results."""

import math

from mld_nav.types import Pose2D, Scan
from msg_adapters import AdapterError, scan_from_msg, scan_to_msg
import numpy as np
import pytest
from sensor_msgs.msg import LaserScan


def hokuyo(n=1081, fov=math.radians(270.0), frame='base_scan'):
    msg = LaserScan()
    msg.header.frame_id = frame
    msg.header.stamp.sec, msg.header.stamp.nanosec = 12, 500_000_000
    msg.angle_min = -fov / 2
    msg.angle_increment = fov / (n - 1)
    msg.angle_max = fov / 2
    msg.range_min, msg.range_max = 0.06, 10.0
    msg.ranges = np.linspace(0.5, 9.0, n, dtype=np.float32)
    return msg


def test_hokuyo_scan_takes_geometry_from_the_message():
    scan = scan_from_msg(hokuyo(), mount=Pose2D(0.1, 0.0, math.pi))
    assert len(scan) == 1081
    assert scan.angles[0] == pytest.approx(-math.radians(135.0))
    assert scan.angles[-1] == pytest.approx(math.radians(135.0))
    assert scan.stamp == pytest.approx(12.5)
    assert scan.mount == Pose2D(0.1, 0.0, math.pi)
    assert scan.ranges[-1] == pytest.approx(9.0, abs=1e-6)


def test_scan_round_trip_keeps_every_field():
    ranges = np.r_[np.linspace(0.2, 5.0, 359), np.inf]
    scan = Scan(ranges, -math.pi, 2 * math.pi / 360, 0.05, 6.0, stamp=3.25)
    back = scan_from_msg(scan_to_msg(scan), frame_id='base_scan')
    np.testing.assert_allclose(back.ranges, ranges, rtol=1e-6)
    assert back.angle_min == pytest.approx(scan.angle_min)
    assert back.angle_increment == pytest.approx(scan.angle_increment)
    assert (back.range_min, back.range_max) == pytest.approx((0.05, 6.0))
    assert back.stamp == 3.25


def test_rep117_readings_have_defined_meanings():
    msg = hokuyo(n=5, fov=1.0)
    msg.ranges = [float('nan'), float('inf'), float('-inf'), 0.01, 42.0]
    r = scan_from_msg(msg).ranges
    assert math.isnan(r[0])  # invalid stays invalid
    assert r[1] == math.inf  # no return
    assert r[2] == pytest.approx(0.06)  # too close: assume the worst, at range_min
    assert math.isnan(r[3])  # below range_min: invalid
    assert math.isnan(r[4])  # beyond range_max: invalid (LaserScan: discard)
    msg.range_min = 0.0
    assert scan_from_msg(msg).ranges[2] == pytest.approx(0.05)  # a point the planners see


def test_upside_down_scanner_has_negative_increment():
    msg = hokuyo(n=360, fov=math.radians(359))
    msg.angle_min, msg.angle_max = msg.angle_max, msg.angle_min
    msg.angle_increment = -msg.angle_increment
    scan = scan_from_msg(msg)
    assert scan.angles[0] > scan.angles[-1]


@pytest.mark.parametrize('mutate, match', [
    (lambda m: setattr(m, 'ranges', []), 'no ranges'),
    (lambda m: setattr(m, 'ranges', [1.0] * 100), 'has 100 ranges but its angles imply 1081'),
    (lambda m: setattr(m, 'ranges', np.ones(200_000, dtype=np.float32)), 'more than'),
    (lambda m: setattr(m, 'angle_increment', 0.0), 'angles are invalid'),
    (lambda m: setattr(m, 'angle_min', float('nan')), 'angles are invalid'),
    (lambda m: setattr(m, 'range_max', 0.01), 'range interval is invalid'),
    (lambda m: setattr(m, 'range_max', float('inf')), 'range interval is invalid'),
])
def test_malformed_scans_raise_with_the_reason(mutate, match):
    msg = hokuyo()
    mutate(msg)
    with pytest.raises(AdapterError, match=match):
        scan_from_msg(msg)


def test_wrong_frame_is_refused():
    with pytest.raises(AdapterError, match="scan frame is 'laser', expected 'base_scan'"):
        scan_from_msg(hokuyo(frame='laser'), frame_id='base_scan')


def test_off_by_one_driver_is_accepted():
    msg = hokuyo(n=720)
    msg.ranges = np.ones(719, dtype=np.float32)  # some drivers drop the last beam
    assert len(scan_from_msg(msg)) == 719
