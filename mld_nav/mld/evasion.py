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
Evasive manoeuvres and the stopping shield (our addition: the paper has neither).

The paper's flowchart (Fig. 6) ends in "failure" when no admissible position exists, and a robot
without reverse that stops there can still be run into. Two layers close that gap, both on the
robot's real dynamics (the (v, omega) arcs it drives under its acceleration limits, eqs. 1-3)
rather than on the straight candidate steps of eq. 14:

- `evasive_command`: when no candidate is admissible and a moving obstacle is predicted to reach
  the robot where it stands, roll out a fan of (v, omega) commands over `evade_horizon` and take
  the one whose first predicted contact (with a moving obstacle's predicted disc, or a static
  point) comes latest; among those with no contact, the widest berth, then goal progress.
- `shield`: every command, whatever layer chose it, must leave the robot able to stop without
  its square footprint touching a static scan point (one period of the command, then full
  braking with the turn held or released). A command that fails is replaced by the nearest one
  that passes, or, when none does, by the one whose stop keeps the most clearance.
"""

from __future__ import annotations

import functools
import math
from typing import NamedTuple

from mld_nav.footprint import polygon_distance
from mld_nav.mld import kernels
from mld_nav.mld.command import limit
from mld_nav.mld.geometry import clearance
from mld_nav.planner_base import RobotLimits
from mld_nav.types import Pose2D, Twist2D
import numpy as np

__all__ = ['rollout', 'rollout_from', 'square_distance', 'StaticContact', 'Evasion',
           'evasive_command', 'held_contact', 'shield']


DISC_MARGIN = 0.01  # [m] clearance of the circumscribed disc the layers keep (free to turn)
SQUARE_FLOOR = 0.02  # [m] footprint clearance kept inside the margin (twice the range noise)
SQUARE_MIN = 0.01  # [m] ... and never less, whatever the (noisy) clearance now


def rollout(pose: Pose2D, ref: Twist2D, v_target: np.ndarray, w_target: np.ndarray,
            lim: RobotLimits, dt: float, steps: int) -> np.ndarray:
    """
    Return the poses (s, steps, 3) [m, m, rad] after 1..steps periods of `dt` [s].

    For each target command, the velocity ramping from `ref` at the acceleration limits (as the
    base does).
    """
    s = v_target.size
    start = np.tile([pose.x, pose.y, pose.theta], (s, 1))
    return rollout_from(start, np.full(s, ref.v), np.full(s, ref.omega), v_target, w_target,
                        lim, dt, steps)[0]


def rollout_from(start: np.ndarray, v0: np.ndarray, w0: np.ndarray, v_target: np.ndarray,
                 w_target: np.ndarray, lim: RobotLimits, dt: float, steps: int):
    """`rollout` from a start pose (s, 3) and velocity (s,) per command; also the final v, w."""
    vt = np.clip(v_target, lim.min_v, lim.max_v)
    wt = np.clip(w_target, -lim.max_omega, lim.max_omega)
    return kernels.rollout(np.ascontiguousarray(start, dtype=float), v0.astype(float),
                           w0.astype(float), vt.astype(float), wt.astype(float),
                           lim.acc_v * dt, lim.acc_omega * dt, dt, steps)


def square_distance(local: np.ndarray, half: float) -> np.ndarray:
    """
    Return the signed distance [m] from points to the square footprint.

    Points in the robot frame (..., 2), half side `half`: positive outside, minus the depth inside.
    """
    ax, ay = np.abs(local[..., 0]) - half, np.abs(local[..., 1]) - half
    outside = np.hypot(np.maximum(ax, 0.0), np.maximum(ay, 0.0))
    return np.where((ax < 0.0) & (ay < 0.0), np.maximum(ax, ay), outside)


class StaticContact:
    """
    Footprint distance to static scan points, for many poses at once.

    The paper's square, or the robot's circle or polygon (RobotLimits), measured about the
    footprint's disc centre.
    """

    def __init__(self, points: np.ndarray, lim: RobotLimits):
        self.points = np.ascontiguousarray(points, dtype=float)
        self.half = float(0.5 * lim.footprint_side)
        self.circ = float(lim.radius)  # about base_link: all the robot can reach turning
        self.shape = lim.shape
        self._disc = self.circ  # the disc of the clearance query, about its centre
        if self.shape != 'square':
            self._init_shape(lim)

    def _init_shape(self, lim: RobotLimits) -> None:
        """Set up a circle (no vertices) or a polygon about its disc centre `offset`."""
        cx, cy = lim.disc_centre
        self.offset = (cx, cy) if (cx, cy) != (0.0, 0.0) else None
        self._disc = float(lim.disc_radius)
        if self.shape == 'circle':
            self._verts, self._inner = np.zeros((0, 2)), self._disc
            return
        self._verts = np.ascontiguousarray(np.subtract(lim.polygon, (cx, cy)), dtype=float)
        inner = -float(polygon_distance(np.zeros(2), self._verts))
        self._inner = max(inner, 0.0)  # the disc about the centre inside the polygon

    def _query(self, poses: np.ndarray, cap: float):
        """
        Return per pose the distance [m] to the nearest point and the footprint's clearance.

        Per pose (..., 3): distance [m] to the nearest point (inf beyond circ + cap) and the
        footprint's clearance (<= cap): the nearest point bounds it, d - circ <= clearance <= d -
        half, and the exact square is measured where that does not decide. For a circle or a
        polygon, distances are from the footprint's disc centre.
        """
        flat = np.ascontiguousarray(poses.reshape(-1, 3), dtype=float)
        if self.shape == 'square':
            d, clear = kernels.footprint_clearance(self.points, flat, self.half, self.circ,
                                                   float(cap))
        else:
            if self.offset is not None:
                flat = flat.copy()
                c, s = np.cos(flat[:, 2]), np.sin(flat[:, 2])
                flat[:, 0] += self.offset[0] * c - self.offset[1] * s
                flat[:, 1] += self.offset[0] * s + self.offset[1] * c
            d, clear = kernels.shape_clearance(self.points, flat, self._verts, self._inner,
                                               self._disc, float(cap))
        return d.reshape(poses.shape[:-1]), clear.reshape(poses.shape[:-1])

    def clearance(self, poses: np.ndarray, cap: float):
        """Distance [m] from the footprint at each pose (..., 3) to the nearest point, <= cap."""
        return self._query(poses, cap)[1]

    def now(self, pose: Pose2D) -> float:
        """Footprint clearance [m] at `pose` (capped at 1 m)."""
        return float(self.clearance(np.array([[pose.x, pose.y, pose.theta]]), 1.0)[0])

    def needs(self, pose: Pose2D, margin: float) -> tuple[float, float, float]:
        """
        Return what `safe` asks of a pose, seen from where the robot is.

        (square clearance, disc clearance, query cap) [m]. The square keeps `margin` and the
        circumscribed disc DISC_MARGIN (so the robot can still turn in place). Where the disc is
        already closer than that now, it must not get closer; where the square is, it keeps
        SQUARE_FLOOR (closer still, it must not get closer, and never below SQUARE_MIN).

        "Never closer than now" for the square too froze robots that had stopped a few
        millimetres inside the margin with a wall ahead: turning in place swings a corner
        closer, so every command but a stop failed, for good (7 of the 8 stuck runs of the
        paper protocol). And "now" is a noisy measurement, the nearest of many scan points
        (biased low, about 1 cm of noise): a bound reset to it every scan can walk the robot
        into a wall by the noise alone, hence the fixed SQUARE_MIN under it.
        """
        cap = max(margin, DISC_MARGIN) + 0.01
        if self.points.shape[0] == 0:
            return margin, DISC_MARGIN, cap
        d, square = self._query(np.array([[pose.x, pose.y, pose.theta]]), cap)
        disc = min(float(d[0]) - self._disc, cap)
        if self.shape == 'polygon':  # its enclosing disc is no footprint: no turn-free rule
            disc = -math.inf
        now = float(square[0])
        square_need = margin if now >= margin else max(min(now, SQUARE_FLOOR), SQUARE_MIN)
        return square_need, min(DISC_MARGIN, disc), cap

    def safe(self, poses: np.ndarray, needs: tuple[float, float, float]) -> np.ndarray:
        """Poses (..., 3) that meet `needs` (from `needs`)."""
        square, disc, cap = needs
        if self.points.shape[0] == 0:
            return np.ones(poses.shape[:-1], dtype=bool)
        d, clear = self._query(poses, cap)
        return (clear >= square) & (np.minimum(d - self._disc, cap) >= disc)


class Evasion(NamedTuple):
    """What `evasive_command` found."""

    cmd: Twist2D  # the first step of the best manoeuvre
    ttc: float  # [s] its first predicted contact (inf: none within the horizon)
    threatened: bool  # stopping where it stands lets a moving obstacle too near
    preferred_ttc: float  # [s] the `preferred` command's first contact with a moving obstacle


def evasive_command(pose: Pose2D, ref: Twist2D, lim: RobotLimits, contact: StaticContact,
                    future: np.ndarray, radius: np.ndarray, times: np.ndarray,
                    goal: np.ndarray, horizon: float, margin: float, levels: tuple[int, int],
                    preferred: Twist2D | None = None,
                    threat_margin: float | None = None) -> Evasion:
    """
    Return the (v, omega) of the fan whose first predicted contact comes latest.

    `future` (m, K, 2) and `radius` (m,) are the moving obstacles' predicted centres at `times`
    and their radii plus the robot's; `margin` [m] is the clearance that counts as contact.
    `preferred`, when given, is rolled out too (held over the horizon) and scored alike.
    The robot is `threatened` when stopping where it stands would let a moving obstacle come
    within `threat_margin` [m] (default, and at least, `margin`).
    """
    dt, steps = _horizon(times, horizon)
    v_t, w_t = _fan(levels, lim.min_v, lim.max_v, lim.max_omega)  # the fan, then: stop
    stop = v_t.size - 1
    if preferred is not None:  # then: the preferred one
        v_t, w_t = np.append(v_t, preferred.v), np.append(w_t, preferred.omega)
    poses = rollout(pose, ref, v_t, w_t, lim, dt, steps)
    wall = ~contact.safe(poses, contact.needs(pose, margin))
    first, first_hit, berth = _outcome(poses, future, radius, wall, margin, steps)
    progress = np.hypot(poses[:, -1, 0] - goal[0], poses[:, -1, 1] - goal[1])
    key = first * 1e3 + np.where(first == steps, 10.0 * berth - 0.1 * progress, berth)
    best = int(np.argmax(key))
    # the preferred move is judged on moving obstacles only (static ones are the shield's)
    preferred_ttc = _seconds(times, first_hit[-1], steps) if preferred is not None else math.inf
    threat = margin if threat_margin is None else max(threat_margin, margin)
    return Evasion(limit(float(v_t[best]), float(w_t[best]), lim, ref),
                   _seconds(times, first[best], steps), bool(berth[stop] < threat),
                   preferred_ttc)


def held_contact(pose: Pose2D, ref: Twist2D, lim: RobotLimits, cmd: Twist2D,
                 future: np.ndarray, radius: np.ndarray, times: np.ndarray, horizon: float,
                 margin: float) -> float:
    """
    Return the first predicted contact [s] of `cmd` with a moving obstacle (inf: none).

    `cmd` held over the horizon: `evasive_command`'s `preferred_ttc` for it, without rolling out
    the whole fan.
    """
    dt, steps = _horizon(times, horizon)
    poses = rollout(pose, ref, np.array([cmd.v]), np.array([cmd.omega]), lim, dt, steps)
    no_wall = np.zeros((1, steps), dtype=np.bool_)
    return _seconds(times, _outcome(poses, future, radius, no_wall, margin, steps)[1][0], steps)


def _horizon(times: np.ndarray, horizon: float) -> tuple[float, int]:
    """Return the rollouts' period [s] (the prediction step) and their steps over `horizon`."""
    dt = float(times[0])
    return dt, max(1, min(times.size, int(round(horizon / dt))))


