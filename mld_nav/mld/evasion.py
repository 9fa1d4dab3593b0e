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
  that passes, or by the hardest brake.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scipy.spatial import cKDTree

from mld_nav.mld.command import limit
from mld_nav.mld.geometry import clearance
from mld_nav.planner_base import RobotLimits
from mld_nav.types import Pose2D, Twist2D

__all__ = ['rollout', 'rollout_from', 'square_distance', 'StaticContact', 'Evasion',
           'evasive_command', 'shield']


DISC_MARGIN = 0.01  # [m] clearance of the circumscribed disc the layers keep (free to turn)


def rollout(pose: Pose2D, ref: Twist2D, v_target: np.ndarray, w_target: np.ndarray,
            lim: RobotLimits, dt: float, steps: int) -> np.ndarray:
    """
    Poses (s, steps, 3) [m, m, rad] after 1..steps periods of `dt` [s] for each target command,
    the velocity ramping from `ref` at the acceleration limits (as the base does).
    """
    s = v_target.size
    start = np.tile([pose.x, pose.y, pose.theta], (s, 1))
    return rollout_from(start, np.full(s, ref.v), np.full(s, ref.omega), v_target, w_target,
                        lim, dt, steps)[0]


def rollout_from(start: np.ndarray, v0: np.ndarray, w0: np.ndarray, v_target: np.ndarray,
                 w_target: np.ndarray, lim: RobotLimits, dt: float, steps: int):
    """`rollout` from a start pose (s, 3) and velocity (s,) per command; also the final v, w."""
    out = np.empty((v_target.size, steps, 3))
    x, y, th = start[:, 0].copy(), start[:, 1].copy(), start[:, 2].copy()
    v, w = v0.astype(float), w0.astype(float)
    dv, dw = lim.acc_v * dt, lim.acc_omega * dt
    vt = np.clip(v_target, lim.min_v, lim.max_v)
    wt = np.clip(w_target, -lim.max_omega, lim.max_omega)
    for k in range(steps):
        v = np.clip(vt, v - dv, v + dv)
        w = np.clip(wt, w - dw, w + dw)
        mid = th + 0.5 * w * dt  # midpoint rule: exact to O(dt^3) for an arc
        x = x + v * dt * np.cos(mid)
        y = y + v * dt * np.sin(mid)
        th = th + w * dt
        out[:, k, 0], out[:, k, 1], out[:, k, 2] = x, y, th
    return out, v, w


def square_distance(local: np.ndarray, half: float) -> np.ndarray:
    """
    Signed distance [m] from points in the robot frame (..., 2) to the square footprint of
    half side `half`: positive outside, minus the depth inside.
    """
    ax, ay = np.abs(local[..., 0]) - half, np.abs(local[..., 1]) - half
    outside = np.hypot(np.maximum(ax, 0.0), np.maximum(ay, 0.0))
    return np.where((ax < 0.0) & (ay < 0.0), np.maximum(ax, ay), outside)


