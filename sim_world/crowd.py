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
A crowd of pedestrians (moving obstacles of kind 'social'), moved by a social force model.

Each pedestrian a is a disc of radius r_a at x_a with velocity v_a, walking through its
waypoints at its preferred speed v0_a. Its acceleration (force per unit mass) is

    dv_a/dt = (v0_a e_a - v_a) / tau                     driving (Helbing & Molnar 1995)
            + sum_b [w(e_a, f_ab) f_ab + s_ab + c_ab]    the other pedestrians and the robot
            + sum_W [f_aW + s_aW + c_aW]                 walls and static obstacles

- e_a: the unit vector to its current waypoint.
- f_ab = -grad_a V0 exp(-max(b_ab - r_ab, 0) / sigma): HM95's elliptical repulsion, with
  2 b_ab = sqrt((|d| + |d - v_b dt|)^2 - |v_b dt|^2), d = x_a - x_b and dt the anticipation
  (the ellipse holds the step b is about to take). HM95 treats pedestrians as points; here
  the potential is measured from the body surfaces, b_ab - r_ab with r_ab = r_a + r_b, as
  HFV 2000 measures its forces, so a large body (the robot) is given room in proportion,
  and it saturates at V0 where b_ab < r_ab (bodies about to touch: the contact rule acts).
- w: HM95's field of view: 1 when b is within view_angle of e_a, else out_of_view (c).
- c_ab = g [k n_ab + kappa ((v_b - v_a) . t_ab) t_ab], g = max(r_ab - |d|, 0), n_ab = d / |d|,
  t_ab = n_ab turned +90 deg: HFV 2000's body compression and sliding friction.
- f_aW = A exp((r_a - d_aW) / B) n_aW and c_aW (its compression and friction, as c_ab with
  v_b = 0): HFV 2000's wall term, d_aW the distance to the nearest point of each boundary
  ring (so a round pillar cut into 64 edges pushes as one surface), n_aW the unit vector
  from that point to the pedestrian.
