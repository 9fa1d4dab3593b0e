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
Motion models of the moving obstacles (`MotionSpec.kind`).

Every model moves the obstacle's local origin (its shape only translates, never turns) and
answers `position(t)` / `velocity(t)` for any t inside the interval of its last `advance`:
- 'bounce': constant speed in a straight line, mirrored (angle of incidence = angle of
  reflection) where its polygon meets a wall or a static obstacle (exact time of contact);
- 'random_walk': the same, but every RANDOM_WALK_TICK seconds its heading turns by a uniform
  draw in [-turn_rate, +turn_rate] * RANDOM_WALK_TICK from the obstacle's own generator;
- 'patrol': at `speed` along (x, y) -> waypoints... and back to (x, y) when `loop`, else back
  along the same polyline (ping-pong); a scripted path, it ignores everything;
- 'keyframes': a periodic cubic spline through the keyframes (t, x, y), scripted;
- 'transit': once along a route at constant speed, from its start time on, scripted; absent
  before and after (`present(t)` is False: it entered or left the arena);
- 'social': a pedestrian of the world's crowd (`sim_world.crowd`), advanced with the others;
- 'static': never moves.
Apart from the crowd's pedestrians, moving obstacles ignore each other (they pass through each
other) and ignore the robot: hitting the robot is the robot's collision, for its planner to
prevent. An absent obstacle is parked at `ABSENT_XY` (far outside any world), where nothing
sees or meets it.
"""

from __future__ import annotations

import bisect
import math

import numpy as np
from scipy.interpolate import CubicSpline
from sim_world.contact import Environment, first_contact, reflect, swept_box
from sim_world.spec import DynamicObstacleSpec

__all__ = ['Motion', 'StaticMotion', 'BounceMotion', 'RandomWalkMotion', 'PatrolMotion',
           'KeyframeMotion', 'TransitMotion', 'make_motion', 'route_points', 'RANDOM_WALK_TICK',
           'MAX_BOUNCES', 'ABSENT_XY']

RANDOM_WALK_TICK = 0.1  # [s] period of the random walk's heading changes
MAX_BOUNCES = 16  # per advance; an obstacle wedged in a corner waits for the rest of it
TURN_DRAWS = 64  # random-walk turn draws fetched from the generator at once (speed only)
ABSENT_XY = (1.0e6, 1.0e6)  # [m] where an obstacle that is not in the arena is parked
SMOOTH_STEP = 0.05  # [m] a smooth transit route is this fine a polyline along its spline


class Motion:
    """A motion model: where the obstacle's origin is, and how fast it goes."""

    speed_bound = 0.0  # [m/s] no point of the obstacle moves faster than this

    def advance(self, t0: float, t1: float, free: bool = False, safe: bool = False) -> None:
        """
        Move the state from time t0 to t1 [s].

        `free`: nothing can be met, skip contacts; `safe`: nothing *will* be met (the world's
        contact horizon), skip the tests but keep the non-free rules (no move below 1e-12 s).
        """

    def position(self, t: float) -> tuple[float, float]:
        """Position [m] of the obstacle's origin at time t [s]."""
        raise NotImplementedError

    def velocity(self, t: float) -> tuple[float, float]:
        """Velocity [m/s] of the obstacle at time t [s]."""
        return 0.0, 0.0

    def present(self, t: float) -> bool:
        """Return True while the obstacle is in the arena at time t [s]."""
        return True


class StaticMotion(Motion):
    """Never moves (also a moving obstacle frozen for the static comparison)."""

    def __init__(self, x: float, y: float) -> None:
        self.xy = (x, y)

    def position(self, t: float) -> tuple[float, float]:
        return self.xy


