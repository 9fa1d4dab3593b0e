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

"""Robot motion, candidates, contacts and predictions: the kernels' NumPy definitions."""

import math

from mld_nav.mld.evasion import square_distance
from mld_nav.mld.priority import _candidate_layout, free_distances
from mld_nav.mld.sensing_circles import _area_of_sample
import numpy as np
from scipy.spatial import cKDTree


def footprint_clearance(points, poses, half, circ, cap):
    """Return the nearest distance (KD-tree, inf past circ + cap) and clearance per pose."""
    tree = cKDTree(points)
    d = tree.query(poses[:, :2], k=1, distance_upper_bound=circ + cap)[0]
    out = np.full(poses.shape[0], cap)
    near = np.isfinite(d)
    out[near] = np.minimum(d[near] - half, cap)
    for p in np.flatnonzero(near & (d - circ < cap)):
        idx = tree.query_ball_point(poses[p, :2], circ + cap)
        rel = points[idx] - poses[p, :2]
        c, s = np.cos(poses[p, 2]), np.sin(poses[p, 2])
        local = np.stack((rel[:, 0] * c + rel[:, 1] * s, rel[:, 1] * c - rel[:, 0] * s), 1)
        out[p] = min(cap, float(square_distance(local, half).min()))
    return d, out


def rollout(start, v0, w0, v_target, w_target, lim, dt, steps):
    """Roll every command out at once, period by period."""
    out = np.empty((v_target.size, steps, 3))
    x, y, th, v, w = start[:, 0], start[:, 1], start[:, 2], v0.astype(float), w0.astype(float)
    vt = np.clip(v_target, lim.min_v, lim.max_v)
    wt = np.clip(w_target, -lim.max_omega, lim.max_omega)
    for k in range(steps):
        v = np.clip(vt, v - lim.acc_v * dt, v + lim.acc_v * dt)
        w = np.clip(wt, w - lim.acc_omega * dt, w + lim.acc_omega * dt)
        mid = th + 0.5 * w * dt
        x, y, th = x + v * dt * np.cos(mid), y + v * dt * np.sin(mid), th + w * dt
        out[:, k, 0], out[:, k, 1], out[:, k, 2] = x, y, th
    return out, v, w


def fan_outcome(poses, future, radius, wall, margin):
    """Return the first contact, first moving contact and berth per rollout."""
    steps = poses.shape[1]
    gap = np.full(wall.shape, np.inf)
    if future.shape[0]:
        d = poses[:, None, :, :2] - future[None, :, :steps, :]
        gap = (np.hypot(d[..., 0], d[..., 1]) - radius[None, :, None]).min(axis=1)
    hit = gap < margin

    def first(a):
        return np.where(a.any(axis=-1), np.argmax(a, axis=-1), a.shape[-1])
    return np.minimum(first(wall), first(hit)), first(hit), np.minimum(gap.min(axis=1), 1.0)


def trajectory_penalty(centre, ends, future, radius, robot_radius, sigma):
    """Return priority 2, each candidate broadcast against every predicted position."""
    pts = future[:, 1::2].reshape(-1, 2)
    rad = np.repeat(radius, future[:, 1::2].shape[1])
    s = ends - centre
    r = pts[None, :, :] - ends[:, None, :]
    t = (r[..., 0] * s[:, None, 0] + r[..., 1] * s[:, None, 1]) / np.maximum(
        s[:, 0] * s[:, 0] + s[:, 1] * s[:, 1], 1e-12)[:, None]
    t = np.clip(t, 0.0, 1.0)
    rx, ry = r[..., 0] - t * s[:, None, 0], r[..., 1] - t * s[:, None, 1]
    gap = np.sqrt(rx * rx + ry * ry) - rad[None, :] - robot_radius
    return np.exp(-(np.maximum(gap.min(axis=1), 0.0) / sigma) ** 2)


