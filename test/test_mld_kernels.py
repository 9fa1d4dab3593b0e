"""
The compiled kernels (the package mld_nav/mld/kernels/) give the same numbers, bit for bit, as
the NumPy and KD-tree definitions they replaced (the planner is chaotic: a last-bit difference
changes whole runs). Each `plain_*` below is such a definition.
"""

import math

import numpy as np
import pytest
from scipy.spatial import cKDTree

from mld_nav.mld.evasion import StaticContact, evasive_command, rollout_from, square_distance
from mld_nav.mld.priority import trajectory_penalty
from mld_nav.mld.sensing_circles import _area_of_sample, circle_counts
from mld_nav.planner_base import RobotLimits
from mld_nav.types import Pose2D, Twist2D

LIM = RobotLimits(footprint_side=0.3, max_v=1.0, max_omega=2.0, acc_v=1.5, acc_omega=4.0)


def plain_clearance(points, poses, half, circ, cap):
    """Nearest distance (KD-tree, inf beyond circ + cap) and square clearance per pose."""
    tree = cKDTree(points)
    d = tree.query(poses[:, :2], k=1, distance_upper_bound=circ + cap)[0]
    out = np.full(poses.shape[0], cap)
    near = np.isfinite(d)
    out[near] = np.minimum(d[near] - half, cap)
    for p in np.flatnonzero(near & (d - circ < cap)):
        idx = tree.query_ball_point(poses[p, :2], circ + cap)
        rel = points[idx] - poses[p, :2]
        c, s = np.cos(poses[p, 2]), np.sin(poses[p, 2])
        local = np.stack((rel[:, 0] * c + rel[:, 1] * s, rel[:, 1] * c - rel[:, 0] * s), 1)
        out[p] = min(cap, float(square_distance(local, half).min()))
    return d, out


@pytest.mark.parametrize('cap', [0.03, 0.2, 1.0])
def test_footprint_clearance_equals_the_kd_tree_definition(cap):
    rng = np.random.default_rng(5)
    points = rng.uniform(-2.0, 2.0, (300, 2))
    poses = np.column_stack((rng.uniform(-4.0, 4.0, (400, 2)), rng.uniform(-4, 4, 400)))
    d, clear = StaticContact(points, LIM)._query(poses, cap)
    want_d, want = plain_clearance(points, poses, 0.15, LIM.radius, cap)
    assert np.array_equal(d, want_d) and np.array_equal(clear, want)
    assert np.any(clear < cap) and np.any(np.isinf(d))  # (the cases are not all trivial)


def plain_rollout(start, v0, w0, v_target, w_target, lim, dt, steps):
    """Every command at once, period by period, with NumPy."""
    out = np.empty((v_target.size, steps, 3))
    x, y, th, v, w = start[:, 0], start[:, 1], start[:, 2], v0.astype(float), w0.astype(float)
    vt = np.clip(v_target, lim.min_v, lim.max_v)
    wt = np.clip(w_target, -lim.max_omega, lim.max_omega)
    for k in range(steps):
        v = np.clip(vt, v - lim.acc_v * dt, v + lim.acc_v * dt)
        w = np.clip(wt, w - lim.acc_omega * dt, w + lim.acc_omega * dt)
        mid = th + 0.5 * w * dt
        x, y, th = x + v * dt * np.cos(mid), y + v * dt * np.sin(mid), th + w * dt
        out[:, k, 0], out[:, k, 1], out[:, k, 2] = x, y, th
    return out, v, w


def test_rollout_equals_the_numpy_loop():
    rng = np.random.default_rng(6)
    start = rng.uniform(-3, 3, (50, 3))
    args = (start, rng.uniform(0, 1, 50), rng.uniform(-2, 2, 50), rng.uniform(-0.5, 1.5, 50),
            rng.uniform(-3, 3, 50), LIM, 0.1, 15)
    for got, want in zip(rollout_from(*args), plain_rollout(*args)):
        assert np.array_equal(got, want)


def plain_fan(poses, future, radius, wall, margin):
    """First contact (static or moving), first moving contact and berth per rollout."""
    steps = poses.shape[1]
    gap = np.full(wall.shape, np.inf)
    if future.shape[0]:
        d = poses[:, None, :, :2] - future[None, :, :steps, :]
        gap = (np.hypot(d[..., 0], d[..., 1]) - radius[None, :, None]).min(axis=1)
    hit = gap < margin

    def first(a):
        return np.where(a.any(axis=-1), np.argmax(a, axis=-1), a.shape[-1])
    return np.minimum(first(wall), first(hit)), first(hit), np.minimum(gap.min(axis=1), 1.0)