class BounceMotion(Motion):
    """Straight lines at constant speed, reflected off walls and static obstacles."""

    def __init__(self, spec: DynamicObstacleSpec, local_verts: np.ndarray,
                 local_segs: np.ndarray, env: Environment) -> None:
        m = spec.motion
        self.x, self.y = spec.x, spec.y
        self.vx, self.vy = m.speed * math.cos(m.heading), m.speed * math.sin(m.heading)
        self.speed_bound = abs(m.speed)
        self._verts, self._segs, self._env = local_verts, local_segs, env
        lo, hi = local_verts.min(axis=0), local_verts.max(axis=0)
        self._box = (float(lo[0]), float(lo[1]), float(hi[0]), float(hi[1]))  # local bbox [m]
        self._knots = [(0.0, self.x, self.y)]

    def _move(self, t: float, h: float, knots: list, free: bool, safe: bool = False) -> None:
        """Move for h [s] from time t, bouncing; append (t, x, y) at every contact."""
        if free:
            self.x, self.y = self.x + self.vx * h, self.y + self.vy * h
            return
        if safe:  # no contact possible: the move the tests below would allow, without them
            dx, dy = self.vx * h, self.vy * h
            if not (h <= 1e-12 or (dx == 0.0 and dy == 0.0)):
                self.x, self.y = self.x + dx, self.y + dy
            return
        for _ in range(MAX_BOUNCES):
            dx, dy = self.vx * h, self.vy * h
            if h <= 1e-12 or (dx == 0.0 and dy == 0.0):
                break
            lo, hi = swept_box(self._box, self.x, self.y, dx, dy)
            fixed = self._env.near(lo, hi)
            frac = None
            if fixed.shape[0]:
                off = np.array([self.x, self.y, self.x, self.y])
                frac, normal = first_contact(self._verts + off[:2], self._segs + off, fixed,
                                             dx, dy)
            if frac is None:
                self.x, self.y = self.x + dx, self.y + dy
                return
            self.x, self.y = self.x + frac * dx, self.y + frac * dy
            t, h = t + frac * h, h * (1.0 - frac)
            knots.append((t, self.x, self.y))
            self.vx, self.vy = reflect(self.vx, self.vy, normal)

    def advance(self, t0: float, t1: float, free: bool = False, safe: bool = False) -> None:
        knots = [(t0, self.x, self.y)]
        self._move(t0, t1 - t0, knots, free, safe)
        knots.append((t1, self.x, self.y))
        self._knots = knots

    def position(self, t: float) -> tuple[float, float]:
        knots = self._knots
        if t >= knots[-1][0]:
            return knots[-1][1], knots[-1][2]
        for (ta, xa, ya), (tb, xb, yb) in zip(knots, knots[1:]):
            if t <= tb:
                f = (t - ta) / (tb - ta) if tb > ta else 1.0
                f = min(max(f, 0.0), 1.0)
                return xa + f * (xb - xa), ya + f * (yb - ya)
        return knots[-1][1], knots[-1][2]

    def velocity(self, t: float) -> tuple[float, float]:
        return self.vx, self.vy


class RandomWalkMotion(BounceMotion):
    """Bounce motion whose heading turns by a bounded random amount every tick."""

    def __init__(self, spec: DynamicObstacleSpec, local_verts: np.ndarray,
                 local_segs: np.ndarray, env: Environment, rng: np.random.Generator) -> None:
        super().__init__(spec, local_verts, local_segs, env)
        self._speed = abs(spec.motion.speed)
        self._max_turn = abs(spec.motion.turn_rate) * RANDOM_WALK_TICK  # [rad] per tick
        self._rng = rng
        self._draws: list[float] = []  # U(-1, 1) draws fetched but not used yet, last first
        self._ticks = 0  # heading changes made so far

    def _turn(self) -> None:
        if not self._draws:  # a block of draws is the same numbers as one draw at a time
            self._draws = self._rng.uniform(-1.0, 1.0, TURN_DRAWS)[::-1].tolist()
        heading = math.atan2(self.vy, self.vx) + self._draws.pop() * self._max_turn
        self.vx, self.vy = self._speed * math.cos(heading), self._speed * math.sin(heading)

    def advance(self, t0: float, t1: float, free: bool = False, safe: bool = False) -> None:
        knots = [(t0, self.x, self.y)]
        t = t0
        while (self._ticks + 1) * RANDOM_WALK_TICK <= t1 + 1e-12:
            tick = (self._ticks + 1) * RANDOM_WALK_TICK
            self._move(t, tick - t, knots, free, safe)
            knots.append((tick, self.x, self.y))
            self._turn()
            self._ticks += 1
            t = tick
        self._move(t, t1 - t, knots, free, safe)
        knots.append((t1, self.x, self.y))
        self._knots = knots


