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

"""MLDPlanner.step: defined behaviour for bad input, limits always respected, goal handling."""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
from mld_nav.mld.command import brake
from mld_nav.mld.evasion import shield, StaticContact
from mld_nav.mld.planner import MLDPlanner
from mld_nav.planner_base import make_planner, RobotLimits
from mld_nav.types import Goal, Pose2D, Scan, Status, Twist2D
import numpy as np
import pytest

LIMITS = RobotLimits()
EPS = 1e-9


def free_scan(n=360, r=np.inf, **kw):
    return Scan(np.full(n, r), -math.pi, 2 * math.pi / n, 0.05, 6.0, **kw)


def planner(goal=(5.0, 0.0)):
    p = MLDPlanner(LIMITS)
    p.reset(Goal(*goal, 0.2))
    return p


def within_limits(cmd: Twist2D, ref: Twist2D, limits=LIMITS) -> bool:
    """
    Return the velocity limits, and the acceleration limits around the reference.

    The reference is itself clipped into the velocity limits: a measured speed above max_v is
    answered with max_v.
    """
    dt = limits.control_period
    ref = Twist2D(min(max(ref.v, limits.min_v), limits.max_v),
                  min(max(ref.omega, -limits.max_omega), limits.max_omega))
    return (limits.min_v - EPS <= cmd.v <= limits.max_v + EPS
            and abs(cmd.omega) <= limits.max_omega + EPS
            and abs(cmd.v - ref.v) <= limits.acc_v * dt + EPS
            and abs(cmd.omega - ref.omega) <= limits.acc_omega * dt + EPS)


def test_registered_with_the_contract_attributes():
    p = make_planner('mld', LIMITS, seed=3, n_headings=36)
    assert isinstance(p, MLDPlanner) and p.name == 'mld' and p.map_based is False
    assert p.config.n_headings == 36


def test_drives_straight_at_a_free_goal():
    p = planner()
    d = p.step(free_scan(), Pose2D(), Twist2D(), 0.0)
    assert d.status is Status.RUNNING and d.debug.mode == 'goal_seeking'
    assert d.debug.chosen_heading == pytest.approx(0.0)
    assert d.cmd.v == pytest.approx(LIMITS.acc_v * LIMITS.control_period)  # accelerating


def test_goal_at_the_robot_is_reached_at_once():
    p = planner(goal=(0.0, 0.0))
    d = p.step(free_scan(), Pose2D(), Twist2D(), 0.0)
    assert d.status is Status.REACHED and d.cmd == Twist2D(0.0, 0.0)


def test_no_goal_means_stop():
    d = MLDPlanner(LIMITS).step(free_scan(), Pose2D(), Twist2D(1.0, 0.0), 0.0)
    assert d.reason == 'no goal' and d.cmd.v == pytest.approx(0.7)  # braking at acc_v


@pytest.mark.parametrize('scan, why', [
    (Scan(np.zeros(0), 0.0, 0.1, 0.0, 6.0), 'bad scan: empty scan'),
    (Scan(np.ones(360), -math.pi, 0.1, 0.0, 6.0), 'does not match 360 ranges'),
    (Scan(np.ones(10), 0.0, 0.0, 0.0, 6.0), 'bad angle metadata'),
])
def test_unusable_scans_brake_with_a_reason(scan, why):
    p = planner()
    d = p.step(scan, Pose2D(), Twist2D(1.5, 0.5), 0.0)
    assert why in d.reason and d.status is Status.RUNNING
    assert d.cmd == Twist2D(pytest.approx(1.2), pytest.approx(0.0))


def test_nan_inf_and_negative_beams_are_ignored():
    r = np.full(360, np.inf)
    r[:120] = np.nan
    r[120:240] = -1.0
    r[240:250] = 0.0
    d = planner().step(free_scan(r=0.0) if False else Scan(r, -math.pi, 2 * math.pi / 360,
                                                           0.05, 6.0),
                       Pose2D(), Twist2D(), 0.0)
    assert d.reason == '' and d.debug.mode == 'goal_seeking' and d.cmd.v > 0.0


def test_time_standing_still_and_going_back():
    p = planner()
    p.step(free_scan(), Pose2D(), Twist2D(), 1.0)
    assert p.step(free_scan(), Pose2D(), Twist2D(), 1.0).reason == 'time did not advance'
    d = p.step(free_scan(), Pose2D(), Twist2D(), 0.5)
    assert d.reason.startswith('time went backwards')
    assert p.step(free_scan(), Pose2D(), Twist2D(), 0.6).reason == ''  # recovers


def test_invalid_pose_and_velocity():
    p = planner()
    d = p.step(free_scan(), Pose2D(float('nan'), 0.0, 0.0), Twist2D(), 0.0)
    assert d.reason.startswith('invalid pose') and d.cmd == Twist2D(0.0, 0.0)
    d = p.step(free_scan(), Pose2D(), Twist2D(float('nan'), float('inf')), 0.1)
    assert d.reason == '' and within_limits(d.cmd, Twist2D())  # last command is the reference


def test_a_pose_jump_resets_the_tracks():
    p = planner(goal=(20.0, 0.0))
    wall = np.full(360, np.inf)
    wall[170:190] = 2.0
    p.step(Scan(wall, -math.pi, 2 * math.pi / 360, 0.05, 6.0), Pose2D(), Twist2D(), 0.0)
    before = {t.id for t in p.tracker.frame.tracks}
    p.step(Scan(wall, -math.pi, 2 * math.pi / 360, 0.05, 6.0), Pose2D(5.0, 0.0, 0.0),
           Twist2D(), 0.1)
    assert before and not before & {t.id for t in p.tracker.frame.tracks}


