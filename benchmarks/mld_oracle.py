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
Which of MLD's collisions better perception or prediction would have avoided (an oracle study).

    PYTHONPATH=. .venv/bin/python benchmarks/mld_oracle.py
        [--envs mix_4] [--first-seed 0] [--seeds 100] [--workers 2] [--oracles all]
        [--timelines]

Each run is the protocol's run (`run_episode`, moving obstacles). The planner is MLD, and
only what its tracker hands to the decision layers differs: the TrackFrame's predicted
obstacles (centres, velocities, radii, predicted centres) and its points' moving flags. The
decision layers are the shipped ones. The oracles (`ORACLES`):

- `tracked`: the tracker's own frame (what ships; bit for bit the 'mld' planner's run).
- `tracked_true_velocity`: the tracker's predicted tracks, each moving at the true velocity
  of the obstacle whose polygon is nearest its centre (within `MATCH`), reflected off this
  scan's static surfaces as the tracker reflects its predictions: its velocity error alone.
- `tracked_true_state`: as `tracked_true_velocity`, and the matched tracks' centres and radii
  the obstacles' (the disc enclosing each): the tracker still decides what is predicted.
- `tracked_plus_missed`: the tracker's frame, plus each moving obstacle in view (a point of
  this scan on it) that no predicted track covers, with its true state and its points
  flagged moving: what the tracker's detection and classification miss, alone.
- `tracked_true_all`: both: only the tracker's false tracks (no obstacle within `MATCH`)
  are left of its errors.
- `tracked_true_young` / `tracked_true_old`: `tracked_true_all` split by the tracks' age:
  the first corrects the tracks younger than `YOUNG` scans and adds the missed obstacles,
  the second corrects only the older tracks.
- `truth_visible_scan`: the moving obstacles in view with their true states, reflected off
  this scan's static surfaces: a perfect tracker.