class StaticContact:
    """Square-footprint distance to static scan points, for many poses at once."""

    def __init__(self, points: np.ndarray, lim: RobotLimits):
        self.points = points
        self.half = 0.5 * lim.footprint_side
        self.circ = lim.radius
        self._tree = None

    @property
    def tree(self):
        """KD-tree over the points (built on first use; None without points)."""
        if self._tree is None and self.points.shape[0]:
            self._tree = cKDTree(self.points)
        return self._tree

    def _nearest(self, flat: np.ndarray, cap: float) -> np.ndarray:
        """Distance [m] from each pose (n, 3) to the nearest point (inf beyond circ + cap)."""
        return self.tree.query(flat[:, :2], k=1, distance_upper_bound=self.circ + cap)[0]

    def clearance(self, poses: np.ndarray, cap: float, d: np.ndarray | None = None):
        """
        Distance [m] from the footprint at each pose (..., 3) to the nearest point, <= cap;
        `d` may give `_nearest` of the flattened poses for this cap.
        """
        flat = poses.reshape(-1, 3)
        out = np.full(flat.shape[0], cap)
        if self.tree is None:
            return out.reshape(poses.shape[:-1])
        d = self._nearest(flat, cap) if d is None else d
        near = np.isfinite(d)
        # the nearest point bounds the footprint distance: d - circ <= distance <= d - half
        out[near] = np.minimum(d[near] - self.half, cap)
        unsure = np.flatnonzero(near & (d - self.circ < cap))
        if unsure.size:  # only these poses need the exact square
            lists = self.tree.query_ball_point(flat[unsure, :2], self.circ + cap)
            counts = np.fromiter((len(x) for x in lists), dtype=np.int64, count=unsure.size)
            idx = np.fromiter((j for x in lists for j in x), dtype=np.int64,
                              count=int(counts.sum()))
            owner = np.repeat(unsure, counts)
            rel = self.points[idx] - flat[owner, :2]
            c, s = np.cos(flat[owner, 2]), np.sin(flat[owner, 2])
            local = np.stack((rel[:, 0] * c + rel[:, 1] * s, rel[:, 1] * c - rel[:, 0] * s), 1)
            exact = np.full(flat.shape[0], cap)
            np.minimum.at(exact, owner, square_distance(local, self.half))
            out[unsure] = exact[unsure]
        return out.reshape(poses.shape[:-1])

    def now(self, pose: Pose2D) -> float:
        """Footprint clearance [m] at `pose` (capped at 1 m)."""
        return float(self.clearance(np.array([[pose.x, pose.y, pose.theta]]), 1.0)[0])

    def needs(self, pose: Pose2D, margin: float) -> tuple[float, float, float]:
        """
        What `safe` asks of a pose, seen from where the robot is: (square clearance, disc
        clearance, query cap) [m]. The square keeps `margin` and the circumscribed disc
        DISC_MARGIN (so the robot can still turn in place); where the robot is already closer
        than that now, it must not get closer.
        """
        cap = max(margin, DISC_MARGIN) + 0.01
        if self.tree is None:
            return margin, DISC_MARGIN, cap
        here = np.array([[pose.x, pose.y, pose.theta]])
        d = self._nearest(here, cap)
        square = float(self.clearance(here, cap, d)[0])
        disc = float(min(d[0] - self.circ, cap))
        return min(margin, square), min(DISC_MARGIN, disc), cap

    def safe(self, poses: np.ndarray, needs: tuple[float, float, float]) -> np.ndarray:
        """Poses (..., 3) that meet `needs` (from `needs`), with one nearest-point query."""
        square, disc, cap = needs
        if self.tree is None:
            return np.ones(poses.shape[:-1], dtype=bool)
        flat = poses.reshape(-1, 3)
        d = self._nearest(flat, cap)
        ok = (self.clearance(flat, cap, d) >= square) & (np.minimum(d - self.circ, cap) >= disc)
        return ok.reshape(poses.shape[:-1])


def _first_contact(hit: np.ndarray) -> np.ndarray:
    """Index of the first True along the last axis (its length when there is none)."""
    return np.where(hit.any(axis=-1), np.argmax(hit, axis=-1), hit.shape[-1])


class Evasion(NamedTuple):
    """What `evasive_command` found."""

    cmd: Twist2D  # the first step of the best manoeuvre
    ttc: float  # [s] its first predicted contact (inf: none within the horizon)
    threatened: bool  # stopping where it stands would meet a moving obstacle
    preferred_ttc: float  # [s] the `preferred` command's first contact with a moving obstacle


