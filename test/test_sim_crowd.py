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

"""The crowd's social force model: routes, passing, walls, the robot, entries, determinism."""

import math

import numpy as np
import pytest
import shapely
from sim_world.crowd import Crowd, SocialForceParams
from sim_world.geometry import circle, polygon_segments, rectangle, wall_polygons
from sim_world.motion import ABSENT_XY
from sim_world.spec import DynamicObstacleSpec, MotionSpec

FAR = (50.0, 50.0)  # [m] a robot out of everyone's way
R = 0.25  # [m] body radius of the pedestrians


def ped(x, y, waypoints, speed=1.2, loop=False, start_time=0.0, radius=R):
    motion = MotionSpec('social', speed, waypoints=tuple(waypoints), loop=loop,
                        start_time=start_time)
    return DynamicObstacleSpec(shapely.Point(0.0, 0.0).buffer(radius), x, y, motion)


def room(bounds, obstacles=()):
    """Segments of a walled room and its obstacles, and their union (for clearances)."""
    polys = list(wall_polygons(bounds, 0.1)) + list(obstacles)
    return polygon_segments(polys), shapely.union_all(polys)


class Run:
    """Advance a crowd step by step, recording every knot: times, positions, presence."""

    def __init__(self, crowd):
        self.crowd = crowd
        self.t = 0.0
        self.times = [0.0]
        self.xy = [self.snapshot(0.0)]

    def snapshot(self, t):
        c = self.crowd
        return np.array([c.position(k, t) if c.present(k, t) else (np.nan, np.nan)
                         for k in range(c.n)])

    def advance(self, dt, robot=FAR, robot_v=(0.0, 0.0), robot_r=0.2):
        self.crowd.advance(self.t, self.t + dt, robot, robot_v, robot_r)
        self.t += dt
        for tk in self.crowd.knot_times[1:]:
            self.times.append(tk)
            self.xy.append(self.snapshot(tk))

    def until(self, seconds, dt=0.1, **robot):
        while self.t < seconds - 1e-9:
            self.advance(dt, **robot)
        return self

    @property
    def track(self):
        """(knots, n, 2) positions, NaN where absent."""
        return np.array(self.xy)


def gaps_between(track, radius=R):
    """Smallest body gap [m] between two present pedestrians at any knot."""
    d = np.linalg.norm(track[:, :, None, :] - track[:, None, :, :], axis=-1)
    n = track.shape[1]
    d[:, np.arange(n), np.arange(n)] = np.inf
    return float(np.nanmin(d)) - 2.0 * radius


def first_arrival(times, xy, point, within=0.3):
    near = np.flatnonzero(np.hypot(xy[:, 0] - point[0], xy[:, 1] - point[1]) <= within)
    return times[near[0]] if near.size else math.inf


def test_walks_its_waypoints_in_order_at_its_preferred_speed_then_leaves():
    segs, _ = room((0.0, 0.0, 10.0, 10.0))
    wps = [(8.0, 1.0), (8.0, 8.0), (2.0, 8.0)]
    run = Run(Crowd([ped(1.0, 1.0, wps, speed=1.0)], [R], segs)).until(30.0)
    times, xy = np.array(run.times), run.track[:, 0]
    left = np.flatnonzero(np.isnan(xy[:, 0]))[0]  # it leaves where it reaches the last one
    arrivals = [first_arrival(times, xy, w) for w in wps[:2]] + [times[left]]
    assert arrivals[0] < arrivals[1] < arrivals[2] < math.inf
    assert math.dist(xy[left - 1], wps[2]) < 0.3 + 0.05 * 1.3  # a sub-step before
    # 20 m of route at 1 m/s; corners are cut where each waypoint is reached 0.3 m early
    assert arrivals[2] == pytest.approx(20.0 - 0.3, rel=0.05)
    leg = (times > 1.0) & (times < 5.0)  # straight along y = 1
    speed = np.hypot(*np.diff(xy[leg], axis=0).T) / np.diff(times[leg])
    assert speed == pytest.approx(1.0, abs=0.02)
    # gone for good
    assert np.all(np.isnan(xy[left:]))
    assert not run.crowd.present(0, run.t)
    assert run.crowd.position(0, run.t) == ABSENT_XY
    assert run.crowd.velocity(0, run.t) == (0.0, 0.0)


