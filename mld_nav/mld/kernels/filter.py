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
The tracker's velocity filter: the alignment's measurement covariance and the Kalman update.

numba kernels. Unlike the package's other kernels these are not copies of a NumPy definition:
they *are* the definition, with every 2x2 inverse and product written out. np.linalg.inv
(LAPACK's LU) and the batched `@` (OpenBLAS, whose kernels use fused multiply-adds on some
CPUs and not on others) would make the last bits depend on the machine's BLAS; the
written-out formulas give the same bits on every machine. The tests
(test_mld_kernels_filter.py) check them against the LAPACK forms (`reference.filter`) to
rounding and check the gating decisions.
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

__all__ = ['shift_covariances', 'velocity_measurements', 'kalman_update']

NIS_GATE = 25.0  # normalised innovation squared beyond which a measurement is odd (a
# manoeuvre or a bad match): chi-square with 2 degrees of freedom, p ~ 4e-6
RESTART_VARIANCE = 1e2  # [m^2/s^2] added to a restarting track's velocity covariance
MANOEUVRE_NIS = 9.0  # a measurement this far from the track (p ~ 0.011) may confirm a
# pending manoeuvre...
MANOEUVRE_DEVIANCE = 9.2  # ... when the manoeuvre explains it this much better (-2 log of
# the likelihood ratio: 100 to 1)
MANOEUVRE_VARIANCE = 0.1  # [m^2/s^2] added to the pending velocity a restart starts from: the
# manoeuvre happened somewhere in its interval, so it is partly the old velocity
TURN_SPEED = 0.3  # [m/s] a track at least this fast whose odd measurement keeps its speed...
TURN_SPEED_RATIO = 0.3  # ... within this share of it...
TURN_COS = math.cos(math.radians(30.0))  # ... and turns it by more than 30 degrees...
TURN_VARIANCE = 0.04  # [m^2/s^2] ... measured this well restarts at once (a turn, a bounce)


@njit(cache=True, inline='always')
def _inverse(a, b, c, d):
    """Inverse of [[a, b], [c, d]] as (a', b', c', d')."""
    det = a * d - b * c
    return d / det, -b / det, -c / det, a / det


@njit(cache=True, inline='always')
def _nis(e0, e1, a, b, c, d):
    """e^T S^-1 e for the innovation e and S^-1 = [[a, b], [c, d]]."""
    return e0 * (a * e0 + b * e1) + e1 * (c * e0 + d * e1)


@njit(cache=True, inline='always')
def _turned(v0, v1, z0, z1, r00, r11):
    """Tell whether the measurement (z0, z1) turns the velocity (v0, v1) at its speed."""
    speed, seen = math.hypot(v0, v1), math.hypot(z0, z1)
    return (speed >= TURN_SPEED and abs(seen - speed) <= TURN_SPEED_RATIO * speed
            and v0 * z0 + v1 * z1 < TURN_COS * speed * seen and max(r00, r11) <= TURN_VARIANCE)


@njit(cache=True)
def shift_covariances(info, use, range_var, extra, scale):
    """
    Return the alignment shifts' covariances, scaled per track.

    scale[k] (range_var H^-1 + extra H^-2) for each information matrix H = info[k] (k, 2, 2)
    where `use[k]`, zero elsewhere: `alignment.shift_covariance`'s formula (see there).
    """
    k = info.shape[0]
    out = np.zeros((k, 2, 2))
    for q in range(k):
        if not use[q]:
            continue
        a, b, c, d = _inverse(info[q, 0, 0], info[q, 0, 1], info[q, 1, 0], info[q, 1, 1])
        f = scale[q]
        out[q, 0, 0] = f * (range_var * a + extra * (a * a + b * c))
        out[q, 0, 1] = f * (range_var * b + extra * (a * b + b * d))
        out[q, 1, 0] = f * (range_var * c + extra * (c * a + d * c))
        out[q, 1, 1] = f * (range_var * d + extra * (c * b + d * d))
    return out