class PatrolMotion(Motion):
    """At constant speed along a closed route; a ping-pong route is there-and-back."""

    def __init__(self, spec: DynamicObstacleSpec) -> None:
        m = spec.motion
        pts = [(spec.x, spec.y)] + [tuple(map(float, w)) for w in m.waypoints]
        pts = [p for i, p in enumerate(pts) if i == 0 or p != pts[i - 1]]
        if m.loop:
            if pts[-1] != pts[0]:
                pts.append(pts[0])
        else:
            pts = pts + pts[-2::-1]
        self._pts = [(float(x), float(y)) for x, y in pts]
        self._s = [0.0]  # [m] arc length at each point
        for (xa, ya), (xb, yb) in zip(self._pts, self._pts[1:]):
            self._s.append(self._s[-1] + math.hypot(xb - xa, yb - ya))
        self._speed = abs(m.speed)
        self.speed_bound = self._speed if self._s[-1] > 0.0 else 0.0

    def _leg(self, t: float) -> tuple[int, float]:
        """Index of the leg the obstacle is on at t, and the arc length [m] it is at."""
        s = (self._speed * t) % self._s[-1]
        i = min(max(bisect.bisect_right(self._s, s) - 1, 0), len(self._s) - 2)
        return i, s

    def position(self, t: float) -> tuple[float, float]:
        if self.speed_bound == 0.0:
            return self._pts[0]
        i, s = self._leg(t)
        f = (s - self._s[i]) / (self._s[i + 1] - self._s[i])
        (xa, ya), (xb, yb) = self._pts[i], self._pts[i + 1]
        return xa + f * (xb - xa), ya + f * (yb - ya)

    def velocity(self, t: float) -> tuple[float, float]:
        if self.speed_bound == 0.0:
            return 0.0, 0.0
        i, _ = self._leg(t)
        (xa, ya), (xb, yb) = self._pts[i], self._pts[i + 1]
        k = self._speed / (self._s[i + 1] - self._s[i])
        return k * (xb - xa), k * (yb - ya)


class KeyframeMotion(Motion):
    """A closed periodic cubic spline through keyframes (t, x, y), repeating every period."""

    def __init__(self, spec: DynamicObstacleSpec) -> None:
        kf = np.asarray(spec.motion.keyframes, dtype=np.float64)
        period = float(spec.motion.period)
        if period <= 0.0:  # the last keyframe closes the loop
            kf, period = kf[:-1], kf[-1, 0] - kf[0, 0]
        elif math.isclose(kf[-1, 0] - kf[0, 0], period):
            kf = kf[:-1]
        ts = np.append(kf[:, 0], kf[0, 0] + period)
        xy = np.vstack([kf[:, 1:], kf[:1, 1:]])
        self._t0, self._period = float(kf[0, 0]), period
        spline = CubicSpline(ts, xy, bc_type='periodic')
        dense = np.linspace(ts[0], ts[-1], 64 * len(ts) + 1)
        self.speed_bound = float(np.hypot(*spline(dense, 1).T).max()) * 1.05 + 1e-9
        self._breaks = [float(b) for b in ts]
        # per piece: (cx3, cx2, cx1, cx0, cy3, cy2, cy1, cy0) in powers of (t - break)
        self._coef = [tuple(spline.c[:, i, 0]) + tuple(spline.c[:, i, 1])
                      for i in range(len(ts) - 1)]

    def _piece(self, t: float) -> tuple[float, tuple]:
        u = self._t0 + (t - self._t0) % self._period
        i = min(max(bisect.bisect_right(self._breaks, u) - 1, 0), len(self._coef) - 1)
        return u - self._breaks[i], self._coef[i]

    def position(self, t: float) -> tuple[float, float]:
        h, (a3, a2, a1, a0, b3, b2, b1, b0) = self._piece(t)
        return ((a3 * h + a2) * h + a1) * h + a0, ((b3 * h + b2) * h + b1) * h + b0

    def velocity(self, t: float) -> tuple[float, float]:
        h, (a3, a2, a1, _, b3, b2, b1, _) = self._piece(t)
        return (3.0 * a3 * h + 2.0 * a2) * h + a1, (3.0 * b3 * h + 2.0 * b2) * h + b1


