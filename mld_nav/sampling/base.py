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
The common map-based planner: plan once, follow the path, replan when the scan shows it blocked.

Planning happens inside `step()` (the first one after `reset()`, which only stores the goal
and the map), so the harness's step timer counts it in the planner's runtime; `reset()` does
no planning because the start pose is only known at the first step. Each subclass supplies
`plan(start, goal, cmap) -> PlanResult`.

With moving obstacles (the paper's dynamic comparison) the robot checks every scan: scan
points that the static map does not explain and that lie within radius + block_clearance of
the next `block_horizon` metres of path block it. It then brakes and waits up to `wait_time`
for the obstacle to pass; if the path is still blocked, or at once when the obstacle is within
`danger_distance` of the robot, it replans from where it stands, treating the unexplained scan
points as temporary obstacles (at most one replan per `replan_interval`). While following,
the speed is capped so that the robot can stop short of the nearest unexplained point ahead.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
import math
import time

from mld_nav.planner_base import Planner, RobotLimits
from mld_nav.sampling.collision import InflatedMap, MapError
from mld_nav.sampling.config import config_from_params
from mld_nav.sampling.geometry import (escape_point, KnownRegions, points_near_polyline,
                                       scan_points_world)
from mld_nav.sampling.roadmap import path_length
from mld_nav.sampling.tracker import PathTracker
from mld_nav.types import DebugInfo, Decision, Goal, Pose2D, Scan, StaticMap, Status, Twist2D
import numpy as np
import shapely

__all__ = ['PlanResult', 'SamplingPlanner']

_STOP_MARGIN = 0.1  # [m] distance kept to an unexplained scan point when braking for it


@dataclass(frozen=True, eq=False)
class PlanResult:
    """What one planning query produced."""

    path: np.ndarray | None  # (m, 2) [m] start ... goal, or None on failure
    reason: str = ''  # why it failed
    samples: int = 0  # roadmap nodes or tree vertices used
    seconds: float = 0.0  # [s] wall-clock planning time


class SamplingPlanner(Planner):
    """Plan on the static map, track the path, wait or replan around what the scan shows."""

    name = 'sampling'
    map_based = True

    def __init__(self, limits: RobotLimits, seed: int = 0, **params) -> None:
        if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
            raise ValueError(f'{self.name}: seed must be an integer >= 0, got {seed!r}')
        self.limits = limits
        self.seed = int(seed)
        self.config = config_from_params(params)
        self.tracker = PathTracker(limits, self.config.lookahead, self.config.rotate_threshold)
        self.plans: list[PlanResult] = []  # every plan of the current run, for benchmarks
        self._goal: Goal | None = None
        self._map: StaticMap | None = None

    # -- the planner interface -------------------------------------------------------------
    def reset(self, goal: Goal, static_map: StaticMap | None = None) -> None:
        """Store the goal and the map; the generator restarts from the seed (same run again)."""
        self.rng = np.random.default_rng(self.seed)
        self._goal, self._map = goal, static_map
        self._cmap = self._bare = self._known = None
        self._path: np.ndarray | None = None
        self._wait_since: float | None = None
        self._last_replan = -math.inf
        self.plans = []
        self.on_reset()

    def step(self, scan: Scan, pose: Pose2D, velocity: Twist2D, t: float) -> Decision:
        """One control step; never raises (an unexpected error is a failure with its reason)."""
        try:
            return self._step(scan, pose, velocity, t)
        except Exception as exc:  # noqa: BLE001 - the interface promises a Decision
            return Decision.stop(Status.FAILED, f'{self.name}: internal error: '
                                 f'{type(exc).__name__}: {exc}')

    # -- what subclasses provide -----------------------------------------------------------
    def on_reset(self) -> None:
        """Forget per-run state (e.g. a roadmap built on the previous map)."""

    @abc.abstractmethod
    def plan(self, start: np.ndarray, goal: np.ndarray, cmap: InflatedMap,
             temporary=None) -> PlanResult:
        """Find a free path start -> goal in `cmap` (`temporary`: grown scan obstacles)."""

    # -- the loop --------------------------------------------------------------------------
    def _step(self, scan: Scan, pose: Pose2D, velocity: Twist2D, t: float) -> Decision:
        if self._goal is None:
            return Decision.stop(Status.FAILED, f'{self.name}: step() before reset()')
        if self._map is None:
            return Decision.stop(Status.FAILED, f'{self.name}: a map-based planner needs the '
                                 'static map at reset()')
        goal = self._goal
        if not all(math.isfinite(v) for v in (goal.x, goal.y, goal.tolerance)):
            return Decision.stop(Status.FAILED, f'{self.name}: goal ({goal.x}, {goal.y}) '
                                 f'tolerance {goal.tolerance} is not finite')
        if not all(math.isfinite(v) for v in (pose.x, pose.y, pose.theta)):
            return Decision.stop(Status.RUNNING, 'invalid pose: holding still')
        if math.hypot(goal.x - pose.x, goal.y - pose.y) <= goal.tolerance:
            return Decision.stop(Status.REACHED, 'goal reached', self._debug('reached'))
        if self._path is None:
            failure = self._first_plan(pose)
            if failure:
                return Decision.stop(Status.FAILED, f'{self.name}: {failure}',
                                     self._debug('failed'))
        pts = self._unexplained(scan, pose)
        if self._blocked(pts, pose):
            return self._wait_or_replan(pts, pose, velocity, t)
        self._wait_since = None
        cmd = self.tracker.command(pose, velocity)
        cap = self._speed_cap(pts, pose)
        if cmd.v > cap:
            cmd = self.tracker.limited(cap, cmd.omega, velocity)
        return Decision(cmd, debug=self._debug('following'))

    def _speed_cap(self, pts: np.ndarray, pose: Pose2D) -> float:
        """
        Return the speed [m/s] from which the robot can still stop short of the scan.

        Short of the nearest unexplained scan point ahead (front half-plane): sqrt(2 a d), d =
        distance - radius - stop margin.
        """
        if not len(pts):
            return math.inf
        rel = pts - np.array([pose.x, pose.y])
        ahead = rel @ np.array([math.cos(pose.theta), math.sin(pose.theta)]) > 0.0
        if not ahead.any():
            return math.inf
        gap = float(np.hypot(*rel[ahead].T).min()) - self.limits.radius - _STOP_MARGIN
        return math.sqrt(2.0 * 0.8 * self.limits.acc_v * max(gap, 0.0))

    def _first_plan(self, pose: Pose2D) -> str:
        """Build the collision maps and plan from the start; return a failure reason or ''."""
        clearance = self.limits.radius + self.config.margin
        try:
            self._cmap = InflatedMap(self._map, clearance)
            self._bare = InflatedMap(self._map, self.limits.radius)
        except MapError as exc:
            return str(exc)
        result = self._plan_between(np.array([pose.x, pose.y]), self._cmap, None)
        if result.path is None:
            return result.reason
        self._set_path(result.path)
        return ''

    def _plan_between(self, start: np.ndarray, cmap: InflatedMap, temporary) -> PlanResult:
        """Plan start -> goal, stepping off the planning margin at either end if needed."""
        t0 = time.perf_counter()
        goal = np.array([self._goal.x, self._goal.y])
        ends = []
        for label, point in (('start', start), ('goal', goal)):
            free = escape_point(point, cmap, self._bare)
            if free is None:
                result = PlanResult(None, f'{label} ({point[0]:.2f}, {point[1]:.2f}) is inside '
                                    'an obstacle grown by the robot radius')
                self.plans.append(result)
                return result
            ends.append(free)
        result = self.plan(ends[0], ends[1], cmap, temporary)
        if result.path is not None:
            path = result.path
            if np.linalg.norm(ends[0] - start) > 0:
                path = np.vstack([start, path])
            if np.linalg.norm(ends[1] - goal) > 0:
                path = np.vstack([path, goal])
            result = PlanResult(path, '', result.samples, 0.0)
        result = PlanResult(result.path, result.reason, result.samples,
                            time.perf_counter() - t0)
        self.plans.append(result)
        return result

    def _set_path(self, path: np.ndarray) -> None:
        self._path = path
        self.tracker.set_path(path)

    def _unexplained(self, scan: Scan, pose: Pose2D) -> np.ndarray:
        """Scan points [m] (world frame) that the static map does not explain."""
        pts = scan_points_world(scan, pose)
        if not len(pts):
            return pts
        if self._known is None:
            self._known = KnownRegions(self._map, self.config.known_tolerance)
        return pts[~self._known.explains(pts)]

    def _blocked(self, pts: np.ndarray, pose: Pose2D) -> bool:
        """Return True when an unexplained scan point lies near the next stretch of path."""
        if not len(pts):
            return False
        ahead = self.tracker.remaining(pose, self.config.block_horizon)
        reach = self.limits.radius + self.config.block_clearance
        return bool(points_near_polyline(pts, ahead, reach).any())

    def _wait_or_replan(self, pts: np.ndarray, pose: Pose2D, velocity: Twist2D,
                        t: float) -> Decision:
        """Brake and wait for the obstacle to pass; after `wait_time`, replan around it."""
        if self._wait_since is None:
            self._wait_since = t
        waited = t - self._wait_since
        nearest = float(np.hypot(pts[:, 0] - pose.x, pts[:, 1] - pose.y).min())
        close = nearest <= self.limits.radius + self.config.danger_distance
        if (not close and waited < self.config.wait_time) \
                or t - self._last_replan < self.config.replan_interval:
            return Decision(self.tracker.brake(velocity), debug=self._debug('waiting'))
        self._last_replan = t
        near = pts[np.hypot(pts[:, 0] - pose.x, pts[:, 1] - pose.y)
                   <= self.config.temporary_radius]
        # grown by clearance + block_clearance, so that the new path does not count as blocked
        # by the very points it avoids
        extra = self.config.block_clearance
        blobs = (shapely.buffer(shapely.multipoints(near), extra),) if len(near) else ()
        cmap = self._cmap.with_extra(blobs)
        temporary = shapely.buffer(blobs[0], self._cmap.clearance) if blobs else None
        result = self._plan_between(np.array([pose.x, pose.y]), cmap, temporary)
        if result.path is None:
            return Decision(self.tracker.brake(velocity), reason=f'replan failed: '
                            f'{result.reason}', debug=self._debug('waiting'))
        self._wait_since = None
        self._set_path(result.path)
        return Decision(self.tracker.brake(velocity), debug=self._debug('replanned'))

    def _debug(self, mode: str) -> DebugInfo:
        path = () if self._path is None else tuple(map(tuple, self._path.tolist()))
        last = self.plans[-1] if self.plans else PlanResult(None)
        extra = (('plans', float(len(self.plans))), ('plan_time', last.seconds),
                 ('samples', float(last.samples)),
                 ('path_length', path_length(self._path) if path else 0.0))
        return DebugInfo(mode=mode, path=path, extra=extra)
