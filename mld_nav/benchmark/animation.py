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
An animated GIF of one run (matplotlib's PillowWriter): people would rather watch than read.

Each frame shows the obstacles at that time (moving ones with velocity arrows), the robot's
footprint and path so far, the optimal path, and what the planner thinks: its tracked
obstacles' predicted trajectories (`Decision.debug.tracks[].predicted`) and chosen heading.
Needs an episode run with keep_decisions=True and snapshot_every=1.
"""

from __future__ import annotations

import math
from pathlib import Path

__all__ = ['write_gif']


def _frame(ax, spec, ep, waypoints, k: int) -> None:
    from matplotlib.patches import Polygon as MplPolygon
    from sim_world.render import draw_obstacle_states, draw_world, robot_outline
    ax.clear()
    draw_world(ax, spec, optimal=waypoints, arrows=False, dynamic=False)
    t, states = ep.snapshots[k]
    draw_obstacle_states(ax, states, arrows=True)
    tr = ep.trajectory
    ax.plot(tr.x[:k + 1], tr.y[:k + 1], color='#1a1a1a', lw=1.3, zorder=6)
    x, y, th = tr.x[k], tr.y[k], tr.theta[k]
    ax.add_patch(MplPolygon(robot_outline(spec.robot, x, y, th), closed=True,
                            facecolor='#2c7bb6', edgecolor='black', lw=0.6, zorder=7))
    if k < len(ep.decisions):
        _draw_debug(ax, ep.decisions[k].debug, x, y)
    m = ep.metrics
    ax.set_title(f'{spec.name} seed {spec.seed} ({m.planner}) t = {t:.1f} s'
                 f'{"  -> " + m.reason if k == len(ep.snapshots) - 1 else ""}', fontsize=9)


def _draw_debug(ax, debug, x: float, y: float) -> None:
    for track in debug.tracks:
        if track.predicted:
            xs = [track.x] + [p[1] for p in track.predicted]
            ys = [track.y] + [p[2] for p in track.predicted]
            ax.plot(xs, ys, color='#8e44ad', lw=1.0, ls=':', zorder=8)
            ax.plot(xs[-1:], ys[-1:], 'x', color='#8e44ad', ms=4, zorder=8)
    if debug.chosen_heading is not None:
        ax.annotate('', xy=(x + 0.8 * math.cos(debug.chosen_heading),
                            y + 0.8 * math.sin(debug.chosen_heading)), xytext=(x, y),
                    arrowprops={'arrowstyle': '->', 'color': '#2c7bb6', 'lw': 1.5}, zorder=9)
    if debug.mode:
        ax.text(0.01, 0.01, debug.mode, transform=ax.transAxes, fontsize=7, va='bottom')


def write_gif(path: Path, spec, ep, waypoints, every: int = 2, max_frames: int = 150,
              fps: int = 10) -> Path:
    """Write the GIF of episode `ep` (every `every`-th step, at most `max_frames` frames)."""
    import matplotlib
    matplotlib.use('Agg')
    from matplotlib.animation import FuncAnimation, PillowWriter
    import matplotlib.pyplot as plt
    n = len(ep.snapshots)
    every = max(every, math.ceil(n / max_frames))
    frames = list(range(0, n, every))
    if frames and frames[-1] != n - 1:
        frames.append(n - 1)
    fig, ax = plt.subplots(figsize=(5.5, 5.5))
    try:
        anim = FuncAnimation(fig, lambda k: _frame(ax, spec, ep, waypoints, k), frames=frames)
        anim.save(str(path), writer=PillowWriter(fps=fps), dpi=70)
    finally:
        plt.close(fig)
    return Path(path)
