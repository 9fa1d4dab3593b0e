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
`mld_paper`: the MLD algorithm as the paper writes it (Kamil et al. 2017, section III, Fig. 6).

Nothing of what `mld` adds: no tracker, no filtered velocities, no braking rule, no evasion,
no shield, no scan memory, no patience. One step (paper Fig. 6):

1. *Sensor reading*: the scan's returns within R4 (the outer sensing circle, "the maximum range
   of the sensor"); none: the way is free, goal seeking (eqs. 9-10).
2. *Record the obstacles' positions in two successive iterations*: the sensing circles' counts
   N(i, q) (eqs. 11-13) at t and t + T around the robot's centre now, the earlier scan kept in
   the odometry frame; the scan split into obstacles at gaps, each one's position its centroid.
3. *Static obstacle?* Counts unchanged (eq. 13): every obstacle is static. Changed in areas q:
   an obstacle in a changed area whose position changed is dynamic, its velocity the two
   positions' difference over T (section III.2: ((x_T - x_0) / T, (y_T - y_0) / T)); a large
   one (its points farther apart than `large_extent`), whose position a centroid does not give,
   is left by the robot instead: candidates heading into an area whose counts grew (an
   obstacle approaching from there) are rejected ("the robot navigates away from this area").
4. *Predict*: each dynamic obstacle's centroid extrapolated at its velocity every T up to
   `prediction_horizon`.
5. *New position*: the goal step first (priority 3: return to the original path, eqs. 9-10),
   then candidates N_i = C + Step [cos phi_i, sin phi_i] (eq. 14) over `n_headings` headings;
   one is admissible when the straight way to it keeps the body clear of every obstacle seen
   ("new position intersects with other obstacles?") and N_i is off every predicted
   trajectory (eq. 16); the admissible one nearest to the goal wins (eq. 15).
6. *New position found?* No: failure, the robot stops and the planner reports it (Fig. 6).
7. *Navigate* toward it: the heading controller of a differential drive (eqs. 1-8).

Every interpretation (what the paper leaves open) is listed in docs/mld_paper.md with the page
of the paper it reads.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
import math

from mld_nav.baselines.common import clamp_twist, points_in_world_frame, stop_before_step
from mld_nav.mld.sensing_circles import area_of, circle_counts, compare_counts
from mld_nav.planner_base import Planner, RobotLimits
from mld_nav.types import (Candidate, DebugInfo, Decision, Goal, Pose2D, Scan, StaticMap, Status,
                           TrackedObstacle, Twist2D, wrap_angle)
import numpy as np

__all__ = ['PaperMLDConfig', 'PaperMLDPlanner', 'Obstacles', 'split_obstacles',
           'two_sample_velocity', 'predict_trajectories', 'next_positions',
           'off_trajectories', 'way_clear']

HEADING_GAIN = 2.5  # [1/s] yaw rate per radian of heading error (the baselines' controller)


@dataclass(frozen=True)
class PaperMLDConfig:
    """The paper's parameters, and the values chosen where it gives none (docs/mld_paper.md)."""

    sensing_radius: float = 2.0  # [m] R4, the outer sensing circle
    circle_ratios: tuple[float, float, float] = (0.4, 0.6, 0.8)  # R1..R3 / R4 (paper 0.2..0.4
    # over R4 = 0.5)
    circle_samples: int = 72  # samples per circle (eq. 12)
    circle_tolerance: int = 1  # count change per circle and area still called unchanged
    n_headings: int = 36  # candidate headings phi_i, evenly spaced (eq. 14)
    step_periods: int = 1  # Step = max_vel_x * step_periods * T + the braking distance (eq. 14)
    prediction_horizon: float = 2.0  # [s] the predicted trajectories' length
    clearance: float = 0.05  # [m] kept between the body and an obstacle (beyond touching)
    segment_gap: float = 0.3  # [m] returns farther apart are two obstacles
    large_extent: float = 1.0  # [m] an obstacle this wide is placed by the circles alone
    moved: float = 0.03  # [m] a position that changed by less is unchanged
    aligned: float = 0.15  # [rad] heading error below which the robot runs; above, it turns

    def __post_init__(self) -> None:
        r1, r2, r3 = self.circle_ratios
        checks = [(self.sensing_radius > 0.0, 'sensing_radius must be > 0'),
                  (0.0 < r1 < r2 < r3 < 1.0, 'circle_ratios must rise strictly inside (0, 1)'),
                  (self.circle_samples >= 8, 'circle_samples must be >= 8'),
                  (self.circle_tolerance >= 0, 'circle_tolerance must be >= 0'),
                  (self.n_headings >= 4, 'n_headings must be >= 4'),
                  (self.step_periods >= 1, 'step_periods must be >= 1'),
                  (self.prediction_horizon > 0.0, 'prediction_horizon must be > 0'),
                  (self.clearance >= 0.0, 'clearance must be >= 0'),
                  (self.segment_gap > 0.0, 'segment_gap must be > 0'),
                  (self.large_extent > 0.0, 'large_extent must be > 0'),
                  (self.moved >= 0.0, 'moved must be >= 0'),
                  (0.0 < self.aligned < 0.5 * math.pi, 'aligned must be in (0, pi / 2)')]
        for ok, why in checks:
            if not ok:
                raise ValueError(f'mld_paper: {why}')

    @property
    def radii(self) -> tuple[float, float, float, float]:
        """[m] R1..R4 (eq. 11)."""
        r4 = self.sensing_radius
        return tuple(r * r4 for r in self.circle_ratios) + (r4,)


