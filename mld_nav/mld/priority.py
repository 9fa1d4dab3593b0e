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
                  radius: float, reach: float) -> np.ndarray:
    """
    Distance [m] a disc of `radius` can travel from `origin` along each heading before it
    touches a point (capped at `reach`); 0 when it already touches one.
    """
    out = np.full(headings.shape, reach, dtype=float)
    if points.shape[0] == 0:
        return out
    rel = points - origin
    near = np.hypot(rel[:, 0], rel[:, 1]) <= reach + radius
    rel = rel[near]
    if rel.shape[0] == 0:
        return out
    c, s = np.cos(headings)[:, None], np.sin(headings)[:, None]
    along = rel[None, :, 0] * c + rel[None, :, 1] * s  # (h, n)
    lateral2 = (rel[None, :, 0] * s - rel[None, :, 1] * c) ** 2
    hit = np.sqrt(np.maximum(radius * radius - lateral2, 0.0))
    stop = np.where((lateral2 < radius * radius) & (along + hit > 0.0), along - hit, np.inf)
    return np.clip(np.min(stop, axis=1, initial=reach), 0.0, reach)


def build_candidates(cfg: MLDConfig, centre: np.ndarray, theta: float, goal_heading: float,
                     static_xy: np.ndarray, robot_radius: float, max_v: float) -> CandidateSet:
    """Eq. 14 candidates with their static admissibility (full margin, else reduced margin)."""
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
    min_step = 0.25 * want
    narrow = (free_w < min_step) & (free_t >= min_step)
    usable = np.where(narrow, free_t, free_w)
    length = np.minimum(want, usable)
    static_ok = (length >= min_step) | (speed == 0.0)
    end = centre + length[:, None] * np.stack((np.cos(heading), np.sin(heading)), axis=1)
    return CandidateSet(heading, speed, length, end, narrow, static_ok)


def dynamic_clearance(cands: CandidateSet, centre: np.ndarray, theta: float, max_omega: float,
                      future: np.ndarray, radius: np.ndarray, times: np.ndarray) -> np.ndarray:
    """
    Min over predicted times of (distance robot <-> obstacle centre - obstacle radius) [m].

    The robot turns in place first (|dphi| / max_omega), then drives at the candidate's speed
    until the end of its step, where it stays.
    """
    if future.shape[0] == 0:
        return np.full(cands.heading.shape, np.inf)
    turn = np.abs((cands.heading - theta + math.pi) % (2 * math.pi) - math.pi) / max_omega
    s = np.clip(cands.speed[:, None] * (times[None, :] - turn[:, None]), 0.0,
                cands.length[:, None])  # (c, K)
    u = np.stack((np.cos(cands.heading), np.sin(cands.heading)), axis=1)
    pos = centre[None, None, :] + s[:, :, None] * u[:, None, :]  # (c, K, 2)
    d = pos[:, :, None, :] - future.transpose(1, 0, 2)[None, :, :, :]  # (c, K, m, 2)
    gap = np.hypot(d[..., 0], d[..., 1]) - radius[None, None, :]
    return gap.min(axis=(1, 2))


def trajectory_penalty(ends: np.ndarray, future: np.ndarray, radius: np.ndarray,
                       robot_radius: float, sigma: float) -> np.ndarray:
    """Priority 2 (eq. 16): closeness of each N_i to any predicted obstacle position."""
    if future.shape[0] == 0:
        return np.zeros(ends.shape[0])
    pts = future.reshape(-1, 2)
    rad = np.repeat(radius, future.shape[1])
    d = np.hypot(ends[:, None, 0] - pts[None, :, 0], ends[:, None, 1] - pts[None, :, 1])
    gap = np.maximum(d - rad[None, :] - robot_radius, 0.0).min(axis=1)
    return np.exp(-(gap / sigma) ** 2)
