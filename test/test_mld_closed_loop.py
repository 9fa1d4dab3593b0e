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
MLD in closed loop in the paper's 20 environments (reduced: one seed each, moving obstacles).

The full table (20 seeds, optimality beside the paper's Table 1) is
`benchmarks/mld_closed_loop.py`.
"""

from mld_nav.benchmark.runner import make_jobs, read_results, run_jobs
from mld_nav.harness import run_episode
import pytest
from sim_world.scenario import load_scenario, PAPER_ENVIRONMENTS, SCENARIO_DIR

# Known failures as strict xfails (the suite notices when one is mended). The paper protocol
# (seeds 0..99) has 11 collisions and 2 stuck runs in 2000, none on seeds 0-2 (docs/mld.md).
KNOWN: dict[tuple[str, int], str] = {}  # (env, seed) -> why it fails


def _known(name, seed):
    why = KNOWN.get((name, seed))
    return [pytest.mark.xfail(reason=why, strict=True)] if why else []


@pytest.mark.parametrize('name', [pytest.param(n, marks=_known(n, 0))
                                  for n in PAPER_ENVIRONMENTS])
def test_reaches_the_goal_without_collision(name):
    spec = load_scenario(name).instantiate(0)
    m = run_episode(spec, 'mld').metrics
    assert m.collisions == 0, f'{name}: collision'
    assert m.success, f'{name}: {m.reason}'


def _seeds():
    for name in PAPER_ENVIRONMENTS:
        for seed in (1, 2):
            yield pytest.param(name, seed, marks=_known(name, seed), id=f'{name}-{seed}')


@pytest.mark.slow
@pytest.mark.parametrize('name, seed', list(_seeds()))
def test_more_seeds(name, seed):
    m = run_episode(load_scenario(name).instantiate(seed), 'mld').metrics
    assert m.collisions == 0 and m.success, f'{name} seed {seed}: {m.reason}'


# The acceptance runs known to fail: none, with the surface memory (docs/mld.md, departure 28)
# that keeps mix_4 7 and 11 (bounces near the robot) clear. On fresh
# seeds the paper protocol still collides in some runs (mix_4 above all), so a change that
# brings a failure back here may be the closed loop's noise: look at the protocol too.
ACCEPTANCE_KNOWN: dict[tuple[str, int], str] = {}


@pytest.mark.slow
def test_the_acceptance_set_no_collision_and_99_percent_success(tmp_path):
    # the acceptance target: all 20 environments x seeds 0..19 with moving obstacles, no collision
    # and >= 99 % success (the benchmark runner, two workers; mld_closed_loop.py prints it).
    # The runs that fail must be exactly the known ones, none now (a new failure fails the
    # test, and so does a known one that passes, so the list stays true)
    envs = {n: str(SCENARIO_DIR / f'{n}.yaml') for n in PAPER_ENVIRONMENTS}
    jobs = make_jobs(envs, ['mld'], list(range(20)), ['dynamic'])
    run_jobs(jobs, tmp_path / 'runs.jsonl', workers=2, progress=False)
    records = read_results(tmp_path / 'runs.jsonl')
    assert len(records) == 400 and not any(r.error for r in records.values())
    failed = {(k.scenario, k.seed): r.metrics.reason for k, r in records.items()
              if not r.metrics.success or r.metrics.collisions}
    assert failed == {k: v.split(':')[0] for k, v in ACCEPTANCE_KNOWN.items()}, failed


def test_same_seed_same_run():
    spec = load_scenario(PAPER_ENVIRONMENTS[0]).instantiate(3)
    a, b = run_episode(spec, 'mld').trajectory, run_episode(spec, 'mld').trajectory
    assert a.x == b.x and a.y == b.y
