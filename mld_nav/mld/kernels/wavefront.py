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
The scan memory's bucket-queue wavefront search (escape.py); its costs are memory.py's.

numba kernels; see the package docstring for what they promise.
"""

from __future__ import annotations

import math

from numba import njit
import numpy as np

__all__ = ['wavefront_state', 'wavefront_aim', 'settle']


BUCKETS = 2048  # label buckets of the wavefront's queue (farther labels wait in an overflow)


def wavefront_state(cost: np.ndarray, src: int, reuse: list | None = None) -> list:
    """
    Start a wavefront search from cell `src`.

    A wavefront search from cell `src` (flat index) over the grid `cost`: see `settle`; its
    heuristic is zero (Dijkstra) until `wavefront_aim` aims it. `reuse` may give a previous
    state of the same grid, whose arrays are then reset and reused.
    """
    n = cost.size
    if reuse is None or reuse[0].size != n:
        reuse = [np.empty(n), np.empty(n), np.empty(n, dtype=np.bool_),
                 np.empty(BUCKETS, dtype=np.int64),
                 (np.empty(8 * n + 64, dtype=np.int64), np.empty(8 * n + 64),
                  np.empty(8 * n + 64, dtype=np.int64)),  # entries: cell, label, next entry
                 (np.empty(8 * n + 64, dtype=np.int64), np.empty(8 * n + 64)),  # overflow
                 np.empty(4, dtype=np.int64), np.empty(2)]
    heur, dist, done, head, entries, overflow, ints, floats = reuse
    heur.fill(0.0)
    dist.fill(np.inf)
    done.fill(False)
    head.fill(-1)
    dist[src], head[0] = 0.0, 0
    entries[0][0], entries[1][0], entries[2][0] = src, 0.0, -1
    ints[:] = (-1, 1, 0, 0)  # free entry list, entries used, overflow size, bucket
    floats[:] = (0.0, max(float(cost.min()), 1e-9))  # key of bucket 0, bucket width
    # (the source waits in bucket 0 whatever its key: an entry in a bucket before its key's
    # only delays the targets' verdicts, and the source is the only entry until it is taken)
    return [heur, dist, done, head, entries, overflow, ints, floats]


@njit(cache=True)
def wavefront_aim(heur, w, fi, fj, reach, lower):
    """
    Set the search's heuristic toward a cell, in place.

    The search's heuristic (`settle`), in place over the flat grid `heur` of width `w`:
    lower x max(0, distance [cells] to the cell (fi, fj) - reach). With `lower` below the
    least edge cost per cell of length, it never overestimates what is left of a path to a cell
    within `reach` of that one, and it is consistent: along an edge it changes by less than the
    edge costs (by a margin of 1 % when lower = 0.99 x the least cell cost).
    """
    for i in range(heur.size // w):
        di2 = (i - fi) * (i - fi)
        for j in range(w):
            heur[i * w + j] = lower * max(math.sqrt(di2 + (j - fj) * (j - fj)) - reach, 0.0)


@njit(cache=True)
def settle(grid, state, targets, diagonal_half, blocked_cost):
    """
    Settle wavefront labels until those of the targets are final.

    Wavefront labels [cells] (priority 1, eq. 15, through the scan memory): the least path
    costs over the 8-connected grid from the source, found as far as the labels of `targets`
    (flat indices) are final, resumed from where the last call stopped. An edge costs half its
    length [cells] x (cost[a] + cost[b]), times `blocked_cost` when the two cells it squeezes
    between are blocked (its ends; for a diagonal, the other diagonal).
    The search is A*: cells are queued by label + heur (`wavefront_aim`; all zeros is
    Dijkstra), so that it goes toward where the targets lie (the robot) instead of spreading
    evenly from the goal. The queue is a ring of key buckets as wide as the least cell cost
    (Dial's); a cell is processed again if its label drops. A target's label is final once
    every queued key lies in a later bucket than its own label + heur: a path through a queued
    cell costs at least that cell's key minus the target's heur (the heuristic is consistent,
    with a margin far above rounding). Any such order gives the labels of scipy's Dijkstra
    (the definition in test_mld_fast_paths.py): a label is the least sum over the paths from
    the source (float addition is monotone).
    State (from `wavefront_state`, updated in place): labels, processed, buckets' first
    entries, entries (cell, label, next), overflow (cell, label), [free entry, entries used,
    overflow size, bucket], [key of bucket 0, bucket width]. One loop on purpose: with the
    relaxation or the queueing in their own functions it ran 2-4x slower (not inlined).
    Grouped: `grid` is (cost, blocked), `state` the list of `wavefront_state` as a tuple.
    """
    cost, blocked = grid
    heur, dist, done, head, entries, overflow, ints, floats = state
    h, w = cost.shape
    c, wall = cost.ravel(), blocked.ravel()
    cell, label, after = entries
    free, used, spill, k = ints[0], ints[1], ints[2], ints[3]
    base, width = floats[0], floats[1]
    t = 0
    while True:
        # a target's label is final once every queued key lies in a later bucket than its
        # verdict key (_verdict_key)
        while t < targets.size and _bucket(_verdict_key(c, heur, dist, targets[t], width),
                                           base, width) < k:
            t += 1
        if t == targets.size:
            break
        while k < BUCKETS and head[k] < 0:
            k += 1
        if k == BUCKETS:
            free, used, spill, base = _refill(state, free, used, spill, base, width)
            if spill < 0:
                spill, k = 0, 0
                break
            k = 0
            continue
        e = head[k]
        u, key = cell[e], label[e]
        head[k], after[e], free = after[e], free, e  # the entry freed
        if done[u] or key != dist[u]:
            continue  # a stale entry
        done[u] = True
        i, j = u // w, u % w
        for a in range(max(i - 1, 0), min(i + 2, h)):
            for b in range(max(j - 1, 0), min(j + 2, w)):
                v = a * w + b
                if a != i and b != j:  # a diagonal squeezes between the other two cells
                    weight = diagonal_half * (c[u] + c[v])
                    closed = wall[i * w + b] and wall[a * w + j]
                else:
                    weight = 0.5 * (c[u] + c[v])
                    closed = wall[u] and wall[v]
                if closed:
                    weight *= blocked_cost
                d = dist[u] + weight
                if d < dist[v]:
                    dist[v], done[v] = d, False
                    bb = max(_bucket(d + heur[v], base, width), k)  # queued (inline: hot)
                    if bb >= BUCKETS:
                        if spill == overflow[0].size:
                            spill = _drop_stale(dist, done, overflow, spill)
                        overflow[0][spill], overflow[1][spill] = v, d
                        spill += 1
                        continue
                    if free < 0 and used == cell.size:
                        free, used = _compact(dist, done, head, entries)
                    if free >= 0:
                        e, free = free, after[free]
                    else:
                        e, used = used, used + 1
                    cell[e], label[e], after[e] = v, d, head[bb]
                    head[bb] = e
    ints[0], ints[1], ints[2], ints[3] = free, used, spill, k
    floats[0] = base


@njit(cache=True)
def _verdict_key(c, heur, dist, v, least):
    """
    Return the key the queue must pass for the label of `v` to be final.

    The key the queue must pass for the label of target `v` to be final (`settle`): its label
    + heur, less what the last edge into it costs at least beyond what the heuristic counts:
    a path from a queued cell y ends with an edge from a neighbour n, and costs at least
    (label of y + heur[y]) - heur[v] - 1.5 x `least` (heur changes by at most 0.99 x 1.41 x
    the least cell cost between n and v) + (least + c[v]) / 2 (the edge). Inside a wall that
    is about 500: a candidate there is settled as soon as those beside it are, where without
    it the search would go on over the whole grid first (about 0.8 ms a refresh).
    """
    return dist[v] + heur[v] - max(0.5 * (least + c[v]) - 1.5 * least, 0.0)


@njit(cache=True)
def _bucket(value, base, width):
    """Bucket index of a key (monotone in the key; inf: never final)."""
    if value == np.inf:
        return BUCKETS + 1
    return min(math.floor((value - base) / width), BUCKETS)


@njit(cache=True)
def _queue(state, counts, b, v, d):
    """
    Queue cell v with label d in bucket b, or in the overflow (`settle` does it inline).

    `state` as `settle`'s, `counts` (free, used, spill); returns the new counts.
    """
    _, dist, done, head, entries, overflow, _, _ = state
    free, used, spill = counts
    if b >= BUCKETS:
        if spill == overflow[0].size:
            spill = _drop_stale(dist, done, overflow, spill)
        overflow[0][spill], overflow[1][spill] = v, d
        return free, used, spill + 1
    if free < 0 and used == entries[0].size:
        free, used = _compact(dist, done, head, entries)
    e = free
    if e >= 0:
        free = entries[2][e]
    else:
        e, used = used, used + 1
    entries[0][e], entries[1][e], entries[2][e] = v, d, head[b]
    head[b] = e
    return free, used, spill


@njit(cache=True)
def _drop_stale(dist, done, overflow, spill):
    """Keep only the live overflow entries (at most one per cell); returns their number."""
    keep = 0
    for p in range(spill):
        v, d = overflow[0][p], overflow[1][p]
        if d == dist[v] and not done[v]:
            overflow[0][keep], overflow[1][keep] = v, d
            keep += 1
    if keep == overflow[0].size:
        raise ValueError('wavefront overflow full')  # never: live entries <= cells < capacity
    return keep


@njit(cache=True)
def _compact(dist, done, head, entries):
    """Rebuild the buckets with their live entries only (at most one per cell): free, used."""
    cells, labels = np.empty(dist.size, dtype=np.int64), np.empty(dist.size)
    slots, used = np.empty(dist.size, dtype=np.int64), 0
    for b in range(BUCKETS):
        e = head[b]
        head[b] = -1
        while e >= 0:
            v, d = entries[0][e], entries[1][e]
            if d == dist[v] and not done[v]:
                cells[used], labels[used], slots[used] = v, d, b
                used += 1
            e = entries[2][e]
    if used == entries[0].size:
        raise ValueError('wavefront queue full')  # never: live entries <= cells < capacity
    for e in range(used):
        entries[0][e], entries[1][e], entries[2][e] = cells[e], labels[e], head[slots[e]]
        head[slots[e]] = e
    return -1, used


@njit(cache=True)
def _refill(state, free, used, spill, base, width):
    """
    Restart the empty ring at the least live overflow key.

    The ring is empty: restart it at the least live overflow key; returns free, used,
    overflow size (-1: nothing left) and the new key of bucket 0. `state` as `settle`'s.
    """
    heur, dist, done, _, _, overflow, _, _ = state
    keep, low = 0, np.inf
    for p in range(spill):
        v, d = overflow[0][p], overflow[1][p]
        if d == dist[v] and not done[v]:  # live
            overflow[0][keep], overflow[1][keep] = v, d
            keep += 1
            low = min(low, d + heur[v])
    if keep == 0:
        return free, used, -1, base
    spill = 0
    for p in range(keep):
        v, d = overflow[0][p], overflow[1][p]
        free, used, spill = _queue(state, (free, used, spill),
                                   _bucket(d + heur[v], low, width), v, d)
    return free, used, spill, low
