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


# Known failures (issue 3 stays open for them), strict: the suite notices when one is mended.
KNOWN = {
    # a slow random walker (0.23 m/s) seen merged with a static obstacle is not yet tracked as
    # moving when it closes in on the robot turning beside that obstacle: nothing is predicted
    # until it is 7 cm away, and without reverse the robot cannot get clear in time
    ('convex_3', 2): 'slow walker merged with a static obstacle pushes into the robot',
}


def _seeds():
    for name in PAPER_ENVIRONMENTS:
        for seed in (1, 2):
            why = KNOWN.get((name, seed))
            marks = [pytest.mark.xfail(reason=why, strict=True)] if why else []
            yield pytest.param(name, seed, marks=marks, id=f'{name}-{seed}')


@pytest.mark.slow
@pytest.mark.parametrize('name, seed', _seeds())
def test_more_seeds(name, seed):
    m = run_episode(load_scenario(name).instantiate(seed), 'mld').metrics
    assert m.collisions == 0 and m.success, f'{name} seed {seed}: {m.reason}'


def test_same_seed_same_run():
    spec = load_scenario(PAPER_ENVIRONMENTS[0]).instantiate(3)
    a, b = run_episode(spec, 'mld').trajectory, run_episode(spec, 'mld').trajectory
    assert a.x == b.x and a.y == b.y
