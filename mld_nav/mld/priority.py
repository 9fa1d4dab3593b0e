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

import math
from dataclasses import dataclass

import numpy as np

from mld_nav.mld.config import MLDConfig

__all__ = ['CandidateSet', 'free_distance', 'build_candidates', 'dynamic_clearance',
           'trajectory_penalty']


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
    out = np.full(headings.shape, reach, dtype=float)
    if points.shape[0] == 0:
        return out
    rel = points - origin
    radius = np.broadcast_to(np.asarray(radius, dtype=float), (points.shape[0],))
    near = np.hypot(rel[:, 0], rel[:, 1]) <= reach + radius
    rel, radius = rel[near], radius[near]
    if rel.shape[0] == 0:
        return out
    c, s = np.cos(headings)[:, None], np.sin(headings)[:, None]
    along = rel[None, :, 0] * c + rel[None, :, 1] * s  # (h, n)
    lateral2 = (rel[None, :, 0] * s - rel[None, :, 1] * c) ** 2
    r2 = (radius * radius)[None, :]
    inside = rel[:, 0] ** 2 + rel[:, 1] ** 2 < r2
    hit = np.sqrt(np.maximum(r2 - lateral2, 0.0))
    # a point already inside the disc blocks only the headings that close in on it
    stop = np.where(inside, np.where(along > 0.0, 0.0, np.inf),
                    np.where((lateral2 < r2) & (along > 0.0), along - hit, np.inf))
    return np.clip(np.min(stop, axis=1, initial=reach), 0.0, reach)


def build_candidates(cfg: MLDConfig, centre: np.ndarray, theta: float, goal_heading: float,
                     static_xy: np.ndarray, robot_radius: float, max_v: float,
                     goal_gap: float = np.inf) -> CandidateSet:
    """
    Eq. 14 candidates with their static admissibility (full margin, else reduced margin).

    A step must be at least a quarter of its nominal length, or `goal_gap` [m] (what is left
    to the goal), so that a goal right next to an obstacle can still be reached.
    """
    base = theta + np.linspace(-math.pi, math.pi, cfg.n_headings, endpoint=False)
    headings = np.append(base, goal_heading)
    levels = max_v * np.arange(cfg.speed_levels, 0, -1) / cfg.speed_levels
    reach = levels[0] * cfg.step_time
    wide = free_distance(static_xy, centre, headings, robot_radius + cfg.safety_margin, reach)
    tight = free_distance(static_xy, centre, headings, robot_radius + cfg.min_margin, reach)
    heading = np.concatenate((np.repeat(headings, levels.size), [theta]))
    speed = np.concatenate((np.tile(levels, headings.size), [0.0]))
    want = speed * cfg.step_time
    free_w = np.concatenate((np.repeat(wide, levels.size), [reach]))
    free_t = np.concatenate((np.repeat(tight, levels.size), [reach]))
    min_step = np.minimum(0.25 * want, max(goal_gap, 0.02))
    narrow = (free_w < min_step) & (free_t >= min_step)
    usable = np.where(narrow, free_t, free_w)
    length = np.minimum(want, usable)
    static_ok = (length >= min_step) | (speed == 0.0)
    end = centre + length[:, None] * np.stack((np.cos(heading), np.sin(heading)), axis=1)
    return CandidateSet(heading, speed, length, end, narrow, static_ok)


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
    u = np.stack((np.cos(cands.heading), np.sin(cands.heading)), axis=1)
    u0 = np.array([math.cos(theta), math.sin(theta)])
    pos = (centre[None, None, :] + s[:, :, None] * u[:, None, :]
           + (turns[:, None] * brake[None, :])[:, :, None] * u0[None, None, :])  # (c, K, 2)
    d = pos[:, :, None, :] - future.transpose(1, 0, 2)[None, :, :, :]  # (c, K, m, 2)
    gap = np.hypot(d[..., 0], d[..., 1]) - radius.T[None, :, :]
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
    step = ends - centre  # (c, 2): the stretch N_i -> N_i + step
    rel = pts[None, :, :] - ends[:, None, :]  # (c, p, 2)
    t = np.clip(np.einsum('cpk,ck->cp', rel, step) / np.maximum(
        np.sum(step * step, axis=1), 1e-12)[:, None], 0.0, 1.0)
    d = rel - t[:, :, None] * step[:, None, :]
    gap = np.maximum(np.sqrt(np.einsum('cpk,cpk->cp', d, d)) - rad[None, :] - robot_radius,
                     0.0).min(axis=1)
    return np.exp(-(gap / sigma) ** 2)