def test_a_looping_pedestrian_walks_back_to_its_start_and_round_again():
    segs, _ = room((0.0, 0.0, 10.0, 10.0))
    start, wps = (1.0, 1.0), [(8.0, 1.0), (8.0, 8.0)]
    run = Run(Crowd([ped(*start, wps, speed=1.0, loop=True)], [R], segs)).until(100.0)
    times, xy = np.array(run.times), run.track[:, 0]
    assert not np.any(np.isnan(xy))  # never leaves

    points = [wps[0], wps[1], start]
    near = np.stack([np.hypot(xy[:, 0] - px, xy[:, 1] - py) <= 0.3 for px, py in points])
    visits = [(times[k], i) for i in range(3) for k in np.flatnonzero(near[i, 1:]
                                                                      & ~near[i, :-1]) + 1]
    order = [i for _, i in sorted(visits)]
    assert order[:9] == [0, 1, 2] * 3  # three laps, each in order
    lap = 7.0 + 7.0 + math.hypot(7.0, 7.0)  # [m] 23.9 m at 1 m/s (turning costs a little)
    back = [t for t, i in sorted(visits) if i == 2]
    assert np.diff(back) == pytest.approx(lap, rel=0.05)


def test_two_pedestrians_head_on_in_a_corridor_pass_without_touching():
    segs, walls = room((0.0, 0.0, 12.0, 3.0))
    crowd = Crowd([ped(1.0, 1.5, [(11.0, 1.5)]), ped(11.0, 1.5, [(1.0, 1.5)])], [R, R], segs)
    run = Run(crowd)
    run.until(15.0)
    track = run.track
    both = ~np.isnan(track[:, :, 0]).any(axis=1)
    assert gaps_between(track[both]) > 0.05
    present = track[~np.isnan(track[:, :, 0])]
    assert (shapely.distance(shapely.points(present), walls) - R).min() >= 0.0
    assert not crowd.present(0, run.t) and not crowd.present(1, run.t)  # both got through
    swerve = np.nanmax(np.abs(track[:, :, 1] - 1.5))
    assert 0.1 < swerve < 1.25 - R  # they stepped aside, within the corridor


def crowd_in_a_room_with_pillars(n=30, seed=5):
    """Return n looping pedestrians with random routes in a 12 x 12 m room with five pillars."""
    pillars = [circle(3.0, 3.0, 0.4, 64), circle(9.0, 3.0, 0.4, 64), circle(3.0, 9.0, 0.4, 64),
               circle(9.0, 9.0, 0.4, 64), rectangle(6.0, 6.0, 1.0, 1.0, 0.3)]
    segs, union = room((0.0, 0.0, 12.0, 12.0), pillars)
    rng = np.random.default_rng(seed)  # the test's layout only; the crowd draws nothing

    def free_point(clear):
        while True:
            x, y = rng.uniform(0.5, 11.5, 2)
            if union.distance(shapely.Point(x, y)) > clear:
                return float(x), float(y)

    members = []
    while len(members) < n:
        x, y = free_point(R + 0.1)
        if all(math.hypot(x - m.x, y - m.y) > 2.0 * R + 0.1 for m in members):
            route = [free_point(0.5) for _ in range(3)]
            members.append(ped(x, y, route, speed=float(rng.uniform(0.8, 1.4)), loop=True))
    return members, segs, union


def test_a_crowd_never_enters_walls_or_pillars_nor_each_other():
    members, segs, union = crowd_in_a_room_with_pillars()
    run = Run(Crowd(members, [R] * len(members), segs)).until(60.0)
    track = run.track
    assert not np.any(np.isnan(track))
    clearance = shapely.distance(shapely.points(track.reshape(-1, 2)), union) - R
    assert clearance.min() >= 0.0
    assert gaps_between(track) >= 0.0
    # and they get somewhere: everyone reached the first waypoint of its route
    times = np.array(run.times)
    for k, m in enumerate(members):
        assert first_arrival(times, track[:, k], m.motion.waypoints[0]) < 60.0, k


def test_a_standing_robot_in_the_way_is_passed_at_a_clearance():
    segs, _ = room((0.0, 0.0, 10.0, 10.0))
    crowd = Crowd([ped(1.0, 5.0, [(9.5, 5.0)])], [R], segs)
    run = Run(crowd).until(15.0, robot=(5.0, 5.0), robot_r=0.3)
    xy = run.track[:, 0]
    here = ~np.isnan(xy[:, 0])
    gap = np.hypot(xy[here, 0] - 5.0, xy[here, 1] - 5.0) - R - 0.3
    assert gap.min() > 0.05
    assert not crowd.present(0, run.t)  # it got past and left


def head_on_with_robot(robot_speed, seconds=16.0):
    """Return a pedestrian walking +x at 1 m/s to a robot at (8, 5) driving -x at robot_speed."""
    segs, _ = room((0.0, 0.0, 12.0, 10.0))
    crowd = Crowd([ped(1.0, 5.0, [(10.5, 5.0)], speed=1.0)], [R], segs)
    run, robot, dt = Run(crowd), np.array([8.0, 5.0]), 0.1
    robots = [robot.copy()]
    while run.t < seconds - 1e-9:
        run.advance(dt, robot=tuple(robot), robot_v=(-robot_speed, 0.0), robot_r=0.3)
        robot = robot + dt * np.array([-robot_speed, 0.0])
        robots += [robot.copy()] * (len(run.times) - len(robots))
    return run, np.array(robots)


