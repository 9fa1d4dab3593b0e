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
Pictures of worlds: `mld_nav render` (one scenario and seed) and `mld_nav contact-sheet`.

Reusable pieces for the other figures (benchmark, demo): `draw_world`, `draw_obstacle_states`,
`draw_trajectory`, `render_png`. Colours follow the paper's figures: obstacles red, start
yellow, goal green; moving obstacles lighter, with velocity arrows (paper Fig. 7).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
import sys

import numpy as np
from shapely import affinity
from sim_world.scenario_schema import file_stem

__all__ = ['draw_world', 'draw_obstacle_states', 'draw_trajectory', 'draw_polygon',
           'render_png', 'main', 'contact_sheet_main']

STATIC_COLOUR = '#c0392b'
DYNAMIC_COLOUR = '#e67e22'
WALL_COLOUR = '#444444'
START_COLOUR = '#f1c40f'
GOAL_COLOUR = '#27ae60'
PATH_COLOUR = '#2c7bb6'
ARROW_SECONDS = 1.0  # [s] a velocity arrow is the distance covered in this time


def draw_polygon(ax, poly, **kw) -> None:
    """Fill a shapely Polygon (holes left open)."""
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path as MplPath
    rings = [poly.exterior, *poly.interiors]
    verts = np.concatenate([np.asarray(r.coords) for r in rings])
    codes = np.concatenate([[MplPath.MOVETO] + [MplPath.LINETO] * (len(r.coords) - 2)
                            + [MplPath.CLOSEPOLY] for r in rings])
    ax.add_patch(PathPatch(MplPath(verts, codes), **kw))


def _draw_walls(ax, bounds, thickness: float) -> None:
    from matplotlib.patches import Rectangle
    xmin, ymin, xmax, ymax = bounds
    t = thickness
    for x, y, w, h in ((xmin - t, ymin - t, xmax - xmin + 2 * t, t),
                       (xmin - t, ymax, xmax - xmin + 2 * t, t),
                       (xmin - t, ymin, t, ymax - ymin), (xmax, ymin, t, ymax - ymin)):
        ax.add_patch(Rectangle((x, y), w, h, color=WALL_COLOUR, lw=0))


def _arrow(ax, x: float, y: float, vx: float, vy: float) -> None:
    if math.hypot(vx, vy) > 1e-6:
        ax.annotate('', xy=(x + vx * ARROW_SECONDS, y + vy * ARROW_SECONDS), xytext=(x, y),
                    arrowprops={'arrowstyle': '->', 'color': 'black', 'lw': 1.0})


def _initial_velocity(motion, x: float, y: float) -> tuple[float, float]:
    """Return the velocity [m/s] a moving obstacle starts with (for the arrow at t = 0)."""
    if motion.kind in ('bounce', 'random_walk'):
        return motion.speed * math.cos(motion.heading), motion.speed * math.sin(motion.heading)
    if motion.kind in ('patrol', 'transit', 'social') and motion.waypoints:
        (x1, y1) = motion.waypoints[0]
        d = math.hypot(x1 - x, y1 - y)
        return (motion.speed * (x1 - x) / d, motion.speed * (y1 - y) / d) if d else (0, 0)
    if motion.kind == 'keyframes' and len(motion.keyframes) > 1:
        t1, x1, y1 = motion.keyframes[1]
        return (x1 - x) / t1, (y1 - y) / t1
    return 0.0, 0.0


