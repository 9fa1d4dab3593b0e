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
    both = _both_ways(prev, cur)
    for k in range(iterations):
        n0, n1, e, row = _matches_both(both, shift, max(gate * 0.5 ** k, min_gate))
        a00, a01, a11 = _normal_equations(n0, n1, row, m)
        b0 = np.bincount(row, weights=n0 * e, minlength=m)
        b1 = np.bincount(row, weights=n1 * e, minlength=m)
        b0 = b0 + PRIOR_WEIGHT * (anchor[:, 0] - shift[:, 0])
        b1 = b1 + PRIOR_WEIGHT * (anchor[:, 1] - shift[:, 1])
        det = a00 * a11 - a01 * a01  # closed-form solve of the m 2x2 systems
        shift[:, 0] += (a11 * b0 - a01 * b1) / det
        shift[:, 1] += (a00 * b1 - a01 * b0) / det
    info = np.empty((m, 2, 2))
    info[:, 0, 0], info[:, 0, 1], info[:, 1, 0], info[:, 1, 1] = a00, a01, a01, a11
    return shift, info, np.bincount(row, minlength=m)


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
    _, e, r = _matches(_sources(prev, cur), zero, gate, reverse=False)
    total = np.bincount(cur[1][cur[1] >= 0], minlength=m)
    found = np.bincount(r, minlength=m)
    sq = np.bincount(r, weights=e * e, minlength=m)
    rms = np.sqrt(sq / np.maximum(found, 1))
    return (found >= 0.7 * np.maximum(total, 1)) & (rms <= tolerance) & (found >= 3)


def _sources(target: tuple, source: tuple) -> tuple:
    """The source points that belong to a track (rows >= 0), with the target's chords."""
    use = source[1] >= 0
    return source[0][use], source[1][use], target[2], target[3], target[4], target[5]


def _matches(pair: tuple, shift: np.ndarray, gate: float, reverse: bool):
    """
    Match source points to target chords of the same track; residuals along chord normals.

    `pair` is `_sources(target, source)`. Forward (source = current scan): current points
    moved back by their track's shift meet the previous scan. Reverse (source = previous
    scan): previous points moved forward meet the current scan. Both give
    e = n . (p_current - p_previous - shift).
    """
    p, row, tree, t_xy, t_normal, t_row = pair
    moved = shift[row]
    _, j = tree.query(p + moved if reverse else p - moved, k=1, distance_upper_bound=gate)
    ok = j < tree.n  # tree.n: no chord within the gate
    jj = j[ok]
    ok[ok] = t_row[jj] == row[ok]
    r, jj, pp = row[ok], j[ok], p[ok]
    nrm = t_normal[jj]
    diff = (t_xy[jj] - pp) if reverse else (pp - t_xy[jj])
    diff -= shift[r]
    return nrm, nrm[:, 0] * diff[:, 0] + nrm[:, 1] * diff[:, 1], r


def _both_ways(prev: tuple, cur: tuple) -> tuple:
    """
    Both matching directions in one set of arrays: the current points (to the previous
    chords), then the previous points (to the current chords); the chords of both scans
    concatenated, each scan's followed by a row-less entry that stands for "no chord".
    """
    pf, rf = _sources(prev, cur)[:2]
    pb, rb = _sources(cur, prev)[:2]
    nf, off = rf.size, prev[3].shape[0] + 1
    pad2, pad1 = np.zeros((1, 2)), np.full(1, -2, dtype=np.int64)
    t_xy = np.concatenate((prev[3], pad2, cur[3], pad2))
    t_normal = np.concatenate((prev[4], pad2, cur[4], pad2))
    t_row = np.concatenate((prev[5], pad1, cur[5], pad1))
    sign = np.ones((nf + rb.size, 1))
    sign[nf:] = -1.0  # previous points: e = n . (chord - point - shift)
    return (np.concatenate((pf, pb)), np.concatenate((rf, rb)), nf, off, prev[2], cur[2],
            t_xy, t_normal, t_row, sign)


def _matches_both(both: tuple, shift: np.ndarray, gate: float):
    """`_matches` forward and reverse at once: (n_x, n_y, residual, track row) per match."""
    p, row, nf, off, prev_tree, cur_tree, t_xy, t_normal, t_row, sign = both
    moved = shift[row]
    _, jf = prev_tree.query(p[:nf] - moved[:nf], k=1, distance_upper_bound=gate)
    _, jb = cur_tree.query(p[nf:] + moved[nf:], k=1, distance_upper_bound=gate)
    j = np.concatenate((jf, jb + off))
    ok = t_row[j] == row  # the nearest chord (within the gate) belongs to the same track
    r, j = row[ok], j[ok]
    nrm = t_normal[j]
    diff = p[ok] - t_xy[j]
    diff *= sign[ok]
    diff -= shift[r]
    return nrm[:, 0], nrm[:, 1], nrm[:, 0] * diff[:, 0] + nrm[:, 1] * diff[:, 1], r


def _normal_equations(n0: np.ndarray, n1: np.ndarray, row: np.ndarray, m: int):
    """Per-track sums of n n^T plus the prior: A = [[a00, a01], [a01, a11]]."""
    a00 = np.bincount(row, weights=n0 * n0, minlength=m) + PRIOR_WEIGHT
    a01 = np.bincount(row, weights=n0 * n1, minlength=m)
    a11 = np.bincount(row, weights=n1 * n1, minlength=m) + PRIOR_WEIGHT
    return a00, a01, a11