def route_points(spec: DynamicObstacleSpec) -> list[tuple[float, float]]:
    """Return the route of a transit from its start (x, y): waypoints, or a spline through them."""
    pts = [(float(spec.x), float(spec.y))] + [tuple(map(float, w)) for w in spec.motion.waypoints]
    pts = [p for i, p in enumerate(pts) if i == 0 or p != pts[i - 1]]
    if not spec.motion.smooth or len(pts) < 3:
        return pts
    xy = np.asarray(pts)
    chord = np.concatenate([[0.0], np.cumsum(np.hypot(*np.diff(xy, axis=0).T))])
    spline = CubicSpline(chord, xy, bc_type='natural')
    n = max(int(math.ceil(chord[-1] / SMOOTH_STEP)), 2)
    return [tuple(p) for p in spline(np.linspace(0.0, chord[-1], n + 1)).tolist()]


class TransitMotion(Motion):
    """Once along a route at constant speed from `start_time`; absent before and after."""

    def __init__(self, spec: DynamicObstacleSpec) -> None:
        m = spec.motion
        self._pts = route_points(spec)
        self._s = [0.0]  # [m] arc length at each point
        for (xa, ya), (xb, yb) in zip(self._pts, self._pts[1:]):
            self._s.append(self._s[-1] + math.hypot(xb - xa, yb - ya))
        self._speed = abs(m.speed)
        self._start = float(m.start_time)
        self._end = self._start + (self._s[-1] / self._speed if self._speed > 0.0 else math.inf)
        self.speed_bound = self._speed

    def present(self, t: float) -> bool:
        return self._start <= t <= self._end and len(self._pts) > 1

    def _leg(self, t: float) -> tuple[int, float]:
        s = min(self._speed * (t - self._start), self._s[-1])
        i = min(max(bisect.bisect_right(self._s, s) - 1, 0), len(self._s) - 2)
        return i, s

    def position(self, t: float) -> tuple[float, float]:
        if not self.present(t):
            return ABSENT_XY
        i, s = self._leg(t)
        f = (s - self._s[i]) / (self._s[i + 1] - self._s[i])
        (xa, ya), (xb, yb) = self._pts[i], self._pts[i + 1]
        return xa + f * (xb - xa), ya + f * (yb - ya)

    def velocity(self, t: float) -> tuple[float, float]:
        if not self.present(t):
            return 0.0, 0.0
        i, _ = self._leg(t)
        (xa, ya), (xb, yb) = self._pts[i], self._pts[i + 1]
        k = self._speed / (self._s[i + 1] - self._s[i])
        return k * (xb - xa), k * (yb - ya)


def make_motion(spec: DynamicObstacleSpec, local_verts: np.ndarray, local_segs: np.ndarray,
                env: Environment, rng: np.random.Generator) -> Motion:
    """Return the motion model of one moving obstacle (spec validated beforehand)."""
    kind = spec.motion.kind
    if kind == 'bounce':
        return BounceMotion(spec, local_verts, local_segs, env)
    if kind == 'random_walk':
        return RandomWalkMotion(spec, local_verts, local_segs, env, rng)
    if kind == 'patrol':
        return PatrolMotion(spec)
    if kind == 'keyframes':
        return KeyframeMotion(spec)
    if kind == 'transit':
        return TransitMotion(spec)
    if kind == 'social':
        raise ValueError('a social motion belongs to the crowd (sim_world.crowd), not alone')
    return StaticMotion(spec.x, spec.y)
