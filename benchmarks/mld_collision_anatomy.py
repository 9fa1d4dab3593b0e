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
How MLD's collisions happen, and how well it predicts obstacles that change course.

    PYTHONPATH=. .venv/bin/python benchmarks/mld_collision_anatomy.py collisions
        [--envs all] [--first-seed 500] [--seeds 100] [--workers 2]
    PYTHONPATH=. .venv/bin/python benchmarks/mld_collision_anatomy.py predictions
        [--envs mix_4,concave_3,maze_3] [--first-seed 500] [--seeds 3]

`collisions` runs MLD headless (as the protocol does) and, for each run that ends in a
collision, prints the obstacle that hit, when it last changed course by more than
`COURSE_CHANGE` (and how far from the robot it was then), the robot's mean speed over the
last second and its distance to the nearest static obstacle or wall of the bounds
(docs/mld.md, "What the collisions have in common").

`predictions` compares, at every scan, the predicted centre of each moving track within
`NEAR` of the robot with where its obstacle really is 0.5 s and 1.0 s later (the truth
shifted by the track's offset from the obstacle's centroid now), separately for obstacles
that change course within the next second and those that do not; for the course changes it
tells how many the prediction foresaw (its own path turned by more than `COURSE_CHANGE`) and,
for the others, how far the nearest surface the tracker bounces predictions off was from the
point where the obstacle turned.
"""

from __future__ import annotations

import argparse
import math
from multiprocessing import Pool
import sys

from mld_nav.harness import run_episode
from mld_nav.mld import tracking
from mld_nav.types import wrap_angle
import numpy as np
import shapely
from sim_world.scenario import load_scenario, PAPER_ENVIRONMENTS

COURSE_CHANGE = 0.35  # [rad] (20 degrees) a change of heading that counts as a turn
NEAR = 2.0  # [m] tracks this close to the robot are scored
LOOK = 10  # scans (1 s at 10 Hz) ahead


def _heading_change(a: float, b: float) -> float:
    return abs(wrap_angle(a - b))


def _by_name(snapshots) -> list[dict]:
    """Per snapshot, its obstacles by name."""
    return [{o.name: o for o in obstacles} for _, obstacles in snapshots]


def anatomy(job) -> dict | None:
    """One run; what its collision was like (None when it had none)."""
    env, seed = job
    spec = load_scenario(env).instantiate(seed, dynamic=True)
    episode = run_episode(spec, 'mld', snapshot_every=1, dynamic=True)
    if episode.metrics.collisions == 0:
        return None
    traj, snaps = episode.trajectory, episode.snapshots
    n = len(snaps) - 1
    robot = shapely.Point(traj.x[n], traj.y[n])
    hit = min(snaps[n][1], key=lambda o: o.polygon.distance(robot))
    walls = shapely.box(*spec.bounds).exterior  # the bounds are walled (WorldSpec)
    out = {'run': f'{env} {seed}', 'hit': hit.name, 'moving': hit.dynamic,
           'speed': math.hypot(hit.vx, hit.vy), 'turned': math.inf, 'turned_gap': math.nan,
           'robot_speed': float(np.mean(traj.v[max(0, n - 10):n + 1])),
           'static_gap': min([robot.distance(s) for s in spec.static_obstacles]
                             + [walls.distance(robot)])}
    if not hit.dynamic:
        return out
    last = math.atan2(hit.vy, hit.vx)
    for k in range(n, max(-1, n - 30), -1):  # the last 3 s
        state = next(o for o in snaps[k][1] if o.name == hit.name)
        if _heading_change(math.atan2(state.vy, state.vx), last) > COURSE_CHANGE:
            out['turned'] = snaps[n][0] - snaps[k][0]
            out['turned_gap'] = state.polygon.distance(shapely.Point(traj.x[k], traj.y[k]))
            break
    return out


def collisions(args) -> int:
    jobs = [(e, s) for s in range(args.first_seed, args.first_seed + args.seeds)
            for e in args.envs]
    with Pool(args.workers) as pool:
        found = [c for c in pool.imap(anatomy, jobs, chunksize=1) if c is not None]
    for c in found:
        what = ('no course change in 3 s' if not math.isfinite(c['turned']) else
                f'turned {c["turned"]:.1f} s before, {c["turned_gap"]:.2f} m away')
        hit = (f'hit by {c["hit"]} at {c["speed"]:.2f} m/s, {what}' if c['moving'] else
               f'ran into the static {c["hit"]}')
        print(f'{c["run"]}: {hit}; robot {c["robot_speed"]:.2f} m/s over the last second, '
              f'{c["static_gap"]:.2f} m from the nearest static obstacle or wall')
    turned = sum(c['turned'] <= 1.3 + 1e-6 for c in found)  # (times are multiples of 0.1 s)
    slow = sum(c['robot_speed'] < 0.35 for c in found)
    print(f'{len(found)} collisions in {len(jobs)} runs; the obstacle turned within 1.3 s '
          f'before in {turned}; the robot under 0.35 m/s over the last second in {slow}')
    return 0


class _Recorder:
    """Keeps, per scan, the predicted tracks and the surfaces their paths bounced off."""

    def __init__(self):
        self.frames = []
        self._surfaces = np.zeros((0, 2))
        predict = tracking.predict_with_bounces

        def with_surfaces(centre, velocity, radius, times, surface_xy):
            self._surfaces = surface_xy
            return predict(centre, velocity, radius, times, surface_xy)

        update = tracking.ObstacleTracker.update

        def recording(tracker, scan, pose, t):
            self._surfaces = np.zeros((0, 2))
            out = update(tracker, scan, pose, t)
            f = tracker.frame
            self.frames.append((round(t, 6), (pose.x, pose.y), f.dyn_centre.copy(),
                                f.dyn_future.copy(), self._surfaces))
            return out

        tracking.predict_with_bounces = with_surfaces
        tracking.ObstacleTracker.update = recording


def predictions(args) -> int:
    recorder = _Recorder()
    turned = {5: [], 10: []}
    kept = {5: [], 10: []}
    foreseen, missed_gap = 0, []
    for env in args.envs:
        for seed in range(args.first_seed, args.first_seed + args.seeds):
            recorder.frames.clear()
            spec = load_scenario(env).instantiate(seed, dynamic=True)
            snaps = run_episode(spec, 'mld', snapshot_every=1, dynamic=True).snapshots
            at = {round(t, 6): k for k, (t, _) in enumerate(snaps)}
            named = _by_name(snaps)
            for t, robot, centre, future, surfaces in recorder.frames:
                k0 = at.get(t)
                if k0 is None or k0 + LOOK >= len(snaps):
                    continue
                moving = [o for o in snaps[k0][1] if o.dynamic]
                for i in range(centre.shape[0]):
                    if math.hypot(centre[i, 0] - robot[0], centre[i, 1] - robot[1]) > NEAR:
                        continue
                    truth = _truth(named, k0, moving, centre[i])
                    if truth is None:
                        continue
                    xy, heading = truth
                    change = [k for k in range(LOOK + 1)
                              if _heading_change(heading[k], heading[0]) > COURSE_CHANGE]
                    offset = centre[i] - xy[0]
                    sink = turned if change else kept
                    for k in (5, 10):
                        sink[k].append(float(np.hypot(*(future[i, k - 1] - xy[k] - offset))))
                    if not change:
                        continue
                    path = np.diff(np.vstack((centre[i], future[i, :LOOK])), axis=0)
                    ways = np.arctan2(path[:, 1], path[:, 0])
                    if any(_heading_change(w, ways[0]) > COURSE_CHANGE for w in ways):
                        foreseen += 1
                    else:
                        bx, by = xy[change[0] - 1]
                        missed_gap.append(float(np.min(np.hypot(surfaces[:, 0] - bx,
                                                                surfaces[:, 1] - by)))
                                          if surfaces.shape[0] else math.inf)
    for label, data in (('course change within 1 s', turned), ('no course change', kept)):
        for k in (5, 10):
            e = np.asarray(data[k])
            if e.size:
                print(f'{label:26s} +{k / 10:.1f} s: n {e.size:5d}  median {np.median(e):.3f} m'
                      f'  rms {np.sqrt(np.mean(e ** 2)):.3f} m')
    gap = np.asarray(missed_gap)
    changes = foreseen + gap.size
    if changes:
        print(f'course changes foreseen by the prediction: {foreseen} of {changes}')
    if gap.size:
        print(f'missed ones, nearest bounce surface to the turning point: '
              f'< 0.35 m {np.mean(gap < 0.35):.2f}, 0.35-0.7 m '
              f'{np.mean((gap >= 0.35) & (gap < 0.7)):.2f}, > 0.7 m {np.mean(gap >= 0.7):.2f}')
    return 0


def _truth(named, k0, moving, centre):
    """
    Return the centroids (LOOK + 1, 2) and headings of the mover nearest `centre`.

    From snapshot `k0` on (`named`: `_by_name`); None when no moving obstacle is within 0.3 m.
    """
    if not moving:
        return None
    cs = np.array([[o.polygon.centroid.x, o.polygon.centroid.y] for o in moving])
    d = np.hypot(*(cs - centre).T)
    j = int(np.argmin(d))
    if d[j] > 0.3:
        return None
    name = moving[j].name
    xy, heading = [], []
    for k in range(LOOK + 1):
        o = named[k0 + k][name]
        xy.append((o.polygon.centroid.x, o.polygon.centroid.y))
        heading.append(math.atan2(o.vy, o.vx))
    return np.array(xy), heading


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    ap.add_argument('what', choices=('collisions', 'predictions'))
    ap.add_argument('--envs', default='')
    ap.add_argument('--first-seed', type=int, default=500)
    ap.add_argument('--seeds', type=int, default=0)
    ap.add_argument('--workers', type=int, default=2)
    args = ap.parse_args(argv)
    default_envs = ('all' if args.what == 'collisions' else 'mix_4,concave_3,maze_3')
    envs = args.envs or default_envs
    args.envs = list(PAPER_ENVIRONMENTS) if envs == 'all' else envs.split(',')
    args.seeds = args.seeds or (100 if args.what == 'collisions' else 3)
    return collisions(args) if args.what == 'collisions' else predictions(args)


if __name__ == '__main__':
    sys.exit(main())