def evasive_command(pose: Pose2D, ref: Twist2D, lim: RobotLimits, contact: StaticContact,
                    future: np.ndarray, radius: np.ndarray, times: np.ndarray,
                    goal: np.ndarray, horizon: float, margin: float, levels: tuple[int, int],
                    preferred: Twist2D | None = None) -> Evasion:
    """
    The (v, omega) of the fan whose first predicted contact comes latest.

    `future` (m, K, 2) and `radius` (m,) are the moving obstacles' predicted centres at `times`
    and their radii plus the robot's; `margin` [m] is the clearance that counts as contact.
    `preferred`, when given, is rolled out too (held over the horizon) and scored alike.
    """
    dt = float(times[0])
    steps = max(1, min(times.size, int(round(horizon / dt))))
    nv, nw = levels
    v_t, w_t = np.meshgrid(np.linspace(0.0, lim.max_v, nv),
                           np.linspace(-lim.max_omega, lim.max_omega, nw), indexing='ij')
    extra = [(0.0, 0.0)] + ([(preferred.v, preferred.omega)] if preferred is not None else [])
    v_t = np.append(v_t.ravel(), [e[0] for e in extra])  # then: stop, the preferred one
    w_t = np.append(w_t.ravel(), [e[1] for e in extra])
    poses = rollout(pose, ref, v_t, w_t, lim, dt, steps)
    wall = ~contact.safe(poses, contact.needs(pose, margin))
    gap = np.full((v_t.size, steps), np.inf)
    if future.shape[0]:
        d = poses[:, None, :, :2] - future[None, :, :steps, :]
        gap = (np.hypot(d[..., 0], d[..., 1]) - radius[None, :, None]).min(axis=1)
    hit = gap < margin
    first = np.minimum(_first_contact(wall), _first_contact(hit))
    berth = np.minimum(gap.min(axis=1), 1.0)
    progress = np.hypot(poses[:, -1, 0] - goal[0], poses[:, -1, 1] - goal[1])
    key = first * 1e3 + np.where(first == steps, 10.0 * berth - 0.1 * progress, berth)
    best = int(np.argmax(key))
    seconds = np.where(first == steps, math.inf, times[np.minimum(first, steps - 1)])
    stop = nw * nv
    # the preferred move is judged on moving obstacles only (static ones are the shield's)
    meets = int(_first_contact(hit[-1]))
    preferred_ttc = float(times[meets]) if preferred is not None and meets < steps else math.inf
    return Evasion(limit(float(v_t[best]), float(w_t[best]), lim, ref), float(seconds[best]),
                   bool(_first_contact(hit[stop]) < steps), preferred_ttc)


def shield(cmd: Twist2D, pose: Pose2D, ref: Twist2D, lim: RobotLimits,
           contact: StaticContact, margin: float) -> tuple[Twist2D, bool]:
    """
    `cmd` if the robot can still stop clear of static points after it, else the nearest
    command that can (or the hardest brake). Returns (command, whether it was replaced).
    """
    cmd = limit(cmd.v, cmd.omega, lim, ref)  # what the base will do with it
    speed = max(abs(cmd.v), abs(ref.v))
    reach = speed * lim.control_period + speed * speed / (2.0 * max(lim.acc_v, 1e-9))
    if clearance(contact.points, np.array([pose.x, pose.y])) - contact.circ > (
            reach + margin + 0.05):
        return cmd, False  # nothing within the distance it could still travel
    needs = contact.needs(pose, margin)
    if contact.tree is None or _stoppable(np.array([cmd.v]), np.array([cmd.omega]), pose,
                                          ref, lim, contact, needs)[0]:
        return cmd, False
    dt = lim.control_period
    v = np.linspace(max(ref.v - lim.acc_v * dt, lim.min_v),
                    min(ref.v + lim.acc_v * dt, lim.max_v), 7)
    w = np.linspace(max(ref.omega - lim.acc_omega * dt, -lim.max_omega),
                    min(ref.omega + lim.acc_omega * dt, lim.max_omega), 9)
    vv, ww = (a.ravel() for a in np.meshgrid(v, w, indexing='ij'))
    ok = _stoppable(vv, ww, pose, ref, lim, contact, needs)
    if not ok.any():
        return limit(0.0, 0.0, lim, ref), True
    cost = np.abs(vv - cmd.v) + 0.2 * np.abs(ww - cmd.omega)
    best = int(np.argmin(np.where(ok, cost, np.inf)))
    return limit(float(vv[best]), float(ww[best]), lim, ref), True


def _stoppable(v: np.ndarray, w: np.ndarray, pose: Pose2D, ref: Twist2D, lim: RobotLimits,
               contact: StaticContact, needs: tuple[float, float, float]) -> np.ndarray:
    """Per command: one period of it, then a full stop (turn held or released) stays clear."""
    dt = lim.control_period
    start = np.tile([pose.x, pose.y, pose.theta], (v.size, 1))
    first, v1, w1 = rollout_from(start, np.full(v.size, ref.v), np.full(v.size, ref.omega),
                                 v, w, lim, dt, 1)
    steps = max(1, int(math.ceil(float(np.max(np.abs(v1))) / max(lim.acc_v * dt, 1e-9))) + 1)
    ok = contact.safe(first[:, 0], needs)
    two = np.concatenate((first[:, 0], first[:, 0]))
    after = rollout_from(two, np.concatenate((v1, v1)), np.concatenate((w1, w1)),
                         np.zeros(two.shape[0]), np.concatenate((w1, np.zeros_like(w1))),
                         lim, dt, steps)[0]
    clear = np.all(contact.safe(after, needs), axis=1)
    return ok & (clear[:v.size] | clear[v.size:])