@dataclass(frozen=True)
class Obstacles:
    """The obstacles of one scan: each one's centroid [m] (m, 2), half extent [m] and points."""

    centroid: np.ndarray
    radius: np.ndarray
    label: np.ndarray  # (n,) obstacle of each point


def split_obstacles(xy: np.ndarray, gap: float) -> Obstacles:
    """Split beam-ordered points [m] into obstacles where consecutive ones are > `gap` apart."""
    n = xy.shape[0]
    if n == 0:
        return Obstacles(np.zeros((0, 2)), np.zeros(0), np.zeros(0, dtype=np.int64))
    jump = np.hypot(*np.diff(xy, axis=0).T) > gap
    label = np.concatenate(([0], np.cumsum(jump)))
    if n > 2 and label[-1] > 0 and math.dist(xy[0], xy[-1]) <= gap:
        label[label == label[-1]] = 0  # the scan's seam cuts one obstacle in two
        label = np.unique(label, return_inverse=True)[1]
    m = int(label.max()) + 1
    count = np.bincount(label, minlength=m)
    centroid = np.column_stack([np.bincount(label, xy[:, k], m) / count for k in (0, 1)])
    radius = np.zeros(m)
    np.maximum.at(radius, label, np.hypot(*(xy - centroid[label]).T))
    return Obstacles(centroid, radius, label)


def two_sample_velocity(before: Obstacles, now: Obstacles, dt: float,
                        reach: float) -> tuple[np.ndarray, np.ndarray]:
    """
    Return each obstacle's velocity [m/s] (m, 2) and whether it was found at t.

    Section III.2: from its positions at t and t + T, the earlier one the nearest earlier
    centroid within `reach` [m].
    """
    m = now.centroid.shape[0]
    vel, found = np.zeros((m, 2)), np.zeros(m, dtype=bool)
    if m == 0 or before.centroid.shape[0] == 0 or not dt > 0.0:
        return vel, found
    d = np.hypot(*(now.centroid[:, None, :] - before.centroid[None, :, :]).transpose(2, 0, 1))
    k = np.argmin(d, axis=1)
    found = d[np.arange(m), k] <= reach
    vel[found] = (now.centroid[found] - before.centroid[k[found]]) / dt
    return vel, found


def predict_trajectories(centre: np.ndarray, velocity: np.ndarray, dt: float,
                         horizon: float) -> np.ndarray:
    """Return the future positions [m] (m, K, 2) every `dt` up to `horizon` [s] (section III.2)."""
    k = np.arange(1, max(1, int(math.floor(horizon / dt + 1e-9))) + 1) * dt
    return centre[:, None, :] + velocity[:, None, :] * k[None, :, None]


def next_positions(centre: np.ndarray, headings: np.ndarray, step: np.ndarray) -> np.ndarray:
    """Eq. 14: N_i = C + Step [cos phi_i, sin phi_i] (m, 2)."""
    return centre + step[:, None] * np.column_stack((np.cos(headings), np.sin(headings)))


