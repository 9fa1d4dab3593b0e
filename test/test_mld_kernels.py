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
The compiled kernels give the same numbers, bit for bit, as their NumPy definitions.

The definitions are mld_nav.mld.kernels.reference (the planner is chaotic: a last-bit
difference changes whole runs).
"""

import math

from hypothesis import given, settings
from hypothesis import strategies as st
from mld_nav.mld import kernels
from mld_nav.mld.evasion import evasive_command, rollout_from, StaticContact
from mld_nav.mld.kernels.reference import motion as ref_motion
from mld_nav.mld.kernels.reference import tracks as ref_tracks
from mld_nav.mld.priority import trajectory_penalty
from mld_nav.mld.sensing_circles import circle_counts
from mld_nav.planner_base import RobotLimits
from mld_nav.types import Pose2D, Twist2D
import numpy as np
import pytest

LIM = RobotLimits(footprint_side=0.3, max_v=1.0, max_omega=2.0, acc_v=1.5, acc_omega=4.0)


@pytest.mark.parametrize('cap', [0.03, 0.2, 1.0])
def test_footprint_clearance_equals_the_kd_tree_definition(cap):
    rng = np.random.default_rng(5)
    points = rng.uniform(-2.0, 2.0, (300, 2))
    poses = np.column_stack((rng.uniform(-4.0, 4.0, (400, 2)), rng.uniform(-4, 4, 400)))
    d, clear = StaticContact(points, LIM)._query(poses, cap)
    want_d, want = ref_motion.footprint_clearance(points, poses, 0.15, LIM.radius, cap)
    assert np.array_equal(d, want_d) and np.array_equal(clear, want)
    assert np.any(clear < cap) and np.any(np.isinf(d))  # (the cases are not all trivial)


def test_rollout_equals_the_numpy_loop():
    rng = np.random.default_rng(6)
    start = rng.uniform(-3, 3, (50, 3))
    args = (start, rng.uniform(0, 1, 50), rng.uniform(-2, 2, 50), rng.uniform(-0.5, 1.5, 50),
            rng.uniform(-3, 3, 50), LIM, 0.1, 15)
    for got, want in zip(rollout_from(*args), ref_motion.rollout(*args)):
        assert np.array_equal(got, want)


@pytest.mark.parametrize('movers', [0, 1, 12])
def test_fan_outcome_equals_its_definition(movers):
    from mld_nav.mld import kernels
    rng = np.random.default_rng(7)
    poses = rng.uniform(-2, 2, (67, 15, 3))
    future = rng.uniform(-2, 2, (movers, 20, 2))
    radius = rng.uniform(0.3, 0.6, movers)
    wall = rng.random((67, 15)) < 0.03
    got = kernels.fan_outcome(poses, np.ascontiguousarray(future[:, :15]), radius, wall, 0.05)
    for a, b in zip(got, ref_motion.fan_outcome(poses, future, radius, wall, 0.05)):
        assert np.array_equal(a, b)


def test_the_cached_fan_is_shared_not_changed():
    contact = StaticContact(np.stack((np.full(40, 0.9), np.linspace(-1, 1, 40)), 1), LIM)
    future = np.array([[[2.0 - 0.15 * k, 0.1] for k in range(1, 21)]])
    args = (Pose2D(0, 0, 0), Twist2D(0.5, 0.0), LIM, contact, future, np.array([0.5]),
            0.1 * np.arange(1, 21), np.array([5.0, 0.0]), 1.5, 0.05, (5, 13))
    first = evasive_command(*args)
    assert evasive_command(*args, Twist2D(1.0, 0.0)).preferred_ttc < math.inf
    assert evasive_command(*args) == first


def test_trajectory_penalty_equals_its_definition():
    rng = np.random.default_rng(8)
    centre = np.array([0.3, -0.2])
    ends = centre + rng.uniform(-0.8, 0.8, (73, 2))
    ends[5] = centre  # a zero step (waiting)
    future = rng.uniform(-3, 3, (9, 20, 2))
    radius = rng.uniform(0.2, 0.5, 9)
    got = trajectory_penalty(centre, ends, future, radius, 0.22, 0.5)
    want = ref_motion.trajectory_penalty(centre, ends, future, radius, 0.22, 0.5)
    assert np.array_equal(got, want)


def test_circle_counts_equal_their_definition():
    rng = np.random.default_rng(9)
    xy = rng.uniform(-2.5, 2.5, (500, 2))
    for centre in ((0.0, 0.0), (0.7, -0.3)):
        radii = (0.4, 0.8, 1.2, 2.0)
        assert np.array_equal(circle_counts(xy, centre, radii, 72),
                              ref_motion.circle_counts(xy, centre, radii, 72))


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
        want = ref_motion.dynamic_clearance(cands, centre, theta, v0, LIM, cfg.turn_in_place,
                                            future, radius, times)
        assert np.array_equal(got, want)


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
        heading, length, end, narrow, static_ok = ref_motion.candidates(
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
    tracks = kernels.new_tracks(m, centre=centre, vel=vel.copy(), cov=cov, radius=radius,
                                age=age, missed=missed, dynamic=dynamic, still=still,
                                still_run=run, anchor=anchor.copy())
    args = (tracks, 2.0, 5, 1.25, (0.15, 0.1, 0.08, 0.3))
    want_dynamic, want_predicted, want_vel, want_anchor = ref_tracks.classify_tracks(*args)
    got = kernels.classify_tracks(*args)
    assert np.array_equal(got[0], want_dynamic) and np.array_equal(got[1], want_predicted)
    # seen in its second scan now, faster than young_speed (0.3) and 3 sigma: predicted
    assert np.array_equal(want_predicted[:4] & ~want_dynamic[:4], [True, True, True, False])
    assert np.array_equal(tracks[2], want_vel) and np.array_equal(tracks[10], want_anchor)
    settled = (want_vel == 0.0).all(axis=1) & (vel != 0.0).any(axis=1)
    assert want_dynamic.any() and settled.any()  # (the cases are not all trivial)
    keep, new = rng.random(m) < 0.7, rng.uniform(-3, 3, (5, 2))
    # the last odd measurement and its variance, NaN for none
    suspect = np.where(still[:, None], np.column_stack((vel, radius)), np.nan)
    tracks = (np.arange(m), centre, vel, cov, radius, age, age, dynamic, still, run, anchor,
              suspect, age, radius)
    args = (keep, 100, (new, np.full(5, 0.3)), 0.25 * np.eye(2), tracks, 7.5)
    out = kernels.compact_tracks(*args)
    want = ref_tracks.compact_tracks(*args)
    assert len(out) == len(want) == 14
    for got, exp in zip(out, want):
        assert np.array_equal(got, exp, equal_nan=True)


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
    segments = (xy, start, count, centroid, np.ones(n_seg), end_free)
    args = (segments, (segs, rows), before, (prev_row, prev_end, prev_free), m)
    want = ref_tracks.end_displacements(*args)
    got = kernels.end_displacements(*args)
    plain = centroid[segs] - before[rows]
    partial = (want != plain).any(axis=1)
    assert partial.sum() >= 3 and (~partial).sum() >= 3  # both kinds of prior
    assert np.array_equal(got, want)
    # a previous scan without segments: every prior is the centroid's displacement
    got = kernels.end_displacements(segments, (segs, rows), before,
                                    (np.zeros(0, dtype=np.int64), np.zeros((0, 2, 2)),
                                     np.zeros((0, 2), dtype=bool)), m)
    assert np.array_equal(got, centroid[segs] - before[rows])


def test_warm_up_compiles_every_signature_the_planner_uses():
    """
    Compile nothing more after `warm_up` (the planner's constructor) in closed loop.

    Runs through open space, a concave trap (the wavefront) and moving obstacles (the fan):
    the first scan does not wait for numba. In a fresh process, so that no earlier test has
    compiled a signature already.
    """
    import os
    import pathlib
    import subprocess
    import sys
    code = """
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
"""
    root = pathlib.Path(__file__).resolve().parents[1]
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(
        [str(root)] + [p for p in os.environ.get('PYTHONPATH', '').split(os.pathsep) if p]))
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=600, check=True, cwd=root, env=env).stdout.split('\n')
    assert out[0] == '[]', f'compiled at run time: {out[0]}'
    assert int(out[1]) >= 30  # (the kernels were found)


# Random and edge inputs (empty arrays, one element, coincident points), shrunk by hypothesis
# toward the smallest sizes; derandomized, so that a run is repeatable.
PROPERTY = settings(max_examples=60, deadline=None, derandomize=True)


@PROPERTY
@given(seed=st.integers(0, 2 ** 32 - 1), s=st.integers(0, 6), steps=st.integers(1, 12))
def test_rollout_equals_its_definition_on_any_commands(seed, s, steps):
    rng = np.random.default_rng(seed)
    args = (rng.uniform(-5, 5, (s, 3)), rng.uniform(-0.5, 1.5, s), rng.uniform(-3, 3, s),
            rng.uniform(-1, 2, s), rng.uniform(-4, 4, s), LIM, 0.1, steps)
    for got, want in zip(rollout_from(*args), ref_motion.rollout(*args)):
        assert got.shape == want.shape and np.array_equal(got, want)


@PROPERTY
@given(seed=st.integers(0, 2 ** 32 - 1), s=st.integers(0, 5), steps=st.integers(1, 8),
       movers=st.integers(0, 4))
def test_fan_outcome_equals_its_definition_on_any_fan(seed, s, steps, movers):
    rng = np.random.default_rng(seed)
    poses = rng.uniform(-1, 1, (s, steps, 3))
    future = rng.uniform(-1, 1, (movers, steps, 2))
    if movers and s:
        future[0, 0] = poses[0, 0, :2]  # an obstacle centre on a pose
    radius = rng.uniform(0.0, 0.6, movers)
    wall = rng.random((s, steps)) < 0.2
    got = kernels.fan_outcome(poses, future, radius, wall, 0.05)
    for a, b in zip(got, ref_motion.fan_outcome(poses, future, radius, wall, 0.05)):
        assert np.array_equal(a, b)


@PROPERTY
@given(seed=st.integers(0, 2 ** 32 - 1), n=st.integers(1, 40), obstacles=st.integers(0, 4))
def test_trajectory_penalty_equals_its_definition_on_any_candidates(seed, n, obstacles):
    rng = np.random.default_rng(seed)
    centre = rng.uniform(-1, 1, 2)
    ends = centre + rng.uniform(-0.5, 0.5, (n, 2)) * (rng.random((n, 1)) < 0.8)  # some waits
    future = rng.uniform(-2, 2, (obstacles, 6, 2))
    radius = rng.uniform(0.1, 0.5, obstacles)
    got = trajectory_penalty(centre, ends, future, radius, 0.2, 0.5)
    if obstacles == 0:
        assert np.array_equal(got, np.zeros(n))  # nothing predicted: no penalty
    else:
        want = ref_motion.trajectory_penalty(centre, ends, future, radius, 0.2, 0.5)
        assert np.array_equal(got, want)


@PROPERTY
@given(seed=st.integers(0, 2 ** 32 - 1), n=st.integers(1, 200),
       samples=st.sampled_from([8, 36, 72]))
def test_circle_counts_equal_their_definition_on_any_points(seed, n, samples):
    rng = np.random.default_rng(seed)
    xy = rng.uniform(-2.5, 2.5, (n, 2))
    xy[rng.random(n) < 0.1] = 0.0  # points on the centre
    radii = np.sort(rng.uniform(0.1, 2.5, 4))
    assert np.array_equal(circle_counts(xy, (0.0, 0.0), radii, samples),
                          ref_motion.circle_counts(xy, (0.0, 0.0), radii, samples))


@PROPERTY
@given(seed=st.integers(0, 2 ** 32 - 1), n=st.integers(0, 12), m=st.integers(0, 12))
def test_association_costs_equal_their_definition_on_any_sizes(seed, n, m):
    rng = np.random.default_rng(seed)
    centroid, seg_radius = rng.uniform(-2, 2, (n, 2)), rng.uniform(0.05, 1.0, n)
    centre, radius = rng.uniform(-2, 2, (m, 2)), rng.uniform(0.05, 1.0, m)
    if n and m:
        centre[0] = centroid[0]  # a track exactly on a segment
    got = kernels.association_costs(centroid, seg_radius, centre, radius, 0.5)
    want = ref_tracks.association_costs(centroid, seg_radius, centre, radius, 0.5)
    assert got.shape == want.shape == (n, m) and np.array_equal(got, want)