def test_a_robot_driving_at_a_pedestrian_makes_it_give_way():
    run, robots = head_on_with_robot(0.8)
    xy = run.track[:, 0]
    here = ~np.isnan(xy[:, 0])
    gap = np.hypot(*(xy[here] - robots[here]).T) - R - 0.3
    assert gap.min() > 0.05
    assert np.nanmax(np.abs(xy[:, 1] - 5.0)) > 0.4
    assert not run.crowd.present(0, run.t)  # then it walks on to its goal
    # it gives way sooner than to the robot standing at the same spot: 2 m apart, it is
    # already further aside
    still, _ = head_on_with_robot(0.0)

    def aside_at_two_metres(r, robots):
        p = r.track[:, 0]
        k = np.flatnonzero(np.hypot(*(p - robots).T) < 2.0)[0]
        return abs(p[k, 1] - 5.0)

    assert aside_at_two_metres(run, robots) > aside_at_two_metres(still, np.array([8.0, 5.0]))


def test_a_pillar_dead_ahead_is_walked_round():
    pillar = circle(5.0, 5.0, 0.5, 64)
    segs, union = room((0.0, 0.0, 10.0, 10.0), [pillar])
    crowd = Crowd([ped(1.0, 5.0, [(9.0, 5.0)], speed=1.0)], [R], segs)
    run = Run(crowd).until(15.0)
    xy = run.track[:, 0]
    here = xy[~np.isnan(xy[:, 0])]
    assert (shapely.distance(shapely.points(here), union) - R).min() >= 0.0
    assert not crowd.present(0, run.t)  # it got round (by its right) and reached the goal
    assert here[:, 1].min() < 5.0 - 0.5 - R


def test_a_pedestrian_alone_walks_a_straight_line():
    segs, _ = room((0.0, 0.0, 12.0, 10.0))
    run = Run(Crowd([ped(1.0, 5.0, [(10.5, 5.0)], speed=1.0)], [R], segs)).until(12.0)
    assert np.nanmax(np.abs(run.track[:, 0, 1] - 5.0)) == 0.0
    assert not run.crowd.present(0, run.t)


def test_entry_waits_while_the_robot_stands_on_it():
    segs, _ = room((0.0, 0.0, 10.0, 10.0))
    crowd = Crowd([ped(5.0, 5.0, [(9.0, 5.0)], start_time=0.5)], [R], segs)
    run = Run(crowd)
    run.until(3.0, robot=(5.3, 5.0), robot_r=0.3)  # robot body over the entry
    assert not crowd.present(0, 3.0) and crowd.position(0, 3.0) == ABSENT_XY
    run.until(3.5)  # the robot has gone
    entered = [t for t in run.times if crowd.present(0, t)]
    assert 3.0 < entered[0] <= 3.05 + 1e-12
    k = run.times.index(entered[0])
    assert tuple(run.track[k, 0]) == (5.0, 5.0)  # at its start, exactly


def test_entry_waits_until_another_pedestrian_has_walked_off_it():
    segs, _ = room((0.0, 0.0, 10.0, 10.0))
    a = ped(1.0, 5.0, [(9.0, 5.0)], speed=1.0)
    b = ped(3.2, 5.0, [(3.2, 9.0)], speed=1.0, start_time=2.0)  # A is there at t = 2
    crowd = Crowd([a, b], [R, R], segs)
    run = Run(crowd).until(6.0)
    times, track = np.array(run.times), run.track
    entered = np.flatnonzero(~np.isnan(track[:, 1, 0]))[0]
    assert times[entered] > 2.3
    gap_then = np.hypot(*(track[entered, 0] - (3.2, 5.0))) - 2.0 * R
    gap_before = np.hypot(*(track[entered - 1, 0] - (3.2, 5.0))) - 2.0 * R
    assert gap_before < 0.0 <= gap_then  # it entered at the first knot its start was free
    assert gaps_between(track) >= 0.0


def test_a_late_member_is_absent_until_its_start_time_exactly():
    segs, _ = room((0.0, 0.0, 10.0, 10.0))
    crowd = Crowd([ped(2.0, 2.0, [(8.0, 2.0)], start_time=1.23)], [R], segs)
    run = Run(crowd).until(2.0)
    assert 1.23 in crowd.knot_times or 1.23 in run.times
    assert not crowd.present(0, 1.2299)
    assert crowd.present(0, 1.23)
    assert crowd.velocity(0, 1.2) == (0.0, 0.0)