@njit(cache=True)
def velocity_measurements(measured, info, matched, segments, tracks, seen_velocity, t, noise):
    """
    Fill in the tracks' velocity measurements; return their covariances.

    The velocity measurements of `ObstacleTracker._measure` after the alignment, filling `ok`
    (k,) and `z` (k, 2) [m/s] in place and returning their covariances (k, 2, 2), for the
    track rows `rows` of the segments `segs`:
    1. an alignment with 4 or more matches (`ok` on entry, `z` its shift / dt): the shift's
       covariance (`shift_covariances`, information `info`) times inv_dt2 = 1 / dt^2 and,
       for a matched track, 1 + (radius change / `extent_change`)^2;
    2. a track seen again (missed >= 1) whose segment is whole now (both ends free) and that
       the alignment did not measure: its centroid's displacement since it was last seen
       (`seen` [s]) over that time, variance `centroid_var2` / gap^2;
    3. a half-hidden track in view in both scans that neither measured: `seen_velocity` (its
       free end's displacement / dt), variance `anchor_var`.
    Mirrors `reference.filter.velocity_measurements`, bit for bit. Grouped: `measured` is
    (ok, z), filled in place; `matched` (segs, rows); `segments` and `tracks` the SEGMENTS and
    TRACKS tuples (records.py; their radii give `seg_radius` and `track_radius`); `noise` is
    (range_var, extra, inv_dt2, extent_change, centroid_var2, anchor_var).
    """
    ok, z = measured
    segs, rows = matched
    _, _, _, centroid, seg_radius, end_free = segments
    _, centre, vel, _, track_radius, _, missed, _, _, _, _, _, _, seen = tracks
    range_var, extra, inv_dt2, extent_change, centroid_var2, anchor_var = noise
    k = info.shape[0]
    scale = np.full(k, inv_dt2)
    for q in range(segs.shape[0]):
        c = (seg_radius[segs[q]] - track_radius[rows[q]]) / extent_change
        scale[rows[q]] = scale[rows[q]] * (1.0 + c * c)
    out = shift_covariances(info, ok, range_var, extra, scale)
    for q in range(segs.shape[0]):
        r, s = rows[q], segs[q]
        whole = end_free[s, 0] and end_free[s, 1]
        var = -1.0
        if missed[r] >= 1 and not ok[r] and whole:
            gap = t - seen[r]
            for a in range(2):
                z[r, a] = (centroid[s, a] - (centre[r, a] - vel[r, a] * gap)) / gap
            var = centroid_var2 / (gap * gap)
        elif not ok[r] and missed[r] == 0 and not whole:
            z[r, 0], z[r, 1] = seen_velocity[r, 0], seen_velocity[r, 1]
            var = anchor_var
        if var >= 0.0:
            out[r, 0, 0], out[r, 0, 1], out[r, 1, 0], out[r, 1, 1] = var, 0.0, 0.0, var
            ok[r] = True
    return out


@njit(cache=True, inline='always')
def _log_det(a, b, c, d):
    """Return log det [[a, b], [c, d]] (positive definite)."""
    return math.log(a * d - b * c)