@pytest.mark.parametrize('movers', [0, 1, 12])
def test_fan_outcome_equals_its_definition(movers):
    from mld_nav.mld import kernels
    rng = np.random.default_rng(7)
    poses = rng.uniform(-2, 2, (67, 15, 3))
    future = rng.uniform(-2, 2, (movers, 20, 2))
    radius = rng.uniform(0.3, 0.6, movers)
    wall = rng.random((67, 15)) < 0.03
    got = kernels.fan_outcome(poses, np.ascontiguousarray(future[:, :15]), radius, wall, 0.05)
    for a, b in zip(got, plain_fan(poses, future, radius, wall, 0.05)):
        assert np.array_equal(a, b)


def test_the_cached_fan_is_shared_not_changed():
    contact = StaticContact(np.stack((np.full(40, 0.9), np.linspace(-1, 1, 40)), 1), LIM)
    future = np.array([[[2.0 - 0.15 * k, 0.1] for k in range(1, 21)]])
    args = (Pose2D(0, 0, 0), Twist2D(0.5, 0.0), LIM, contact, future, np.array([0.5]),
            0.1 * np.arange(1, 21), np.array([5.0, 0.0]), 1.5, 0.05, (5, 13))
    first = evasive_command(*args)
    assert evasive_command(*args, Twist2D(1.0, 0.0)).preferred_ttc < math.inf
    assert evasive_command(*args) == first


def plain_trajectory_penalty(centre, ends, future, radius, robot_radius, sigma):
    """Priority 2 by broadcasting every candidate against every predicted position."""
    pts = future[:, 1::2].reshape(-1, 2)
    rad = np.repeat(radius, future[:, 1::2].shape[1])
    s = ends - centre
    r = pts[None, :, :] - ends[:, None, :]
    t = (r[..., 0] * s[:, None, 0] + r[..., 1] * s[:, None, 1]) / np.maximum(
        s[:, 0] * s[:, 0] + s[:, 1] * s[:, 1], 1e-12)[:, None]
    t = np.clip(t, 0.0, 1.0)
    rx, ry = r[..., 0] - t * s[:, None, 0], r[..., 1] - t * s[:, None, 1]
    gap = np.sqrt(rx * rx + ry * ry) - rad[None, :] - robot_radius
    return np.exp(-(np.maximum(gap.min(axis=1), 0.0) / sigma) ** 2)


def test_trajectory_penalty_equals_its_definition():
    rng = np.random.default_rng(8)
    centre = np.array([0.3, -0.2])
    ends = centre + rng.uniform(-0.8, 0.8, (73, 2))
    ends[5] = centre  # a zero step (waiting)
    future = rng.uniform(-3, 3, (9, 20, 2))
    radius = rng.uniform(0.2, 0.5, 9)
    got = trajectory_penalty(centre, ends, future, radius, 0.22, 0.5)
    assert np.array_equal(got, plain_trajectory_penalty(centre, ends, future, radius, 0.22, 0.5))


