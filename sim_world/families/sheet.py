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
A contact sheet of the families: one world each, drawn with `sim_world.render`.

    python -m sim_world.families.sheet --out docs/figures/generalisation_families.png
        [--seeds obstacle_field=12,crowd=3]

Each panel shows the world at t = 0 with its optimal path (dashed), the routes of its transits
and pedestrians (dotted, from `draw_world`) and the loops of its keyframed movers (dotted).
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path
import sys

from sim_world.families import FAMILIES, FamilyError, get_family, name_parts
from sim_world.families.check import scripted_path
from sim_world.optimal import optimal_path
from sim_world.render import draw_world, DYNAMIC_COLOUR

__all__ = ['SHEET_SEEDS', 'draw_sheet', 'main']

# a train seed of each family, chosen to show each at a medium or hard level and all robots
SHEET_SEEDS = {'obstacle_field': 12, 'crossing': 8, 'corridor': 0, 'doors': 6, 'crowd': 6,
               'cluttered_room': 11}


def _panel(ax, family: str, seed: int) -> None:
    spec = get_family(family).instantiate(seed)
    length, path = optimal_path(spec)
    draw_world(ax, spec, optimal=path)
    for ob in spec.dynamic_obstacles:
        if ob.motion.kind == 'keyframes':
            xs, ys = zip(*scripted_path(ob))
            ax.plot(xs, ys, color=DYNAMIC_COLOUR, lw=0.8, ls=':', zorder=2)
    p = name_parts(spec.name)
    ax.set_title(f'{family} (seed {seed}): {p["level"]}, {p["robot"]}, {p["lidar"]}\n'
                 f'{len(spec.static_obstacles)} static, {len(spec.dynamic_obstacles)} moving, '
                 f'optimal {length:.1f} m, limit {spec.time_limit:.0f} s', fontsize=9, pad=10)
    ax.tick_params(labelsize=7)


def draw_sheet(out: str | Path, seeds: dict[str, int]) -> Path:
    """Draw one world per family (`seeds`: family -> seed) on a 2-column PNG."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    names = list(seeds)
    rows = math.ceil(len(names) / 2)
    fig, axes = plt.subplots(rows, 2, figsize=(14, 4.6 * rows), squeeze=False)
    try:
        for ax, name in zip(axes.flat, names):
            _panel(ax, name, seeds[name])
        for ax in list(axes.flat)[len(names):]:
            ax.axis('off')
        fig.tight_layout()
        out = Path(out)
        out.parent.mkdir(parents=True, exist_ok=True)
        fig.savefig(out, dpi=80)
    finally:
        plt.close(fig)
    return out


def _parse_seeds(text: str) -> dict[str, int]:
    seeds = dict(SHEET_SEEDS)
    for item in filter(None, text.split(',')):
        name, _, value = item.partition('=')
        if name not in FAMILIES or not value.strip().isdigit():
            raise FamilyError(f'--seeds: {item!r} is not <family>=<seed> '
                              f'(families: {", ".join(FAMILIES)})')
        seeds[name] = int(value)
    return seeds


def main(argv: list[str] | None = None) -> int:
    """Write the contact sheet; print its path."""
    ap = argparse.ArgumentParser(prog='python -m sim_world.families.sheet',
                                 description='one world of each family on one PNG')
    ap.add_argument('--out', default='generalisation_families.png')
    ap.add_argument('--seeds', default='', help='family=seed,... (default: SHEET_SEEDS)')
    args = ap.parse_args(argv)
    try:
        print(draw_sheet(args.out, _parse_seeds(args.seeds)))
    except FamilyError as exc:
        print(f'sheet: {exc}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