@njit(cache=True)
def kalman_update(state, rows, measured, pending, pair_q, max_speed):
    """
    Update the tracks' velocities from their measurements, in place.

    Velocity update of the track rows `rows` from their measurements `z` (m, 2) [m/s] of
    covariance `meas_cov` (m, 2, 2) (both per track row; other rows unused), in place on the
    track arrays `vel`, `cov`, `coast` and `suspect` (see `ObstacleTracker._kalman_update`
    for the rules). `suspect` and `pending` (m, 3) hold a suspect velocity and its variance
    [m^2/s^2] per track row; `pending` is the last scan's (NaN: none). `pair_q` [m^2/s^2] is
    the process noise between two scans. Every track's speed is capped at `max_speed`
    afterwards. Grouped: `state` is (vel, cov, coast, suspect), `measured` (z, meas_cov).
    """
    vel, cov, coast, suspect = state
    z, meas_cov = measured
    for q in range(rows.shape[0]):
        r = rows[q]
        p00, p01, p10, p11 = cov[r, 0, 0], cov[r, 0, 1], cov[r, 1, 0], cov[r, 1, 1]
        r00, r01, r10, r11 = meas_cov[r, 0, 0], meas_cov[r, 0, 1], meas_cov[r, 1, 0], \
            meas_cov[r, 1, 1]
        v0, v1 = vel[r, 0], vel[r, 1]
        s = _inverse(p00 + r00, p01 + r01, p10 + r10, p11 + r11)
        nis = _nis(z[r, 0] - v0, z[r, 1] - v1, s[0], s[1], s[2], s[3])
        odd = nis > NIS_GATE
        manoeuvre = False
        if not math.isnan(pending[r, 0]):
            # the constant-velocity track against a manoeuvre to the pending velocity
            m00, m11 = r00 + pending[r, 2] + pair_q, r11 + pending[r, 2] + pair_q
            sm = _inverse(m00, r01, r10, m11)
            nis_m = _nis(z[r, 0] - pending[r, 0], z[r, 1] - pending[r, 1], sm[0], sm[1],
                         sm[2], sm[3])
            deviance = (nis + _log_det(p00 + r00, p01 + r01, p10 + r10, p11 + r11)) - (
                nis_m + _log_det(m00, r01, r10, m11))
            manoeuvre = nis > MANOEUVRE_NIS and deviance > MANOEUVRE_DEVIANCE
        back = odd and not manoeuvre and (coast[r] > 0  # back from hiding in clutter
                                          or _turned(v0, v1, z[r, 0], z[r, 1], r00, r11))
        coast[r] = 0
        if odd and not (manoeuvre or back):
            suspect[r, 0], suspect[r, 1] = z[r, 0], z[r, 1]
            suspect[r, 2] = max(r00, r11)
            continue  # skipped: velocity and covariance as predicted
        if back:  # the old velocity becomes the suspect one
            suspect[r, 0], suspect[r, 1], suspect[r, 2] = v0, v1, max(p00, p11)
        else:
            suspect[r, 0], suspect[r, 1], suspect[r, 2] = np.nan, np.nan, np.nan
        if manoeuvre:  # a restart from the pending velocity, then this measurement
            v0, v1 = pending[r, 0], pending[r, 1]
            p00 = pending[r, 2] + pair_q + MANOEUVRE_VARIANCE
            p01, p10, p11 = 0.0, 0.0, p00
        elif back:  # a restart from this measurement
            p00, p11 = p00 + RESTART_VARIANCE, p11 + RESTART_VARIANCE
        if manoeuvre or back:
            s = _inverse(p00 + r00, p01 + r01, p10 + r10, p11 + r11)
        e0, e1 = z[r, 0] - v0, z[r, 1] - v1
        g00, g01 = p00 * s[0] + p01 * s[2], p00 * s[1] + p01 * s[3]
        g10, g11 = p10 * s[0] + p11 * s[2], p10 * s[1] + p11 * s[3]
        vel[r, 0] = v0 + (g00 * e0 + g01 * e1)
        vel[r, 1] = v1 + (g10 * e0 + g11 * e1)
        cov[r, 0, 0] = (1.0 - g00) * p00 - g01 * p10
        cov[r, 0, 1] = (1.0 - g00) * p01 - g01 * p11
        cov[r, 1, 0] = -g10 * p00 + (1.0 - g11) * p10
        cov[r, 1, 1] = -g10 * p01 + (1.0 - g11) * p11
    for r in range(vel.shape[0]):
        speed = math.hypot(vel[r, 0], vel[r, 1])
        if speed > max_speed:
            cap = max_speed / speed
            vel[r, 0], vel[r, 1] = vel[r, 0] * cap, vel[r, 1] * cap
