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
The tracker's velocity filter (kernels.filter) against its textbook form.

The written-out 2x2 algebra equals the textbook Kalman update with LAPACK inverses to
rounding, each gating rule does what it says, and the measurements fed to it are bit for bit
their NumPy definition (mld_nav.mld.kernels.reference.filter).
"""

from mld_nav.mld import kernels
from mld_nav.mld.alignment import ANCHOR_NOISE, prior_term, PRIOR_WEIGHT, shift_covariance
from mld_nav.mld.kernels import kalman_update, shift_covariances, velocity_measurements
from mld_nav.mld.kernels.reference import filter as ref_filter
from mld_nav.mld.tracking import CENTROID_NOISE, EXTENT_CHANGE
import numpy as np
import pytest

EYE = np.eye(2)[None]


def spd(rng, k, low, high):
    """Return k random symmetric positive definite 2x2 matrices, eigenvalues in [low, high]."""
    angle = rng.uniform(0, np.pi, k)
    c, s = np.cos(angle), np.sin(angle)
    rot = np.stack((np.stack((c, -s), 1), np.stack((s, c), 1)), 1)
    diag = np.zeros((k, 2, 2))
    diag[:, 0, 0], diag[:, 1, 1] = rng.uniform(low, high, k), rng.uniform(low, high, k)
    return rot @ diag @ rot.transpose(0, 2, 1)


def random_tracks(rng, m):
    """
    Return track arrays and measurements of every kind.

    Agreeing, odd, paired, turning (a quarter of them: the velocity turned at about its
    speed) and coasting cases.
    """
    vel = rng.normal(0, 0.6, (m, 2))
    cov = spd(rng, m, 1e-4, 0.05)
    meas_cov = spd(rng, m, 1e-4, 0.02)
    z = vel + rng.normal(0, 1, (m, 1)) * rng.choice([0.02, 0.3, 1.5], (m, 1)) \
        * rng.normal(0, 1, (m, 2))
    turn = rng.random(m) < 0.25
    angle = rng.uniform(-np.pi, np.pi, m) * turn
    c, s = np.cos(angle), np.sin(angle)
    stretch = rng.uniform(0.7, 1.3, m)
    z[turn] = (stretch[:, None] * np.column_stack((c * vel[:, 0] - s * vel[:, 1],
                                                   s * vel[:, 0] + c * vel[:, 1])))[turn]
    pending = np.column_stack((z + rng.normal(0, 1, (m, 1)) * rng.choice([0.05, 0.5], (m, 1))
                               * rng.normal(0, 1, (m, 2)), rng.uniform(1e-4, 0.02, m)))
    pending[rng.random(m) < 0.5] = np.nan
    coast = rng.integers(0, 3, m) * (rng.random(m) < 0.4)
    suspect = np.full((m, 3), np.nan)
    return vel, cov, coast.astype(np.int64), suspect, z, meas_cov, pending


@pytest.mark.parametrize('seed', range(5))
def test_kalman_update_equals_the_textbook_form(seed):
    rng = np.random.default_rng(seed)
    vel, cov, coast, suspect, z, meas_cov, pending = random_tracks(rng, 200)
    ok = rng.random(200) < 0.8
    *want, turns = ref_filter.kalman_update((vel, cov, coast, suspect), ok, (z, meas_cov),
                                            pending, 4e-3, 1.6)
    kalman_update((vel, cov, coast, suspect), np.flatnonzero(ok), (z, meas_cov), pending, 4e-3,
                  1.6)
    assert turns >= 5  # the turn rule restarted some (not only clutter)
    for got, exp in zip((vel, cov, coast, suspect), want):
        assert np.array_equal(np.isnan(got), np.isnan(exp))
        np.testing.assert_allclose(np.nan_to_num(got), np.nan_to_num(exp), rtol=1e-10,
                                   atol=1e-12)


def one_track(v=(0.5, 0.0), z=(0.52, 0.01), pending=(np.nan, np.nan), coast=0,
              z_var=1e-3):
    """
    Return a single well-known track and a measurement of variance `z_var`.

    The track's velocity variance is 1e-3, and so is a pending suspect velocity's.
    """
    return (np.array([v], float), 1e-3 * np.eye(2)[None].copy(), np.array([coast]),
            np.full((1, 3), np.nan), np.array([z], float), z_var * np.eye(2)[None].copy(),
            np.array([(*pending, np.nan if np.isnan(pending[0]) else 1e-3)], float))


def update(vel, cov, coast, suspect, z, meas_cov, pending, max_speed=2.0):
    kalman_update((vel, cov, coast, suspect), np.array([0]), (z, meas_cov), pending, 1e-3,
                  max_speed)


def test_a_consistent_measurement_is_fused():
    vel, cov, coast, suspect, z, meas_cov, pending = one_track()
    update(vel, cov, coast, suspect, z, meas_cov, pending)
    np.testing.assert_allclose(vel[0], [0.51, 0.005])  # halfway: equal variances
    np.testing.assert_allclose(cov[0], 5e-4 * np.eye(2))
    assert np.all(np.isnan(suspect))


def test_a_single_odd_measurement_is_skipped_and_kept_as_suspect():
    vel, cov, coast, suspect, z, meas_cov, pending = one_track(z=(-0.2, 0.0))
    update(vel, cov, coast, suspect, z, meas_cov, pending)
    assert np.array_equal(vel[0], [0.5, 0.0]) and np.array_equal(cov[0], 1e-3 * np.eye(2))
    assert np.array_equal(suspect[0], [-0.2, 0.0, 1e-3])  # (with its variance)


@pytest.mark.parametrize('z', [(0.0, 0.5), (-0.5, 0.0), (0.3, -0.45), (0.0, 0.6)])
def test_an_odd_measurement_that_turns_the_velocity_at_its_speed_restarts_at_once(z):
    # a bounce or a turn: the speed kept within TURN_SPEED_RATIO and the
    # heading turned by more than 30 degrees; the old velocity stays the alternative (as on
    # coming back from clutter), so a bad match costs one scan
    vel, cov, coast, suspect, z, meas_cov, pending = one_track(z=z)
    update(vel, cov, coast, suspect, z, meas_cov, pending)
    np.testing.assert_allclose(vel[0], z[0], atol=2e-3)
    assert np.array_equal(suspect[0], [0.5, 0.0, 1e-3])


@pytest.mark.parametrize('v, z, z_var, why', [
    ((0.5, 0.0), (0.0, 0.25), 1e-3, 'the speed halved'),
    ((0.5, 0.0), (0.0, 0.9), 1e-3, 'the speed nearly doubled'),
    ((0.2, 0.0), (0.0, 0.2), 1e-4, 'a slow track'),
    ((1.0, 0.0), (0.0, 1.0), 0.05, 'a measurement too weak'),
    ((1.0, 0.0), (0.85, 0.45), 1e-4, 'a turn under 30 degrees'),
])
def test_an_odd_measurement_is_no_turn_unless_it_keeps_the_speed_of_a_fast_track(
        v, z, z_var, why):
    vel, cov, coast, suspect, z, meas_cov, pending = one_track(v=v, z=z, z_var=z_var)
    update(vel, cov, coast, suspect, z, meas_cov, pending)
    assert np.array_equal(vel[0], v), why  # skipped, kept as the suspect
    assert np.array_equal(suspect[0, :2], z[0]), why


def test_two_agreeing_odd_measurements_restart_the_track():
    # it bounced: the last scan's odd measurement and this one agree
    vel, cov, coast, suspect, z, meas_cov, pending = one_track(z=(-0.5, 0.0),
                                                               pending=(-0.49, 0.01))
    update(vel, cov, coast, suspect, z, meas_cov, pending)
    assert np.allclose(vel[0], [-0.5, 0.0], atol=2e-3)  # restarted, then the measurement
    assert np.all(np.isnan(suspect)) and 9e-4 < cov[0, 0, 0] < 1e-3


def test_a_bounce_across_a_scan_restarts_the_track_at_the_next():
    # the last scan's measurement straddled the bounce (half the old velocity, half the new):
    # odd against the track; this one, wholly after it, disagrees with it too, but it is far
    # nearer the pending velocity than the track's: the manoeuvre is confirmed now
    vel, cov, coast, suspect, z, meas_cov, pending = one_track(z=(-0.5, 0.0),
                                                               pending=(0.0, 0.0))
    update(vel, cov, coast, suspect, z, meas_cov, pending)
    assert np.allclose(vel[0], [-0.5, 0.0], atol=0.01) and np.all(np.isnan(suspect))


def test_a_weak_measurement_that_favours_the_pending_manoeuvre_confirms_it():
    # a sliver of the obstacle (measurement sigma 0.32 m/s) near the pending velocity: not
    # odd against the track (NIS 12), but explained far better by the manoeuvre (a plain
    # update would take it with a gain of 1 % and forget the suspect)
    vel, cov, coast, suspect, z, meas_cov, pending = one_track(z=(-0.6, 0.0),
                                                               pending=(-0.5, 0.0), z_var=0.1)
    update(vel, cov, coast, suspect, z, meas_cov, pending)
    assert np.allclose(vel[0], [-0.55, 0.0], atol=0.01) and np.all(np.isnan(suspect))


def test_a_second_odd_measurement_nearer_the_track_than_the_pending_one_is_skipped():
    vel, cov, coast, suspect, z, meas_cov, pending = one_track(z=(-0.2, 0.0),
                                                               pending=(0.5, 0.8))
    update(vel, cov, coast, suspect, z, meas_cov, pending)
    assert np.array_equal(vel[0], [0.5, 0.0])
    assert np.array_equal(suspect[0], [-0.2, 0.0, 1e-3])


def test_a_measurement_the_track_explains_forgets_the_pending_one():
    vel, cov, coast, suspect, z, meas_cov, pending = one_track(pending=(-0.5, 0.0))
    update(vel, cov, coast, suspect, z, meas_cov, pending)
    np.testing.assert_allclose(vel[0], [0.51, 0.005])
    assert np.all(np.isnan(suspect))


def test_back_from_clutter_restarts_and_keeps_the_old_velocity_as_suspect():
    vel, cov, coast, suspect, z, meas_cov, pending = one_track(z=(-0.5, 0.0), coast=2)
    update(vel, cov, coast, suspect, z, meas_cov, pending)
    assert np.allclose(vel[0], [-0.5, 0.0], atol=2e-3)
    assert np.array_equal(suspect[0], [0.5, 0.0, 1e-3]) and coast[0] == 0


def test_every_track_is_capped_at_the_largest_obstacle_speed():
    vel = np.array([[3.0, 4.0], [0.3, 0.4], [0.0, -9.0]])  # the last two not updated
    cov, meas_cov = np.tile(1e-3 * np.eye(2), (3, 1, 1)), np.tile(1e-3 * np.eye(2), (3, 1, 1))
    kalman_update((vel, cov, np.zeros(3, np.int64), np.full((3, 3), np.nan)), np.array([0]),
                  (vel.copy(), meas_cov), np.full((3, 3), np.nan), 1e-3, 1.0)
    np.testing.assert_allclose(vel, [[0.6, 0.8], [0.3, 0.4], [0.0, -1.0]])


def test_shift_covariance_equals_its_inverse_form():
    rng = np.random.default_rng(3)
    info = spd(rng, 50, 0.3, 40.0)
    scale, use = rng.uniform(1, 100, 50), rng.random(50) < 0.7
    range_var = 2e-4
    extra = PRIOR_WEIGHT ** 2 * ANCHOR_NOISE ** 2 - PRIOR_WEIGHT * range_var
    want = ref_filter.shift_covariances_inverse(info, use, range_var, extra, scale)
    got = shift_covariances(info, use, range_var, prior_term(range_var), scale)
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-18)
    # the alignment's own (unscaled, every track): the same numbers divided by the scale
    unscaled = shift_covariance(info, range_var)
    assert np.array_equal(unscaled[use] * scale[use, None, None], got[use])
    # an open face (info ~ the prior's weight along it): the prior's variance, not the scan's
    open_face = np.array([[[PRIOR_WEIGHT, 0.0], [0.0, 1e4]]])
    along = shift_covariance(open_face, range_var)[0, 0, 0]
    assert along == pytest.approx(ANCHOR_NOISE ** 2, rel=1e-9)


@pytest.mark.parametrize('seed', range(4))
def test_velocity_measurements_equal_their_numpy_definition(seed):
    # the alignment's (scaled for a changed extent), a seen-again centroid's and a free end's
    rng = np.random.default_rng(40 + seed)
    m, k, dt, t = 30, 25, 0.1, 7.0
    rows = rng.choice(m, k, replace=False)
    segs = rng.permutation(k + 5)[:k]
    ok0, z0, info = rng.random(m) < 0.5, rng.normal(0, 1, (m, 2)), spd(rng, m, 0.3, 40.0)
    seg_radius, track_radius = rng.uniform(0.1, 0.5, k + 5), rng.uniform(0.1, 0.5, m)
    end_free, missed = rng.random((k + 5, 2)) < 0.6, rng.integers(0, 3, m)
    seen, centre = t - rng.uniform(0.1, 0.5, m), rng.uniform(-5, 5, (m, 2))
    vel, centroid = rng.normal(0, 1, (m, 2)), rng.uniform(-5, 5, (k + 5, 2))
    seen_velocity, range_var = rng.normal(0, 1, (m, 2)), 2e-4
    segments = (np.zeros((0, 2)), np.zeros(k + 5, np.int64), np.ones(k + 5, np.int64), centroid,
                seg_radius, end_free)
    tracks = kernels.new_tracks(m, radius=track_radius, missed=missed, seen=seen, centre=centre,
                                vel=vel)
    noise = (range_var, prior_term(range_var), 1.0 / dt ** 2, EXTENT_CHANGE,
             2.0 * CENTROID_NOISE ** 2, (ANCHOR_NOISE / dt) ** 2)
    rest = (info, (segs, rows), segments, tracks, seen_velocity, t, noise)
    want = ref_filter.velocity_measurements((ok0, z0), *rest)
    ok, z = ok0.copy(), z0.copy()
    cov = velocity_measurements((ok, z), *rest)
    assert np.array_equal(ok, want[0]) and np.array_equal(z, want[1])
    assert np.array_equal(cov, want[2])
    assert ok.sum() > ok0.sum()  # (some were measured the other two ways)
