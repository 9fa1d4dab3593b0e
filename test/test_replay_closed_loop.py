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
The MLD planner replayed over recorded closed-loop runs gives the recorded decisions.

Two recordings: a headless `run_episode` written to a bag by this test (both storages), and
the recorder node's own bag of a lock-step run through DDS (`bringup.run_scenario`).
"""

from __future__ import annotations

import json

from mld_nav.replay.bag_metrics import metrics_from_bag
from mld_nav.replay.offline import replay_bag, ReplayConfig
from mld_nav.types import Goal
import pytest

sim_scenario = pytest.importorskip('sim_world.scenario')
harness = pytest.importorskip('mld_nav.harness')
pytest.importorskip('mld_nav.mld.planner')

SCENARIO = 'convex_1'


class Collect:
    """A sink that keeps the step records."""

    def __init__(self) -> None:
        self.steps = []

    def on_message(self, m) -> None:
        pass

    def on_step(self, s) -> None:
        self.steps.append(s)

    def close(self, result) -> None:
        pass


def _config(spec) -> ReplayConfig:
    return ReplayConfig(planner='mld', seed=spec.seed, limits=harness.limits_for(spec),
                        goal=Goal(spec.goal[0], spec.goal[1], spec.goal_tolerance))


@pytest.fixture(scope='module')
def episode():
    from mld_nav.planner_base import make_planner
    from mld_nav.replay.synth import WireFaithful
    spec = sim_scenario.load_scenario(SCENARIO).instantiate(0)
    run = WireFaithful(make_planner('mld', harness.limits_for(spec), seed=spec.seed))
    ep = harness.run_episode(spec, run, keep_decisions=True)
    return spec, run, ep


@pytest.mark.parametrize('storage', ['mcap', 'sqlite3'])
def test_headless_episode_replays_step_for_step(tmp_path, episode, storage):
    from mld_nav.replay.synth import write_recorded_steps
    spec, run, ep = episode
    bag = write_recorded_steps(tmp_path / 'run', run, storage, limits=harness.limits_for(spec),
                               trajectory=ep.trajectory)
    sink = Collect()
    result = replay_bag(bag, _config(spec), [sink])
    assert ep.metrics.reason == 'reached' and len(sink.steps) == len(ep.decisions) > 30
    for s, d in zip(sink.steps, ep.decisions):
        assert s.decision.cmd == d.cmd and s.decision.status is d.status
        assert s.decision.debug.chosen_heading == d.debug.chosen_heading
        assert s.decision.debug.tracks == d.debug.tracks
    assert result.divergence['agree_fraction'] == 1.0
    assert result.divergence['max_abs_dv'] == result.divergence['max_abs_domega'] == 0.0
    # the run's metrics from the bag (odometry + ground truth) are the harness's metrics
    m, ref = result.metrics, ep.metrics
    assert (m.reason, m.success, m.collisions) == (ref.reason, ref.success, ref.collisions)
    for name in ('path_length', 'arrival_time', 'min_clearance', 'time_near', 'sim_time'):
        assert getattr(m, name) == pytest.approx(getattr(ref, name), abs=1e-9), name


def test_cli_with_the_scenario_agrees_with_every_recorded_command(tmp_path, episode):
    from mld_nav.replay.cli import main as replay_main
    from mld_nav.replay.synth import write_recorded_steps
    spec, run, ep = episode
    bag = write_recorded_steps(tmp_path / 'run', run, limits=harness.limits_for(spec),
                               trajectory=ep.trajectory)
    out = tmp_path / 'out'
    assert replay_main([str(bag), '--scenario', SCENARIO, '--out', str(out), '--no-picture',
                        '--no-bag']) == 0
    summary = json.loads((out / 'summary.json').read_text())
    assert summary['cmd_divergence']['agree_fraction'] == 1.0
    assert summary['metrics']['reason'] == 'reached'
    assert summary['metrics']['path_length'] == pytest.approx(ep.metrics.path_length, abs=1e-9)


def test_mld_replay_is_deterministic(tmp_path, episode):
    from mld_nav.replay.synth import write_recorded_steps
    spec, run, ep = episode
    bag = write_recorded_steps(tmp_path / 'run', run, limits=harness.limits_for(spec))
    runs = []
    for _ in range(2):
        sink = Collect()
        replay_bag(bag, _config(spec), [sink])
        runs.append([(s.decision.cmd, s.decision.status, s.decision.debug.tracks,
                      s.decision.debug.chosen_heading, s.decision.debug.mode)
                     for s in sink.steps])
    assert runs[0] == runs[1] and len(runs[0]) == len(ep.decisions)


@pytest.mark.ros
def test_recorder_bag_replays_step_for_step(tmp_path):
    from mld_nav.nodes.bringup import run_scenario
    from rosbags.highlevel import AnyReader
    spec = sim_scenario.load_scenario(SCENARIO).instantiate(0)
    recorded = run_scenario(SCENARIO, 0, tmp_path, picture=False, timeout=120.0)
    assert recorded.reason == 'reached'
    bag = tmp_path / 'bag'
    with AnyReader([bag]) as r:
        n_scans = r.topics['/scan'].msgcount
    sink = Collect()
    result = replay_bag(bag, _config(spec), [sink])
    assert result.steps == n_scans and result.dropped == {}
    assert all(s.odom_t == s.t for s in sink.steps)  # each scan with its step's odometry
    assert result.divergence['steps_compared'] == n_scans
    assert result.divergence['max_abs_dv'] == result.divergence['max_abs_domega'] == 0.0
    written = json.loads((tmp_path / 'metrics.json').read_text())
    m = metrics_from_bag(bag, goal_tolerance=spec.goal_tolerance,
                         footprint_side=spec.robot.side)
    assert m.reason == written['reason'] and m.success == written['success']
    for name in ('path_length', 'arrival_time', 'min_clearance', 'time_near', 'collisions'):
        assert getattr(m, name) == pytest.approx(written[name], abs=1e-9), name