def _outcome(poses, future, radius, wall, margin: float, steps: int):
    """kernels.fan_outcome over the first `steps` predicted times."""
    return kernels.fan_outcome(poses, np.ascontiguousarray(future[:, :steps], dtype=float),
                               radius.astype(float), wall, float(margin))


def _seconds(times: np.ndarray, step, steps: int) -> float:
    """[s] The predicted time of contact step `step` (inf: `steps`, no contact)."""
    return float(times[step]) if step < steps else math.inf


@functools.lru_cache(maxsize=8)
def _fan(levels: tuple[int, int], min_v: float, max_v: float, max_omega: float):
    """
    Return the fan's target (v, omega).

    Speeds 0 .. max_v (and full reverse, min_v, on a base that has it) x yaw rates -max .. max,
    then a stop.
    """
    nv, nw = levels
    speeds = np.linspace(0.0, max_v, nv)
    if min_v < 0.0:  # backing away is an escape a robot pinned against a wall may still have
        speeds = np.append(min_v, speeds)
    v_t, w_t = np.meshgrid(speeds, np.linspace(-max_omega, max_omega, nw), indexing='ij')
    out = np.append(v_t.ravel(), 0.0), np.append(w_t.ravel(), 0.0)
    for a in out:
        a.flags.writeable = False
    return out