def test_boxed_in_robot_waits_then_fails_with_a_reason():
    p = MLDPlanner(LIMITS, fail_after=1.0)
    p.reset(Goal(5.0, 0.0, 0.2))
    ring = free_scan(r=0.3)  # an obstacle all around, 0.3 m away
    d = p.step(ring, Pose2D(), Twist2D(), 0.0)
    assert d.status is Status.RUNNING and d.reason == 'waiting: no admissible position'
    for k in range(1, 12):
        d = p.step(ring, Pose2D(), Twist2D(), 0.1 * k)
    assert d.status is Status.FAILED and d.reason.startswith('no admissible position')
    assert d.cmd == Twist2D(0.0, 0.0)


def test_goal_inside_an_obstacle_fails_with_a_reason():
    p = MLDPlanner(LIMITS, goal_blocked_after=0.5)
    p.reset(Goal(1.5, 0.0, 0.2))
    r = np.full(360, np.inf)
    r[175:186] = 1.5  # a wall through the goal, 1.5 m ahead
    scan = Scan(r, -math.pi, 2 * math.pi / 360, 0.05, 6.0)
    statuses = [p.step(scan, Pose2D(), Twist2D(), 0.1 * k).status for k in range(8)]
    assert statuses[0] is Status.RUNNING and statuses[-1] is Status.FAILED
    assert p.step(scan, Pose2D(), Twist2D(), 1.0).reason == 'goal inside an obstacle'


def test_slower_near_obstacles():
    p_free, p_near = planner(goal=(5.0, 2.0)), planner(goal=(5.0, 2.0))
    side = np.full(360, np.inf)
    side[80:100] = 0.45  # a wall 0.45 m to the right
    fast = Twist2D(2.0, 0.0)
    v_free = p_free.step(free_scan(), Pose2D(), fast, 0.0).cmd.v
    v_near = p_near.step(Scan(side, -math.pi, 2 * math.pi / 360, 0.05, 6.0), Pose2D(), fast,
                         0.0).cmd.v
    assert v_near < v_free


ranges = st.lists(st.one_of(st.floats(-1.0, 8.0),
                            st.sampled_from([math.nan, math.inf, -math.inf, 0.0])),
                  min_size=0, max_size=120)


@settings(max_examples=150, deadline=None, derandomize=True)
@given(r=ranges, inc=st.floats(-0.2, 0.2), amin=st.floats(-4.0, 4.0),
       x=st.floats(-20, 20), y=st.floats(-20, 20), th=st.floats(-10, 10),
       v=st.floats(-1.0, 3.0), w=st.floats(-4.0, 4.0), t=st.floats(-5.0, 100.0),
       gx=st.floats(-20, 20), gy=st.floats(-20, 20))
def test_step_never_raises_and_respects_the_limits(r, inc, amin, x, y, th, v, w, t, gx, gy):
    p = MLDPlanner(LIMITS)
    p.reset(Goal(gx, gy, 0.2))
    scan = Scan(np.asarray(r, float), amin, inc, 0.05, 6.0)
    ref = Twist2D(v, w)
    for k in range(2):
        d = p.step(scan, Pose2D(x, y, th), ref, t + 0.1 * k)
        assert isinstance(d.status, Status)
        assert within_limits(d.cmd, ref), (d.cmd, ref, d.reason)
        assert not d.reason.startswith('internal error'), d.reason  # caught, but a bug
        ref = d.cmd


def _scan_of_points(points: np.ndarray, n=360) -> Scan:
    """Return a 360-beam scan from the origin (heading 0) that sees `points` (nearest per beam)."""
    ranges = np.full(n, np.inf)
    beam = np.floor((np.arctan2(points[:, 1], points[:, 0]) + math.pi) / (2 * math.pi / n))
    for b, r in zip(beam.astype(int) % n, np.hypot(points[:, 0], points[:, 1])):
        ranges[b] = min(ranges[b], r)
    return Scan(ranges, -math.pi, 2 * math.pi / n, 0.05, 6.0)


def test_a_stop_while_turning_clear_of_a_wall_keeps_the_turn_it_needs():
    """
    A stop while turning beside a wall goes through the stopping shield and keeps turning.

    Braking with no admissible position at 2 m/s, turning right (-1 rad/s) beside a wall that
    closes in from the left: the hardest brake (which also releases the turn) would stop
    against the wall; the shielded stop keeps turning (mix_4 seed 1 hit a wall this way at
    2 m/s without the shield).
    """
    xs = np.arange(0.0, 1.6, 0.01)
    wall = np.stack((xs, 0.45 - 0.5 * xs), axis=1)  # closing in from the left
    p = planner(goal=(5.0, 0.0))
    ref = Twist2D(2.0, -1.0)
    p.step(_scan_of_points(wall), Pose2D(), ref, 0.0)
    frame = p.tracker.frame
    contact = StaticContact(frame.segments.xy, LIMITS)
    hardest = brake(LIMITS, ref)  # the unshielded hardest brake
    assert hardest.omega > -0.5
    assert shield(hardest, Pose2D(), ref, LIMITS, contact, 0.05)[1]  # its stop hits the wall
    cmd = p._shielded_stop(frame, Pose2D(), ref, 'waiting: no admissible position').cmd
    assert cmd.omega <= -0.5  # the turn kept
    assert cmd.v <= ref.v  # still a stop, not a speed-up
    assert not shield(cmd, Pose2D(), ref, LIMITS, contact, 0.05)[1]  # its stop clears it
