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
`mld_nav run`: one headless closed-loop run of a planner in a scenario.

Writes the run's metrics as JSON and a trajectory picture; exits 0 on success, 1 on failure,
2 on bad input.
"""

from __future__ import annotations

import argparse
import json
import pathlib
import sys

__all__ = ['main']


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog='mld_nav run', description=__doc__.strip().splitlines()[0])
    p.add_argument('scenario', help="scenario name (e.g. 'mix_1') or path to a YAML file")
    p.add_argument('--planner', default='mld', help='planner name (default: mld)')
    p.add_argument('--seed', type=int, default=0, help='randomisation seed (default: 0)')
    p.add_argument('--obstacles', choices=('dynamic', 'static'), default='dynamic',
                   help='moving obstacles on, or frozen (default: dynamic)')
    p.add_argument('--out', type=pathlib.Path, default=None,
                   help='folder for metrics.json and trajectory.png (default: print only)')
    return p


def main(argv: list[str] | None = None) -> int:
    """Run one episode and report it."""
    args = _parser().parse_args(argv)
    from mld_nav.harness import run_episode
    from mld_nav.planner_base import planner_names
    from sim_world.optimal import optimal_path
    from sim_world.scenario import load_scenario, scenario_path, ScenarioError

    if args.planner not in planner_names():
        print(f'mld_nav run: unknown planner {args.planner!r}; valid: '
              f'{", ".join(planner_names())}', file=sys.stderr)
        return 2
    try:
        path = pathlib.Path(args.scenario)
        scenario = load_scenario(path if path.suffix in ('.yaml', '.yml')
                                 else scenario_path(args.scenario))
        spec = scenario.instantiate(args.seed, dynamic=args.obstacles == 'dynamic')
    except (ScenarioError, FileNotFoundError) as exc:
        print(f'mld_nav run: {exc}', file=sys.stderr)
        return 2
    optimal, opt_path = optimal_path(spec, to_tolerance=True)
    episode = run_episode(spec, args.planner, optimal_length=optimal,
                          snapshot_every=10 if args.out else 0,
                          dynamic=args.obstacles == 'dynamic')
    metrics = episode.metrics.to_dict()
    print(json.dumps(metrics, indent=2))
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / 'metrics.json').write_text(json.dumps(metrics, indent=2) + '\n')
        _picture(spec, episode, opt_path, args.out / 'trajectory.png')
        print(f'wrote {args.out / "metrics.json"} and {args.out / "trajectory.png"}')
    return 0 if episode.metrics.success else 1


def _picture(spec, episode, opt_path, out: pathlib.Path) -> None:
    """Trajectory over the world, with the obstacles' positions along the run."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    from sim_world.render import draw_obstacle_states, draw_trajectory, draw_world

    fig, ax = plt.subplots(figsize=(7, 7))
    draw_world(ax, spec, optimal=opt_path)
    for _, states in episode.snapshots:
        draw_obstacle_states(ax, states)
    draw_trajectory(ax, episode.trajectory.x, episode.trajectory.y)
    m = episode.metrics
    ax.set_title(f'{spec.name} seed {spec.seed}: {m.reason}, path {m.path_length:.2f} m, '
                 f'optimal {m.optimal_length:.2f} m')
    fig.savefig(out, dpi=110, bbox_inches='tight')
    plt.close(fig)


if __name__ == '__main__':
    sys.exit(main())