def plain_circle_counts(xy, centre, radii, samples):
    """Eqs. 12-13 with NumPy: nearest point per bearing bin, compared with each R_i."""
    dx, dy = xy[:, 0] - centre[0], xy[:, 1] - centre[1]
    dist = np.hypot(dx, dy)
    near = dist <= radii[3]
    width = 2.0 * math.pi / samples
    k = ((np.arctan2(dy[near], dx[near]) + math.pi) // width).astype(np.int64) % samples
    nearest = np.full(samples, np.inf)
    np.minimum.at(nearest, k, dist[near])
    inside = nearest[None, :] <= np.asarray(radii, dtype=float)[:, None]
    return inside.astype(np.int64) @ _area_of_sample(samples)


def test_circle_counts_equal_their_definition():
    rng = np.random.default_rng(9)
    xy = rng.uniform(-2.5, 2.5, (500, 2))
    for centre in ((0.0, 0.0), (0.7, -0.3)):
        radii = (0.4, 0.8, 1.2, 2.0)
        assert np.array_equal(circle_counts(xy, centre, radii, 72),
                              plain_circle_counts(xy, centre, radii, 72))


def plain_dynamic_clearance(cands, centre, theta, v0, lim, turn_in_place, future, radius,
                            times):
    """Eq. 16, time-synchronised, by broadcasting candidates x times x obstacles."""
    dphi = np.abs((cands.heading - theta + math.pi) % (2 * math.pi) - math.pi)
    turns = (dphi >= turn_in_place) | (cands.speed == 0.0)
    turn = np.where(turns, dphi / lim.max_omega, 0.0)
    a = max(lim.acc_v, 1e-6)
    stop = v0 * v0 / (2.0 * a)
    brake = np.where(times < v0 / a, np.minimum(v0 * times - 0.5 * a * times ** 2, stop), stop)
    s = np.clip(cands.speed[:, None] * (times[None, :] - turn[:, None]), 0.0,
                cands.length[:, None])
    back = turns[:, None] * brake[None, :]
    px = centre[0] + s * np.cos(cands.heading)[:, None] + back * math.cos(theta)
    py = centre[1] + s * np.sin(cands.heading)[:, None] + back * math.sin(theta)
    gap = np.hypot(px[:, :, None] - future[:, :, 0].T[None],
                   py[:, :, None] - future[:, :, 1].T[None])
    return (gap - radius.T[None, :, :]).min(axis=2).min(axis=1)


def test_dynamic_clearance_equals_its_definition():
    from mld_nav.mld.config import MLDConfig
    from mld_nav.mld.priority import build_candidates, dynamic_clearance
    rng = np.random.default_rng(10)
    cfg, centre = MLDConfig(), np.array([0.2, 0.1])
    points = rng.uniform(-3, 3, (150, 2))
    cands = build_candidates(cfg, centre, 0.4, 1.0, points, LIM.radius, LIM.max_v)
    times = 0.1 * np.arange(1, 21)
    future = rng.uniform(-3, 3, (11, 1, 2)) + rng.uniform(-1, 1, (11, 1, 2)) * times[:, None]
    radius = rng.uniform(0.3, 0.6, (11, 1)) + 0.1 * times[None, :]
    for theta, v0 in ((0.4, 0.0), (0.4, 0.7), (-3.0, 1.9), (3.1, 0.3)):
        got = dynamic_clearance(cands, centre, theta, v0, LIM, cfg.turn_in_place, future,
                                radius, times)
        want = plain_dynamic_clearance(cands, centre, theta, v0, LIM, cfg.turn_in_place,
                                       future, radius, times)
        assert np.array_equal(got, want)


def plain_candidates(cfg, centre, theta, goal_heading, static_xy, robot_radius, max_v,
                     goal_gap=np.inf):
    """Eq. 14's candidates with their static admissibility, with NumPy."""
    from mld_nav.mld.priority import _candidate_layout, free_distances
    offsets, levels, speed, want, quarter = _candidate_layout(
        cfg.n_headings, cfg.speed_levels, max_v, cfg.step_time)
    headings = np.concatenate((theta + offsets, [goal_heading]))
    reach = levels[0] * cfg.step_time
    wide, tight = free_distances(static_xy, centre, headings, (
        robot_radius + cfg.safety_margin, robot_radius + cfg.min_margin), reach)
    n = levels.size
    heading = np.concatenate((np.repeat(headings, n), [theta]))
    free_w = np.concatenate((np.repeat(wide, n), [reach]))
    free_t = np.concatenate((np.repeat(tight, n), [reach]))
    min_step = np.minimum(quarter, max(goal_gap, 0.02))
    narrow = (free_w < min_step) & (free_t >= min_step)
    length = np.minimum(want, np.where(narrow, free_t, free_w))
    static_ok = (length >= min_step) | (speed == 0.0)
    u = np.empty((heading.size, 2))
    u[:-1, 0], u[:-1, 1] = np.repeat(np.cos(headings), n), np.repeat(np.sin(headings), n)
    u[-1] = np.cos(heading[-1:])[0], np.sin(heading[-1:])[0]
    return heading, length, centre + length[:, None] * u, narrow, static_ok


@pytest.mark.parametrize('seed', range(3))
def test_candidates_equal_their_numpy_definition(seed):
    from mld_nav.mld.config import MLDConfig
    from mld_nav.mld.priority import build_candidates
    rng = np.random.default_rng(20 + seed)
    cfg = MLDConfig()
    narrow_seen = blocked_seen = 0
    for k in range(6):
        centre = rng.uniform(-1, 1, 2)
        points = centre + rng.uniform(-1.2, 1.2, (rng.integers(0, 200), 2))
        theta, goal_heading = rng.uniform(-4, 4, 2)
        gap = (np.inf, 0.05, 0.3, -1.0)[k % 4]
        cands = build_candidates(cfg, centre, theta, goal_heading, points, LIM.radius,
                                 LIM.max_v, gap)
        heading, length, end, narrow, static_ok = plain_candidates(
            cfg, centre, theta, goal_heading, points, LIM.radius, LIM.max_v, gap)
        for got, want in ((cands.heading, heading), (cands.length, length), (cands.end, end),
                          (cands.narrow, narrow), (cands.static_ok, static_ok)):
            assert got.dtype == want.dtype and np.array_equal(got, want)
        narrow_seen += narrow.any()
        blocked_seen += (~static_ok).any()
    assert narrow_seen and blocked_seen  # (the cases are not all trivial)


def test_track_bookkeeping_equals_its_numpy_definition():
    from mld_nav.mld import kernels
    rng = np.random.default_rng(11)
    m = 40
    centre = rng.uniform(-3, 3, (m, 2))
    vel = rng.uniform(-1, 1, (m, 2)) * (rng.random((m, 1)) < 0.7)
    cov = rng.uniform(0.001, 0.05, (m, 1, 1)) * np.eye(2) + 0.001
    radius, age = rng.uniform(0.1, 2.0, m), rng.integers(1, 6, m)
    missed = rng.integers(0, 2, m)
    dynamic, still = rng.random(m) < 0.5, rng.random(m) < 0.5
    run, anchor = rng.integers(0, 7, m), np.c_[centre + rng.normal(0, 0.05, (m, 2)), np.ones(m)]
    # four fast small tracks in their second scan, not yet moving, one of them missed now
    age[:4], missed[:4], vel[:4], radius[:4], dynamic[:4], still[:4], run[:4] = \
        2, [0, 0, 0, 1], 0.8, 0.3, False, False, 0
    want_vel, want_anchor = vel.copy(), anchor.copy()
    # the NumPy definition (ObstacleTracker._classify and _settled as they were)
    speed = np.hypot(vel[:, 0], vel[:, 1])
    start = run == 1
    want_anchor[start, :2], want_anchor[start, 2] = centre[start], 2.0
    moved = np.hypot(*(centre - want_anchor[:, :2]).T)
    settled = (run >= 5) & (moved < 0.5 * speed * (2.0 - want_anchor[:, 2]))
    sigma = np.sqrt(np.maximum(cov[:, 0, 0], cov[:, 1, 1]))
    small = radius <= 1.25
    moving = (speed > 0.15) & (sigma < 0.1) & (speed > 3.0 * sigma) & (age >= 3)
    stay = dynamic & (speed >= 0.08)
    want_vel[settled] = 0.0
    want_dynamic = small & ~settled & ((moving & ~still) | stay)
    # seen in its second scan now, faster than young_speed (0.3) and 3 sigma is predicted
    young = (age == 2) & (missed == 0) & ~still & (speed > 0.3) & (speed > 3.0 * sigma)
    want_predicted = want_dynamic | (small & (moving | young) & ~settled)
    got = kernels.classify_tracks(centre, vel, cov, radius, age, missed, dynamic, still, run,
                                  anchor, 2.0, 5, 1.25, (0.15, 0.1, 0.08, 0.3))
    assert np.array_equal(got[0], want_dynamic) and np.array_equal(got[1], want_predicted)
    assert np.array_equal(want_predicted[:4] & ~want_dynamic[:4], [True, True, True, False])
    assert np.array_equal(vel, want_vel) and np.array_equal(anchor, want_anchor)
    assert settled.any() and want_dynamic.any()
    keep, new = rng.random(m) < 0.7, rng.uniform(-3, 3, (5, 2))
    # the last odd measurement and its variance, NaN for none
    suspect = np.where(still[:, None], np.column_stack((vel, radius)), np.nan)
    out = kernels.compact_tracks(keep, 100, new, np.full(5, 0.3), 0.25 * np.eye(2),
                                 np.arange(m), centre, vel, cov, radius, age, age, dynamic,
                                 still, run, anchor, suspect, age, radius, 7.5)
    p0 = np.repeat(0.25 * np.eye(2)[None], 5, axis=0)
    assert len(out) == 14
    for got, kept, added in zip(out, (np.arange(m), centre, vel, cov, radius, age, age, dynamic,
                                      still, np.where(still, run + 1, 0), anchor, suspect, age,
                                      radius),
                                (100 + np.arange(5), new, np.zeros((5, 2)), p0, np.full(5, 0.3),
                                 np.ones(5), np.zeros(5), np.zeros(5), np.zeros(5),
                                 np.zeros(5), np.zeros((5, 3)), np.full((5, 3), np.nan),
                                 np.zeros(5), np.full(5, 7.5))):
        assert np.array_equal(got, np.concatenate((kept[keep], added)), equal_nan=True)


def test_end_displacements_equal_their_numpy_definition():
    from mld_nav.mld import kernels
    rng = np.random.default_rng(12)
    n_seg, m, n_prev = 30, 25, 28
    count = rng.integers(1, 6, n_seg)
    start = np.concatenate(([0], np.cumsum(count)[:-1]))
    xy = rng.normal(0, 3, (int(count.sum()), 2))
    centroid, end_free = rng.normal(0, 3, (n_seg, 2)), rng.random((n_seg, 2)) < 0.7
    segs = rng.permutation(n_seg)[:20]
    rows = rng.permutation(m)[:20]
    before = rng.normal(0, 3, (m, 2))
    prev_row = np.where(rng.random(n_prev) < 0.8, rng.permutation(n_prev) % m, -1)
    prev_end, prev_free = rng.normal(0, 3, (n_prev, 2, 2)), rng.random((n_prev, 2)) < 0.7
    # the NumPy definition (ObstacleTracker._displacement as it was)
    want = centroid[segs] - before[rows]
    at = np.full(m, -1, dtype=np.int64)
    at[prev_row[prev_row >= 0]] = np.flatnonzero(prev_row >= 0)
    prev = at[rows]
    ends = np.stack((start[segs], start[segs] + count[segs] - 1), axis=1)
    free = end_free[segs] & (prev >= 0)[:, None]
    free &= np.where((prev >= 0)[:, None], prev_free[np.maximum(prev, 0)], False)
    partial = free.any(axis=1) & ~free.all(axis=1)
    step = xy[ends[partial]] - prev_end[prev[partial]]
    use = free[partial][:, :, None]
    want[partial] = (step * use).sum(axis=1) / use.sum(axis=1)
    got = kernels.end_displacements(centroid, before, xy, start, count, end_free, segs, rows,
                                    prev_row, prev_end, prev_free, m)
    assert partial.sum() >= 3 and (~partial).sum() >= 3
    assert np.array_equal(got, want)
    # a previous scan without segments: every prior is the centroid's displacement
    got = kernels.end_displacements(centroid, before, xy, start, count, end_free, segs, rows,
                                    np.zeros(0, dtype=np.int64), np.zeros((0, 2, 2)),
                                    np.zeros((0, 2), dtype=bool), m)
    assert np.array_equal(got, centroid[segs] - before[rows])


def test_warm_up_compiles_every_signature_the_planner_uses():
    """After `warm_up` (the planner's constructor), closed-loop runs through open space, a
    concave trap (the wavefront) and moving obstacles (the fan) compile nothing more: the
    first scan does not wait for numba. In a fresh process, so that no earlier test has
    compiled a signature already."""
    import os
    import pathlib
    import subprocess
    import sys
    code = '''
from mld_nav.mld import kernels
from mld_nav.mld.planner import MLDPlanner
from mld_nav.harness import run_episode, limits_for
from sim_world.scenario import load_scenario
kernels.warm_up()
names = [n for n in kernels.__all__ if hasattr(getattr(kernels, n), 'signatures')]
before = {n: len(getattr(kernels, n).signatures) for n in names}
for env in ('mix_1', 'concave_2'):
    spec = load_scenario(env).instantiate(0)
    run_episode(spec, MLDPlanner(limits_for(spec)))
print(sorted(n for n in names if len(getattr(kernels, n).signatures) != before[n]))
print(len(names))
'''
    root = pathlib.Path(__file__).resolve().parents[1]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(root)] + [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep) if p]))
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=600, check=True, cwd=root, env=env).stdout.split('\n')
    assert out[0] == '[]', f'compiled at run time: {out[0]}'
    assert int(out[1]) >= 30  # (the kernels were found)