def shield(cmd: Twist2D, pose: Pose2D, ref: Twist2D, lim: RobotLimits,
           contact: StaticContact, margin: float) -> tuple[Twist2D, bool]:
    """
    Return (command, whether it was replaced): `cmd` if the robot can still stop after it.

    The robot must stop clear of static points after `cmd`; else the nearest command that can, or,
    when none can, the one whose stop keeps the most clearance (not the hardest brake, which
    releases the turn).
    """
    cmd = limit(cmd.v, cmd.omega, lim, ref)  # what the base will do with it
    speed = max(abs(cmd.v), abs(ref.v))
    reach = speed * lim.control_period + speed * speed / (2.0 * max(lim.acc_v, 1e-9))
    if clearance(contact.points, np.array([pose.x, pose.y])) - contact.circ > (
            reach + margin + 0.05):
        return cmd, False  # nothing within the distance it could still travel
    needs = contact.needs(pose, margin)  # (no points: returned above, clearance is inf)
    if _stoppable(_stops(np.array([cmd.v]), np.array([cmd.omega]), pose, ref, lim), contact,
                  needs)[0]:
        return cmd, False
    dt = lim.control_period
    v = np.linspace(max(ref.v - lim.acc_v * dt, lim.min_v),
                    min(ref.v + lim.acc_v * dt, lim.max_v), 7)
    w = np.linspace(max(ref.omega - lim.acc_omega * dt, -lim.max_omega),
                    min(ref.omega + lim.acc_omega * dt, lim.max_omega), 9)
    vv, ww = (a.ravel() for a in np.meshgrid(v, w, indexing='ij'))
    stops = _stops(vv, ww, pose, ref, lim)
    ok = _stoppable(stops, contact, needs)
    if not ok.any():  # none keeps the margin: the one whose stop keeps the most clearance
        best = int(np.argmax(_stop_clearance(stops, contact)))
        return limit(float(vv[best]), float(ww[best]), lim, ref), True
    cost = np.abs(vv - cmd.v) + 0.2 * np.abs(ww - cmd.omega)
    best = int(np.argmin(np.where(ok, cost, np.inf)))
    return limit(float(vv[best]), float(ww[best]), lim, ref), True


