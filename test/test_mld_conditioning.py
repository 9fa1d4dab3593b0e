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

"""Scan conditioning: the measured range noise, dropouts marked unknown, the smoothing."""

import math

from mld_nav.mld.conditioning import (DROPOUT_RUN, mark_dropouts, range_noise_of,
                                      ScanConditioner, smooth_ranges)
from mld_nav.mld.config import MLDConfig
from mld_nav.types import Scan
import numpy as np
import pytest

CFG = MLDConfig()
GAP, RATIO = CFG.segment_gap, CFG.segment_gap_ratio


def room(n=720, radius=3.0, sigma=0.0, seed=0):
    """Return the ranges of a round room seen from its centre, with Gaussian range noise."""
    rng = np.random.default_rng(seed)
    return radius + sigma * rng.standard_normal(n)


def scan_of(ranges, full_circle=True):
    n = len(ranges)
    span = 2.0 * math.pi if full_circle else math.pi
    return Scan(ranges, -0.5 * span, span / n, 0.05, 6.0)


def dropouts(r, full_circle=True, n=None):
    inc = (2.0 * math.pi if full_circle else math.pi) / (n or r.size)
    return mark_dropouts(r, 0.05, 6.0, inc, GAP, RATIO, full_circle)


@pytest.mark.parametrize('seed', [0, 1, 2])
def test_the_noise_of_a_round_room_is_recovered(seed):
    estimate = range_noise_of(room(sigma=0.05, seed=seed), 0.05, 6.0)
    assert estimate == pytest.approx(0.05, rel=0.15)


def test_a_smooth_surface_measures_almost_no_noise_and_edges_do_not_count():
    r = room(sigma=0.0)
    r[100:140] = 1.0  # an obstacle in front of the wall: two 2 m edges
    assert range_noise_of(r, 0.05, 6.0) < 1e-6


def test_too_few_returns_give_nan():
    r = np.full(720, np.inf)
    r[:20] = 2.0
    assert math.isnan(range_noise_of(r, 0.05, 6.0))
    assert math.isnan(range_noise_of(np.full(720, np.nan), 0.05, 6.0))


def test_a_short_dropout_inside_a_wall_is_unknown():
    r = room(n=360)
    r[100:102] = np.inf
    out = dropouts(r)
    assert np.isnan(out[100:102]).all()
    assert np.array_equal(out[:100], r[:100]) and np.array_equal(out[102:], r[102:])
    assert np.isinf(r[100:102]).all()  # the input is left as it was


@pytest.mark.parametrize('no_return', [6.0, 7.5])  # range_max, or beyond it
def test_a_driver_that_reports_no_return_as_range_max_gets_the_same_marking(no_return):
    r = room(n=360)
    r[[50, 51, 200, 201, 202]] = no_return
    r[300:300 + DROPOUT_RUN + 1] = no_return  # too long: stays as it was
    out = dropouts(r)
    assert np.isnan(out[[50, 51, 200, 201, 202]]).all()
    assert (out[300:300 + DROPOUT_RUN + 1] == no_return).all()
    assert np.array_equal(np.isnan(out), np.isnan(dropouts(np.where(r == no_return, np.inf, r))))


def test_several_short_runs_and_one_round_the_back_are_all_marked():
    r = room(n=360)
    runs = [[-1, 0, 1], [10], [20, 21], [100, 101, 102]]
    for run in runs:
        r[run] = np.inf
    out = dropouts(r)
    assert np.isnan(out[sum(runs, [])]).all()
    assert np.isfinite(out).sum() == 360 - 9


def test_a_doorway_between_two_surfaces_far_apart_stays_free():
    r = room(n=360, radius=2.0)
    r[102:200] = 4.0  # a deeper surface beyond the gap
    r[100:102] = np.inf
    assert np.isposinf(dropouts(r)[100:102]).all()


def test_a_run_longer_than_dropout_run_stays_free():
    r = room(n=360)
    r[100:100 + DROPOUT_RUN + 1] = np.inf
    assert np.isposinf(dropouts(r)[100:100 + DROPOUT_RUN + 1]).all()
    r = room(n=360)
    r[100:100 + DROPOUT_RUN] = np.inf
    assert np.isnan(dropouts(r)[100:100 + DROPOUT_RUN]).all()