def way_clear(centre: np.ndarray, ends: np.ndarray, points: np.ndarray, keep: float) -> np.ndarray:
    """
    Return whether the straight way from `centre` to each end keeps `keep` [m] from the points.

    A point already nearer than `keep` only must not come nearer: a robot that stands close to
    a wall may still move along it or away.
    """
    if points.shape[0] == 0:
        return np.ones(ends.shape[0], dtype=bool)
    s = ends - centre
    r = points[None, :, :] - centre
    length2 = np.maximum(np.einsum('ij,ij->i', s, s), 1e-12)
    u = np.clip(np.einsum('ipk,ik->ip', r, s) / length2[:, None], 0.0, 1.0)
    gap = np.hypot(*(r - u[..., None] * s[:, None, :]).transpose(2, 0, 1))
    now = np.hypot(*r[0].T)
    return np.all(gap >= np.minimum(keep, now)[None, :] - 1e-9, axis=1)


def off_trajectories(ends: np.ndarray, future: np.ndarray, keep: np.ndarray) -> np.ndarray:
    """Eq. 16: whether each next position keeps `keep` [m] (per obstacle) off every trajectory."""
    if future.shape[0] == 0:
        return np.ones(ends.shape[0], dtype=bool)
    d = np.hypot(*(ends[:, None, None, :] - future[None]).transpose(3, 0, 1, 2))
    return np.all(d >= keep[None, :, None], axis=(1, 2))


