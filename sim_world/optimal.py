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
The optimal path length of a world: the shortest collision-free path for the robot.

docs/design.md's definition: the shortest path from start to goal through the static obstacles
inflated by the robot's circumradius, by visibility graph. The configuration space of the disc
that encloses the square robot is the free space
    F = box(bounds shrunk by r) - union(obstacle.buffer(r)).
Shortest paths in F are polylines that bend only at reflex vertices of F (the convex corners of
the inflated obstacles), along edges that are tangent to the obstacle at both ends. We build the
graph on those vertices (tangent pruning, and visibility as "no proper crossing with an edge of
F and the midpoint in F", both vectorised in numpy; the rare segments that pass exactly through
a vertex of F, common along the collinear walls of mazes, go to shapely's exact `covers`).

Approximation (documented departure from the exact round buffer): the obstacles are buffered
by g = (r + SIMPLIFY_TOL) / cos(pi / (4 QUAD_SEGS)) with `QUAD_SEGS` chords per quarter circle
and then simplified by `SIMPLIFY_TOL`, so the inflated polygons *contain* the exact C-obstacles:
every path found keeps >= r from every obstacle (collision-free for the disc). The price is a
slightly fatter robot: g = 0.251 m instead of r = 0.212 m for the paper profile, so passages
narrower than 2 g ~ 0.50 m count as closed, and lengths are a few centimetres longer than the
exact optimum per obstacle the path bends around (tests compare with a fine-grid search).
Moving obstacles are ignored (they are not part of the optimum). The graph is searched by A*
built lazily (`_lazy_astar`): visibility is only tested from the nodes it expands.
"""

from __future__ import annotations

import argparse
import heapq
import math
import sys
import time

import numpy as np
import shapely
from shapely.geometry import Polygon
from shapely.geometry.polygon import orient

__all__ = ['optimal_path', 'optimal_lengths', 'path_until_within', 'shortest_path', 'free_space',
           'fine_free_space', 'reachable', 'main']

QUAD_SEGS = 2  # segments per quarter circle of the inflation arcs
SIMPLIFY_TOL = 0.02  # [m]
# the fine inflation of `reachable` (and of the search when the coarse one closes every way):
# 16 chords per quarter circle, no simplification: g = r / cos(pi / 64) = 1.0012 r
FINE_QUAD_SEGS = 16
_EPS = 1e-9
_EPS2 = 1e-18  # [m^4] products of cross products below -this are strict sign changes
_ON_BOUNDARY = 1e-7  # [m] a midpoint this close to F counts as in F (rounding)


def free_space(bounds, obstacles, radius: float, quad_segs: int = QUAD_SEGS,
               tol: float = SIMPLIFY_TOL):
    """
    Return the free space F of a disc of `radius` [m]: a Polygon or MultiPolygon (maybe empty).

    The obstacles grow by (radius + tol) / cos(pi / (4 quad_segs)) with `quad_segs` chords per
    quarter circle and are then simplified by `tol` [m]: the grown polygons contain the exact
    C-obstacles (every point of F keeps >= radius from every obstacle), and they are at most
    that much fatter.
    """
    xmin, ymin, xmax, ymax = bounds
    box = shapely.box(xmin + radius, ymin + radius, xmax - radius, ymax - radius)
    if xmax - xmin <= 2 * radius or ymax - ymin <= 2 * radius:
        return Polygon()
    if not len(obstacles):
        return box
    # chords of the buffer's arcs stay >= radius + tol from the obstacle, simplify takes <= tol
    grow = (radius + tol) / math.cos(math.pi / (4 * quad_segs))
    inflated = shapely.buffer(np.asarray(obstacles, dtype=object), grow, quad_segs=quad_segs)
    if tol > 0.0:
        inflated = shapely.simplify(inflated, tol)
    return box.difference(shapely.union_all(inflated))


def fine_free_space(bounds, obstacles, radius: float):
    """F with the fine inflation (0.12 % fatter than the exact one): what `reachable` uses."""
    return free_space(bounds, obstacles, radius, FINE_QUAD_SEGS, 0.0)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Return z of the 2D cross product a x b, row-wise."""
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _unit(v: np.ndarray) -> np.ndarray:
    """Rows scaled to unit length (zero rows stay zero)."""
    n = np.hypot(v[..., 0], v[..., 1])[..., None]
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def _parts(free) -> list[Polygon]:
    return [g for g in getattr(free, 'geoms', [free]) if not g.is_empty]


def _part_holding(free, start, goal) -> Polygon | None:
    """Return the connected part of F holding both start and goal, or None."""
    return next((p for p in _parts(free)
                 if shapely.intersects_xy(p, *start) and shapely.intersects_xy(p, *goal)), None)


def reachable(bounds, obstacles, radius: float, start, goal) -> bool:
    """
    Return True when start and goal lie in the same connected part of the free space.

    The fine inflation: a passage wider than 2.0024 radius is open (a corridor 1 cm wider than
    the robot's diameter, for any robot under 4 m across).
    """
    return _part_holding(fine_free_space(bounds, obstacles, radius), start, goal) is not None


def _reflex_vertices(part: Polygon) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Reflex vertices of F (where paths may bend) with their previous and next vertices."""
    # exterior CCW, holes CW: free space on the left; repeated points would hide corners
    part = orient(shapely.remove_repeated_points(part, 1e-9), sign=1.0)
    pts, prev, nxt = [], [], []
    for ring in [part.exterior, *part.interiors]:
        c = np.asarray(ring.coords)[:-1]
        if len(c) < 3:
            continue
        p, n = np.roll(c, 1, axis=0), np.roll(c, -1, axis=0)
        turn = _cross(c - p, n - c)
        keep = turn < -_EPS  # a right turn with free space on the left: a reflex vertex of F
        pts.append(c[keep]), prev.append(p[keep]), nxt.append(n[keep])
    if not pts:
        return (np.empty((0, 2)),) * 3
    return np.concatenate(pts), np.concatenate(prev), np.concatenate(nxt)


def _tangent(origin, direction, prev, nxt) -> np.ndarray:
    """Return True where the line from origin along direction is tangent to prev-origin-nxt."""
    a = _cross(direction, prev - origin)
    b = _cross(direction, nxt - origin)
    return a * b >= -1e-12


class _Visibility:
    """Segment-in-free-space tests against one part of F (all its boundary edges, numpy)."""

    def __init__(self, part: Polygon):
        coords = [np.asarray(r.coords) for r in [part.exterior, *part.interiors]]
        edges = np.concatenate([np.stack([c[:-1], c[1:]], axis=1) for c in coords])
        self.e0, self.e1 = edges[:, 0], edges[:, 1]
        self.part = part
        shapely.prepare(part)

    def visible(self, a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """Return True where segment a -> b[k] stays in F (no proper crossing, midpoint in F)."""
        if not len(b):
            return np.zeros(0, dtype=bool)
        d = b - a  # all candidate segments against all edges, broadcast (k, E)
        e0, f = self.e0, self.e1 - self.e0
        c0 = _cross(d[:, None], e0 - a)  # |c0| / |d|: distance of edge start e0 from line ab
        side_e = c0 * _cross(d[:, None], self.e1 - a)
        side_s = _cross(f, a - e0) * _cross(f, b[:, None] - e0)
        # proper crossings only: edge ends strictly on both sides of ab and a, b of the edge
        ok = ~((side_e < -_EPS2) & (side_s < -_EPS2)).any(axis=1)
        # a segment through a vertex of F (collinear walls of mazes) may enter an obstacle
        # without any proper crossing: the exact (slow) shapely test decides those few
        dd = np.einsum('ki,ki->k', d, d)[:, None]
        t = ((e0 - a) @ d.T).T / dd
        on_line = np.abs(c0) < _ON_BOUNDARY * np.sqrt(dd)
        grazing = ok & (on_line & (t > _EPS) & (t < 1.0 - _EPS)).any(axis=1)
        if grazing.any():
            segs = shapely.linestrings(np.stack([np.broadcast_to(a, b[grazing].shape),
                                                 b[grazing]], axis=1))
            ok[grazing] = shapely.covers(self.part, segs)
        mid = shapely.points(0.5 * (a + b[ok]))  # on F's boundary for edges along it
        ok[np.flatnonzero(ok)[~shapely.dwithin(self.part, mid, _ON_BOUNDARY)]] = False
        return ok


def _candidates(u: int, nodes, prev, nxt, inward, g, h, parent, closed):
    """Nodes worth a visibility test from u, and their distances (see _lazy_astar)."""
    v = np.flatnonzero(~closed)
    d = nodes[v] - nodes[u]
    step = np.hypot(d[:, 0], d[:, 1])
    # only improvements, and only ones that can still beat the goal's tentative length
    ok = (g[u] + step < g[v] - _EPS) & (g[u] + step + h[v] < g[1] - _EPS)
    if u >= 2:  # u is a reflex vertex, not the start
        ok &= _tangent(nodes[u], d, prev[u - 2], nxt[u - 2])
        # taut: the path turns towards the obstacle it bends around, never away from it
        d_in = nodes[u] - nodes[parent[u]]
        ok &= _cross(d_in, d) * _cross(d_in, inward[u - 2]) >= 0.0
    rv = (v >= 2) & ok
    ok[rv] = _tangent(nodes[v[rv]], -d[rv], prev[v[rv] - 2], nxt[v[rv] - 2])
    return v[ok], step[ok]


def _lazy_astar(nodes, prev, nxt, vis: _Visibility) -> tuple[float, list[int]]:
    """
    Search A* from node 0 to node 1 over the visibility graph, built lazily.

    Nodes >= 2 are reflex vertices of F; an edge u-v is a candidate only if it is tangent at each
    reflex end (a shortest path never leaves a corner into the obstacle's side), keeps the path
    taut at u (it turns around the corner it touches) and can still beat the goal's tentative
    length. Visibility is tested for the candidate edges of the expanded node only, in one
    vectorised batch.
    """
    n = len(nodes)
    goal = nodes[1]
    h = np.hypot(*(nodes - goal).T)
    g = np.full(n, math.inf)
    g[0] = 0.0
    parent = np.full(n, -1)
    closed = np.zeros(n, dtype=bool)
    inward = _unit(prev - nodes[2:]) + _unit(nxt - nodes[2:])  # into the obstacle's corner
    heap = [(h[0], 0)]
    while heap:
        _, u = heapq.heappop(heap)
        if closed[u]:
            continue
        closed[u] = True
        if u == 1:
            break
        v, step = _candidates(u, nodes, prev, nxt, inward, g, h, parent, closed)
        seen = vis.visible(nodes[u], nodes[v])
        for k, w in zip(v[seen], step[seen]):
            g[k], parent[k] = g[u] + w, u
            heapq.heappush(heap, (g[k] + h[k], int(k)))
    if not math.isfinite(g[1]):
        return math.inf, []
    path = [1]
    while path[-1] != 0:
        path.append(int(parent[path[-1]]))
    return float(g[1]), path[::-1]


def shortest_path(bounds, obstacles, radius: float, start, goal):
    """
    (length [m], [(x, y), ...]) of the shortest path of a disc; (inf, []) when unreachable.

    Searched in the coarse F (fast, a few centimetres fatter); when that closes every way, in
    the fine F that `reachable` uses, so that every world that loads has an optimal length.
    """
    part = _part_holding(free_space(bounds, obstacles, radius), start, goal)
    if part is None:
        part = _part_holding(fine_free_space(bounds, obstacles, radius), start, goal)
    if part is None:
        return math.inf, []
    pts, prev, nxt = _reflex_vertices(part)
    nodes = np.vstack([np.asarray([start, goal], dtype=float), pts])
    length, path = _lazy_astar(nodes, prev, nxt, _Visibility(part))
    return length, [(float(nodes[k, 0]), float(nodes[k, 1])) for k in path]


def optimal_path(spec, *, to_tolerance: bool = False) -> tuple[float, list[tuple[float, float]]]:
    """
    Return the optimal path of a WorldSpec: (length [m], waypoints); (inf, []) when unreachable.

    The path ends at the goal point (docs/design.md's optimal length). With `to_tolerance` it ends
    where it first enters the goal's tolerance disc, as a run does when it is judged arrived
    (then the length is shorter by up to `goal_tolerance`).
    """
    length, path = shortest_path(spec.bounds, spec.static_obstacles, spec.robot.circumradius,
                                 (spec.start.x, spec.start.y), spec.goal)
    if to_tolerance and path:
        return path_until_within(path, spec.goal, spec.goal_tolerance)
    return length, path


def optimal_lengths(spec) -> tuple[float, float]:
    """
    Both optimal lengths of a WorldSpec from one search: (to the goal point, to the goal disc).

    The first is docs/design.md's optimal length (Table 1); the second is what a run that stops on
    entering the tolerance disc is compared with (optimality). (inf, inf) when unreachable.
    """
    length, path = optimal_path(spec)
    if not path:
        return math.inf, math.inf
    return float(length), float(path_until_within(path, spec.goal, spec.goal_tolerance)[0])


def path_until_within(path, goal, tol: float) -> tuple[float, list[tuple[float, float]]]:
    """Return a polyline's prefix up to its first point within `tol` of `goal`, and its length."""
    g = np.asarray(goal, dtype=float)
    done, out = 0.0, [path[0]]
    if math.dist(path[0], goal) <= tol:
        return 0.0, out
    for a, b in zip(path[:-1], path[1:]):
        a, b = np.asarray(a), np.asarray(b)
        d, f = b - a, a - g
        qa, qb, qc = d @ d, 2.0 * (f @ d), f @ f - tol * tol
        disc = qb * qb - 4.0 * qa * qc
        s = (-qb - math.sqrt(disc)) / (2.0 * qa) if disc >= 0.0 and qa > 0.0 else math.inf
        if 0.0 <= s <= 1.0:
            p = a + s * d
            out.append((float(p[0]), float(p[1])))
            return done + s * math.sqrt(qa), out
        done += math.sqrt(qa)
        out.append((float(b[0]), float(b[1])))
    return done, out


def _row(name: str, seeds: int) -> tuple:
    from sim_world.scenario import load_scenario, PAPER_OPTIMAL_LENGTH
    sc = load_scenario(name)
    lengths, t_inst, t_opt = [], [], []
    for seed in range(seeds):
        t0 = time.perf_counter()
        spec = sc.instantiate(seed)
        t1 = time.perf_counter()
        lengths.append(optimal_path(spec)[0])
        t_opt.append(time.perf_counter() - t1)
        t_inst.append(t1 - t0)
    straight = math.hypot(sc.goal[0] - sc.start.x, sc.goal[1] - sc.start.y)
    finite = [v for v in lengths if math.isfinite(v)]
    return (sc.name, lengths[0], float(np.mean(finite)) if finite else math.inf,
            float(np.std(finite)) if finite else math.nan, straight,
            PAPER_OPTIMAL_LENGTH.get(sc.name, math.nan), len(finite), 1e3 * np.median(t_inst),
            1e3 * np.median(t_opt), 1e3 * np.max(t_opt))


def main(argv: list[str] | None = None) -> int:
    """`mld_nav optimal [scenario ...] [--seeds N]`: the optimal length table (Markdown)."""
    from sim_world.scenario import PAPER_ENVIRONMENTS, ScenarioError
    ap = argparse.ArgumentParser(prog='mld_nav optimal',
                                 description='optimal path length of scenarios (Markdown table)')
    ap.add_argument('scenarios', nargs='*', help="files or names (default: the paper's 20)")
    ap.add_argument('--seeds', type=int, default=100, help='seeds 0..N-1 (default 100)')
    args = ap.parse_args(argv)
    if args.seeds < 1:
        ap.error('--seeds must be >= 1')
    print('| env | optimal, seed 0 [m] | optimal, mean ± std over seeds [m] | straight line [m] '
          '| paper Table 1 | reachable seeds | instantiate median [ms] '
          '| optimal median / max [ms] |')
    print('|---|---|---|---|---|---|---|---|')
    for name in args.scenarios or PAPER_ENVIRONMENTS:
        try:
            r = _row(name, args.seeds)
        except ScenarioError as exc:
            print(f'mld_nav optimal: {exc}', file=sys.stderr)
            return 1
        print(f'| {r[0]} | {r[1]:.2f} | {r[2]:.2f} ± {r[3]:.2f} | {r[4]:.2f} | {r[5]:.2f} '
              f'| {r[6]}/{args.seeds} | {r[7]:.1f} | {r[8]:.1f} / {r[9]:.1f} |')
        sys.stdout.flush()
    return 0
