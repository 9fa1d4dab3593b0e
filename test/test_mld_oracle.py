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

"""benchmarks/mld_oracle.py: the oracle planners see what the world really holds, and no more."""

import importlib.util
import pathlib
import sys

from mld_nav.harness import run_episode
import numpy as np
import pytest
from sim_world.scenario import load_scenario

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture(scope='module')
def oracle():
    spec = importlib.util.spec_from_file_location('mld_oracle', ROOT / 'benchmarks/mld_oracle.py')
    module = importlib.util.module_from_spec(spec)
    sys.modules['mld_oracle'] = module  # its dataclass looks its module up there
    spec.loader.exec_module(module)
    yield module
    del sys.modules['mld_oracle']


@pytest.fixture(scope='module')
def mix_4_seed_1210():
    """
    Return mix_4 seed 1210, a run MLD loses: a ball that bounces runs into it.

    Perfect prediction avoids it.

    The run is outside the acceptance set, on which MLD loses no run.
    """
    return load_scenario('mix_4').instantiate(1210, dynamic=True)


def test_the_tracked_oracle_is_the_shipped_planner(oracle, mix_4_seed_1210):
    shipped = run_episode(mix_4_seed_1210, 'mld')
    tracked = run_episode(mix_4_seed_1210, oracle.OraclePlanner(mix_4_seed_1210, 'tracked'))
    assert shipped.metrics.collisions == 1
    a, b = shipped.trajectory, tracked.trajectory
    assert (a.t, a.x, a.y, a.theta) == (b.t, b.x, b.y, b.theta)


def test_perfect_prediction_avoids_the_collision(oracle):
    row = oracle.one_run(('mix_4', 1210, 'truth_future'))  # one_run checks the twin, every step
    assert row['success'] and not row['collision']


def test_the_twin_check_fails_for_another_world(oracle, mix_4_seed_1210):
    planner = oracle.OraclePlanner(mix_4_seed_1210, 'truth_future')
    episode = run_episode(mix_4_seed_1210, planner, snapshot_every=1)
    planner.twin.check(episode.snapshots)  # its own run: no error
    other = oracle.OraclePlanner(load_scenario('mix_4').instantiate(10, dynamic=True),
                                 'truth_future')
    for t, _ in episode.snapshots[:3]:
        other.twin.at(t)
    with pytest.raises(RuntimeError, match='differs'):
        other.twin.check(episode.snapshots)


def test_the_twin_refuses_a_time_it_has_not_stepped_to(oracle, mix_4_seed_1210):
    twin = oracle.Twin(mix_4_seed_1210, 20)
    twin.at(0.0)
    with pytest.raises(RuntimeError, match='out of step'):
        twin.at(0.05)


def test_an_unknown_oracle_is_refused(oracle, mix_4_seed_1210, capsys):
    with pytest.raises(ValueError, match='unknown oracle'):
        oracle.OraclePlanner(mix_4_seed_1210, 'clairvoyant')
    with pytest.raises(SystemExit) as exc:
        oracle.main(['--oracles', 'tracked,clairvoyant'])
    assert exc.value.code == 2
    assert "unknown oracle(s) ['clairvoyant']" in capsys.readouterr().err


def test_surface_samples_lie_on_the_segments_at_most_a_step_apart(oracle):
    segs = np.array([[0.0, 0.0, 1.0, 0.0], [1.0, 0.0, 1.0, 0.12], [2.0, 2.0, 1.0, 3.0]])
    xy = oracle.surface_samples(segs)
    assert xy.shape == (20 + 3 + 29, 2)  # ceil(1 / 0.05), ceil(0.12 / 0.05), ceil(1.414 / 0.05)
    np.testing.assert_allclose(xy[:20, 1], 0.0)
    np.testing.assert_allclose(np.diff(xy[:20, 0]), 0.05)
    np.testing.assert_allclose(xy[20:23, 0], 1.0)
    np.testing.assert_allclose(xy[23:].sum(axis=1), 4.0)  # on x + y = 4
    np.testing.assert_allclose(np.diff(xy[23:, 0]), -1.0 / 29)  # evenly along it


def test_the_timeline_of_the_obstacle_that_hit(oracle):
    row = oracle.one_run(('mix_4', 1210, 'tracked', True))
    assert row['collision']
    name, kind, marks, *errors = row['hit'].replace('[', ' ').replace(']', ' ').replace(
        ',', ' ').split()
    assert (name, kind) == ('extra_dynamic_3', '(bounce)')
    assert len(marks) == 20 and set(marks) <= set('Pcvh')
    assert marks.endswith('hccccPPPPPPPP')  # hidden, predicted unseen, then seen for 0.8 s
    errors = [float(e) for e in errors]
    assert len(errors) == 12
    # an error wherever a track covers it, none where it is not predicted
    assert [e == e for e in errors] == [m in 'Pc' for m in marks[-12:]]
