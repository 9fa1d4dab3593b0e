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
The roadmap shared by PRM, the randomized bridge builder and Gaussian sampling.

Kavraki et al. 1996, learning phase: *construction step* (add free configurations, connect each
to its k nearest neighbours with the straight-line local planner) and *expansion step* (add
configurations near the nodes whose connections most often fail); query phase: connect start
and goal to the roadmap and search the graph (Dijkstra, edge cost = length). Paths are then
shortened by greedy shortcutting.
"""

from __future__ import annotations

from mld_nav.sampling.collision import InflatedMap
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components, dijkstra
from scipy.spatial import cKDTree
import shapely

__all__ = ['Roadmap', 'shortcut_path', 'path_length']

_COMPONENT_CANDIDATES = 48  # nearest nodes looked at for links to other components
_PER_COMPONENT = 4  # links tried per (node, other component)


class Roadmap:
    """An undirected graph of free configurations joined by collision-free straight edges."""

    def __init__(self, cmap: InflatedMap, k: int, max_edge: float) -> None:
        self.cmap = cmap
        self.k = int(k)
        self.max_edge = float(max_edge)  # [m]
        self.nodes = np.zeros((0, 2))  # [m]
        self.edges = np.zeros((0, 2), dtype=np.int64)
        self.attempts = np.zeros(0)  # local-planner calls per node
        self.failures = np.zeros(0)  # failed local-planner calls per node
        self._lines = None  # cached edge LineStrings, for temporary-obstacle checks

    def __len__(self) -> int:
        return len(self.nodes)

    def add_nodes(self, xy: np.ndarray) -> None:
        """
        Construct the roadmap: add free nodes and connect them.

        Connect each to its k nearest neighbours, then try the nearest nodes of *other* connected
        components within max_edge (Kavraki et al. skip candidates already graph-connected to the
        node: this is what bridges gaps).
        """
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        if not len(xy):
            return
        first = len(self.nodes)
        self.nodes = np.vstack([self.nodes, xy])
        self.attempts = np.concatenate([self.attempts, np.zeros(len(xy))])
        self.failures = np.concatenate([self.failures, np.zeros(len(xy))])
        tree = cKDTree(self.nodes)
        new = np.arange(first, len(self.nodes))
        self._try_edges(*self._candidates(tree, new, self.k + 1))
        labels = self.components()
        src, dst = self._candidates(tree, new, _COMPONENT_CANDIDATES)
        other = labels[src] != labels[dst]
        src, dst = src[other], dst[other]
        # keep the nearest _PER_COMPONENT candidates of each (node, other component) pair
        order = np.lexsort((np.linalg.norm(self.nodes[src] - self.nodes[dst], axis=1),
                            labels[dst], src))
        src, dst = src[order], dst[order]
        key = src * (labels.max() + 1) + labels[dst]
        start = np.flatnonzero(np.r_[True, key[1:] != key[:-1]])
        rank = np.arange(len(key)) - np.repeat(start, np.diff(np.r_[start, len(key)]))
        keep = rank < _PER_COMPONENT
        self._try_edges(src[keep], dst[keep])

    def _candidates(self, tree: cKDTree, new: np.ndarray, k: int):
        """(src, dst) pairs: each new node and its up to k-1 nearest nodes within max_edge."""
        k = min(k, len(self.nodes))
        dist, nbr = tree.query(self.nodes[new], k=k, distance_upper_bound=self.max_edge)
        dist, nbr = dist.reshape(len(new), -1), nbr.reshape(len(new), -1)
        src = np.repeat(new, nbr.shape[1])
        dst, d = nbr.reshape(-1), dist.reshape(-1)
        keep = np.isfinite(d) & (dst != src)
        return src[keep], dst[keep]

    def _try_edges(self, src: np.ndarray, dst: np.ndarray) -> None:
        """Run the local planner (a straight segment) on new pairs; keep the free edges."""
        pairs = np.sort(np.stack([src, dst], axis=1), axis=1)
        pairs = np.unique(pairs, axis=0) if len(pairs) else pairs.reshape(0, 2)
        n = len(self.nodes)
        if len(self.edges) and len(pairs):
            old = self.edges[:, 0] * n + self.edges[:, 1]
            pairs = pairs[~np.isin(pairs[:, 0] * n + pairs[:, 1], old)]
        if not len(pairs):
            return
        free = self.cmap.segments_free(self.nodes[pairs[:, 0]], self.nodes[pairs[:, 1]])
        np.add.at(self.attempts, pairs.reshape(-1), 1.0)
        np.add.at(self.failures, pairs[~free].reshape(-1), 1.0)
        self.edges = np.vstack([self.edges, pairs[free]])
        self._lines = None

    def expansion_weights(self) -> np.ndarray:
        """Kavraki's failure ratio f / (n + 1) per node, normalised to a distribution."""
        w = self.failures / (self.attempts + 1.0)
        total = w.sum()
        return w / total if total > 0 else np.full(len(w), 1.0 / max(len(w), 1))

    def components(self) -> np.ndarray:
        """Connected-component label of every node."""
        return connected_components(self._graph(np.ones(len(self.edges), bool)),
                                    directed=False)[1]

    def connect_point(self, xy, cmap: InflatedMap) -> tuple[np.ndarray, np.ndarray]:
        """Nodes reachable from `xy` by a free straight edge in `cmap`: (indices, lengths)."""
        if not len(self.nodes):
            return np.zeros(0, np.int64), np.zeros(0)
        k = min(3 * self.k, len(self.nodes))
        dist, idx = cKDTree(self.nodes).query(np.asarray(xy, float), k=k,
                                              distance_upper_bound=self.max_edge)
        dist, idx = np.atleast_1d(dist), np.atleast_1d(idx)
        keep = np.isfinite(dist)
        dist, idx = dist[keep], idx[keep]
        a = np.repeat(np.asarray(xy, float).reshape(1, 2), len(idx), axis=0)
        free = cmap.segments_free(a, self.nodes[idx])
        return idx[free], dist[free]

    def edges_blocked(self, temporary) -> np.ndarray:
        """Mask of edges that cross `temporary` (a grown geometry), e.g. scan obstacles."""
        if temporary is None or temporary.is_empty or not len(self.edges):
            return np.zeros(len(self.edges), dtype=bool)
        if self._lines is None:
            self._lines = shapely.linestrings(
                np.stack([self.nodes[self.edges[:, 0]], self.nodes[self.edges[:, 1]]], axis=1))
        shapely.prepare(temporary)
        return shapely.intersects(temporary, self._lines)

    def query(self, start, goal, cmap: InflatedMap, temporary=None):
        """
        Query phase: connect start and goal, then Dijkstra over the roadmap.

        Returns (path (m, 2) or None, reason). `cmap` checks the start and goal connections
        (it may hold temporary obstacles); edges crossing `temporary` are left out.
        """
        start, goal = np.asarray(start, float), np.asarray(goal, float)
        if cmap.segment_free(start, goal):
            return np.array([start, goal]), ''
        s_idx, s_len = self.connect_point(start, cmap)
        g_idx, g_len = self.connect_point(goal, cmap)
        if not len(s_idx):
            return None, 'start cannot be connected to the roadmap'
        if not len(g_idx):
            return None, 'goal cannot be connected to the roadmap'
        n = len(self.nodes)
        usable = ~self.edges_blocked(temporary)
        extra_src = np.concatenate([np.full(len(s_idx), n), np.full(len(g_idx), n + 1)])
        extra_dst = np.concatenate([s_idx, g_idx])
        extra_w = np.concatenate([s_len, g_len])
        graph = self._graph(usable, (extra_src, extra_dst, extra_w), n + 2)
        dist, pred = dijkstra(graph, directed=False, indices=n, return_predecessors=True)
        if not np.isfinite(dist[n + 1]):
            return None, 'start and goal are not connected in the roadmap'
        order = [n + 1]
        while order[-1] != n:
            order.append(int(pred[order[-1]]))
        pts = np.vstack([self.nodes, start, goal])
        return pts[order[::-1]], ''

    def _graph(self, usable: np.ndarray, extra=None, size: int | None = None):
        """Sparse symmetric length-weighted adjacency of the usable edges (+ extra edges)."""
        e = self.edges[usable]
        w = np.linalg.norm(self.nodes[e[:, 0]] - self.nodes[e[:, 1]], axis=1)
        src, dst = e[:, 0], e[:, 1]
        if extra is not None:
            src = np.concatenate([src, extra[0]])
            dst = np.concatenate([dst, extra[1]])
            w = np.concatenate([w, extra[2]])
        size = size or len(self.nodes)
        # zero-length edges would vanish from a sparse matrix; give them a tiny length
        w = np.maximum(w, 1e-9)
        return coo_matrix((w, (src, dst)), shape=(size, size)).tocsr()


def shortcut_path(path: np.ndarray, cmap: InflatedMap) -> np.ndarray:
    """
    Greedy shortcutting: from each kept vertex jump to the farthest vertex in straight sight.

    Deterministic (no random pairs), never longer than the input, and every new segment is
    checked against `cmap`.
    """
    path = np.asarray(path, float)
    if len(path) <= 2:
        return path
    out = [0]
    i = 0
    while i < len(path) - 1:
        later = np.arange(i + 1, len(path))
        free = cmap.segments_free(np.repeat(path[i:i + 1], len(later), axis=0), path[later])
        free[0] = True  # the original edge is free by construction
        i = int(later[np.flatnonzero(free)[-1]])
        out.append(i)
    return path[out]


def path_length(path: np.ndarray) -> float:
    """Length [m] of a polyline (m, 2)."""
    path = np.asarray(path, float).reshape(-1, 2)
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
