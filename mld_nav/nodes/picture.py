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

"""The demo's trajectory picture: the world, the robot's path and where the movers were."""

from __future__ import annotations

from pathlib import Path

from mld_nav.types import Twist2D

__all__ = ['draw_run']

SNAPSHOT_EVERY = 2.0  # [s] of sim time between drawn obstacle snapshots


def _snapshots(spec, times: list[float]):
    """
    Return the obstacle states at the given times.

    Moving obstacles ignore the robot, so a world stepped with zero commands has them where the run
    had them.
    """
    from sim_world.world import World

    world = World(spec)
    dt = 1.0 / spec.lidar.rate
    out = []
    for t in times:
        while world.t < t - 1e-9:
            world.step(Twist2D(0.0, 0.0), dt)
        out.append((world.t, [s for s in world.obstacle_states() if s.dynamic]))
    return out


def draw_run(spec, traj, metrics, optimal, path: str | Path) -> Path:
    """Write a PNG of the run: world at t = 0, optimal path, trajectory, mover snapshots."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from sim_world.render import draw_obstacle_states, draw_trajectory, draw_world

    fig, ax = plt.subplots(figsize=(7, 7))
    draw_world(ax, spec, optimal=optimal, arrows=False)
    if traj.t:
        ks = [k for k, t in enumerate(traj.t)
              if t > 0 and round(t / SNAPSHOT_EVERY, 6).is_integer()]
        for k, (t, states) in zip(ks, _snapshots(spec, [traj.t[k] for k in ks])):
            draw_obstacle_states(ax, states, arrows=True, alpha=0.25)
            ax.plot(traj.x[k], traj.y[k], 'o', ms=3, color='#1a1a1a', zorder=7)
            ax.annotate(f'{t:.0f} s', (traj.x[k], traj.y[k]), fontsize=7,
                        xytext=(3, 3), textcoords='offset points', zorder=7)
    draw_trajectory(ax, traj.x, traj.y)
    ax.set_title(f'{spec.name} seed {spec.seed}: {metrics.reason}, '
                 f'{metrics.path_length:.2f} m, {metrics.sim_time:.1f} s '
                 f'(movers every {SNAPSHOT_EVERY:.0f} s)')
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches='tight')
    plt.close(fig)
    return path