def draw_world(ax, spec, *, t: float = 0.0, optimal=None, arrows: bool = True,
               dynamic: bool = True) -> None:
    """
    Draw a WorldSpec at t = 0: walls, static and moving obstacles, start, goal, optimal path.

    `optimal` is a list of (x, y) waypoints (from `sim_world.optimal.optimal_path`) or None;
    `t` is accepted for the interface and ignored (the WorldSpec is the world at t = 0; draw
    later states with `draw_obstacle_states`).
    """
    _draw_walls(ax, spec.bounds, spec.wall_thickness)
    for poly in spec.static_obstacles:
        draw_polygon(ax, poly, facecolor=STATIC_COLOUR, edgecolor='none')
    if dynamic:
        for d in spec.dynamic_obstacles:
            if d.motion.kind in ('transit', 'social'):  # where it will walk, and enter
                xs, ys = zip(*([(d.x, d.y)] + list(d.motion.waypoints)))
                ax.plot(xs, ys, color=DYNAMIC_COLOUR, lw=0.8, ls=':', zorder=2)
            draw_polygon(ax, affinity.translate(d.shape, d.x, d.y), facecolor=DYNAMIC_COLOUR,
                         edgecolor='black', lw=0.4, alpha=0.85)
            if arrows:
                _arrow(ax, d.x, d.y, *_initial_velocity(d.motion, d.x, d.y))
    if optimal:
        xs, ys = zip(*optimal)
        ax.plot(xs, ys, color=PATH_COLOUR, lw=1.2, ls='--', zorder=4)
    _draw_start_goal(ax, spec)
    xmin, ymin, xmax, ymax = spec.bounds
    pad = spec.wall_thickness
    ax.set_xlim(xmin - pad, xmax + pad)
    ax.set_ylim(ymin - pad, ymax + pad)
    ax.set_aspect('equal')


def robot_outline(robot, x: float, y: float, theta: float) -> list[tuple[float, float]]:
    """Return the corners [m] of the robot's footprint at pose (x, y, theta), world frame."""
    c, si = math.cos(theta), math.sin(theta)
    return [(x + c * a - si * b, y + si * a + c * b) for a, b in robot.outline()]


def _draw_start_goal(ax, spec) -> None:
    from matplotlib.patches import Circle
    from matplotlib.patches import Polygon as MplPolygon
    s = spec.start
    ax.add_patch(MplPolygon(robot_outline(spec.robot, s.x, s.y, s.theta), closed=True,
                            facecolor=START_COLOUR, edgecolor='black', lw=0.6, zorder=5))
    gx, gy = spec.goal
    ax.add_patch(Circle((gx, gy), spec.goal_tolerance, facecolor=GOAL_COLOUR,
                        edgecolor='black', lw=0.6, zorder=5))


def draw_obstacle_states(ax, states, *, arrows: bool = True, alpha: float = 0.85) -> None:
    """Draw World.obstacle_states() items (name, polygon, vx, vy, dynamic) at their time."""
    for s in states:
        colour = DYNAMIC_COLOUR if s.dynamic else STATIC_COLOUR
        draw_polygon(ax, s.polygon, facecolor=colour, edgecolor='black' if s.dynamic else
                     'none', lw=0.4, alpha=alpha if s.dynamic else 1.0)
        if arrows and s.dynamic:
            c = s.polygon.centroid
            _arrow(ax, c.x, c.y, s.vx, s.vy)


def draw_trajectory(ax, xs, ys=None, **kw) -> None:
    """Plot a robot trajectory, given as (ax, xs, ys) or as (ax, [(x, y)])."""
    if ys is None:
        xs, ys = zip(*xs) if len(xs) else ((), ())
    style = {'color': '#1a1a1a', 'lw': 1.5, 'zorder': 6}
    style.update(kw)
    ax.plot(xs, ys, **style)


