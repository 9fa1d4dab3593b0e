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

"""The velocity filter's textbook forms (np.linalg), and its measurements in NumPy."""

from mld_nav.mld.kernels.filter import (shift_covariances, TURN_COS, TURN_SPEED,
                                        TURN_SPEED_RATIO, TURN_VARIANCE)
import numpy as np

EYE = np.eye(2)[None]


def kalman_update(state, ok, measured, pending, pair_q, max_speed):
    """
    Run the filter with np.linalg.inv, slogdet and batched products, on copies.

    Returns (vel, cov, coast, suspect) and how many rows the turn rule restarted (not back
    from clutter). `ok` selects the measured rows (a mask, or the rows); the other arguments
    as `kernels.kalman_update`. Equal to it to rounding, not bit for bit (LAPACK's inverse
    and BLAS's products).
    """
    vel, cov, coast, suspect = (a.copy() for a in state)
    z, meas_cov = measured
    p, v, zk, rk = cov[ok], vel[ok], z[ok], meas_cov[ok]

    def nis(e, s_inv):
        return np.einsum('ki,kij,kj->k', e, s_inv, e)
    s0 = p + rk
    dev0 = nis(zk - v, np.linalg.inv(s0))
    odd = dev0 > 25.0
    last = pending[ok]
    has = ~np.isnan(last[:, 0])
    manoeuvre = np.zeros(odd.shape, dtype=bool)
    if np.any(has):
        prior = (np.nan_to_num(last[:, 2]) + pair_q)[:, None, None] * EYE
        s1 = rk + prior
        dev1 = nis(zk - np.nan_to_num(last[:, :2]), np.linalg.inv(s1))
        deviance = dev0 + np.linalg.slogdet(s0)[1] - dev1 - np.linalg.slogdet(s1)[1]
        manoeuvre = has & (dev0 > 9.0) & (deviance > 9.2)
    speed, seen = np.hypot(*v.T), np.hypot(*zk.T)
    turned = ((speed >= TURN_SPEED) & (np.abs(seen - speed) <= TURN_SPEED_RATIO * speed)
              & (np.einsum('ki,ki->k', v, zk) < TURN_COS * speed * seen)
              & (np.maximum(rk[:, 0, 0], rk[:, 1, 1]) <= TURN_VARIANCE))
    back = odd & ((coast[ok] > 0) | turned) & ~manoeuvre
    turns = int(np.sum(back & turned & (coast[ok] == 0)))
    coast[ok] = 0
    p = np.where(back[:, None, None], p + 1e2 * EYE, p)
    restart = (np.nan_to_num(last[:, 2]) + pair_q + 0.1)[:, None, None] * EYE
    p = np.where(manoeuvre[:, None, None], restart, p)
    v = np.where(manoeuvre[:, None], np.nan_to_num(last[:, :2]), v)
    gain = p @ np.linalg.inv(p + rk)
    take = ~odd | manoeuvre | back
    gain = np.where(take[:, None, None], gain, 0.0)
    skipped = odd & ~take
    kept = np.column_stack((zk, np.maximum(rk[:, 0, 0], rk[:, 1, 1])))
    old = np.column_stack((vel[ok], np.maximum(cov[ok][:, 0, 0], cov[ok][:, 1, 1])))
    suspect[ok] = np.where(skipped[:, None], kept, np.where(back[:, None], old, np.nan))
    vel[ok] = v + np.einsum('kij,kj->ki', gain, zk - v)
    cov[ok] = (EYE - gain) @ p
    speed = np.hypot(vel[:, 0], vel[:, 1])
    vel *= np.minimum(1.0, max_speed / np.maximum(speed, 1e-9))[:, None]
    return vel, cov, coast, suspect, turns


def velocity_measurements(measured, info, matched, segments, tracks, seen_velocity, t, noise):
    """
    Return the tracker's three velocity measurements (on copies): ok, z, covariances.

    The alignment's shift covariance is the kernel's (`shift_covariances`, checked against its
    inverse form by `shift_covariances_inverse`). Arguments as `kernels.velocity_measurements`.
    """
    ok, z = (a.copy() for a in measured)
    segs, rows = matched
    _, _, _, centroid, seg_radius, end_free = segments
    _, centre, vel, _, track_radius, _, missed, _, _, _, _, _, _, seen = tracks
    range_var, extra, inv_dt2, extent_change, centroid_var2, anchor_var = noise
    scale = np.full(info.shape[0], inv_dt2)
    scale[rows] *= 1.0 + ((seg_radius[segs] - track_radius[rows]) / extent_change) ** 2
    cov = shift_covariances(info, ok, range_var, extra, scale)
    whole = end_free[segs].all(axis=1)
    back = (missed[rows] >= 1) & ~ok[rows] & whole
    r, s = rows[back], segs[back]
    gap = t - seen[r]
    z[r] = (centroid[s] - (centre[r] - vel[r] * gap[:, None])) / gap[:, None]
    cov[r] = (centroid_var2 / gap ** 2).reshape(-1, 1, 1) * EYE
    ok[r] = True
    half = ~ok[rows] & (missed[rows] == 0) & ~whole
    r = rows[half]
    z[r] = seen_velocity[r]
    cov[r] = anchor_var * EYE
    ok[r] = True
    return ok, z, cov


def shift_covariances_inverse(info, use, range_var, extra, scale):
    """Return scale (range_var H^-1 + extra H^-2) per information matrix H, with LAPACK."""
    h_inv = np.linalg.inv(info)
    out = (range_var * h_inv + extra * (h_inv @ h_inv)) * scale[:, None, None]
    out[~use] = 0.0
    return out