def test_dropouts_across_the_wrap_of_a_full_circle_scan():
    short = room(n=360)
    short[[-1, 0]] = np.inf
    assert np.isnan(dropouts(short)[[-1, 0]]).all()
    long = room(n=360)
    long[[-2, -1, 0, 1]] = np.inf  # DROPOUT_RUN + 1 beams round the back
    assert np.isposinf(dropouts(long)[[-2, -1, 0, 1]]).all()


def test_the_ends_of_a_partial_scan_are_not_joined():
    r = room(n=360)
    r[[-1, 0]] = np.inf
    out = dropouts(r, full_circle=False)
    assert np.isposinf(out[[-1, 0]]).all()


def test_a_step_of_one_metre_is_not_smoothed():
    r = np.concatenate((np.full(20, 2.0), np.full(20, 3.0)))
    out, count = smooth_ranges(r, np.ones(r.size, bool), 2, 0.3, False)
    assert np.array_equal(out, r)
    assert count[19] == 3 and count[20] == 3  # the edge beams average their own side only
    assert count[10] == 5 and count[0] == 3  # inside: 2 half + 1; at an end: one side


def test_a_flat_surface_is_averaged():
    rng = np.random.default_rng(4)
    r = 2.0 + 0.02 * rng.standard_normal(200)
    out, count = smooth_ranges(r, np.ones(r.size, bool), 3, 1.0, True)
    assert (count == 7).all()
    k = 50
    assert out[k] == pytest.approx(r[k - 3:k + 4].mean())
    assert out[0] == pytest.approx(np.concatenate((r[-3:], r[:4])).mean())  # round the back
    assert out.std() < 0.6 * r.std()


def test_smoothing_leaves_no_returns_alone():
    r = np.array([2.0, np.inf, 2.1, np.nan, 2.0])
    ok = np.isfinite(r)
    out, _ = smooth_ranges(r, ok, 1, 1.0, False)
    assert np.isposinf(out[1]) and np.isnan(out[3])
    assert out[0] == 2.0 and out[2] == 2.1  # no neighbouring returns to average with


def conditioner():
    return ScanConditioner(CFG.range_noise, GAP, RATIO)


def test_a_clean_scan_passes_through_unchanged():
    c = conditioner()
    scan = scan_of(room(sigma=CFG.range_noise))
    assert c.condition(scan) is scan
    assert c.noise == CFG.range_noise
    assert c.measured == pytest.approx(CFG.range_noise, rel=0.15)


def test_a_noisy_scan_is_smoothed_and_the_model_takes_the_noise_left():
    c = conditioner()
    scan = scan_of(room(sigma=5.0 * CFG.range_noise, seed=3))
    out = c.condition(scan)
    assert out is not scan
    before, after = range_noise_of(scan.ranges, 0.05, 6.0), range_noise_of(out.ranges, 0.05, 6.0)
    assert after < 0.5 * before
    assert CFG.range_noise < c.noise < before
    assert (out.angle_min, out.angle_increment, out.range_max) == (
        scan.angle_min, scan.angle_increment, scan.range_max)
    c.reset()
    assert math.isnan(c.measured) and c.noise == CFG.range_noise
    clean = scan_of(room(sigma=CFG.range_noise))
    assert c.condition(clean) is clean  # the noisy past forgotten


def test_the_noise_is_followed_across_scans():
    c = conditioner()
    c.condition(scan_of(room(sigma=0.05, seed=1)))
    first = c.measured
    c.condition(scan_of(room(sigma=CFG.range_noise, seed=2)))
    assert CFG.range_noise < c.measured < first  # one quiet scan moves the estimate part way


@pytest.mark.parametrize('value', [np.inf, np.nan])
def test_a_scan_with_no_returns_passes_without_error(value):
    c = conditioner()
    c.condition(scan_of(room(sigma=0.05)))  # noisy first: the smoothing is on
    scan = scan_of(np.full(720, value))
    out = c.condition(scan)
    assert np.array_equal(out.ranges, scan.ranges, equal_nan=True)
    assert math.isfinite(c.noise) and c.noise >= CFG.range_noise
