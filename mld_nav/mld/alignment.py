"""
Per-obstacle displacement between two scans (our addition: velocity from more than centroids).

A centroid of the visible side of an obstacle slides as the viewpoint changes, which would
fake a velocity. Instead each track's points at t + T are aligned to its own points at t by a
translation-only, *symmetric* point-to-plane ICP, vectorised over all tracks at once: nearest
neighbours in KD-trees of both scans, matches kept only when both points belong to the same
track, and one 2x2 normal-equation solve per track. Matching both ways cancels, to first order,
the bias a curved surface sampled at different places in the two scans would give one-way
point-to-plane. The information matrix of the solve is returned so the velocity filter knows
which directions the shape constrains (a flat face does not constrain motion along itself).
"""

from __future__ import annotations

import numpy as np

__all__ = ['align_tracks', 'static_consistency']

PRIOR_WEIGHT = 0.3  # [points] weight of the centroid displacement (fixes unconstrained directions)


def align_tracks(prev: tuple, cur: tuple, guess: np.ndarray, anchor: np.ndarray, iterations: int,
                 gate: float, min_gate: float):
    """
    Translation of each track from the previous scan to the current one.

    Parameters
    ----------
    prev, cur : (points (n, 2) [m], their track rows (n,), chord tree, chord midpoints (c, 2),
        chord unit normals (c, 2), chord track rows (c,)) of the previous and current scan;
        rows are -1 for points that belong to no track being aligned
    guess : (m, 2) initial translation per track row [m]
    anchor : (m, 2) centroid displacement per track row [m], a weak prior that fixes the
        directions a shape does not constrain (a box seen face-on sliding along its face)
    iterations : ICP iterations; gate, min_gate : first and last match gate [m]

    Returns
    -------
    shift : (m, 2) [m] displacement (current = previous + shift); info : (m, 2, 2) sum of
    n n^T over matches (+ prior); matches : (m,) number of matched points

    """
    m = guess.shape[0]
    shift = guess.astype(float).copy()
    info = np.zeros((m, 2, 2))
    matches = np.zeros(m, dtype=np.int64)
    if m == 0 or prev[2] is None or cur[2] is None:
        return shift, info, matches
    for k in range(iterations):
        g = max(gate * 0.5 ** k, min_gate)
        nf, ef, rf = _matches(prev, cur, shift, g, reverse=False)
        nb, eb, rb = _matches(cur, prev, shift, g, reverse=True)
        nrm = np.concatenate((nf, nb))
        info, b, matches = _normal_equations(nrm, np.concatenate((ef, eb)),
                                             np.concatenate((rf, rb)), m)
        b = b + PRIOR_WEIGHT * (anchor - shift)
        shift += _solve(info, b)
    return shift, info, matches


def static_consistency(prev: tuple, cur: tuple, m: int, gate: float, tolerance: float):
    """
    Per track: do the two scans agree without any displacement? (the paper's "counts unchanged
    -> static", per obstacle). True when most current points lie within `tolerance` of the
    previous surface (RMS along the normals) and at least 70 % of them find it within `gate`.
    """
    out = np.zeros(m, dtype=bool)
    if m == 0 or prev[2] is None or cur[2] is None:
        return out
    zero = np.zeros((m, 2))
    _, e, r = _matches(prev, cur, zero, gate, reverse=False)
    total = np.bincount(cur[1][cur[1] >= 0], minlength=m)
    found = np.bincount(r, minlength=m)
    sq = np.bincount(r, weights=e * e, minlength=m)
    rms = np.sqrt(sq / np.maximum(found, 1))
    return (found >= 0.7 * np.maximum(total, 1)) & (rms <= tolerance) & (found >= 3)


def _matches(target: tuple, source: tuple, shift: np.ndarray, gate: float, reverse: bool):
    """
    Match source points to target chords of the same track; residuals along chord normals.

    Forward (source = current scan): current points moved back by their track's shift meet
    the previous scan. Reverse (source = previous scan): previous points moved forward meet
    the current scan. Both give e = n . (p_current - p_previous - shift).
    """
    _, _, tree, t_xy, t_normal, t_row = target
    s_xy, s_row = source[0], source[1]
    use = s_row >= 0
    p, row = s_xy[use], s_row[use]
    dist, j = tree.query(p + (shift[row] if reverse else -shift[row]), k=1,
                         distance_upper_bound=gate)
    ok = np.isfinite(dist)
    ok[ok] &= t_row[j[ok]] == row[ok]
    r, jj, pp = row[ok], j[ok], p[ok]
    nrm = t_normal[jj]
    diff = (t_xy[jj] - pp) if reverse else (pp - t_xy[jj])
    return nrm, np.sum(nrm * (diff - shift[r]), axis=1), r


def _normal_equations(nrm: np.ndarray, e: np.ndarray, row: np.ndarray, m: int):
    """Per-track sums: A = sum n n^T + prior, b = sum n e."""
    w = lambda v: np.bincount(row, weights=v, minlength=m)  # noqa: E731
    a = np.empty((m, 2, 2))
    a[:, 0, 0] = w(nrm[:, 0] * nrm[:, 0]) + PRIOR_WEIGHT
    a[:, 0, 1] = a[:, 1, 0] = w(nrm[:, 0] * nrm[:, 1])
    a[:, 1, 1] = w(nrm[:, 1] * nrm[:, 1]) + PRIOR_WEIGHT
    b = np.stack((w(nrm[:, 0] * e), w(nrm[:, 1] * e)), axis=1)
    return a, b, np.bincount(row, minlength=m)


def _solve(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Closed-form solve of m 2x2 systems a x = b."""
    det = a[:, 0, 0] * a[:, 1, 1] - a[:, 0, 1] * a[:, 1, 0]
    x0 = (a[:, 1, 1] * b[:, 0] - a[:, 0, 1] * b[:, 1]) / det
    x1 = (a[:, 0, 0] * b[:, 1] - a[:, 1, 0] * b[:, 0]) / det
    return np.stack((x0, x1), axis=1)