def _stoppable(stops, contact: StaticContact,
               needs: tuple[float, float, float]) -> np.ndarray:
    """
    Tell per command whether one period of it, then a full stop, stays clear.

    Commands of `_stops`; the stop with the turn held or released.
    """
    first, after = stops
    ok = contact.safe(first, needs)
    clear = np.all(contact.safe(after, needs), axis=1)
    return ok & (clear[:ok.size] | clear[ok.size:])


def _stop_clearance(stops, contact: StaticContact) -> np.ndarray:
    """
    Return the footprint's least clearance [m] per command over a period and a stop.

    Per command (`_stops`): the least clearance over one period of it and the better of its two
    full stops (turn held or released), capped at 1 m: what the shield maximises when no command
    keeps the margin. Braking with the turn released is not always the safest stop: a robot in a
    hard turn beside an obstacle may clear it only by holding the turn.
    """
    first, after = stops
    near = contact.clearance(first, 1.0)
    stop = np.min(contact.clearance(after, 1.0), axis=1)
    return np.minimum(near, np.maximum(stop[:near.size], stop[near.size:]))


def _stops(v: np.ndarray, w: np.ndarray, pose: Pose2D, ref: Twist2D, lim: RobotLimits):
    """
    Return the poses after one period of each command (s, 3), and of the stops after.

    The full stops that follow (2 s, steps, 3): first with the turn held, then with it released.
    """
    dt = lim.control_period
    start = np.tile([pose.x, pose.y, pose.theta], (v.size, 1))
    first, v1, w1 = rollout_from(start, np.full(v.size, ref.v), np.full(v.size, ref.omega),
                                 v, w, lim, dt, 1)
    steps = max(1, int(math.ceil(float(np.max(np.abs(v1))) / max(lim.acc_v * dt, 1e-9))) + 1)
    two = np.concatenate((first[:, 0], first[:, 0]))
    after = rollout_from(two, np.concatenate((v1, v1)), np.concatenate((w1, w1)),
                         np.zeros(two.shape[0]), np.concatenate((w1, np.zeros_like(w1))),
                         lim, dt, steps)[0]
    return first[:, 0], after
