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

"""The planner node's input rules without ROS: stamps, odometry jumps, blind scans."""

import math

from mld_nav.input_gate import coverage, GateConfig, InputGate, scaled, speed_factor
from mld_nav.types import Pose2D, Scan, Twist2D
from msg_adapters.rules import clean_ranges
import numpy as np
import pytest


def scan_of(ranges, r_min=0.05, r_max=6.0):
    r = clean_ranges(np.asarray(ranges, dtype=float), r_min, r_max)
    return Scan(r, -math.pi, 2 * math.pi / r.size, r_min, r_max)


def test_coverage_sorts_beams_into_returns_free_and_unknown():
    raw = [1.0, np.inf, np.nan, -np.inf, 0.01, 7.0, -1.0, 6.0]
    cov = coverage(scan_of(raw))
    # returns: 1.0, -inf (at range_min), 6.0; free: +inf; unknown: NaN, 0.01, 7.0, -1.0
    assert (cov.beams, cov.returns, cov.free, cov.unknown) == (8, 3, 1, 4)
    assert cov.known_fraction == 0.5 and not cov.blind


@pytest.mark.parametrize('raw', [np.nan, -1.0, 0.01, 7.0])
def test_a_scan_without_a_return_or_free_beam_is_blind(raw):
    cov = coverage(scan_of(np.full(360, raw)))
    assert cov.blind and speed_factor(cov, 0.5) == 0.0


def test_open_space_drives_and_too_close_is_an_obstacle_not_blindness():
    assert speed_factor(coverage(scan_of(np.full(360, np.inf))), 0.5) == 1.0
    close = coverage(scan_of(np.full(360, -np.inf), r_min=0.0))
    assert close.returns == 360 and not close.blind


def test_a_mostly_unknown_scan_slows_in_proportion():
    raw = np.full(400, np.nan)
    raw[:100] = 2.0  # a quarter known
    factor = speed_factor(coverage(scan_of(raw)), 0.5)
    assert factor == 0.5
    assert scaled(Twist2D(1.0, 0.4), factor) == Twist2D(0.5, 0.2)
    raw[:240] = 2.0  # 60 % known: full speed
    assert speed_factor(coverage(scan_of(raw)), 0.5) == 1.0
    assert speed_factor(coverage(scan_of(raw[:100].tolist() + [np.nan] * 300)), 0.0) == 1.0


def gate():
    g = InputGate(GateConfig(tolerance=0.5, max_v=2.0, jump_allowance=0.5))
    g.clock(100.0)
    return g


@pytest.mark.parametrize('stamp, kind, use', [
    (100.0, '', True), (100.4, '', True), (160.0, 'future', False), (99.0, 'stale', False),
    (0.0, 'unstamped', True)])
def test_scan_stamps_are_judged_against_the_clock(stamp, kind, use):
    v = gate().scan(stamp, 100.0)
    assert (v.kind, v.use) == (kind, use)
    if kind == 'unstamped':
        assert v.stamp == 100.0  # timed by its arrival
    if not use:
        assert v.reason  # something to log


def test_duplicates_and_scans_older_than_the_last_step_are_dropped_not_the_next_ones():
    g = gate()
    assert g.scan(100.0, 100.0).use
    g.stepped(100.0)
    assert g.scan(160.0, 100.05).kind == 'future'  # dropped: it does not become the last
    assert g.scan(100.0, 100.1).kind == 'duplicate'
    assert g.scan(99.9, 100.1).kind == 'out_of_order'
    assert g.scan(100.1, 100.1).use
    g.new_goal()
    assert g.scan(100.0, 100.1).use  # a new goal may plan the last scan again


def test_zero_stamps_at_the_start_of_sim_time_are_real_stamps():
    g = InputGate(GateConfig())
    g.clock(0.0)
    v = g.scan(0.0, 0.0)
    assert v.use and v.kind == '' and not g.unstamped


def test_odometry_jump_is_used_with_a_reset_and_a_reason():
    g = gate()
    assert g.odom(Pose2D(0.0, 0.0), 100.0, 100.0).use
    assert not g.odom(Pose2D(0.1, 0.0), 100.1, 100.1).reset  # 1 m/s: fine
    v = g.odom(Pose2D(100.0, 0.0), 100.2, 100.2)
    assert v.use and v.reset and v.kind == 'jump' and '100' in v.reason
    assert not g.odom(Pose2D(100.1, 0.0), 100.3, 100.3).reset  # measured from the new pose


def test_odometry_back_in_time_is_dropped_and_a_clock_gone_back_resets():
    g = gate()
    assert g.odom(Pose2D(), 100.0, 100.0).use
    assert g.odom(Pose2D(), 90.0, 100.1).kind == 'stale'  # the clock did not go back
    assert g.odom(Pose2D(), 99.9, 100.1).kind == 'out_of_order'
    assert g.clock(90.0)  # the sim was restarted: everything is forgotten
    assert g.age(90.0) == math.inf
    assert g.odom(Pose2D(50.0, 0.0), 90.0, 90.0).use
    assert not g.clock(89.8)  # within the tolerance: jitter, not a restart


def test_age_counts_from_the_last_used_message_of_the_older_stream():
    g = gate()
    assert g.age(100.0) == math.inf
    g.scan(100.0, 100.0)
    g.odom(Pose2D(), 100.0, 100.0)
    g.scan(101.0, 101.0)
    assert g.scan(200.0, 101.2).kind == 'future'  # arrives, is not used
    assert g.age(101.3) == pytest.approx(1.3)  # odometry last used at 100.0


def test_mld_stops_for_a_scan_of_too_close_beams_even_with_range_min_zero():
    from mld_nav.planner_base import make_planner, RobotLimits
    from mld_nav.types import Goal
    planner = make_planner('mld', RobotLimits())
    planner.reset(Goal(5.0, 0.0, 0.3))
    v = Twist2D()
    for k in range(15):
        d = planner.step(scan_of(np.full(360, -np.inf), r_min=0.0), Pose2D(), v, 0.1 * k)
        v = d.cmd
    assert v.v == 0.0 and 'no admissible position' in d.reason  # it may turn on the spot
