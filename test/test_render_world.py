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

"""Pictures: what draw_world and friends put on the axes, and the render / contact-sheet CLIs."""

from __future__ import annotations

import shutil

import matplotlib

matplotlib.use('Agg')

from matplotlib.colors import to_rgb  # noqa: E402
import matplotlib.image as mpimg  # noqa: E402
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from sim_world import render  # noqa: E402
from sim_world.optimal import optimal_path  # noqa: E402
from sim_world.scenario import load_scenario, PAPER_ENVIRONMENTS, SCENARIO_DIR  # noqa: E402
from sim_world.world import World  # noqa: E402


@pytest.fixture(scope='module')
def spec():
    return load_scenario('convex_1').instantiate(0)


@pytest.fixture
def ax():
    fig, ax = plt.subplots()
    yield ax
    plt.close(fig)


def _colour_fraction(png, colour: str, tol: float = 0.06) -> float:
    img = mpimg.imread(png)[..., :3]
    return float((np.abs(img - np.asarray(to_rgb(colour))).max(axis=-1) < tol).mean())


def test_draw_world_draws_every_part(spec, ax):
    _, path = optimal_path(spec)
    render.draw_world(ax, spec, optimal=path)
    moving = [d for d in spec.dynamic_obstacles if d.motion.kind != 'static']
    # 4 walls + static + moving obstacles + start square + goal disc
    assert len(ax.patches) == 4 + len(spec.static_obstacles) + len(spec.dynamic_obstacles) + 2
    assert len([t for t in ax.texts if hasattr(t, 'arrow_patch')]) == len(moving)
    xy = ax.lines[-1].get_xydata()
    assert np.allclose(xy, np.asarray(path))
    assert ax.get_xlim() == pytest.approx((-0.1, 15.1)) and ax.get_aspect() == 1.0


def test_draw_world_without_arrows_or_movers(spec, ax):
    render.draw_world(ax, spec, arrows=False, dynamic=False)
    assert len(ax.patches) == 4 + len(spec.static_obstacles) + 2 and not ax.texts


def test_draw_obstacle_states_from_the_world(spec, ax):
    world = World(spec)
    states = world.obstacle_states()
    render.draw_obstacle_states(ax, states)
    assert len(ax.patches) == len(states)
    moving = [s for s in states if s.dynamic and (s.vx or s.vy)]
    arrows = [t for t in ax.texts if hasattr(t, 'arrow_patch')]
    assert len(arrows) == len(moving) > 0
    end = arrows[0].xy  # the arrow shows one second of motion from the centroid
    c = moving[0].polygon.centroid
    assert end == pytest.approx((c.x + moving[0].vx, c.y + moving[0].vy))


def test_draw_trajectory_both_call_forms(ax):
    render.draw_trajectory(ax, [0.0, 1.0, 2.0], [0.0, 0.5, 0.0], color='red')
    render.draw_trajectory(ax, [(0.0, 1.0), (3.0, 4.0)])
    assert np.allclose(ax.lines[0].get_xydata(), [[0, 0], [1, 0.5], [2, 0]])
    assert ax.lines[0].get_color() == 'red'
    assert np.allclose(ax.lines[1].get_xydata(), [[0, 1], [3, 4]])


def test_render_png_shows_obstacles_goal_and_path(spec, tmp_path):
    out = render.render_png(spec, tmp_path / 'sub' / 'w.png')
    assert out.is_file()
    assert _colour_fraction(out, render.STATIC_COLOUR) > 0.01
    assert _colour_fraction(out, render.GOAL_COLOUR) > 0.0005
    assert _colour_fraction(out, render.PATH_COLOUR) > 0.0005


def test_render_cli(tmp_path, capsys):
    out = tmp_path / 'maze.png'
    assert render.main(['maze_1', '--seed', '3', '--out', str(out)]) == 0
    assert out.is_file() and str(out) in capsys.readouterr().out
    assert render.main(['nowhere_9', '--out', str(out)]) == 1
    assert 'nowhere_9: no such scenario' in capsys.readouterr().err


def test_contact_sheet_layout_is_five_categories_by_four():
    rows = render._sheet_names(None)
    assert [len(r) for r in rows] == [4] * 5
    assert [r[0].split('_')[0] for r in rows] == ['convex', 'concave', 'maze', 'narrow', 'mix']
    assert [n for r in rows for n in r] == list(PAPER_ENVIRONMENTS)


def test_contact_sheet_cli_on_a_folder(tmp_path):
    src = tmp_path / 'worlds'
    src.mkdir()
    for name in ('narrow_3', 'maze_4'):
        shutil.copy(SCENARIO_DIR / f'{name}.yaml', src)
    assert render.contact_sheet_main(['--dir', str(src), '--out', str(tmp_path / 'o')]) == 0
    img = mpimg.imread(tmp_path / 'o' / 'contact_sheet.png')
    assert img.shape[1] > 2 * img.shape[0]  # one row of four panels
    empty = tmp_path / 'empty'
    empty.mkdir()
    assert render.contact_sheet_main(['--dir', str(empty), '--out', str(tmp_path)]) == 1
