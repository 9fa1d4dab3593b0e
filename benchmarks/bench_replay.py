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
Replay throughput (scans per second) and peak memory on long bags.

Generates synthetic recordings (`mld_nav.replay.synth`: 360-beam scans at 10 Hz, odometry,
/cmd_vel, /clock) of increasing length, then replays each in a fresh process and prints its
throughput and peak RSS. The replay streams, so the peak RSS must not grow with the bag
(only a compact trajectory of ~100 B a step does). Two planners: 'null' (answers at once:
the cost of reading, pairing and bookkeeping alone) and 'mld' (the real planner, on a
shorter bag: its step time dominates). Timings on a shared 2-core machine are noisy; run on
an idle one and read the medians of --repeat runs.

    PYTHONPATH=. .venv/bin/python benchmarks/bench_replay.py [--scans 10000,50000]
        [--mld-scans 3000] [--storage mcap] [--outputs] [--repeat 1]
"""

from __future__ import annotations

import argparse
import json
import pathlib
import resource
import statistics
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mld_nav.planner_base import Planner  # noqa: E402
from mld_nav.types import Decision, Twist2D  # noqa: E402


class NullPlanner(Planner):
    """Answers every step with a zero command: measures the replay machinery alone."""

    name = 'null'

    def __init__(self, limits=None, seed: int = 0, **params) -> None:
        pass

    def reset(self, goal, static_map=None) -> None:
        pass

    def step(self, scan, pose, velocity, t) -> Decision:
        return Decision(Twist2D(0.0, 0.0))


def child(bag: str, planner: str, outputs: bool) -> None:
    """Replay one bag in this process; print a JSON line of figures."""
    import mld_nav.harness  # noqa: F401 - imported up front (scipy): not replay time
    from mld_nav.replay.offline import build_planner, replay_bag, ReplayConfig
    from mld_nav.replay.outputs import AnnotatedBagSink, CsvSink
    from mld_nav.types import Goal
    sinks, out = [], pathlib.Path(bag).parent / f'out_{planner}'
    if outputs:
        out.mkdir(exist_ok=True)
        sinks = [CsvSink(out / 'steps.csv'), AnnotatedBagSink(out / f'ann{time.time_ns()}')]
    config = ReplayConfig(planner='mld' if planner == 'mld' else 'null',
                          goal=Goal(-3.0, 0.0, 0.3), copy_all=outputs)
    instance = NullPlanner() if planner == 'null' else build_planner(config)
    t0 = time.perf_counter()
    result = replay_bag(bag, config, sinks, planner=instance)
    wall = time.perf_counter() - t0
    rss = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0  # [MiB] (Linux: KiB)
    print(json.dumps({'steps': result.steps, 'wall': wall, 'rss_mib': rss,
                      'p50_ms': result.step_time.get('p50', 0.0) * 1e3,
                      'p99_ms': result.step_time.get('p99', 0.0) * 1e3}))


def run_child(bag: pathlib.Path, planner: str, outputs: bool) -> dict:
    cmd = [sys.executable, __file__, '--child', str(bag), planner]
    if outputs:
        cmd.append('--outputs')
    out = subprocess.run(cmd, capture_output=True, text=True, check=True, cwd=ROOT)
    return json.loads(out.stdout.strip().splitlines()[-1])


def make_bag(tmp: pathlib.Path, n: int, storage: str) -> tuple[pathlib.Path, float, float]:
    from mld_nav.replay.synth import write_synthetic_bag
    t0 = time.perf_counter()
    bag = write_synthetic_bag(tmp / f'bag_{storage}_{n}', n, storage=storage, beams=360)
    size = sum(f.stat().st_size for f in bag.iterdir()) / 2**20
    return bag, time.perf_counter() - t0, size


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--scans', default='10000,50000', help='bag lengths for the null planner')
    p.add_argument('--mld-scans', type=int, default=3000, help='bag length for MLD (0: skip)')
    p.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap')
    p.add_argument('--outputs', action='store_true', help='also write CSV + annotated bag')
    p.add_argument('--repeat', type=int, default=1)
    p.add_argument('--child', nargs=2, metavar=('BAG', 'PLANNER'), help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.child:
        child(a.child[0], a.child[1], a.outputs)
        return 0
    jobs = [(int(n), 'null') for n in a.scans.split(',') if n]
    if a.mld_scans:
        jobs.append((a.mld_scans, 'mld'))
    print(f'replay benchmark ({a.storage}, 360 beams, outputs: {a.outputs}); medians of '
          f'{a.repeat} run(s)')
    with tempfile.TemporaryDirectory(prefix='bench_replay_') as tmp:
        for n, planner in jobs:
            bag, t_write, size = make_bag(pathlib.Path(tmp), n, a.storage)
            runs = [run_child(bag, planner, a.outputs) for _ in range(a.repeat)]
            wall = statistics.median(r['wall'] for r in runs)
            rss = statistics.median(r['rss_mib'] for r in runs)
            print(f'{planner:>4} {n:>6} scans, bag {size:7.1f} MiB (written in {t_write:5.1f} '
                  f's): {runs[0]["steps"] / wall:7.0f} scans/s, peak RSS {rss:6.1f} MiB, '
                  f'step p50 {runs[0]["p50_ms"]:.3f} ms p99 {runs[0]["p99_ms"]:.3f} ms')
            for f in bag.iterdir():
                f.unlink()
    return 0


if __name__ == '__main__':
    sys.exit(main())
