"""
Priority behaviour (paper eqs. 14-16): candidate next positions, admissibility and ranking.

Candidates N_i = C + step * [cos phi_i, sin phi_i] (eq. 14) for `n_headings` headings phi_i
and `speed_levels` speeds (step = speed * step_time), plus waiting in place. A candidate is
admissible only if
  - the robot's disc (circumradius + margin) swept from C to N_i misses every static point
    (`free_distance`), and
  - at every predicted time tau the robot, moving along the candidate, stays `dynamic_margin`
    clear of every moving obstacle's predicted disc (eq. 16, with the time the robot would be
    there; our refinement of "not on the future trajectory").
Admissible candidates are ranked by the paper's three priorities, as one score (lower wins):
  1. nearer to the goal (eq. 15), by the distance-to-goal field (escape.py; Euclidean in open
     space, through remembered walls otherwise);
  2. off the predicted trajectories of moving obstacles (eq. 16), a soft penalty;
  3. back to the original path toward the goal (eqs. 9-10), a small lateral-offset penalty;
plus a commitment term against flip-flopping between headings.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from mld_nav.mld.config import MLDConfig

__all__ = ['CandidateSet', 'free_distance', 'free_distances', 'build_candidates',
           'dynamic_clearance', 'trajectory_penalty']


@dataclass(frozen=True, eq=False)
class CandidateSet:
    """Arrays over the candidates (the last one is 'wait')."""

    heading: np.ndarray  # [rad] (c,) odometry frame
    speed: np.ndarray  # [m/s] (c,)
    length: np.ndarray  # [m] (c,) step actually available (<= speed * step_time)
    end: np.ndarray  # [m] (c, 2) next position N_i
    narrow: np.ndarray  # (c,) bool: only admissible with the reduced margin
    static_ok: np.ndarray  # (c,) bool


def free_distance(points: np.ndarray, origin: np.ndarray, headings: np.ndarray,
                  radius, reach: float) -> np.ndarray:
    """
    Distance [m] a disc of `radius` can travel from `origin` along each heading before it
    touches a point (capped at `reach`); 0 toward a point already inside the disc. `radius`
    may be one value or one per point (a point with radius r is a disc of that radius).
    """
    return free_distances(points, origin, headings, (radius,), reach)[0]


def free_distances(points: np.ndarray, origin: np.ndarray, headings: np.ndarray,
                   radii: tuple, reach: float) -> list[np.ndarray]:
    """
    `free_distance` for several disc radii at once (each one value or one per point): the
    geometry of the points relative to the headings is computed once.
    """
    return _free_distances(points, origin, headings, radii, reach)[0]


def _free_distances(points, origin, headings, radii, reach):
    """`free_distances`, and the cosines and sines of the headings, (h, 1) each."""
    c, s = np.cos(headings)[:, None], np.sin(headings)[:, None]
    if points.shape[0] == 0:
        return [np.full(headings.shape, reach, dtype=float) for _ in radii], c, s
    rel = points - origin
    dist = np.hypot(rel[:, 0], rel[:, 1])
    radii = [r if np.ndim(r) == 0 else np.broadcast_to(np.asarray(r, dtype=float), dist.shape)
             for r in radii]
    keeps = [dist <= reach + r for r in radii]  # the points within reach of each disc
    near = keeps[0] if len(keeps) == 1 else np.logical_or.reduce(keeps)
    rel = rel[near]
    along = rel[None, :, 0] * c + rel[None, :, 1] * s  # (h, n)
    lateral2 = (rel[None, :, 0] * s - rel[None, :, 1] * c) ** 2
    d2 = rel[:, 0] ** 2 + rel[:, 1] ** 2
    ahead = along > 0.0
    if len(radii) == 1:  # every point left is within reach
        r = radii[0] if np.ndim(radii[0]) == 0 else radii[0][near]
        return [_disc_stops(along, lateral2, ahead, d2, True, r * r, reach)], c, s
    return [_disc_stops(along, lateral2, ahead, d2, k[near], r * r, reach)
            for r, k in zip(radii, keeps)], c, s


def _disc_stops(along, lateral2, ahead, d2, keep, r2, reach):
    """
    Free distance per heading of one disc (r2: its squared radius, one or per point) among
    the points `keep` (True: all). For many headings only the (heading, point) pairs where
    the point lies ahead within the disc's half-width are evaluated; the others cannot stop
    it (the minimum is the same).
    """
    inside = (d2 < r2) & keep
    if along.shape[0] <= 4:  # a few headings: every pair, at once
        stop = np.where(inside, np.where(ahead, 0.0, np.inf), np.where(
            (lateral2 < r2) & ahead & keep, along - np.sqrt(np.maximum(r2 - lateral2, 0.0)),
            np.inf))
        return np.clip(np.min(stop, axis=1, initial=reach), 0.0, reach)
    hh, pp = np.nonzero((lateral2 < r2) & ahead & (~inside & keep))
    stop = np.full(along.shape[0], reach, dtype=float)
    r2 = r2[pp] if np.ndim(r2) else r2
    np.minimum.at(stop, hh, along[hh, pp] - np.sqrt(np.maximum(r2 - lateral2[hh, pp], 0.0)))
    # a point already inside the disc blocks only the headings that close in on it
    if inside.any():
        stop[ahead[:, inside].any(axis=1)] = 0.0
    return np.clip(stop, 0.0, reach, out=stop)


def build_candidates(cfg: MLDConfig, centre: np.ndarray, theta: float, goal_heading: float,
                     static_xy: np.ndarray, robot_radius: float, max_v: float,
                     goal_gap: float = np.inf) -> CandidateSet:
    """
    Eq. 14 candidates with their static admissibility (full margin, else reduced margin).

    A step must be at least a quarter of its nominal length, or `goal_gap` [m] (what is left
    to the goal), so that a goal right next to an obstacle can still be reached.
    """
    offsets, levels, speed, want, quarter = _candidate_layout(
        cfg.n_headings, cfg.speed_levels, max_v, cfg.step_time)
    headings = np.concatenate((theta + offsets, [goal_heading]))
    reach = levels[0] * cfg.step_time
    (wide, tight), c, s = _free_distances(static_xy, centre, headings, (
        robot_radius + cfg.safety_margin, robot_radius + cfg.min_margin), reach)
    n = levels.size
    heading = np.concatenate((np.repeat(headings, n), [theta]))
    free_w = np.concatenate((np.repeat(wide, n), [reach]))
    free_t = np.concatenate((np.repeat(tight, n), [reach]))
    min_step = np.minimum(quarter, max(goal_gap, 0.02))
    narrow = (free_w < min_step) & (free_t >= min_step)
    length = np.minimum(want, np.where(narrow, free_t, free_w))
    static_ok = (length >= min_step) | (speed == 0.0)
    u = np.empty((heading.size, 2))  # unit vectors of the headings
    u[:-1, 0], u[:-1, 1] = np.repeat(c[:, 0], n), np.repeat(s[:, 0], n)
    u[-1] = np.cos(heading[-1:])[0], np.sin(heading[-1:])[0]
    end = centre + length[:, None] * u
    return CandidateSet(heading, speed.copy(), length, end, narrow, static_ok)


@functools.lru_cache(maxsize=8)
def _candidate_layout(n_headings: int, speed_levels: int, max_v: float, step_time: float):
    """Heading offsets, speed levels and per-candidate speed, step and quarter step."""
    offsets = np.linspace(-math.pi, math.pi, n_headings, endpoint=False)
    levels = max_v * np.arange(speed_levels, 0, -1) / speed_levels
    speed = np.concatenate((np.tile(levels, n_headings + 1), [0.0]))
    want = speed * step_time
    out = offsets, levels, speed, want, 0.25 * want
    for a in out:
        a.flags.writeable = False
    return out


def dynamic_clearance(cands: CandidateSet, centre: np.ndarray, theta: float, v0: float,
                      limits, turn_in_place: float, future: np.ndarray, radius: np.ndarray,
                      times: np.ndarray) -> np.ndarray:
    """
    Per candidate and predicted time, min over obstacles of (distance robot <-> obstacle centre
    - obstacle radius) [m], shape (c, K).

    The robot's own motion along a candidate: a heading within `turn_in_place` of the current
    one is driven at once; a larger turn first brakes from the current speed `v0` along the
    current heading while turning in place (|dphi| / max_omega), then drives at the candidate's
    speed until the end of its step, where it stays. `radius` is (m, K): each obstacle's
    radius at each predicted time (it grows with the uncertainty of the prediction).
    """
    if future.shape[0] == 0:
        return np.full((cands.heading.size, times.size), np.inf)
    dphi = np.abs((cands.heading - theta + math.pi) % (2 * math.pi) - math.pi)
    turns = (dphi >= turn_in_place) | (cands.speed == 0.0)
    turn = np.where(turns, dphi / limits.max_omega, 0.0)
    a = max(limits.acc_v, 1e-6)
    stop = v0 * v0 / (2.0 * a)
    brake = np.minimum(v0 * times - 0.5 * a * times ** 2, stop)
    brake = np.where(times < v0 / a, brake, stop)  # (K,) distance while stopping
    s = np.clip(cands.speed[:, None] * (times[None, :] - turn[:, None]), 0.0,
                cands.length[:, None])  # (c, K)
    back = turns[:, None] * brake[None, :]  # (c, K) braking run along the current heading
    # robot position (c, K) per axis, then its distance to every obstacle (c, K, m)
    px = centre[0] + s * np.cos(cands.heading)[:, None] + back * math.cos(theta)
    py = centre[1] + s * np.sin(cands.heading)[:, None] + back * math.sin(theta)
    fx = future[:, :, 0].T[None, :, :]  # (1, K, m)
    fy = future[:, :, 1].T[None, :, :]
    gap = np.hypot(px[:, :, None] - fx, py[:, :, None] - fy)
    gap -= radius.T[None, :, :]
    return gap.min(axis=2)


def trajectory_penalty(centre: np.ndarray, ends: np.ndarray, future: np.ndarray,
                       radius: np.ndarray, robot_radius: float, sigma: float) -> np.ndarray:
    """
    Priority 2 (eq. 16): how close each candidate's way lies to predicted obstacle positions.

    Measured on the stretch from N_i on along the same heading to twice the step, so that
    following an obstacle that moves away along the same line (paper Fig. 2) counts as being
    on its trajectory. Every other predicted position is used.
    """
    if future.shape[0] == 0:
        return np.zeros(ends.shape[0])
    pts = future[:, 1::2].reshape(-1, 2)
    rad = np.repeat(radius, future[:, 1::2].shape[1])
    sx, sy = (ends - centre).T  # (c,) the stretch N_i -> N_i + step
    rx = pts[None, :, 0] - ends[:, None, 0]  # (c, p)
    ry = pts[None, :, 1] - ends[:, None, 1]
    t = rx * sx[:, None]
    t += ry * sy[:, None]
    t /= np.maximum(sx * sx + sy * sy, 1e-12)[:, None]
    np.clip(t, 0.0, 1.0, out=t)
    rx -= t * sx[:, None]
    ry -= t * sy[:, None]
    rx *= rx
    ry *= ry
    rx += ry
    gap = np.sqrt(rx, out=rx)
    gap -= rad[None, :]
    gap -= robot_radius
    gap = np.maximum(gap.min(axis=1), 0.0)
    return np.exp(-(gap / sigma) ** 2)
