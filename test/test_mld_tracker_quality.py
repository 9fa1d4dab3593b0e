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

"""benchmarks/mld_tracker_quality.py: the tracker scored on recorded scans against the truth."""

import dataclasses
import importlib.util
import math
import pathlib
import pickle
import sys

from mld_nav.types import Pose2D
import numpy as np
import pytest
from shapely.geometry import box, Point
from sim_world.spec import DynamicObstacleSpec, LidarSpec, MotionSpec, RobotSpec, WorldSpec

ROOT = pathlib.Path(__file__).resolve().parents[1]


@pytest.fixture(scope='module')
def quality():
    # run as a script its folder is on the path (it imports mld_oracle from there)
    sys.path.insert(0, str(ROOT / 'benchmarks'))
    spec = importlib.util.spec_from_file_location('mld_tracker_quality',
                                                  ROOT / 'benchmarks/mld_tracker_quality.py')
    module = importlib.util.module_from_spec(spec)
    sys.modules['mld_tracker_quality'] = module
    try:
        spec.loader.exec_module(module)
        yield module
    finally:
        del sys.modules['mld_tracker_quality']
        sys.modules.pop('mld_oracle', None)
        sys.path.remove(str(ROOT / 'benchmarks'))


@pytest.fixture(scope='module')
def recorded(quality):
    """
    Record a run in a walled 10 x 10 m room: the robot crossing it, a ball crossing its way.

    The ball moves at 0.6 m/s in the open (no bounce within the run's 1 s look-ahead until it
    nears a wall).
    """
    ball = DynamicObstacleSpec(Point(0, 0).buffer(0.25, 16), 5.0, 1.5,
                               MotionSpec('bounce', speed=0.6, heading=math.pi / 2),
                               name='ball')
    spec = WorldSpec('crossing', 'custom', (0, 0, 10, 10), Pose2D(1.0, 5.0, 0.0), (9.0, 5.0),
                     0.3, 30.0, RobotSpec(), LidarSpec(), (box(7.0, 8.5, 7.5, 9.0),), (ball,),
                     seed=4)
    return quality.record_spec(spec)


def test_a_ball_in_the_open_is_predicted_to_within_centimetres(quality, recorded):
    assert not recorded['collision'] and len(recorded['inputs']) > 30
    score = quality.score_run(recorded, near=4.0)
    assert score['seen'] >= 20 and score['unpredicted'] / score['seen'] < 0.15
    assert np.median(score['disp']) < 0.05 and np.median(score['vel']) < 0.05


def test_the_score_sees_a_wrong_truth(quality, recorded):
    # the same scans against a truth whose ball goes 0.5 m/s faster along x: the tracker's
    # prediction is now 0.5 m off after 1 s
    run = dict(recorded)
    run['truth'] = {t: dataclasses.replace(truth, centre=truth.centre + [0.5 * t, 0.0],
                                           velocity=truth.velocity + [0.5, 0.0])
                    for t, truth in recorded['truth'].items()}
    score = quality.score_run(run, near=4.0)
    assert np.median(score['disp']) == pytest.approx(0.5, abs=0.06)
    assert np.median(score['vel']) == pytest.approx(0.5, abs=0.06)
    share = 100.0 * score['unpredicted'] / score['seen']
    assert f'unpredicted {share:.2f} %' in quality.report([score])


def test_a_file_that_is_not_a_recording_is_refused(quality, tmp_path, capsys):
    missing = tmp_path / 'none.pkl'
    assert quality.main(['--evaluate', str(missing)]) == 2
    assert 'cannot read' in capsys.readouterr().err
    junk = tmp_path / 'junk.pkl'
    junk.write_bytes(b'not a pickle')
    assert quality.main(['--evaluate', str(junk)]) == 2
    assert 'cannot read' in capsys.readouterr().err
    other = tmp_path / 'other.pkl'
    other.write_bytes(pickle.dumps({'runs': []}))
    assert quality.main(['--evaluate', str(other)]) == 2
    assert 'not a recording' in capsys.readouterr().err
    with pytest.raises(SystemExit):
        quality.main(['--evaluate', str(other), '--near', '0'])
