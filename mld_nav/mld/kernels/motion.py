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
Robot rollouts, the evasive fan's contacts, candidate sweeps and obstacle predictions.

numba kernels; see the package docstring for what they promise.
"""

from __future__ import annotations

import math

from mld_nav.mld.kernels.grid import _grid, _nearest
from numba import njit
import numpy as np

__all__ = ['candidate_steps', 'clearance_timing', 'rollout', 'fan_outcome', 'disc_stops',
           'candidate_gaps', 'path_gaps', 'bounce_predictions']


@njit(cache=True)
def rollout(start, v0, w0, vt, wt, dv, dw, dt, steps):
    """
    Roll commands out with the robot's ramped dynamics.

    Poses (s, steps, 3) of each command ramping from (v0, w0) toward the (clipped) targets
    (vt, wt) by at most (dv, dw) per period `dt`, midpoint rule; and the final v, w.
    The robot's dynamics of paper eqs. 1-3. Mirrors `evasion.rollout_from` (after its clip of
    the targets).
    """
    s = vt.size
    out = np.empty((s, steps, 3))
    v_end, w_end = np.empty(s), np.empty(s)
    for c in range(s):
        x, y, th, v, w = start[c, 0], start[c, 1], start[c, 2], v0[c], w0[c]
        for k in range(steps):
            v = min(max(vt[c], v - dv), v + dv)
            w = min(max(wt[c], w - dw), w + dw)
            mid = th + 0.5 * w * dt
            x = x + v * dt * math.cos(mid)
            y = y + v * dt * math.sin(mid)
            th = th + w * dt
            out[c, k, 0], out[c, k, 1], out[c, k, 2] = x, y, th
        v_end[c], w_end[c] = v, w
    return out, v_end, w_end


@njit(cache=True)
def fan_outcome(poses, future, radius, wall, margin):
    """
    Return each rollout's first contacts and its berth.

    Per rollout (s, steps, 3): the first step touching a static point (`wall`, (s, steps)) or
    a moving obstacle, the first touching a moving obstacle (steps when none), and the berth
    min(1, min gap). The gap at a step: min over obstacles of hypot(pose - centre) - radius,
    the predicted centres `future` (m, >= steps, 2) at the same times; contact: gap < margin.
    Mirrors the contacts of `evasion.evasive_command`; an obstacle whose bound max(|dx|, |dy|)
    - radius (never above the hypot) can change neither is skipped.
    """
    s, steps = wall.shape
    first, first_hit, berth = np.full(s, steps), np.full(s, steps), np.full(s, np.inf)
    for c in range(s):
        for k in range(steps):
            if wall[c, k] and first[c] == steps:
                first[c] = k
            for o in range(future.shape[0]):
                dx, dy = poses[c, k, 0] - future[o, k, 0], poses[c, k, 1] - future[o, k, 1]
                if max(abs(dx), abs(dy)) - radius[o] >= max(margin, min(berth[c], 1.0)):
                    continue
                g = math.hypot(dx, dy) - radius[o]
                berth[c] = min(berth[c], g)
                if g < margin and first_hit[c] == steps:
                    first_hit[c] = k
        first[c] = min(first[c], first_hit[c])
        berth[c] = min(berth[c], 1.0)
    return first, first_hit, berth


@njit(cache=True)
def disc_stops(rel, c, s, radii, reach):
    """
    Return the free distance per disc radius and heading.

    Free distance [m] per disc radius (r, n: one per point) and heading (cosines c and sines
    s, (h,)) among the points `rel` (n, 2) relative to the origin: the least `along -
    sqrt(r^2 - lateral^2)` over the points ahead within the disc's half-width, 0 toward a
    point already inside the disc, capped at `reach` (the static test of the eq. 14
    candidates; each disc sees the points within reach + r of the origin). Mirrors
    `priority._free_distances`.
    """
    out = np.full((radii.shape[0], c.size), reach)
    for j in range(rel.shape[0]):
        x, y = rel[j, 0], rel[j, 1]
        dist, d2 = math.hypot(x, y), x * x + y * y
        for d in range(radii.shape[0]):
            r = radii[d, j]
            if not dist <= reach + r:
                continue
            r2 = r * r
            for h in range(c.size):
                along = x * c[h] + y * s[h]
                if not along > 0.0:
                    continue
                if d2 < r2:
                    out[d, h] = min(out[d, h], 0.0)
                    continue
                lat = x * s[h] - y * c[h]
                if lat * lat < r2:
                    out[d, h] = min(out[d, h], along - math.sqrt(max(r2 - lat * lat, 0.0)))
    for d in range(radii.shape[0]):
        for h in range(c.size):
            out[d, h] = min(max(out[d, h], 0.0), reach)
    return out


@njit(cache=True)
def candidate_steps(fan, layout, pose, goal_gap, reach):
    """
    Build eq. 14's candidates from their headings' free distances.

    `fan` is (headings, wide, tight, cos_h, sin_h) per heading, `layout` (n, speed, want,
    quarter) per candidate, `pose` (cx, cy, theta, cos_t, sin_t).

    Eq. 14's candidates from their headings' free distances: per heading of `headings` (h,)
    its `n` speeds, then waiting ('theta', free `reach`); the step available (the wide
    margin's free distance `wide`, or the tight one's `tight` where only that one leaves the
    least step, min(quarter, max(goal_gap, 0.02))), whether it is narrow and statically
    admissible, and its end (cx, cy) + step (cos, sin). Mirrors `reference.motion.candidates`
    (`priority.build_candidates`).
    """
    headings, wide, tight, cos_h, sin_h = fan
    n, speed, want, quarter = layout
    cx, cy, theta, cos_t, sin_t = pose
    total = headings.size * n + 1
    heading, length, end = np.empty(total), np.empty(total), np.empty((total, 2))
    narrow, static_ok = np.empty(total, dtype=np.bool_), np.empty(total, dtype=np.bool_)
    gap = max(goal_gap, 0.02)
    for k in range(total):
        if k < total - 1:
            h = k // n
            head, fw, ft, ux, uy = headings[h], wide[h], tight[h], cos_h[h], sin_h[h]
        else:
            head, fw, ft, ux, uy = theta, reach, reach, cos_t, sin_t
        least = min(quarter[k], gap)
        narrow[k] = fw < least and ft >= least
        length[k] = min(want[k], ft if narrow[k] else fw)
        static_ok[k] = length[k] >= least or speed[k] == 0.0
        heading[k] = head
        end[k, 0], end[k, 1] = cx + length[k] * ux, cy + length[k] * uy
    return heading, length, end, narrow, static_ok


@njit(cache=True)
def clearance_timing(heading, speed, theta, turn_in_place, max_omega, v0, acc, times):
    """
    Return the robot's turn and braking timing per candidate.

    The robot's timing along each candidate for `candidate_gaps`: the time it first turns in
    place (|heading change| / max_omega, for a change of `turn_in_place` or more and for
    waiting, else 0), whether it does (1.0 / 0.0), and the braking run from v0 along the
    current heading at each time (min(v0 t - acc t^2 / 2, v0^2 / (2 acc)), the latter from
    v0 / acc on). Mirrors `priority.dynamic_clearance`.
    """
    turn, turns = np.empty(heading.size), np.empty(heading.size)
    for c in range(heading.size):
        dphi = abs((heading[c] - theta + math.pi) % (2 * math.pi) - math.pi)
        turning = dphi >= turn_in_place or speed[c] == 0.0
        turn[c] = dphi / max_omega if turning else 0.0
        turns[c] = 1.0 if turning else 0.0
    stop = v0 * v0 / (2.0 * acc)
    brake = np.empty(times.size)
    for k in range(times.size):
        run = min(v0 * times[k] - 0.5 * acc * (times[k] * times[k]), stop)
        brake[k] = run if times[k] < v0 / acc else stop
    return turn, turns, brake


@njit(cache=True)
def candidate_gaps(centre, heading, candidates, timing, prediction):
    """
    Return each candidate's least gap to the predicted obstacles.

    `heading` is the current heading's (cos_t, sin_t), `candidates` (cos_h, sin_h, speed,
    length), `timing` (turn, turns, brake) of `clearance_timing`, `prediction` (times, future,
    radius).

    Per candidate (c,): min over the predicted times and obstacles of the distance from the
    robot on the candidate to the predicted centre, minus that obstacle's radius at that time
    (radius (m, K)). The robot: along the candidate min(max(speed (t - turn), 0), length),
    plus the braking run `turns * brake` along the current heading (cos_t, sin_t): eq. 16,
    time-synchronised. Mirrors `priority.dynamic_clearance`; an obstacle whose bound
    max(|dx|, |dy|) - radius (never above the hypot) cannot lower the minimum is skipped.
    """
    cos_t, sin_t = heading
    cos_h, sin_h, speed, length = candidates
    turn, turns, brake = timing
    times, future, radius = prediction
    out = np.full(speed.size, np.inf)
    for c in range(speed.size):
        g = np.inf
        for k in range(times.size):
            s = min(max(speed[c] * (times[k] - turn[c]), 0.0), length[c])
            back = turns[c] * brake[k]
            px = centre[0] + s * cos_h[c] + back * cos_t
            py = centre[1] + s * sin_h[c] + back * sin_t
            for o in range(future.shape[0]):
                dx, dy = px - future[o, k, 0], py - future[o, k, 1]
                if max(abs(dx), abs(dy)) - radius[o, k] >= g:
                    continue
                g = min(g, math.hypot(dx, dy) - radius[o, k])
        out[c] = g
    return out


@njit(cache=True)
def path_gaps(centre, ends, points, rad, robot_radius):
    """
    Return each candidate's least gap to the points past its end.

    Per candidate (c,): min over the points (p, 2) of the distance from the stretch from
    ends[c] on by ends[c] - centre, minus the point's radius and `robot_radius`.
    Priority 2 (eq. 16). Mirrors the gap of `priority.trajectory_penalty` (before the floor
    at 0).
    """
    out = np.full(ends.shape[0], np.inf)
    for c in range(ends.shape[0]):
        sx, sy = ends[c, 0] - centre[0], ends[c, 1] - centre[1]
        norm = max(sx * sx + sy * sy, 1e-12)
        for p in range(points.shape[0]):
            rx, ry = points[p, 0] - ends[c, 0], points[p, 1] - ends[c, 1]
            t = min(max((rx * sx + ry * sy) / norm, 0.0), 1.0)
            rx, ry = rx - t * sx, ry - t * sy
            out[c] = min(out[c], math.sqrt(rx * rx + ry * ry) - rad[p] - robot_radius)
    return out


@njit(cache=True)
def bounce_predictions(centre, velocity, radius, times, surface_xy):
    """
    Predict the tracks' centres, reflected off the surfaces.

    Predicted centres (m, K, 2): centre + velocity t, except for the tracks that come within
    radius + 0.05 of a surface point on that line: those are stepped, p += v dt, and v
    mirrored, v -= 2 (v . n) n, whenever it moves toward the nearest surface point, n the unit
    vector from that point to the centre (a disc's contact normal, departure 28): the
    constant-velocity prediction of paper section III.2 with our reflection. Mirrors
    `reference.motion.reflecting`, the step-by-step definition with a KD-tree.
    """
    m, k_n = centre.shape[0], times.size
    out = np.empty((m, k_n, 2))
    grid = _grid(surface_xy, np.ones(surface_xy.shape[0], np.bool_), radius.max() + 0.05)
    for a in range(m):
        gate, touching = radius[a] + 0.05, False
        for i in range(k_n):
            out[a, i, 0] = centre[a, 0] + velocity[a, 0] * times[i]
            out[a, i, 1] = centre[a, 1] + velocity[a, 1] * times[i]
            if not touching:
                touching = _nearest(grid, surface_xy, out[a, i, 0], out[a, i, 1], gate) >= 0
        if not touching:
            continue
        x, y, vx, vy = centre[a, 0], centre[a, 1], velocity[a, 0], velocity[a, 1]
        for i in range(k_n):
            dt = times[i] - (times[i - 1] if i else 0.0)
            x, y = x + vx * dt, y + vy * dt
            out[a, i, 0], out[a, i, 1] = x, y
            j = _nearest(grid, surface_xy, x, y, gate)
            if j < 0:
                continue
            nx, ny = x - surface_xy[j, 0], y - surface_xy[j, 1]
            norm = math.sqrt(nx * nx + ny * ny)
            if norm < 1e-9:
                continue  # on the point itself: no direction to bounce to
            nx, ny = nx / norm, ny / norm
            vn = vx * nx + vy * ny
            if vn < 0.0:
                vx, vy = vx - 2.0 * vn * nx, vy - 2.0 * vn * ny
    return out
