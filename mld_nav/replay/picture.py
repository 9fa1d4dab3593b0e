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

"""The replay's picture: the recorded path and the moving obstacles the planner detected."""

from __future__ import annotations

import math
from pathlib import Path

__all__ = ['draw_replay', 'MAX_ARROWS']

MAX_ARROWS = 300  # velocity arrows drawn at most, evenly thinned


def draw_replay(path: str | Path, robot_xy, tracks, result, scan_points=()) -> None:
    """
    Save a PNG of the run.

    robot_xy : [(x, y)] [m] the recorded path (thinned);
    tracks : [(t, x, y, vx, vy)] detected moving obstacles, coloured by time, with their
        estimated velocities as arrows (1 s of motion, like the paper's Fig. 7);
    result : the ReplayResult, for the goal and the title;
    scan_points : arrays of (x, y) [m] scan returns in the odometry frame (grey context).
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    import numpy as np

    fig, ax = plt.subplots(figsize=(7, 7), dpi=110)
    if len(scan_points):
        pts = np.concatenate(list(scan_points))
        ax.scatter(pts[:, 0], pts[:, 1], s=0.5, color='0.45', alpha=0.5, linewidths=0,
                   label='scan returns (some steps)')
    if tracks:
        _draw_tracks(fig, ax, np.asarray(tracks, dtype=float))
    if robot_xy:
        xy = np.asarray(robot_xy, dtype=float)
        ax.plot(xy[:, 0], xy[:, 1], '-', color='tab:blue', lw=1.5, label='recorded path')
        ax.plot(xy[0, 0], xy[0, 1], 'o', color='tab:blue', label='start')
    g = result.goal
    ax.plot(g.x, g.y, '*', color='tab:green', ms=14, label='goal')
    ax.add_patch(plt.Circle((g.x, g.y), g.tolerance, fill=False, color='tab:green'))
    m = result.metrics
    arrival = f'{m.arrival_time:.2f} s' if math.isfinite(m.arrival_time) else 'n/a'
    ax.set_title(f'{Path(result.bag).name}: {result.planner} replay, {result.steps} steps\n'
                 f'path {m.path_length:.2f} m, arrival {arrival}, '
                 f'min clearance {m.min_clearance:.2f} m ({m.reason})', fontsize=9)
    ax.set_aspect('equal')
    ax.set_xlabel('x [m]')
    ax.set_ylabel('y [m]')
    ax.grid(True, alpha=0.3)
    ax.legend(loc='best', fontsize=8)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)


def _draw_tracks(fig, ax, tr) -> None:
    """
    Draw the detected moving obstacles (t, x, y, vx, vy rows) with velocity arrows.

    Coloured by t.
    """
    sc = ax.scatter(tr[:, 1], tr[:, 2], c=tr[:, 0], s=6, cmap='autumn', alpha=0.6,
                    label='moving obstacles (detected)')
    fig.colorbar(sc, ax=ax, shrink=0.7, label='t [s]')
    sel = tr[::max(1, len(tr) // MAX_ARROWS)]
    ax.quiver(sel[:, 1], sel[:, 2], sel[:, 3], sel[:, 4], angles='xy', scale_units='xy',
              scale=1.0, width=0.003, color='darkred', alpha=0.7)