class PaperMLDPlanner(Planner):
    """The MLD planner as written in the paper (docs/mld_paper.md): sensing circles decide."""

    name = 'mld_paper'

    def __init__(self, limits: RobotLimits, seed: int = 0, **params) -> None:
        known = {f.name for f in fields(PaperMLDConfig)}
        unknown = sorted(set(params) - known)
        if unknown:
            raise ValueError(f'mld_paper: unknown parameter(s) {", ".join(unknown)}; '
                             f'valid: {", ".join(sorted(known))}')
        if 'circle_ratios' in params:
            params['circle_ratios'] = tuple(float(r) for r in params['circle_ratios'])
        self.limits = limits
        self.config = PaperMLDConfig(**params)
        self.goal: Goal | None = None
        self._clear()

    def _clear(self) -> None:
        self._before: tuple[np.ndarray, Obstacles, float] | None = None  # points, obstacles, t

    def reset(self, goal: Goal, static_map: StaticMap | None = None) -> None:
        """Forget the previous run and aim for `goal` (the static map is not used)."""
        self.goal = goal
        self._clear()

    def step(self, scan: Scan, pose: Pose2D, velocity: Twist2D, t: float) -> Decision:
        """One pass of Fig. 6; bad input stops the robot (zero velocity) and forgets the past."""
        early = stop_before_step(self.goal, scan, pose, 'mld_paper')
        if early is not None:
            if early.status is Status.RUNNING:
                self._clear()
            return early
        cfg, lim = self.config, self.limits
        centre = np.array([pose.x, pose.y])
        goal = np.array([self.goal.x, self.goal.y])
        xy = points_in_world_frame(scan, pose)
        xy = xy[np.hypot(*(xy - centre).T) <= cfg.sensing_radius]  # sensor reading: R4
        obstacles = split_obstacles(xy, cfg.segment_gap)
        before, self._before = self._before, (xy, obstacles, t)
        dt = t - before[2] if before is not None else 0.0  # 0: nothing to compare with
        dyn, vel, away = self._classify(before, obstacles, xy, centre, dt)
        period = dt if dt > 0.0 else lim.control_period  # T, the sample time
        future = predict_trajectories(obstacles.centroid[dyn], vel[dyn], period,
                                      cfg.prediction_horizon)
        keep = lim.radius + cfg.clearance
        d_goal = float(np.hypot(*(goal - centre)))
        goal_heading = math.atan2(goal[1] - centre[1], goal[0] - centre[0])  # eq. 9
        step_time = cfg.step_periods * lim.control_period
        # the next position, and room to stop there from top speed (a robot with mass)
        step = lim.max_v * step_time + lim.max_v ** 2 / (2.0 * lim.acc_v)
        headings = np.append(goal_heading, goal_heading + np.arange(cfg.n_headings)
                             * 2.0 * math.pi / cfg.n_headings)
        steps = np.append(min(step, d_goal), np.full(cfg.n_headings, step))
        ends = next_positions(centre, headings, steps)
        free = way_clear(centre, ends, xy, keep)
        off = off_trajectories(ends, future, obstacles.radius[dyn] + keep)
        forbidden = np.isin(area_of(headings), away)
        admissible = free & off & ~forbidden
        dist = np.hypot(*(ends - goal).T)  # eq. 15
        score = np.where(admissible, dist, np.inf)
        candidates = (headings, admissible, score, free, off)
        debug = self._debug(obstacles, dyn, vel, future, period, candidates)
        if admissible[0]:  # goal seeking, and priority 3 (eqs. 9-10): back toward the goal
            best, mode = 0, 'goal_seeking'
        elif admissible.any():
            best, mode = int(np.argmin(score)), 'priority'
        else:  # Fig. 6: new position found? no -> failure
            return Decision.stop(Status.FAILED, 'no new position found (Fig. 6)',
                                 DebugInfo('failure', debug[0], debug[1]))
        # at a speed from which it can stop within its step (the goal's step may be shorter)
        speed = min(lim.max_v, math.sqrt(2.0 * lim.acc_v * steps[best]))
        cmd = self._navigate(headings[best] - pose.theta, speed)
        return Decision(cmd, Status.RUNNING, '', DebugInfo(mode, debug[0], debug[1],
                                                           float(headings[best])))

    def _navigate(self, error: float, speed: float) -> Twist2D:
        """
        Return the command toward the new position (eqs. 1-8).

        A differential drive cannot slip sideways (eq. 8), so the straight step of eq. 14 is a
        turn on the spot to phi_i, then a straight run.
        """
        error = wrap_angle(error)
        v = speed if abs(error) <= self.config.aligned else 0.0
        return clamp_twist(v, HEADING_GAIN * error, self.limits)

    def _classify(self, before, obstacles: Obstacles, xy: np.ndarray, centre: np.ndarray,
                  dt: float):
        """
        Return which obstacles are dynamic, their velocities, and the areas left alone.

        Eqs. 11-13 and section III.2; the areas (0..3) are those an obstacle too large to place
        approaches from.
        """
        cfg = self.config
        m = obstacles.centroid.shape[0]
        dyn, away = np.zeros(m, dtype=bool), np.zeros(0, dtype=np.int64)
        vel = np.zeros((m, 2))
        if m == 0 or not dt > 0.0:
            return dyn, vel, away
        c = (float(centre[0]), float(centre[1]))
        reading = compare_counts(circle_counts(before[0], c, cfg.radii, cfg.circle_samples),
                                 circle_counts(xy, c, cfg.radii, cfg.circle_samples),
                                 cfg.circle_tolerance)
        if not reading.changed_areas:  # eq. 13: counts unchanged, every obstacle static
            return dyn, vel, away
        changed = np.asarray(reading.changed_areas, dtype=np.int64) - 1
        vel, found = two_sample_velocity(before[1], obstacles, dt,
                                         self.limits.max_v * dt + cfg.segment_gap)
        bearing = np.arctan2(*(obstacles.centroid - centre).T[::-1])
        large = 2.0 * obstacles.radius > cfg.large_extent
        in_changed = np.isin(area_of(bearing), changed)
        moved = np.hypot(*vel.T) * dt > cfg.moved
        dyn = in_changed & found & moved & ~large
        vel[~dyn] = 0.0
        grew = (reading.counts - reading.previous)[:, changed].sum(axis=0) > 0
        large_areas = np.unique(area_of(bearing[large & in_changed]))
        away = changed[grew & np.isin(changed, large_areas)]
        return dyn, vel, away

    @staticmethod
    def _debug(obstacles, dyn, vel, future, period, candidates):
        """Return the obstacles as TrackedObstacle records and the candidates (debug)."""
        headings, admissible, score, free, off = candidates
        times = np.arange(1, future.shape[1] + 1) * period
        rows = np.flatnonzero(dyn)
        tracks = []
        for i, (c, r) in enumerate(zip(obstacles.centroid, obstacles.radius)):
            pred = ()
            if dyn[i]:
                f = future[int(np.searchsorted(rows, i))]
                pred = tuple((float(k), float(p[0]), float(p[1])) for k, p in zip(times, f))
            tracks.append(TrackedObstacle(i, float(c[0]), float(c[1]), float(r),
                                          float(vel[i, 0]), float(vel[i, 1]), bool(dyn[i]),
                                          pred))
        cands = tuple(Candidate(float(h), bool(a), float(s),
                                '' if a else 'static' if not f else 'dynamic' if not o
                                else 'area')
                      for h, a, s, f, o in zip(headings, admissible, score, free, off))
        return tuple(tracks), cands
