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
How well the tracker predicts the moving obstacles near the robot, on recorded runs.

    PYTHONPATH=. .venv/bin/python benchmarks/mld_tracker_quality.py --record runs.pkl \
        [--envs mix_4] [--first-seed 0] [--seeds 100]
    PYTHONPATH=. .venv/bin/python benchmarks/mld_tracker_quality.py --evaluate runs.pkl

A closed-loop collision count is a noisy judge of a tracker change: one collision in seven
mix_4 runs, and any change moves the robot, so the runs compared are different runs (the oracle
study, benchmarks/mld_oracle.py, needs 100-200 runs per cell to see anything). This script
judges the tracker alone on the same inputs. `--record` drives the shipped MLD planner through
the runs and keeps what its tracker saw at every step (scan, pose, time) and where every moving
obstacle really was. `--evaluate` feeds those scans to a fresh `ObstacleTracker` of the code
checked out now and scores its frames against the truth: a tracker change is measured on the
very scans it would have to read, pair by pair with the code it replaces (record once, evaluate
in each checkout).

Scored, at every step, for each moving obstacle that is in view (scan points on it), near
the robot (its polygon within `--near` m) and moving (faster than 0.1 m/s):
- *unpredicted*: no predicted track's centre is within mld_oracle.MATCH of its polygon;
- for the predicted ones, the error [m] of the predicted 1 s displacement (predicted centre
  at t + 1 s minus the centre now, against the true one; the truth's centres are minimum
  enclosing circles, so a constant offset between the two centres cancels), and the
  velocity error [m/s].
The obstacles ignore the robot, so the truth at t + 1 s is in the recording (steps without
1 s of recording after them are not scored). A recording is a pickle: evaluate only the
ones you made.
"""

from __future__ import annotations

import argparse
from multiprocessing import Pool
import pickle
import sys

from mld_nav.harness import limits_for, run_episode
from mld_nav.mld.planner import MLDPlanner
from mld_nav.mld.tracking import ObstacleTracker
from mld_oracle import covering_tracks, Truth, View  # (benchmarks/: the truth, what is seen,
import numpy as np
import shapely
# which track covers an obstacle)
from sim_world.scenario import load_scenario
from tqdm import tqdm

MOVING = 0.1  # [m/s] slower obstacles are not scored
AHEAD = 1.0  # [s] the horizon of the scored displacement
FORMAT = 2  # recording format version (2: the truth as mld_oracle.Truth)


class _Recorder(MLDPlanner):
    """The shipped planner, keeping what its tracker was given at every step."""

    def __init__(self, spec):
        super().__init__(limits_for(spec), seed=spec.seed)
        self.inputs = []

    def step(self, scan, pose, velocity, t):
        self.inputs.append((scan, pose, float(t)))
        return super().step(scan, pose, velocity, t)


def record_run(job) -> dict:
    """One closed-loop run (env, seed) of the shipped planner: `record_spec`."""
    env, seed = job
    return record_spec(load_scenario(env).instantiate(seed, dynamic=True))


def record_spec(spec) -> dict:
    """
    Run the shipped planner in `spec` once, closed loop: its tracker's inputs and the truth.

    The inputs are scan, pose and time per step; the truth is an mld_oracle.Truth per time,
    rounded to the us.
    """
    planner = _Recorder(spec)
    episode = run_episode(spec, planner, dynamic=True, snapshot_every=1)
    truth = {round(t, 6): Truth.of_states(t, states) for t, states in episode.snapshots}
    return {'env': spec.name, 'seed': spec.seed, 'collision': bool(episode.metrics.collisions),
            'dt': 1.0 / spec.lidar.rate, 'inputs': planner.inputs, 'truth': truth}


def score_run(run: dict, near: float) -> dict:
    """Score a fresh tracker over the run's inputs against its truth (module docstring)."""
    tracker = ObstacleTracker()
    ahead = int(round(AHEAD / run['dt']))
    k_ahead = int(round(AHEAD / tracker.config.prediction_dt)) - 1  # index of t + 1 s
    seen = unpredicted = 0
    disp_err, vel_err = [], []
    for scan, pose, t in run['inputs']:
        tracker.update(scan, pose, t)
        later = run['truth'].get(round(t + ahead * run['dt'], 6))
        now = run['truth'][round(t, 6)]
        if later is None or len(now.names) == 0:
            continue
        frame = tracker.frame
        scored = ((shapely.distance(now.polygons, shapely.Point(pose.x, pose.y)) <= near)
                  & (np.hypot(*now.velocity.T) > MOVING)
                  & View(now, frame.segments.xy).in_view)
        if not scored.any():
            continue
        future = later.centre[[later.names.index(n) for n in now.names]]  # (same obstacles)
        rows = np.flatnonzero(scored)
        seen += rows.size
        track = covering_tracks(now.polygons[rows], frame.dyn_centre)
        ok = track >= 0
        unpredicted += int((~ok).sum())
        rows, track = rows[ok], track[ok]
        moved = frame.dyn_future[track, k_ahead] - frame.dyn_centre[track]
        true = future[rows] - now.centre[rows]
        disp_err.extend(np.hypot(*(moved - true).T).tolist())
        vel_err.extend(np.hypot(*(frame.dyn_velocity[track] - now.velocity[rows]).T).tolist())
    return {'env': run['env'], 'seed': run['seed'], 'seen': seen, 'unpredicted': unpredicted,
            'disp': disp_err, 'vel': vel_err}