def test_two_crowds_from_the_same_inputs_move_identically():
    members, segs, _ = crowd_in_a_room_with_pillars(n=20, seed=9)
    runs = []
    for seed in (1, 2):
        np.random.seed(seed)  # a global generator, were one used, would now differ
        run, robot = Run(Crowd(members, [R] * len(members), segs)), np.array([1.0, 6.0])
        while run.t < 20.0 - 1e-9:
            run.advance(0.1, robot=tuple(robot), robot_v=(0.5, 0.0), robot_r=0.25)
            robot = robot + (0.05, 0.0)
        runs.append(run)
    assert np.array_equal(runs[0].track, runs[1].track, equal_nan=True)
    assert runs[0].times == runs[1].times
    c0, c1 = runs[0].crowd, runs[1].crowd
    assert [c0.velocity(k, 19.95) for k in range(20)] == [c1.velocity(k, 19.95)
                                                          for k in range(20)]


def test_speeds_stay_within_the_bound_and_positions_interpolate_linearly():
    members, segs, _ = crowd_in_a_room_with_pillars(n=20, seed=3)
    crowd = Crowd(members, [R] * len(members), segs)
    steps = np.random.default_rng(0).uniform(0.01, 0.2, 150)  # any lengths
    bound = crowd.speed_bound
    assert bound == pytest.approx([1.3 * m.motion.speed for m in members], rel=1e-6)
    t, last = 0.0, crowd.positions(0.0)
    for h in steps:
        crowd.advance(t, t + h, (6.0, 0.8), (0.0, 0.3), 0.25)
        assert np.array_equal(crowd.positions(t), last)  # the knot t0 is what it was
        knots = crowd.knot_times
        assert knots[0] == t and knots[-1] == t + h
        assert max(np.diff(knots)) <= SocialForceParams().dt + 1e-12
        for ta, tb in zip(knots[:-1], knots[1:]):
            pa, pb, mid = (crowd.positions(ta), crowd.positions(tb),
                           crowd.positions(0.25 * ta + 0.75 * tb))
            assert np.all(np.hypot(*(pb - pa).T) / (tb - ta) <= bound)
            assert mid == pytest.approx(pa + 0.75 * (pb - pa), abs=1e-12)
            for k in range(crowd.n):
                v = crowd.velocity(k, 0.5 * (ta + tb))
                assert v == pytest.approx((pb[k] - pa[k]) / (tb - ta), abs=1e-9)
                assert math.hypot(*v) <= bound[k]
        t += h
        last = crowd.positions(t)


def test_bad_input_gets_a_clear_error():
    segs, _ = room((0.0, 0.0, 10.0, 10.0))
    good = ped(1.0, 1.0, [(5.0, 5.0)])
    transit = DynamicObstacleSpec(good.shape, 1.0, 1.0, MotionSpec('transit', 1.0,
                                                                   waypoints=((5.0, 5.0),)))
    with pytest.raises(ValueError, match='social'):
        Crowd([transit], [R], segs)
    with pytest.raises(ValueError, match='one radius per member'):
        Crowd([good], [R, R], segs)
    with pytest.raises(ValueError, match='radii must be finite and > 0'):
        Crowd([good], [0.0], segs)
    with pytest.raises(ValueError, match=r'\(m, 4\)'):
        Crowd([good], [R], np.zeros((3, 3)))
    with pytest.raises(ValueError, match='waypoint'):
        Crowd([ped(1.0, 1.0, [(math.nan, 1.0)])], [R], segs)
    with pytest.raises(ValueError, match='dt'):
        SocialForceParams(dt=0.0)
    crowd = Crowd([good], [R], segs)
    with pytest.raises(ValueError, match='t0 < t1'):
        crowd.advance(0.0, 0.0, FAR, (0.0, 0.0), 0.2)
    with pytest.raises(ValueError, match='not the last t1'):
        crowd.advance(0.5, 0.6, FAR, (0.0, 0.0), 0.2)
    with pytest.raises(ValueError, match='robot_velocity'):
        crowd.advance(0.0, 0.1, FAR, (math.inf, 0.0), 0.2)
    with pytest.raises(ValueError, match='robot_radius'):
        crowd.advance(0.0, 0.1, FAR, (0.0, 0.0), -1.0)
    crowd.advance(0.0, 0.1, FAR, (0.0, 0.0), 0.2)  # still usable after refused calls
    assert crowd.present(0, 0.1)


def test_an_empty_crowd_and_a_room_without_walls_are_fine():
    empty = Crowd([], [], np.zeros((0, 4)))
    empty.advance(0.0, 0.1, FAR, (0.0, 0.0), 0.2)
    assert empty.positions(0.1).shape == (0, 2) and empty.speed_bound.shape == (0,)
    open_field = Crowd([ped(0.0, 0.0, [(3.0, 0.0)], speed=1.0)], [R], np.zeros((0, 4)))
    Run(open_field).until(4.0)
    assert not open_field.present(0, 4.0)
