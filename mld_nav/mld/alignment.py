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
Per-obstacle displacement between two scans (our addition: velocity from more than centroids).

A centroid of the visible side of an obstacle slides as the viewpoint changes, which would
fake a velocity. Instead each track's points at t + T are aligned to its own points at t by a
translation-only, *symmetric* point-to-plane ICP, over all tracks at once: each point is matched
to the nearest chord of the other scan (within a gate), kept only when both belong to the same
track, and one 2x2 normal-equation solve per track. Matching both ways cancels, to first order,
the bias a curved surface sampled at different places in the two scans would give one-way
point-to-plane. The information matrix of the solve is returned so the velocity filter knows
which directions the shape constrains (a flat face does not constrain motion along itself).
The loops run compiled (kernels.align_icp, kernels.still_residuals).
"""

from __future__ import annotations

from mld_nav.mld import kernels
import numpy as np

__all__ = ['align_tracks', 'shift_covariance', 'static_consistency']

PRIOR_WEIGHT = 0.3  # [points] weight of the centroid displacement (fixes unconstrained directions)
EXPLAINED_RATIO = 0.6  # a shift that cuts the residual RMS below this share is a motion
ANCHOR_NOISE = 0.05  # [m] standard deviation of the prior displacement (centroid or free ends:
# where a segment's ends fall between beams), far larger than a range's


def align_tracks(prev: tuple, cur: tuple, guess: np.ndarray, anchor: np.ndarray, iterations: int,
                 gate: float, min_gate: float):
    """
    Return the translation of each track from the previous scan to the current one.

    Parameters
    ----------
    prev, cur : tuple
        (points (n, 2) [m], their track rows (n,), chords used (c,) bool or None
        without chords, chord midpoints (c, 2), chord unit normals (c, 2), chord track rows
        (c,)) of the previous and current scan; rows are -1 for points and chords that belong
        to no track being aligned, and unused chords (those of walls) are never matched
    guess : np.ndarray
        (m, 2) initial translation per track row [m]
    anchor : np.ndarray
        (m, 2) centroid displacement per track row [m], a weak prior that fixes the
        directions a shape does not constrain (a box seen face-on sliding along its face)
    iterations : int
        ICP iterations
    gate, min_gate : float
        first and last match gate [m]

    Returns
    -------
    shift : (m, 2) [m] displacement (current = previous + shift); info : (m, 2, 2) sum of
    n n^T over matches (+ prior); matches : (m,) number of matched points

    """
    m = guess.shape[0]
    shift = np.array(guess, dtype=float)
    if m == 0 or prev[2] is None or cur[2] is None:
        return shift, np.zeros((m, 2, 2)), np.zeros(m, dtype=np.int64)
    shift, nn, matches = kernels.align_icp(
        _compiled(prev), _compiled(cur), shift, np.ascontiguousarray(anchor, dtype=float),
        iterations, float(gate), float(min_gate), PRIOR_WEIGHT)
    info = np.empty((m, 2, 2))
    info[:, 0, 0] = nn[:, 0] + PRIOR_WEIGHT
    info[:, 0, 1] = info[:, 1, 0] = nn[:, 1]
    info[:, 1, 1] = nn[:, 2] + PRIOR_WEIGHT
    return shift, info, matches


def shift_covariance(info: np.ndarray, range_var: float) -> np.ndarray:
    """
    Return the covariance [m^2] (k, 2, 2) of the shifts `align_tracks` returned.

    With the information `info` (k, 2, 2), for residuals of variance `range_var` [m^2] along the
    normals.

    The solve is H s = sum n n^T (q - p) + w a with H = N + w I (N = sum n n^T, w the prior's
    weight, a the prior displacement), so cov(s) = H^-1 (range_var N + w^2 var(a) I) H^-1
    = range_var H^-1 + (w^2 var(a) - w range_var) H^-2. Along a direction the shape leaves
    open H is about w and the shift is the prior's, with the prior's noise (ANCHOR_NOISE);
    taking range_var H^-1 there would make a face-on box's measurement along its face look
    2-3 times more precise than it is, so the filter would reject good ones as manoeuvres
    and restart on bad ones. Compiled:
    kernels.shift_covariances, the 2x2 inverse written out (the tracker calls it through
    kernels.velocity_measurements, scaled to velocities).
    """
    k = info.shape[0]
    return kernels.shift_covariances(np.ascontiguousarray(info, dtype=float),
                                     np.ones(k, dtype=bool), float(range_var),
                                     prior_term(range_var), np.ones(k))


def prior_term(range_var: float) -> float:
    """w^2 var(a) - w range_var [m^2 points^2]: `shift_covariance`'s second term's factor."""
    return float(PRIOR_WEIGHT ** 2 * ANCHOR_NOISE ** 2 - PRIOR_WEIGHT * range_var)


def static_consistency(prev: tuple, cur: tuple, m: int, gate: float, tolerance: float,
                       shift: np.ndarray | None = None, floor: float = 0.0):
    """
    Tell per track whether the two scans agree without any displacement.

    The paper's "counts unchanged -> static", per obstacle. True when most current points lie
    within `tolerance` of the previous surface (RMS along the normals) and at least 70 % of them
    find it within `gate`.

    With the alignment's `shift` (m, 2) [m] it is also False where that shift explains the
    scans much better than no motion: the residual RMS after the shift is below
    `EXPLAINED_RATIO` of the one without, which is above `floor` [m] (the noise level). A
    curved obstacle sliding past along its surface (a disc moving across the line of sight
    at 0.5 m/s) stays within `tolerance` unmoved, but the shift halves its residual; a
    static one gains nothing from a shift (ours, beyond the paper's count comparison).
    """
    if m == 0 or prev[2] is None or cur[2] is None:
        return np.zeros(m, dtype=bool)
    moved = np.zeros((m, 2)) if shift is None else np.ascontiguousarray(shift, dtype=float)
    total, found, sq, found_moved, sq_moved = kernels.still_residuals(
        _compiled(prev), _compiled(cur), m, float(gate), moved)
    still, rms = _agree(total, found, sq, tolerance)
    if shift is None:
        return still
    fits, rms_moved = _agree(total, found_moved, sq_moved, np.inf)
    explained = fits & (rms > floor) & (rms_moved < EXPLAINED_RATIO * rms)
    return still & ~explained


def _agree(total: np.ndarray, found: np.ndarray, sq: np.ndarray, tolerance: float):
    """
    Return (agrees, residual RMS along the normals [m]) per track.

    From its points' count `total`, how many found the other scan's surface `found`, their squared
    residuals' sum.
    """
    rms = np.sqrt(sq / np.maximum(found, 1))
    return (found >= 0.7 * np.maximum(total, 1)) & (rms <= tolerance) & (found >= 3), rms


def _compiled(scan: tuple) -> tuple:
    """
    Return a scan's tuple in the kernels' order and types.

    xy, rows, mid, normal, chord rows, use.
    """
    xy, rows, use, mid, normal, chord_rows = scan
    f = np.ascontiguousarray
    return (f(xy, dtype=float), f(rows, dtype=np.int64), f(mid, dtype=float),
            f(normal, dtype=float), f(chord_rows, dtype=np.int64), f(use, dtype=np.bool_))