- s_ab, s_aW: a sidestep, this model's addition (not the papers'). In an exactly head-on
  encounter every term above is collinear with the walk (and the elliptical gradient even
  vanishes on b's own path), so two pedestrians, or one and a standing robot, would stop face
  to face. An agent or wall closing in pushes to the right of the line towards it, with
  |s_ab| = side_bias max(cos, 0) V0 / sigma exp(-max(b_ab - r_ab, 0) / sigma), cos the cosine
  of the angle between v_b - v_a and d, and A exp(-max(r_a - d_aW, 0) / B) for walls. Two
  pedestrians meeting head-on both keep right and pass; one walking at a wall follows it to
  its right. It breaks every symmetry without a random draw.

Agents farther than agent_cutoff beyond the ellipse (a force below V0 / sigma exp(-cutoff /
sigma), 0.009 m/s^2) and walls farther than wall_cutoff from a body (0.014 m/s^2) are left
out. Speeds are limited to max_speed_factor v0 (HM95's maximal speed). The equations are
integrated by semi-implicit Euler (v += h dv/dt, limit |v|, x += h v) in sub-steps h <= dt,
every pedestrian at once (NumPy arrays; vectors are complex numbers x + iy).

Contact rule, which keeps bodies apart whatever the forces do: a pedestrian is never moved
into a wall or static obstacle, nor into the robot: a sub-step's step that would leave its
clearance below min(0, the clearance without the step) loses its part into that surface (it
slides along it), or is cancelled. Then pedestrian pairs: both of a pair whose gap the steps
would leave below min(0, its gap before) stay put, repeated until no pair fails. Starting
clear (entries are), bodies therefore never overlap a wall or each other, and never overlap
the robot unless the robot drives into them (the robot's collision). The compression and
friction terms act only where a body is already pressed in (the robot drove into it), and
push it out.

Life of a member: absent before `start_time`; enters at its start (x, y) at the first knot
>= start_time where no other pedestrian's body nor the robot's overlaps its own (else it
waits, absent, and tries again at every knot), walking at v0 towards its first waypoint; a
waypoint is reached within arrival_radius of it; after the last one it is absent for good
(it left the arena), or, with `loop`, walks back to its start and round again.

Constants (SocialForceParams): HM95 (D. Helbing, P. Molnar, Social force model for pedestrian
dynamics, Phys. Rev. E 51, 4282, 1995): tau = 0.5 s, V0 = 2.1 m^2/s^2, sigma = 0.3 m,
anticipation 2 s, a 200 deg field of view, c = 0.5, maximal speed 1.3 v0. HFV 2000
(D. Helbing, I. Farkas, T. Vicsek, Simulating dynamical features of escape panic, Nature
407, 487, 2000): A = 2000 N, B = 0.08 m, k = 1.2e5 kg/s^2, kappa = 2.4e5 kg/(m s), for a
mass of 80 kg (used per unit mass).
"""

from __future__ import annotations

import bisect
from dataclasses import dataclass, fields
import math
from typing import Sequence

import numpy as np
import shapely
from sim_world.crowd_forces import (agent_forces, near_pairs, revert_overlaps, Segments,
                                    slide_or_stop, wall_forces)
from sim_world.motion import ABSENT_XY
from sim_world.spec import DynamicObstacleSpec

__all__ = ['SocialForceParams', 'Crowd']

_WAITING, _PRESENT, _GONE = 0, 1, 2
_ROUNDING = 1e-9  # relative margin of speed_bound over the clamp (rounding of x += h v)
VERLET_MARGIN = 0.5  # [m] segments are looked up this far beyond reach, for several steps


@dataclass(frozen=True)
class SocialForceParams:
    """The social force model's constants (see the `sim_world.crowd` docstring)."""

    dt: float = 0.05  # [s] longest integration sub-step
    tau: float = 0.5  # [s] relaxation time of the driving term (HM95)
    max_speed_factor: float = 1.3  # speed limit / preferred speed (HM95)
    agent_strength: float = 2.1  # [m^2/s^2] V0 of the elliptical repulsion (HM95)
    agent_range: float = 0.3  # [m] sigma of the elliptical repulsion (HM95)
    anticipation: float = 2.0  # [s] dt of the ellipse: the step b is about to take (HM95)
    view_angle: float = math.radians(100.0)  # [rad] phi, half of the 200 deg field of view (HM95)
    out_of_view: float = 0.5  # weight c of an agent outside the field of view (HM95)
    wall_strength: float = 25.0  # [m/s^2] A / m = 2000 N / 80 kg (HFV 2000)
    wall_range: float = 0.08  # [m] B (HFV 2000)
    body_stiffness: float = 1500.0  # [1/s^2] k / m = 1.2e5 kg/s^2 / 80 kg (HFV 2000)
    friction: float = 3000.0  # [1/(m s)] kappa / m = 2.4e5 kg/(m s) / 80 kg (HFV 2000)
    side_bias: float = 0.3  # sidestep per unit of repulsion (this model's addition)
    arrival_radius: float = 0.3  # [m] a waypoint is reached this near its centre
    agent_cutoff: float = 2.0  # [m] agents farther beyond the ellipse are not looked at
    wall_cutoff: float = 0.6  # [m] walls farther than this from a body are not looked at

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if not (isinstance(value, (int, float)) and math.isfinite(value)):
                raise ValueError(f'SocialForceParams.{f.name}: must be finite, got {value!r}')
            positive = ('dt', 'tau', 'agent_range', 'wall_range')
            if value < 0.0 or (value == 0.0 and f.name in positive):
                raise ValueError(f'SocialForceParams.{f.name}: must be > 0, got {value!r}')


class Crowd:
    """
    The pedestrians of one world, advanced together (see the module docstring).

    `members` are specs of motion kind 'social', `radii` their body radii [m], and
    `static_segments` (m, 4) the walls' and static obstacles' edges (x0, y0, x1, y1) [m].
    The robot, when given (centre [m], radius [m]), is taken into account by entries at t = 0.
    """

    def __init__(self, members: Sequence[DynamicObstacleSpec], radii: Sequence[float],
                 static_segments: np.ndarray, params: SocialForceParams = SocialForceParams(),
                 robot_xy: tuple[float, float] | None = None, robot_radius: float = 0.0) -> None:
        self.params = params
        self.n = n = len(members)
        self._r = _check_radii(radii, n)
        segs, groups, self._tree = _segments(static_segments)
        self._all_segs = Segments.of(segs, groups) if self._tree is not None else None
        self._near, self._near_z = None, None  # the last STRtree query (see _candidates)
        self._reach_cache = (None, None)  # (members and robot radius, their radius sums)
        routes = [_route(m, k) for k, m in enumerate(members)]
        self._v0 = np.array([float(m.motion.speed) for m in members]).reshape(n)
        self._vmax = self._v0 * params.max_speed_factor
        self.speed_bound = self._vmax * (1.0 + _ROUNDING)
        self._start = np.array([complex(m.x, m.y) for m in members], dtype=complex).reshape(n)
        self._start_t = np.array([float(m.motion.start_time) for m in members]).reshape(n)
        self._loop = np.array([bool(m.motion.loop) for m in members], dtype=bool).reshape(n)
        self._route_len = np.array([len(r) for r in routes], dtype=np.int64).reshape(n)
        self._route_at = np.concatenate([[0], np.cumsum(self._route_len)[:-1]]).astype(np.int64)
        self._route = np.concatenate(routes) if routes else np.zeros(0, dtype=complex)
        self._wp = np.zeros(n, dtype=np.int64)  # index of the waypoint walked to
        self._state = np.full(n, _WAITING)
        self._t_in, self._t_out = np.full(n, np.inf), np.full(n, np.inf)
        self._z, self._w = self._start.copy(), np.zeros(n, dtype=complex)  # x + iy, vx + i vy
        self._t, self._next_start = 0.0, 0.0  # [s] no member waits to enter before _next_start
        robot = None if robot_xy is None else (
            _point(robot_xy, 'robot_xy'), _radius(robot_radius))
        self._enter(0.0, robot)
        self._ts, self._zs, self._ws = [0.0], self._z[None].copy(), np.zeros((0, n), complex)

    # ---------------------------------------------------------------- queries
    @property
    def knot_times(self) -> tuple[float, ...]:
        """Return the times [s] of the last advance's sub-step knots, t0 first and t1 last."""
        return tuple(self._ts)

    def present(self, k: int, t: float) -> bool:
        """Return True while member k is in the arena at time t [s]."""
        return bool(self._t_in[k] <= t < self._t_out[k])

    def position(self, k: int, t: float) -> tuple[float, float]:
        """Position [m] of member k at t [s]: linear between knots; ABSENT_XY when absent."""
        if not self.present(k, t):
            return ABSENT_XY
        ts, zs = self._ts, self._zs
        if t >= ts[-1]:
            z = zs[-1, k]
            return float(z.real), float(z.imag)
        i = min(max(bisect.bisect_right(ts, t) - 1, 0), len(ts) - 2)
        f = max((t - ts[i]) / (ts[i + 1] - ts[i]), 0.0)
        za, zb = complex(zs[i, k]), complex(zs[i + 1, k])
        return za.real + f * (zb.real - za.real), za.imag + f * (zb.imag - za.imag)

    def positions(self, t: float) -> np.ndarray:
        """(n, 2) positions [m] of every member at t [s] (ABSENT_XY rows for the absent)."""
        return np.array([self.position(k, t) for k in range(self.n)]).reshape(self.n, 2)

    def velocity(self, k: int, t: float) -> tuple[float, float]:
        """Velocity [m/s] of member k at t [s], constant between knots; (0, 0) when absent."""
        if not self.present(k, t):
            return 0.0, 0.0
        i = bisect.bisect_right(self._ts, t) - 1
        w = self._ws[i, k] if 0 <= i < self._ws.shape[0] else self._w[k]
        return float(w.real), float(w.imag)

    # ---------------------------------------------------------------- stepping
    def advance(self, t0: float, t1: float, robot_xy: tuple[float, float],
                robot_velocity: tuple[float, float], robot_radius: float) -> None:
        """
        Move every member from t0 to t1 [s] in sub-steps <= params.dt.

        The robot is a disc of robot_radius [m] at robot_xy [m] at t0, moving at
        robot_velocity [m/s] over the interval. t0 must be the previous call's t1 (0 first).
        """
        t0, t1 = float(t0), float(t1)
        if not (math.isfinite(t0) and math.isfinite(t1) and t1 > t0):
            raise ValueError(f'Crowd.advance: needs finite t0 < t1, got {t0!r}, {t1!r}')
        if abs(t0 - self._t) > 1e-9 * max(1.0, abs(self._t)):
            raise ValueError(f'Crowd.advance: t0 = {t0!r} is not the last t1 = {self._t!r}')
        rz, rw = _point(robot_xy, 'robot_xy'), _point(robot_velocity, 'robot_velocity')
        rr = _radius(robot_radius)
        knots = self._knots(t0, t1)
        segs = self._candidates(t1 - t0)
        zs, ws = [self._z.copy()], []
        for ta, tb in zip(knots[:-1], knots[1:]):
            robot_b = rz + rw * (tb - t0)
            self._substep(tb - ta, tb, (rz + rw * (ta - t0), robot_b, rw, rr), segs)
            ws.append(self._w.copy())
            self._enter(tb, (robot_b, rr))
            zs.append(self._z.copy())
        self._t = t1
        self._ts, self._zs, self._ws = knots, np.array(zs), np.array(ws)

    def _knots(self, t0: float, t1: float) -> list[float]:
        """Sub-step ends: an even grid of steps <= dt, and the start times inside it."""
        m = max(int(math.ceil((t1 - t0) / self.params.dt - 1e-9)), 1)
        grid = [t0] + [t0 + (t1 - t0) * k / m for k in range(1, m)] + [t1]
        if self._next_start >= t1:
            return grid
        due = self._start_t[(self._state == _WAITING) & (self._start_t > t0)
                            & (self._start_t < t1)]
        return sorted(set(grid) | set(due.tolist()))

    def _candidates(self, span: float) -> Segments:
        """
        Pairs (member, segment) that can matter over the next `span` seconds.

        An STRtree query with a margin of VERLET_MARGIN beyond reach, redone only when a
        member may have moved past that margin.
        """
        live = np.flatnonzero(self._state != _GONE)
        if self._all_segs is None or live.size == 0:
            return Segments.of(np.zeros((0, 4)), np.zeros(0, dtype=np.int64))
        travel = self._vmax[live] * span
        if self._near is None or (np.abs(self._z[live] - self._near_z[live]) + travel
                                  > VERLET_MARGIN).any():
            half = self._r[live] + self.params.wall_cutoff + VERLET_MARGIN
            x, y = self._z[live].real, self._z[live].imag
            found = self._tree.query(shapely.box(x - half, y - half, x + half, y + half))
            order = np.lexsort((found[1], found[0]))
            self._near = self._all_segs.pairs(live[found[0, order]], found[1, order])
            self._near_z = self._z.copy()
        return self._near

    def _substep(self, h: float, tb: float, robot: tuple, segs: Segments) -> None:
        """One semi-implicit Euler step of length h [s] of the present members, to time tb."""
        idx = np.flatnonzero(self._state == _PRESENT)
        if idx.size == 0:
            return
        robot_a, robot_b, rw, rr = robot
        p, a = self.params, idx.size
        z, w, r = self._z[idx], self._w[idx], self._r[idx]
        e = _unit(self._target(idx) - z)
        sz, sw = np.empty(a + 1, dtype=complex), np.empty(a + 1, dtype=complex)
        sz[:a], sz[a], sw[:a], sw[a] = z, robot_a, w, rw
        reach = self._reach(idx, rr)
        i, j, dz, gap = near_pairs(z, sz, sw, reach, p.agent_cutoff, p.anticipation)
        acc = (self._v0[idx] * e - w) / p.tau + agent_forces(i, j, dz, reach[i, j], w, sw, e, p)
        if a < self.n:  # the pairs of the present members, numbered as in idx
            local = np.full(self.n, -1)
            local[idx] = np.arange(a)
            keep = local[segs.rows] >= 0
            segs = segs.pairs(local[segs.rows[keep]], keep)
        wall_acc, clearance = wall_forces(z, w, r, segs, p)
        w = w + h * (acc + wall_acc)
        w *= np.minimum(self._vmax[idx] / np.maximum(np.abs(w), 1e-300), 1.0)  # |w| <= vmax
        step = slide_or_stop(z, w * h, r, segs, clearance, robot_b, rr)
        step[revert_overlaps(z, step, r, *_pedestrian_pairs(z, r, i, j, gap, step, p))] = 0.0
        changed = step != w * h  # a slid or cancelled step is the sub-step's velocity
        w[changed] = step[changed] / h
        self._z[idx], self._w[idx] = z + step, w
        self._progress(idx, tb)

    def _reach(self, idx: np.ndarray, rr: float) -> np.ndarray:
        """Return (a, a + 1) sums of body radii [m]: members idx with them and with the robot."""
        key = (idx.tobytes(), rr)
        if self._reach_cache[0] != key:
            r = self._r[idx]
            self._reach_cache = (key, r[:, None] + np.append(r, rr)[None, :])
        return self._reach_cache[1]

    def _target(self, idx: np.ndarray) -> np.ndarray:
        return self._route[self._route_at[idx] + self._wp[idx]]

    def _progress(self, idx: np.ndarray, tb: float) -> None:
        """Members at their waypoint walk to the next; at their last, they leave (or loop)."""
        k = idx[np.abs(self._target(idx) - self._z[idx]) <= self.params.arrival_radius]
        if k.size == 0:
            return
        last = self._wp[k] == self._route_len[k] - 1
        leave = k[last & ~self._loop[k]]
        self._state[leave], self._t_out[leave], self._w[leave] = _GONE, tb, 0.0
        on = k[~last | self._loop[k]]
        self._wp[on] = (self._wp[on] + 1) % self._route_len[on]

    def _enter(self, t: float, robot) -> None:
        """Members due by t whose start is free enter at t, in index order."""
        if t < self._next_start:
            return
        due = np.flatnonzero((self._state == _WAITING) & (self._start_t <= t))
        for k in due.tolist():
            there = np.flatnonzero(self._state == _PRESENT)
            gap = np.abs(self._z[there] - self._start[k]) - self._r[there] - self._r[k]
            if there.size and gap.min() < 0.0:
                continue
            if robot is not None and abs(self._start[k] - robot[0]) < self._r[k] + robot[1]:
                continue
            self._state[k], self._t_in[k] = _PRESENT, t
            self._z[k] = self._start[k]
            self._w[k] = self._v0[k] * _unit(self._target(np.array([k])) - self._z[k])[0]
        waiting = self._start_t[self._state == _WAITING]
        self._next_start = float(waiting.min()) if waiting.size else math.inf


def _pedestrian_pairs(z: np.ndarray, r: np.ndarray, i: np.ndarray, j: np.ndarray,
                      gap: np.ndarray, step: np.ndarray, p: SocialForceParams) -> tuple:
    """Pedestrian pairs i < j holding every pair nearer than its steps, and their gaps [m]."""
    a = z.size
    if 2.0 * float(np.abs(step).max(initial=0.0)) < p.agent_cutoff:
        keep = (j < a) & (i < j)  # the near pairs hold them all
        return i[keep], j[keep], gap[keep]
    ii, jj = np.triu_indices(a, 1)
    return ii, jj, np.abs(z[ii] - z[jj]) - r[ii] - r[jj]


def _unit(d: np.ndarray) -> np.ndarray:
    """Scale d (k,) to length 1 (shorter than 1e-12 m: nearly zero, zeros stay zero)."""
    return d / np.maximum(np.abs(d), 1e-12)


def _point(xy, what: str) -> complex:
    p = np.asarray(xy, dtype=np.float64).reshape(-1)
    if p.shape != (2,) or not np.all(np.isfinite(p)):
        raise ValueError(f'Crowd: {what} must be two finite numbers, got {xy!r}')
    return complex(p[0], p[1])


def _radius(value) -> float:
    value = float(value)
    if not (math.isfinite(value) and value >= 0.0):
        raise ValueError(f'Crowd: robot_radius must be finite and >= 0, got {value!r}')
    return value


def _check_radii(radii, n: int) -> np.ndarray:
    r = np.asarray(radii, dtype=np.float64).reshape(-1)
    if r.shape != (n,):
        raise ValueError(f'Crowd: radii must hold one radius per member ({n}), got {r.size}')
    if not np.all(np.isfinite(r) & (r > 0.0)):
        raise ValueError(f'Crowd: radii must be finite and > 0, got {r.tolist()}')
    return r


def _segments(static_segments) -> tuple[np.ndarray, np.ndarray, shapely.STRtree | None]:
    """Return the segments, their ring numbers (a ring is a chain) and an STRtree of them."""
    segs = np.asarray(static_segments, dtype=np.float64)
    segs = segs.reshape(0, 4) if segs.size == 0 else segs
    if segs.ndim != 2 or segs.shape[1] != 4 or not np.all(np.isfinite(segs)):
        raise ValueError(f'Crowd: static_segments must be a finite (m, 4) array, got shape '
                         f'{segs.shape}')
    if segs.shape[0] == 0:
        return segs, np.zeros(0, dtype=np.int64), None
    chained = np.all(segs[1:, :2] == segs[:-1, 2:], axis=1)
    groups = np.concatenate([[0], np.cumsum(~chained)]).astype(np.int64)
    x, y = segs[:, 0::2], segs[:, 1::2]
    boxes = shapely.box(x.min(axis=1), y.min(axis=1), x.max(axis=1), y.max(axis=1))
    return np.ascontiguousarray(segs), groups, shapely.STRtree(boxes)


def _route(spec: DynamicObstacleSpec, k: int) -> np.ndarray:
    """Return the points x + iy member k walks to in order: its waypoints (and start if loop)."""
    m = spec.motion
    where = f'Crowd: member {k}' + (f' ({spec.name})' if spec.name else '')
    if m.kind != 'social':
        raise ValueError(f"{where}: motion kind must be 'social', got {m.kind!r}")
    pts = np.asarray(m.waypoints, dtype=np.float64).reshape(-1, 2) if len(m.waypoints) else (
        np.zeros((0, 2)))
    values = (spec.x, spec.y, m.speed, m.start_time)
    if pts.shape[0] == 0 or not np.all(np.isfinite(pts)) or not all(
            isinstance(v, (int, float)) and math.isfinite(v) for v in values):
        raise ValueError(f'{where}: needs >= 1 finite waypoint and finite x, y, speed, '
                         f'start_time')
    if m.speed < 0.0 or m.start_time < 0.0:
        raise ValueError(f'{where}: speed and start_time must be >= 0, got {m.speed}, '
                         f'{m.start_time}')
    if m.loop:
        pts = np.vstack([pts, [[float(spec.x), float(spec.y)]]])
    return pts[:, 0] + 1j * pts[:, 1]
