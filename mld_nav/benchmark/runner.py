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
The benchmark runner: planners x environments x seeds x obstacle modes, in parallel, resumable.

Each run is a pure function of (world source, seed, planner, obstacle mode, fault preset): the
world is drawn from the source with the seed (a scenario file, or `family:<name>` for a
procedural family of `sim_world.families`), the fault preset (`sim_world.faults`) is applied
to it, the planner is seeded with the seed, and nothing else is random. So the
same run gives the same metrics on any number of worker processes. Every finished run is
appended at once, as one JSON line, to `runs.jsonl`; a rerun reads the file, skips the runs it
holds and does only the rest. A line that cannot be read is reported and skipped.

Each record carries the fingerprint of the code that made it (`code_version`: the sources of
mld_nav and sim_world). A rerun counts the runs it holds that other code made (*stale*: a
planner changed since, and its old runs would be mixed with new ones in one table) and, with
`rerun_stale`, does them again; the newer line of a key is the one read.
"""

from __future__ import annotations

import contextlib
import dataclasses
from dataclasses import asdict, dataclass, field
import functools
import hashlib
import json
import multiprocessing
from pathlib import Path
import signal
import sys
import threading
import time
import warnings

from mld_nav.metrics import RunMetrics

__all__ = ['RunKey', 'Job', 'RunRecord', 'make_jobs', 'run_job', 'read_results', 'run_jobs',
           'world_for', 'RESULTS_FILE', 'NONDETERMINISTIC_FIELDS', 'FAMILY_PREFIX',
           'code_version']

RESULTS_FILE = 'runs.jsonl'


@functools.lru_cache(maxsize=1)
def code_version() -> str:
    """Fingerprint (12 hex digits) of the Python sources of mld_nav and sim_world, as loaded."""
    import mld_nav
    import sim_world
    digest = hashlib.sha256()
    for package in (mld_nav, sim_world):
        root = Path(package.__file__).resolve().parent
        for source in sorted(root.rglob('*.py')):
            digest.update(source.relative_to(root.parent).as_posix().encode())
            digest.update(source.read_bytes())
    return digest.hexdigest()[:12]


# wall-clock fields: they differ between two executions of the same run
NONDETERMINISTIC_FIELDS = ('runtime_planner', 'runtime_total', 'step_time_p50', 'step_time_p99')


@dataclass(frozen=True, order=True)
class RunKey:
    """What identifies a run: sorted by environment, planner, mode, seed, fault preset."""

    scenario: str  # environment name (the scenario file's stem, or the family's name)
    planner: str
    mode: str  # 'dynamic' | 'static'
    seed: int
    faults: str = 'clean'  # fault preset (sim_world.faults)

    def as_tuple(self) -> tuple[str, str, str, int, str]:
        """Return the key as a plain tuple."""
        return (self.scenario, self.planner, self.mode, self.seed, self.faults)


@dataclass(frozen=True)
class Job:
    """One run to do: its key and the scenario file it reads."""

    key: RunKey
    path: str  # scenario file
    planner_params: tuple[tuple[str, object], ...] = ()
    time_cap: float | None = None  # [s] cap on the scenario's time limit (quick protocols)


@dataclass
class RunRecord:
    """One finished run, as written to runs.jsonl."""

    key: RunKey
    metrics: RunMetrics
    path: str = ''
    # [s] wall-clock: 'optimal' (visibility graph), 'instantiate', 'episode', 'planner'
    timing: dict = field(default_factory=dict)
    error: str = ''  # the exception, if the run could not be done at all
    time_cap: float | None = None  # [s] the job's cap on the time limit, if any
    # [m] optimal length to the goal point (metrics.optimal_length is to the tolerance disc)
    optimal_point: float | None = None
    code: str = ''  # code_version() of the code that made it ('' in older files: unknown)
    world: str = ''  # the drawn world's name (a family's names say its draw: level, robot...)

    def to_json(self) -> str:
        """One JSON line (no trailing newline)."""
        return json.dumps({'key': asdict(self.key), 'path': self.path,
                           'metrics': self.metrics.to_dict(), 'timing': self.timing,
                           'error': self.error, 'time_cap': self.time_cap,
                           'optimal_point': self.optimal_point, 'code': self.code,
                           'world': self.world}, sort_keys=True)

    @staticmethod
    def from_json(line: str) -> RunRecord:
        """Inverse of `to_json`; a malformed line raises ValueError."""
        try:
            data = json.loads(line)
            key = RunKey(**data['key'])
            metrics = RunMetrics.from_dict(data['metrics'])
        except (json.JSONDecodeError, KeyError, TypeError) as exc:
            raise ValueError(f'{type(exc).__name__}: {exc}') from exc
        if key.mode not in ('dynamic', 'static') or not isinstance(key.seed, int) or \
                not isinstance(key.faults, str):
            raise ValueError(f'bad key {data["key"]!r}')
        return RunRecord(key, metrics, data.get('path', ''), data.get('timing') or {},
                         data.get('error') or '', data.get('time_cap'),
                         data.get('optimal_point'), str(data.get('code') or ''),
                         str(data.get('world') or ''))


def make_jobs(envs: dict[str, str], planners: list[str], seeds: list[int],
              modes: list[str], time_cap: float | None = None,
              faults: tuple[str, ...] = ('clean',)) -> list[Job]:
    """All combinations, interleaved so that slow environments spread over the workers."""
    jobs = [Job(RunKey(env, planner, mode, seed, fault), path, time_cap=time_cap)
            for seed in seeds for fault in faults for mode in modes
            for env, path in envs.items() for planner in planners]
    return jobs


FAMILY_PREFIX = 'family:'  # a job path naming a procedural family instead of a file


@functools.lru_cache(maxsize=64)
def _scenario(path: str):
    """
    Return what a job's path names: a scenario file, or a family.

    Both have `instantiate`.
    """
    if path.startswith(FAMILY_PREFIX):
        from sim_world.families import get_family
        return get_family(path[len(FAMILY_PREFIX):])
    from sim_world.scenario import load_scenario
    return load_scenario(path)


def world_for(path: str, key: RunKey, time_cap: float | None = None):
    """
    Return the WorldSpec a run drives in.

    Drawn for its seed and mode, faults applied, capped.
    """
    spec = _scenario(path).instantiate(key.seed, dynamic=key.mode == 'dynamic')
    if key.faults != 'clean':
        from sim_world.faults import apply_faults
        spec = apply_faults(spec, key.faults)
    return capped(spec, time_cap)


@functools.lru_cache(maxsize=256)
def _optimal(path: str, seed: int) -> tuple[float, float, float]:
    """
    Optimal lengths [m] through the static obstacles of the seed's world, and the seconds taken.

    (to the goal's tolerance disc, where a run ends: the one optimality uses; to the goal point,
    the paper's and docs/design.md's "optimal length"; seconds).
    """
    from sim_world.optimal import optimal_lengths
    t0 = time.perf_counter()
    to_point, to_disc = optimal_lengths(_scenario(path).instantiate(seed, dynamic=True))
    return float(to_disc), float(to_point), time.perf_counter() - t0


class RunTimeout(Exception):
    """A run took more than RUN_WALL_LIMIT seconds of wall-clock time."""


RUN_WALL_LIMIT = 600  # [s] a run (a hung planner) is abandoned after this long


@contextlib.contextmanager
def _wall_limit(seconds: int):
    """Raise RunTimeout in this (main) thread after `seconds`, where SIGALRM exists."""
    usable = hasattr(signal, 'SIGALRM') and threading.current_thread() is threading.main_thread()
    if not usable:
        yield
        return

    def expire(signum, frame):
        raise RunTimeout(f'run exceeded {seconds} s of wall-clock time')

    previous = signal.signal(signal.SIGALRM, expire)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)


def run_job(job: Job) -> RunRecord:
    """Do one run; an exception (or a hang) becomes a record with `error` set, never a crash."""
    with _wall_limit(RUN_WALL_LIMIT):
        return _run_job(job)


def capped(spec, time_cap: float | None):
    """`spec` with its time limit capped at `time_cap` [s] (None: no cap), as a job runs it."""
    if time_cap is not None and time_cap < spec.time_limit:
        return dataclasses.replace(spec, time_limit=float(time_cap))
    return spec


def _run_job(job: Job) -> RunRecord:
    from mld_nav.harness import run_episode
    key = job.key
    timing: dict = {}
    try:
        t0 = time.perf_counter()
        spec = world_for(job.path, key, job.time_cap)
        timing['instantiate'] = time.perf_counter() - t0
        hits = _optimal.cache_info().hits
        optimal, optimal_point, timing['optimal'] = _optimal(job.path, key.seed)
        if _optimal.cache_info().hits > hits:
            timing['optimal'] = 0.0  # computed for an earlier run of this seed
        episode = run_episode(spec, key.planner, optimal_length=optimal,
                              planner_params=dict(job.planner_params),
                              dynamic=key.mode == 'dynamic')
        m = episode.metrics
        timing['episode'] = m.runtime_total
        timing['planner'] = m.runtime_planner
        m.scenario = key.scenario
        return RunRecord(key, m, job.path, timing, time_cap=job.time_cap,
                         optimal_point=optimal_point, code=code_version(), world=spec.name)
    except Exception as exc:  # noqa: BLE001 - a broken run must not stop the benchmark
        m = RunMetrics(scenario=key.scenario, planner=key.planner, seed=key.seed,
                       dynamic=key.mode == 'dynamic', reason=f'error: {type(exc).__name__}')
        return RunRecord(key, m, job.path, timing, f'{type(exc).__name__}: {exc}',
                         job.time_cap, code=code_version())


def read_results(path: Path) -> dict[RunKey, RunRecord]:
    """Return the runs held by a results file; a corrupted line is warned about and skipped."""
    out: dict[RunKey, RunRecord] = {}
    if not path.exists():
        return out
    with path.open(encoding='utf-8', errors='replace') as f:
        for number, line in enumerate(f, 1):
            if not line.strip():
                continue
            try:
                rec = RunRecord.from_json(line)
            except ValueError as exc:
                warnings.warn(f'{path}:{number}: skipping a corrupted results line ({exc})',
                              stacklevel=2)
                continue
            out[rec.key] = rec
    return out


def _open_for_append(path: Path):
    """Open for appending; a last line cut short by an interruption is closed first."""
    path.parent.mkdir(parents=True, exist_ok=True)
    needs_newline = path.exists() and path.stat().st_size > 0 and \
        path.read_bytes()[-1:] != b'\n'
    f = path.open('a', encoding='utf-8')
    if needs_newline:
        f.write('\n')
    return f


def _progress(total: int, initial: int, enabled: bool):
    from tqdm import tqdm
    tqdm.monitor_interval = 0  # no monitor thread: the pool forks from this process
    return tqdm(total=total, initial=initial, unit='run', dynamic_ncols=True,
                disable=not enabled, file=sys.stderr, smoothing=0.05)


def run_jobs(jobs: list[Job], results: Path, workers: int = 1, progress: bool = True,
             limit: int | None = None, rerun_stale: bool = False) -> dict:
    """
    Do the jobs not yet in `results`, appending each record as soon as it is done.

    A job held in `results` but made by other code (`code_version`, or none recorded) is
    *stale*: kept and counted, or done again with `rerun_stale`. `limit` stops after that
    many new runs (to test interruption). Returns a summary: done before, of them stale, run
    now, errors, elapsed [s].
    """
    done = read_results(results)
    here = code_version()
    kept = [j for j in jobs if j.key in done and done[j.key].time_cap == j.time_cap]
    stale = {j.key for j in kept if done[j.key].code != here}
    if rerun_stale:
        kept = [j for j in kept if j.key not in stale]
        stale = set()
    kept_keys = {j.key for j in kept}
    todo = [j for j in jobs if j.key not in kept_keys]
    if limit is not None:
        todo = todo[:limit]
    held = len(kept)
    t0 = time.perf_counter()
    errors = 0
    with _open_for_append(results) as f, _progress(held + len(todo), held, progress) as bar:
        for rec in _execute(todo, workers):
            f.write(rec.to_json() + '\n')
            f.flush()
            errors += bool(rec.error)
            bar.update(1)
    return {'before': held, 'stale': len(stale), 'ran': len(todo), 'errors': errors,
            'elapsed': time.perf_counter() - t0, 'workers': workers}


def _execute(todo: list[Job], workers: int):
    """Yield records as they finish: in this process, or over a pool of `workers`."""
    if workers <= 1 or len(todo) <= 1:
        for job in todo:
            yield run_job(job)
        return
    _preload(todo)  # forked workers then share the parent's code, imported once
    methods = multiprocessing.get_all_start_methods()
    ctx = multiprocessing.get_context('fork' if 'fork' in methods else 'spawn')
    with warnings.catch_warnings():
        warnings.simplefilter('ignore', DeprecationWarning)  # fork with threads (3.12)
        pool = ctx.Pool(processes=workers)  # all forks happen here, before any thread
    try:
        yield from pool.imap_unordered(run_job, todo, chunksize=1)
    finally:
        pool.terminate()
        pool.join()


def _preload(todo: list[Job]) -> None:
    """Import the harness, the simulator and the jobs' planner modules in this process."""
    import importlib

    from mld_nav.planner_base import PLANNERS
    importlib.import_module('mld_nav.harness')
    for name in sorted({j.key.planner for j in todo}):
        if name in PLANNERS:
            try:
                importlib.import_module(PLANNERS[name].split(':')[0])
            except ImportError:
                pass  # the run records the error