def circle_counts(xy, centre, radii, samples):
    """Count eqs. 12-13: the nearest point per bearing bin, compared with each R_i."""
    dx, dy = xy[:, 0] - centre[0], xy[:, 1] - centre[1]
    dist = np.hypot(dx, dy)
    near = dist <= radii[3]
    width = 2.0 * math.pi / samples
    k = ((np.arctan2(dy[near], dx[near]) + math.pi) // width).astype(np.int64) % samples
    nearest = np.full(samples, np.inf)
    np.minimum.at(nearest, k, dist[near])
    inside = nearest[None, :] <= np.asarray(radii, dtype=float)[:, None]
    return inside.astype(np.int64) @ _area_of_sample(samples)


def dynamic_clearance(cands, centre, theta, v0, lim, turn_in_place, future, radius, times):
    """Return eq. 16, time-synchronised, broadcasting candidates x times x obstacles."""
    dphi = np.abs((cands.heading - theta + math.pi) % (2 * math.pi) - math.pi)
    turns = (dphi >= turn_in_place) | (cands.speed == 0.0)
    turn = np.where(turns, dphi / lim.max_omega, 0.0)
    a = max(lim.acc_v, 1e-6)
    stop = v0 * v0 / (2.0 * a)
    brake = np.where(times < v0 / a, np.minimum(v0 * times - 0.5 * a * times ** 2, stop), stop)
    s = np.clip(cands.speed[:, None] * (times[None, :] - turn[:, None]), 0.0,
                cands.length[:, None])
    back = turns[:, None] * brake[None, :]
    px = centre[0] + s * np.cos(cands.heading)[:, None] + back * math.cos(theta)
    py = centre[1] + s * np.sin(cands.heading)[:, None] + back * math.sin(theta)
    gap = np.hypot(px[:, :, None] - future[:, :, 0].T[None],
                   py[:, :, None] - future[:, :, 1].T[None])
    return (gap - radius.T[None, :, :]).min(axis=2).min(axis=1)


def candidates(cfg, centre, theta, goal_heading, static_xy, robot_radius, max_v,
               goal_gap=np.inf):
    """Return eq. 14's candidates with their static admissibility."""
    offsets, levels, speed, want, quarter = _candidate_layout(
        cfg.n_headings, cfg.speed_levels, max_v, cfg.step_time)
    headings = np.concatenate((theta + offsets, [goal_heading]))
    reach = levels[0] * cfg.step_time
    wide, tight = free_distances(static_xy, centre, headings, (
        robot_radius + cfg.safety_margin, robot_radius + cfg.min_margin), reach)
    n = levels.size
    heading = np.concatenate((np.repeat(headings, n), [theta]))
    free_w = np.concatenate((np.repeat(wide, n), [reach]))
    free_t = np.concatenate((np.repeat(tight, n), [reach]))
    min_step = np.minimum(quarter, max(goal_gap, 0.02))
    narrow = (free_w < min_step) & (free_t >= min_step)
    length = np.minimum(want, np.where(narrow, free_t, free_w))
    static_ok = (length >= min_step) | (speed == 0.0)
    u = np.empty((heading.size, 2))
    u[:-1, 0], u[:-1, 1] = np.repeat(np.cos(headings), n), np.repeat(np.sin(headings), n)
    u[-1] = np.cos(heading[-1:])[0], np.sin(heading[-1:])[0]
    return heading, length, centre + length[:, None] * u, narrow, static_ok


def free_distance(points, origin, headings, radius, reach):
    """Return the free distance per heading, one (heading, point) pair at a time."""
    out = []
    radius = np.broadcast_to(np.asarray(radius, float), (points.shape[0],))
    for h in headings:
        c, s = np.cos(np.array([h]))[0], np.sin(np.array([h]))[0]
        best = reach
        for (x, y), r in zip(points - origin, radius):
            if np.hypot(x, y) > reach + r:
                continue
            along, lateral2 = x * c + y * s, (x * s - y * c) ** 2
            if x ** 2 + y ** 2 < r * r:
                stop = 0.0 if along > 0.0 else math.inf
            elif lateral2 < r * r and along > 0.0:
                stop = along - np.sqrt(max(r * r - lateral2, 0.0))
            else:
                stop = math.inf
            best = min(best, stop)
        out.append(min(max(best, 0.0), reach))
    return np.array(out)


def reflecting(centre, velocity, radius, times, tree, xy):
    """Predict every track time step by time step, reflected at the nearest surface point."""
    out = np.empty((centre.shape[0], times.size, 2))
    pos, vel, prev_t = centre.astype(float), velocity.astype(float), 0.0
    for i, t in enumerate(times):
        pos = pos + vel * (t - prev_t)
        prev_t = t
        dist, j = tree.query(pos, k=1, distance_upper_bound=float(radius.max()) + 0.05)
        for k in np.flatnonzero(np.isfinite(dist) & (dist <= radius + 0.05)):
            d = pos[k] - xy[j[k]]
            n = d / np.sqrt(d[0] * d[0] + d[1] * d[1])
            vn = np.sum(vel[k] * n)
            if vn < 0.0:
                vel[k] = vel[k] - 2.0 * vn * n
        out[:, i] = pos
    return out
