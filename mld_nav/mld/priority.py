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

from dataclasses import dataclass
import functools
import math

from mld_nav.mld import kernels
from mld_nav.mld.config import MLDConfig
import numpy as np

__all__ = ['CandidateSet', 'free_distance', 'free_distances', 'polygon_free_distances',
           'sweep_polygon', 'footprint_free_distance', 'build_candidates', 'drivable_least',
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
    Return the distance [m] a disc can travel along each heading before it touches a point.

    A disc of `radius` from `origin`, capped at `reach`; 0 toward a point already inside the disc.
    `radius` may be one value or one per point (a point with radius r is a disc of that radius).
    """
    return free_distances(points, origin, headings, (radius,), reach)[0]


def free_distances(points: np.ndarray, origin: np.ndarray, headings: np.ndarray,
                   radii: tuple, reach: float) -> list[np.ndarray]:
    """
    Return `free_distance` for several disc radii at once.

    Each radius is one value or one per point: the geometry of the points relative to the headings
    is computed once.
    """
    return _free_distances(points, origin, headings, radii, reach)[0]


def _free_distances(points, origin, headings, radii, reach):
    """`free_distances`, and the cosines and sines of the headings, (h,) each."""
    c, s = np.cos(headings), np.sin(headings)
    if points.shape[0] == 0:
        return [np.full(headings.shape, reach, dtype=float) for _ in radii], c, s
    rel = np.ascontiguousarray(points - origin, dtype=float)
    per_disc = np.empty((len(radii), rel.shape[0]))
    for k, r in enumerate(radii):
        per_disc[k] = r  # one value or one per point
    stops = kernels.disc_stops(rel, c, s, per_disc, float(reach))
    return list(stops), c, s


def polygon_free_distances(points: np.ndarray, origin: np.ndarray, headings: np.ndarray,
                           polygon: np.ndarray, margins: tuple, reach: float):
    """
    Return the `free_distances` of a polygon footprint and the headings' cos, sin.

    The polygon (k, 2) in base_link grown by each margin [m], the robot facing each heading (its
    exact straight sweep).
    """
    c, s = np.cos(headings), np.sin(headings)
    if points.shape[0] == 0:
        return [np.full(headings.shape, reach, dtype=float) for _ in margins], c, s
    rel = np.ascontiguousarray(points - origin, dtype=float)
    stops = kernels.polygon_stops(rel, c, s, polygon, np.array(margins, dtype=float),
                                  float(reach))
    return list(stops), c, s


def sweep_polygon(limits) -> np.ndarray | None:
    """
    Return the polygon the static checks sweep (k, 2), or None.

    None: the disc of `limits.radius` (the paper's square by its circumscribed disc, a circle by
    itself).
    """
    if limits.shape != 'polygon':
        return None
    return np.ascontiguousarray(limits.polygon, dtype=float)


def footprint_free_distance(limits, points: np.ndarray, origin: np.ndarray,
                            headings: np.ndarray, margin: float, reach: float) -> np.ndarray:
    """`free_distance` of the robot's footprint kept `margin` [m] clear (`sweep_polygon`)."""
    polygon = sweep_polygon(limits)
    if polygon is None:
        return free_distance(points, origin, headings, limits.radius + margin, reach)
    return polygon_free_distances(points, origin, headings, polygon, (margin,), reach)[0][0]


def build_candidates(cfg: MLDConfig, centre: np.ndarray, theta: float, goal_heading: float,
                     static_xy: np.ndarray, robot_radius: float, max_v: float,
                     goal_gap: float = np.inf, polygon: np.ndarray | None = None,
                     period: float = 0.0) -> CandidateSet:
    """
    Eq. 14 candidates with their static admissibility (full margin, else reduced margin).

    The robot sweeps its disc of `robot_radius`, or, when given, its `polygon` (k, 2) in
    base_link facing each heading (`sweep_polygon`).

    A step must be at least a quarter of its nominal length and longer than the command
    can drive it (`drivable_least`, with the control `period` [s]), or `goal_gap` [m] (what
    is left to the goal), so that a goal right next to an obstacle can still be reached.
    """
    offsets, levels, speed, want, quarter = _candidate_layout(
        cfg.n_headings, cfg.speed_levels, max_v, cfg.step_time)
    quarter = drivable_least(quarter, speed, cfg.stop_distance, period)
    headings = np.concatenate((theta + offsets, [goal_heading]))
    reach = levels[0] * cfg.step_time
    if polygon is None:
        (wide, tight), c, s = _free_distances(static_xy, centre, headings, (
            robot_radius + cfg.safety_margin, robot_radius + cfg.min_margin), reach)
    else:
        (wide, tight), c, s = polygon_free_distances(static_xy, centre, headings, polygon, (
            cfg.safety_margin, cfg.min_margin), reach)
    # per heading its speeds, then waiting: the step each has (compiled: the NumPy form is
    # `reference.motion.candidates`)
    wait = np.array([theta])  # (its cos and sin by NumPy, as the headings')
    heading, length, end, narrow, static_ok = kernels.candidate_steps(
        (headings, wide, tight, c, s), (levels.size, speed, want, quarter),
        (float(centre[0]), float(centre[1]), float(theta), float(np.cos(wait)[0]),
         float(np.sin(wait)[0])), float(goal_gap), float(reach))
    return CandidateSet(heading, speed.copy(), length, end, narrow, static_ok)


def drivable_least(quarter: np.ndarray, speed: np.ndarray, stop_distance: float,
                   period: float) -> np.ndarray:
    """
    Return the least step [m] per candidate: its quarter step, or more.

    Never less than the braking allowance `stop_distance` plus half a control `period` at its
    speed. The command drives
    only the part of a step beyond the allowance (command.py), so a shorter step was chosen
    and never driven: a 0.1 m robot at 0.22 m/s has quarter steps of 1.7-3.3 cm against the
    paper robot's 5 cm allowance, and stood where such steps won. For the paper robot the
    quarter step is the larger (0.15-0.3 m against 0.1-0.15 m).
    """
    if period <= 0.0:
        return quarter
    least = np.maximum(quarter, stop_distance + 0.5 * period * speed)
    least.flags.writeable = False  # as the cached layout's: one compiled kernel signature
    return least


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
    Return per candidate the least clearance [m] to the predicted obstacles, shape (c,).

    The min over the predicted times and obstacles of (distance robot <-> obstacle centre -
    obstacle radius).

    The robot's own motion along a candidate: a heading within `turn_in_place` of the current
    one is driven at once; a larger turn first brakes from the current speed `v0` along the
    current heading while turning in place (|dphi| / max_omega), then drives at the candidate's
    speed until the end of its step, where it stays. `radius` is (m, K): each obstacle's
    radius at each predicted time (it grows with the uncertainty of the prediction).
    """
    if future.shape[0] == 0:
        return np.full(cands.heading.size, np.inf)
    a = max(limits.acc_v, 1e-6)
    turn, turns, brake = kernels.clearance_timing(
        cands.heading, cands.speed, float(theta), float(turn_in_place), float(limits.max_omega),
        float(v0), float(a), times)
    # the robot at each time: s along the candidate (clipped to its step), plus the braking
    # run along the current heading for the turns; then its gap to every obstacle
    return kernels.candidate_gaps(
        centre.astype(float), (math.cos(theta), math.sin(theta)),
        (np.cos(cands.heading), np.sin(cands.heading), cands.speed, cands.length),
        (turn, turns, brake), (times, np.ascontiguousarray(future, dtype=float),
                               np.ascontiguousarray(radius, dtype=float)))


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
    pts = np.ascontiguousarray(future[:, 1::2].reshape(-1, 2), dtype=float)
    rad = np.repeat(radius, future[:, 1::2].shape[1]).astype(float)
    gap = kernels.path_gaps(np.asarray(centre, dtype=float), np.ascontiguousarray(ends, float),
                            pts, rad, float(robot_radius))  # the stretch N_i -> N_i + step
    gap = np.maximum(gap, 0.0)
    return np.exp(-(gap / sigma) ** 2)