def report(scores: list[dict]) -> str:
    """Report the pooled figures of `score_run`'s results."""
    seen = sum(s['seen'] for s in scores)
    unpredicted = sum(s['unpredicted'] for s in scores)
    disp = np.array([e for s in scores for e in s['disp']])
    vel = np.array([e for s in scores for e in s['vel']])
    if seen == 0 or disp.size == 0:
        return f'{len(scores)} runs: no moving obstacle in view near the robot'
    p = np.percentile(disp, [50, 90, 99])
    return (f'{len(scores)} runs, {seen} obstacle-scans in view near the robot: '
            f'unpredicted {100.0 * unpredicted / seen:.2f} %\n'
            f'  predicted 1 s displacement error [m]: mean {disp.mean():.3f}  p50 {p[0]:.3f}  '
            f'p90 {p[1]:.3f}  p99 {p[2]:.3f}  > 0.5 m {100.0 * np.mean(disp > 0.5):.2f} %\n'
            f'  velocity error [m/s]: mean {vel.mean():.3f}  RMS '
            f'{np.sqrt(np.mean(vel ** 2)):.3f}')


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    mode = ap.add_mutually_exclusive_group(required=True)
    mode.add_argument('--record', metavar='FILE', help='run the shipped planner, save inputs')
    mode.add_argument('--evaluate', metavar='FILE', help="score this checkout's tracker")
    ap.add_argument('--envs', default='mix_4', help='comma-separated environments')
    ap.add_argument('--first-seed', type=int, default=0)
    ap.add_argument('--seeds', type=int, default=100)
    ap.add_argument('--near', type=float, default=2.0,
                    help='[m] score obstacles this near the robot')
    ap.add_argument('--workers', type=int, default=2)
    args = ap.parse_args(argv)
    if args.near <= 0.0:
        ap.error('--near must be positive')
    if args.record:
        jobs = [(e, s) for e in args.envs.split(',')
                for s in range(args.first_seed, args.first_seed + args.seeds)]
        try:
            with Pool(args.workers) as pool:
                runs = list(tqdm(pool.imap(record_run, jobs), total=len(jobs), unit='run'))
        except FileNotFoundError as exc:
            print(f'error: {exc}', file=sys.stderr)
            return 2
        with open(args.record, 'wb') as f:
            pickle.dump({'format': FORMAT, 'runs': runs}, f)
        print(f'{len(runs)} runs recorded to {args.record} '
              f'({sum(r["collision"] for r in runs)} with a collision)')
        return 0
    try:
        with open(args.evaluate, 'rb') as f:
            data = pickle.load(f)
    except (OSError, pickle.UnpicklingError, EOFError) as exc:
        print(f'error: cannot read {args.evaluate}: {exc}', file=sys.stderr)
        return 2
    if not isinstance(data, dict) or data.get('format') != FORMAT:
        print(f'error: {args.evaluate} is not a recording of format {FORMAT}', file=sys.stderr)
        return 2
    runs = data['runs']
    with Pool(args.workers) as pool:
        scores = list(tqdm(pool.imap(_score, [(r, args.near) for r in runs]), total=len(runs),
                           unit='run'))
    print(report(scores))
    return 0


def _score(job) -> dict:
    return score_run(*job)


if __name__ == '__main__':
    sys.exit(main())