- `truth_visible_lagN` (N = 1, 2, 3): as `truth_visible_scan`, with each obstacle's true
  velocity of N scans ago (its position is today's): a perfect tracker that takes N scans to
  see a change of course (a filter needs at least one).
- `truth_now_scan`: the same for every moving obstacle within the lidar's range, seen or
  hidden.
- `truth_now`: those, predicted at constant velocity (the paper's extrapolation, eqs. 11-13,
  with no reflection).
- `truth_now_seen`: reflected off every static surface some scan has seen so far (a sample
  of the world's surfaces within `POINT_TOLERANCE` of a point not on a moving obstacle).
- `truth_now_map`: reflected off every static surface of the world.
- `truth_future`: the obstacles within range at their true future positions over the
  prediction horizon (bounces and random walkers' turns included): perfect prediction.

The simulated obstacles do not react to the robot, so a twin World of the same spec, stepped
with the same period, has them where the run's world will have them; the run's snapshots
check that at every step, to the bit. Centres and radii are the polygons' minimum bounding
circles. `--timelines` adds to each collision the last 20 scans of the obstacle that hit
(`OraclePlanner.timeline`: whether a predicted track covered it, whether it was in view, and
how far off its predicted 1 s displacement was). docs/mld.md ("What a perfect tracker would
change") has the figures.
"""

from __future__ import annotations

import argparse
import dataclasses
from multiprocessing import Pool
import sys

from mld_nav.harness import limits_for, run_episode
from mld_nav.mld.planner import MLDPlanner
from mld_nav.mld.prediction import predict_positions, predict_with_bounces
from mld_nav.types import Twist2D
import numpy as np
import shapely
from sim_world.geometry import polygon_segments, wall_polygons
from sim_world.optimal import optimal_path
from sim_world.scenario import load_scenario
from sim_world.world import World

ORACLES = ('tracked', 'tracked_true_velocity', 'tracked_true_state', 'tracked_plus_missed',
           'tracked_true_all', 'tracked_true_young', 'tracked_true_old', 'truth_visible_scan',
           'truth_visible_lag1', 'truth_visible_lag2', 'truth_visible_lag3', 'truth_now_scan',
           'truth_now', 'truth_now_seen', 'truth_now_map', 'truth_future')
POINT_TOLERANCE = 0.03  # [m] a scan point this near a moving obstacle's polygon is its point
MATCH = 0.3  # [m] a track whose centre is this near an obstacle's polygon is that obstacle
YOUNG = 10  # scans: a track this old or older is old (`tracked_true_young`, `_old`)
SURFACE_STEP = 0.05  # [m] spacing of the world's surface samples (`truth_now_seen`, `_map`)
_STILL = Twist2D(0.0, 0.0)  # the twin's robot stands still (the obstacles ignore it)


@dataclasses.dataclass(frozen=True)
class Truth:
    """The moving obstacles at one time: polygons (n,), enclosing discs, velocities."""

    t: float
    names: tuple[str, ...]
    polygons: np.ndarray
    centre: np.ndarray  # [m] (n, 2)
    radius: np.ndarray  # [m] (n,)
    velocity: np.ndarray  # [m/s] (n, 2)

    @staticmethod
    def of(world: World) -> Truth:
        return Truth.of_states(world.t, world.obstacle_states())

    @staticmethod
    def of_states(t: float, states) -> Truth:
        """Return the moving ones of `states` (World.obstacle_states, or a run's snapshot) at t."""
        movers = [o for o in states if o.dynamic]
        polys = np.array([o.polygon for o in movers], dtype=object)
        circle = shapely.minimum_bounding_circle(polys)
        centre = shapely.get_coordinates(shapely.centroid(circle)).reshape(-1, 2)
        return Truth(t, tuple(o.name for o in movers), polys, centre,
                     shapely.minimum_bounding_radius(polys),
                     np.array([(o.vx, o.vy) for o in movers]).reshape(-1, 2))


def surface_samples(segs: np.ndarray):
    """
    Return points every SURFACE_STEP or less along segments (n, 4).

    The reflections need no normals of the surface: a disc's contact normal is the line from
    the point to its centre (departure 28).
    """
    xy = []
    for x0, y0, x1, y1 in segs:
        length = float(np.hypot(x1 - x0, y1 - y0))
        n = max(1, int(np.ceil(length / SURFACE_STEP)))
        f = (np.arange(n) + 0.5) / n
        xy.append(np.column_stack([x0 + f * (x1 - x0), y0 + f * (y1 - y0)]))
    return np.vstack(xy)


class Twin:
    """A twin World that runs ahead: the moving obstacles now and over the horizon."""

    def __init__(self, spec, horizon_steps: int):
        self.world = World(spec)
        self.dt = 1.0 / spec.lidar.rate
        self.k = horizon_steps
        self.buffer = [Truth.of(self.world)]  # from the planner's time on
        self.history = []  # the Truth handed out at each step (for `check`)
        segs = polygon_segments(list(wall_polygons(spec.bounds, spec.wall_thickness))
                                + list(spec.static_obstacles))
        self.surface_xy = surface_samples(segs)
        self.surface_tree = shapely.STRtree(shapely.points(self.surface_xy))
        self.surface_seen = np.zeros(self.surface_xy.shape[0], dtype=bool)

    def at(self, t: float) -> tuple[Truth, np.ndarray]:
        """Return the obstacles at time t [s], and their true future centres (n, K, 2)."""
        while len(self.buffer) > 1 and self.buffer[0].t < t - 1e-9:
            self.buffer.pop(0)
        if abs(self.buffer[0].t - t) > 1e-9:
            raise RuntimeError(f'twin out of step: planner at t={t}, twin at '
                               f'{self.buffer[0].t}')
        while len(self.buffer) < self.k + 1:
            self.world.step(_STILL, self.dt)
            self.buffer.append(Truth.of(self.world))
        self.history.append(self.buffer[0])
        future = np.stack([b.centre for b in self.buffer[1:self.k + 1]], axis=1)
        return self.buffer[0], future

    def check(self, snapshots) -> None:
        """Raise unless the twin's obstacles were the run's, to the bit, at every step."""
        for (t, states), truth in zip(snapshots, self.history):
            polys = [o.polygon for o in states if o.dynamic]
            if t != truth.t or not all(shapely.equals_exact(a, b, 0.0)
                                       for a, b in zip(polys, truth.polygons)):
                raise RuntimeError(f'the twin differs from the run at t={t}')


class View:
    """Which scan points (xy) lie on which moving obstacle of `truth`, once per step."""

    def __init__(self, truth: Truth, xy: np.ndarray):
        self.tree = shapely.STRtree(truth.polygons)
        self.on = self.tree.query(shapely.points(xy), predicate='dwithin',
                                  distance=POINT_TOLERANCE)  # (point rows, obstacle rows)
        self.on_mover = np.zeros(xy.shape[0], dtype=bool)  # per point
        self.on_mover[self.on[0]] = True
        self.in_view = np.zeros(len(truth.polygons), dtype=bool)  # per obstacle
        self.in_view[self.on[1]] = True


def covering_tracks(polygons: np.ndarray, centres: np.ndarray) -> np.ndarray:
    """
    Return, per obstacle polygon, the row of the nearest predicted track in `centres` (k, 2).

    -1 when no predicted track is within MATCH of it.
    """
    track = np.full(len(polygons), -1)
    if centres.shape[0] and len(polygons):
        d = shapely.distance(polygons[:, None], shapely.points(centres)[None, :])
        near = d.argmin(axis=1)
        ok = d[np.arange(near.size), near] <= MATCH
        track[ok] = near[ok]
    return track


class OraclePlanner(MLDPlanner):
    """MLD whose decision layers get what `oracle` knows (see the module docstring)."""

    def __init__(self, spec, oracle: str, watch: bool = False):
        if oracle not in ORACLES:
            raise ValueError(f'unknown oracle {oracle!r}; choose from {ORACLES}')
        super().__init__(limits_for(spec), seed=spec.seed)
        self.oracle = oracle
        self.range = spec.lidar.range_max
        self.twin = Twin(spec, len(self.tracker.times)) if oracle != 'tracked' or watch \
            else None
        self.watched = [] if watch else None  # per step, what `timeline` reads

    def _decide(self, frame, pose, ref, t, goal_distance):
        if self.twin is not None:
            truth, future = self.twin.at(t)
            view = View(truth, frame.segments.xy)
            if self.oracle != 'tracked':
                frame = self._oracle_frame(frame, pose, truth, future, view)
            if self.watched is not None:
                self._watch(frame, truth, future, view)
        return super()._decide(frame, pose, ref, t, goal_distance)

    def _watch(self, frame, truth, future, view):
        """Record each obstacle's coverage by the frame and its predicted 1 s displacement."""
        ahead = int(round(1.0 / self.config.prediction_dt)) - 1  # index of t + 1 s
        track = covering_tracks(truth.polygons, frame.dyn_centre)
        error = np.full(len(truth.polygons), np.nan)
        ok = track >= 0
        moved = frame.dyn_future[track[ok], ahead] - frame.dyn_centre[track[ok]]
        true = future[ok, ahead] - truth.centre[ok]
        error[ok] = np.hypot(*(moved - true).T)
        self.watched.append((truth.names, view.in_view, track, error))

    def timeline(self, name: str, scans: int = 20) -> tuple[str, list[float]]:
        """
        Return the last `scans` of obstacle `name`, and the error of its predicted displacement.

        Each scan is one mark: P predicted and in view, c predicted unseen, v in view unpredicted,
        h neither; the error [m] is that of its predicted 1 s displacement.
        """
        marks, errors = '', []
        for names, in_view, track, error in self.watched[-scans:]:
            j = names.index(name)
            marks += ('P' if in_view[j] else 'c') if track[j] >= 0 else (
                'v' if in_view[j] else 'h')
            errors.append(round(float(error[j]), 2))
        return marks, errors

    def _oracle_frame(self, frame, pose, truth, future, view):
        seg = frame.segments
        if self.oracle == 'truth_now_seen':
            self._see_surfaces(seg.xy[~view.on_mover])
        if self.oracle.startswith('tracked_'):
            return self._corrected(frame, truth, view, self._surfaces(seg, view.tree))
        near = np.hypot(*(truth.centre - (pose.x, pose.y)).T) - truth.radius <= self.range
        velocity = truth.velocity
        if self.oracle.startswith('truth_visible'):
            near &= view.in_view
        if self.oracle.startswith('truth_visible_lag'):
            lag = int(self.oracle.removeprefix('truth_visible_lag'))
            history = self.twin.history
            velocity = history[max(0, len(history) - 1 - lag)].velocity
        if self.oracle == 'truth_now':
            future = predict_positions(truth.centre, velocity, frame.times)
        elif self.oracle != 'truth_future':
            future = predict_with_bounces(truth.centre, velocity, truth.radius,
                                          frame.times, self._surfaces(seg, view.tree))
        return dataclasses.replace(
            frame, point_dynamic=view.on_mover,
            point_settled=frame.point_settled & ~view.on_mover,
            dyn_centre=truth.centre[near], dyn_velocity=velocity[near],
            dyn_radius=truth.radius[near], dyn_future=future[near],
            dyn_age=np.zeros(int(np.count_nonzero(near)), dtype=np.int64),  # (no tracks)
            dyn_id=-1 - np.flatnonzero(near))  # each obstacle's own (negative) id

    def _see_surfaces(self, static_xy: np.ndarray) -> None:
        seen = self.twin.surface_tree.query(shapely.points(static_xy), predicate='dwithin',
                                            distance=POINT_TOLERANCE)
        self.twin.surface_seen[seen[1]] = True

    def _surfaces(self, seg, tree):
        """Return the static surface points the oracle's predictions reflect off."""
        tw = self.twin
        if self.oracle == 'truth_now_map':
            return tw.surface_xy
        if self.oracle == 'truth_now_seen':
            return tw.surface_xy[tw.surface_seen]
        keep = np.ones(seg.chord_mid.shape[0], dtype=bool)  # this scan's chords off movers
        keep[tree.query(shapely.points(seg.chord_mid), predicate='dwithin',
                        distance=POINT_TOLERANCE)[0]] = False
        return seg.chord_mid[keep]

    def _corrected(self, frame, truth, view, surfaces):
        """Return the tracker's frame with the corrections of a `tracked_*` oracle."""
        c, v, r = frame.dyn_centre.copy(), frame.dyn_velocity.copy(), frame.dyn_radius.copy()
        covered = np.zeros(len(truth.polygons), dtype=bool)  # some track within MATCH
        if c.shape[0]:
            centres = shapely.points(c)
            idx, dist = view.tree.query_nearest(centres, return_distance=True,
                                                all_matches=False)
            ok = dist <= MATCH
            if self.oracle in ('tracked_true_young', 'tracked_true_old'):
                young = frame.dyn_age[idx[0]] < YOUNG  # by the tracker's age of each track
                ok &= young if self.oracle == 'tracked_true_young' else ~young
            track, obstacle = idx[0][ok], idx[1][ok]
            covered[view.tree.query(centres, predicate='dwithin', distance=MATCH)[1]] = True
            if self.oracle != 'tracked_plus_missed':
                v[track] = truth.velocity[obstacle]
            if self.oracle not in ('tracked_true_velocity', 'tracked_plus_missed'):
                c[track], r[track] = truth.centre[obstacle], truth.radius[obstacle]
        point_dynamic, age, ids = frame.point_dynamic, frame.dyn_age, frame.dyn_id
        if self.oracle in ('tracked_plus_missed', 'tracked_true_all', 'tracked_true_young'):
            add = np.flatnonzero(view.in_view & ~covered)
            c, v = np.vstack([c, truth.centre[add]]), np.vstack([v, truth.velocity[add]])
            r = np.concatenate([r, truth.radius[add]])
            age = np.concatenate([age, np.zeros(add.size, dtype=np.int64)])  # (no tracks)
            ids = np.concatenate([ids, -1 - add])  # each obstacle's own (negative) id
            point_dynamic = point_dynamic.copy()
            point_dynamic[view.on[0][np.isin(view.on[1], add)]] = True
        if self.oracle == 'tracked_plus_missed':  # the tracker's own predictions kept
            added = predict_with_bounces(c[len(frame.dyn_centre):], v[len(frame.dyn_centre):],
                                         r[len(frame.dyn_centre):], frame.times, surfaces)
            future = np.concatenate([frame.dyn_future, added], axis=0)
        else:
            future = predict_with_bounces(c, v, r, frame.times, surfaces)
        return dataclasses.replace(
            frame, point_dynamic=point_dynamic,
            point_settled=frame.point_settled & ~point_dynamic, dyn_centre=c, dyn_velocity=v,
            dyn_radius=r, dyn_future=future, dyn_age=age, dyn_id=ids)


def one_run(job) -> dict:
    """
    Run (env, seed, oracle[, watch]) once: its outcome, and what hit the robot.

    With `watch`, the last 20 scans of what hit it (`OraclePlanner.timeline`).
    """
    env, seed, oracle, *watch = job
    spec = load_scenario(env).instantiate(seed, dynamic=True)
    try:
        optimal = optimal_path(spec)[0]
    except Exception:  # noqa: BLE001 - the optimum is a reference, not the run
        optimal = float('nan')
    planner = OraclePlanner(spec, oracle, watch=bool(watch and watch[0]))
    episode = run_episode(spec, planner, optimal_length=optimal, dynamic=True,
                          snapshot_every=1)
    if planner.twin is not None:
        planner.twin.check(episode.snapshots)
    m = episode.metrics
    hit = ''
    if m.collisions:  # the obstacle nearest the robot at contact, and how it moves
        traj = episode.trajectory
        spot = shapely.Point(traj.x[-1], traj.y[-1])
        nearest = min(episode.snapshots[-1][1], key=lambda o: o.polygon.distance(spot))
        kinds = {o.name: o.motion.kind for o in spec.dynamic_obstacles}
        hit = f'{nearest.name} ({kinds.get(nearest.name, "static")})'
        if planner.watched is not None and nearest.name in planner.watched[-1][0]:
            marks, errors = planner.timeline(nearest.name)
            hit += f' {marks} {errors[-12:]}'
    return {'env': env, 'seed': seed, 'oracle': oracle, 'success': bool(m.success), 'hit': hit,
            'collision': bool(m.collisions), 'optimality': float(m.optimality)}


def summary(rows: list[dict], oracles, envs) -> str:
    """One line per oracle and environment, and the seeds that failed."""
    out = [f'{"oracle":22s} {"env":10s} runs success collisions other optimality']
    for o in oracles:
        for e in envs:
            r = [x for x in rows if x['oracle'] == o and x['env'] == e]
            col = [(x['seed'], x['hit']) for x in r if x['collision']]
            other = [x['seed'] for x in r if not x['success'] and not x['collision']]
            ok = [x['optimality'] for x in r if x['success']]
            opt = 100 * float(np.mean(ok)) if ok else float('nan')
            success = 100 * len(ok) / len(r)
            out.append(f'{o:22s} {e:10s} {len(r):4d} {success:6.1f} % {len(col):6d} '
                       f'{len(other):9d} {opt:6.1f} %')
            out += [f'{"":22s} seed {seed} hit by {hit}' for seed, hit in col]
            if other:
                out.append(f'{"":22s} other failures at seeds {other}')
    return '\n'.join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    ap.add_argument('--envs', default='mix_4', help='comma-separated environments')
    ap.add_argument('--first-seed', type=int, default=0)
    ap.add_argument('--seeds', type=int, default=100)
    ap.add_argument('--workers', type=int, default=2)
    ap.add_argument('--oracles', default='all', help=f'comma-separated, of {ORACLES}')
    ap.add_argument('--timelines', action='store_true',
                    help='with each collision, the last 20 scans of the obstacle that hit: '
                         'P predicted in view, c predicted unseen, v seen unpredicted, h '
                         'neither, and the error of its predicted 1 s displacement [m]')
    args = ap.parse_args(argv)
    oracles = list(ORACLES) if args.oracles == 'all' else args.oracles.split(',')
    bad = [o for o in oracles if o not in ORACLES]
    if bad:
        ap.error(f'unknown oracle(s) {bad}; choose from {", ".join(ORACLES)}')
    envs = args.envs.split(',')
    jobs = [(e, s, o, args.timelines) for o in oracles for e in envs
            for s in range(args.first_seed, args.first_seed + args.seeds)]
    from tqdm import tqdm
    with Pool(args.workers) as pool:
        rows = list(tqdm(pool.imap(one_run, jobs, chunksize=1), total=len(jobs), unit='run',
                         file=sys.stderr))
    print(summary(rows, oracles, envs))
    return 0


if __name__ == '__main__':
    sys.exit(main())
