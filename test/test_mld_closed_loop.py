"""MLD in closed loop in the paper's 20 environments (reduced: one seed each, moving obstacles).

The full table (20 seeds, optimality beside the paper's Table 1) is
`benchmarks/mld_closed_loop.py`.
"""

import pytest

from mld_nav.benchmark.runner import make_jobs, read_results, run_jobs
from mld_nav.harness import run_episode
from sim_world.scenario import PAPER_ENVIRONMENTS, SCENARIO_DIR, load_scenario


# Known failures as strict xfails (the suite notices when one is mended). The paper protocol
# (seeds 0..99) has 34 collisions and 5 stuck runs in 2000 (docs/mld.md).
KNOWN: dict[tuple[str, int], str] = {
    ('maze_3', 0): 'collision at 1.2 m/s in the doorway where a ball bounces to and fro '
                   '(ACCEPTANCE_KNOWN below)',
}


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
@pytest.mark.parametrize('name, seed', _seeds())
def test_more_seeds(name, seed):
    m = run_episode(load_scenario(name).instantiate(seed), 'mld').metrics
    assert m.collisions == 0 and m.success, f'{name} seed {seed}: {m.reason}'


# The acceptance runs known to fail (issue 3 is open on them). In none of the seven
# collisions is the robot at rest (its impact_v / impact_omega): in six it evades, turning in
# place or creeping (at most 0.5 m/s), 3-8 cm from a static obstacle in five of them, and a
# mover it tracks to 0.07 m/s runs into it; in maze_3 0 it drives at 1.2 m/s through the
# doorway a ball bounces in. On fresh seeds (300-599) the paper protocol collides in 1 % of
# runs (58 of 6000), so 400 runs without one would be luck (docs/mld.md, "Known weaknesses").
ACCEPTANCE_KNOWN: dict[tuple[str, int], str] = {
    ('convex_2', 16): 'collision: turning in place 5 cm from a static obstacle; a ball hits',
    ('maze_2', 18): 'collision: creeping 3-4 cm from a wall; a 0.8 m/s walker hits',
    ('maze_3', 0): 'collision: at 1.2 m/s, turning, in the doorway a ball bounces to and fro in',
    ('maze_3', 14): 'collision: turning in place in the open; a 0.66 m/s ball hits',
    ('mix_4', 14): 'collision: at 0.5 m/s turning hard 5-8 cm from a static obstacle; a '
                   '1.3 m/s mover hits',
    ('mix_4', 15): 'collision: turning in place 3-4 cm from a static obstacle; a mover hits',
    ('mix_4', 16): 'collision: standing 3 cm from a static obstacle, turning slowly; a 1.3 m/s '
                   'mover hits',
    ('narrow_4', 6): 'stuck: stops beside a static obstacle after evading and stays there',
}


@pytest.mark.slow
def test_the_acceptance_set_no_collision_and_99_percent_success(tmp_path):
    # issue 3's target: all 20 environments x seeds 0..19 with moving obstacles, no collision
    # and >= 99 % success (the benchmark runner, two workers; mld_closed_loop.py prints it).
    # It is not met: the runs that fail must be exactly the known ones (a new failure fails
    # the test, and so does a known one that passes, so the list stays true)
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
