"""MLD in closed loop in the paper's 20 environments (reduced: one seed each, moving obstacles).

The full table (20 seeds, optimality beside the paper's Table 1) is
`benchmarks/mld_closed_loop.py`.
"""

import pytest

from mld_nav.harness import run_episode
from sim_world.scenario import PAPER_ENVIRONMENTS, load_scenario


@pytest.mark.parametrize('name', PAPER_ENVIRONMENTS)
def test_reaches_the_goal_without_collision(name):
    spec = load_scenario(name).instantiate(0)
    m = run_episode(spec, 'mld').metrics
    assert m.collisions == 0, f'{name}: collision'
    assert m.success, f'{name}: {m.reason}'


@pytest.mark.slow
@pytest.mark.parametrize('seed', [1, 2])
@pytest.mark.parametrize('name', PAPER_ENVIRONMENTS)
def test_more_seeds(name, seed):
    m = run_episode(load_scenario(name).instantiate(seed), 'mld').metrics
    assert m.collisions == 0 and m.success, f'{name} seed {seed}: {m.reason}'


def test_same_seed_same_run():
    spec = load_scenario(PAPER_ENVIRONMENTS[0]).instantiate(3)
    a, b = run_episode(spec, 'mld').trajectory, run_episode(spec, 'mld').trajectory
    assert a.x == b.x and a.y == b.y