def render_png(spec, path, *, optimal: bool = True, title: str | None = None,
               trajectory=None, dpi: int = 110, size: float = 6.0) -> Path:
    """Draw one WorldSpec (with its optimal path unless optimal=False) to a PNG file."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from sim_world.optimal import optimal_path
    length, waypoints = optimal_path(spec) if optimal else (math.nan, None)
    fig, ax = plt.subplots(figsize=(size, size))
    try:
        draw_world(ax, spec, optimal=waypoints)
        if trajectory is not None:
            draw_trajectory(ax, trajectory)
        ax.set_title(title if title is not None else _title(spec, length), fontsize=9)
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=dpi, bbox_inches='tight')
    finally:
        plt.close(fig)
    return path


def _title(spec, length: float) -> str:
    straight = spec.start.distance_to(*spec.goal)
    opt = f'optimal {length:.2f} m' if math.isfinite(length) else 'no path'
    return (f'{spec.name} (seed {spec.seed}): {len(spec.static_obstacles)} static, '
            f'{len(spec.dynamic_obstacles)} moving; {opt}, straight {straight:.2f} m')


def main(argv: list[str] | None = None) -> int:
    """`mld_nav render <scenario> --seed N --out x.png`."""
    from sim_world.scenario import load_scenario, ScenarioError
    ap = argparse.ArgumentParser(prog='mld_nav render', description=__doc__.splitlines()[1])
    ap.add_argument('scenario', help="scenario file or name, e.g. 'mix_1'")
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--out', default=None, help='PNG path (default <name>_seed<N>.png)')
    ap.add_argument('--static', action='store_true', help='freeze the moving obstacles')
    ap.add_argument('--no-optimal', action='store_true', help='do not draw the optimal path')
    args = ap.parse_args(argv)
    try:
        spec = load_scenario(args.scenario).instantiate(args.seed, dynamic=not args.static)
    except ScenarioError as exc:
        print(f'mld_nav render: {exc}', file=sys.stderr)
        return 1
    out = render_png(spec, args.out or f'{file_stem(spec.name)}_seed{args.seed}.png',
                     optimal=not args.no_optimal)
    print(out)
    return 0


def _sheet_names(folder: str | None) -> list[list[str]]:
    """Rows of scenario names/paths: the paper's 20 by category, or a folder's files."""
    from sim_world.scenario import PAPER_ENVIRONMENTS
    if folder is None:
        return [list(PAPER_ENVIRONMENTS[i:i + 4]) for i in range(0, 20, 4)]
    files = sorted(str(p) for p in Path(folder).glob('*.yaml'))
    return [files[i:i + 4] for i in range(0, len(files), 4)]


def _sheet_panel(ax, name: str | None, seed: int) -> None:
    """One panel of the contact sheet: a world with its optimal path, or nothing."""
    from sim_world.optimal import optimal_path
    from sim_world.scenario import load_scenario
    if name is None:
        ax.axis('off')
        return
    spec = load_scenario(name).instantiate(seed)
    length, waypoints = optimal_path(spec)
    draw_world(ax, spec, optimal=waypoints)
    ax.set_title(f'{spec.name}: optimal {length:.1f} m, {len(spec.static_obstacles)} static, '
                 f'{len(spec.dynamic_obstacles)} moving', fontsize=9)
    ax.tick_params(labelsize=6)


def contact_sheet_main(argv: list[str] | None = None) -> int:
    """`mld_nav contact-sheet --out dir/`: all 20 environments, 5 rows by category x 4."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from sim_world.scenario import ScenarioError
    ap = argparse.ArgumentParser(prog='mld_nav contact-sheet',
                                 description='draw all scenarios on one PNG')
    ap.add_argument('--out', default='.', help='output folder (writes contact_sheet.png)')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--dir', default=None, help='a folder of scenario files '
                    "(default: the paper's 20 environments, one category per row)")
    args = ap.parse_args(argv)
    rows = _sheet_names(args.dir)
    if not rows:
        print(f'mld_nav contact-sheet: no scenario files in {args.dir}', file=sys.stderr)
        return 1
    fig, axes = plt.subplots(len(rows), 4, figsize=(16, 4.2 * len(rows)), squeeze=False)
    try:
        for r, names in enumerate(rows):
            for c in range(4):
                _sheet_panel(axes[r][c], names[c] if c < len(names) else None, args.seed)
        out = Path(args.out) / 'contact_sheet.png'
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.tight_layout()
        fig.savefig(out, dpi=80)
    except ScenarioError as exc:
        print(f'mld_nav contact-sheet: {exc}', file=sys.stderr)
        return 1
    finally:
        plt.close(fig)
    print(out)
    return 0
