"""MLD in closed loop in the paper's 20 environments (reduced: one seed each, moving obstacles).

The full table (20 seeds, optimality beside the paper's Table 1) is
`benchmarks/mld_closed_loop.py`.
"""

import pytest

from mld_nav.harness import run_episode
from sim_world.scenario import PAPER_ENVIRONMENTS, load_scenario


# Known failures (issue 3 stays open for them), strict: the suite notices when one is mended.
KNOWN = {
    # the escape dithers in a maze corridor a ball keeps crossing: the best heading swings
    # between two routes from one scan to the next (scores -15 and -0.1), the robot turns in
    # place for most of a minute and times out (no collision)
    ('maze_3', 0): 'escape dithers between two routes in a corridor a ball crosses: timeout',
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


def test_same_seed_same_run():
    spec = load_scenario(PAPER_ENVIRONMENTS[0]).instantiate(3)
    a, b = run_episode(spec, 'mld').trajectory, run_episode(spec, 'mld').trajectory
    assert a.x == b.x and a.y == b.y
