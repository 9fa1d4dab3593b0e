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
The benchmark's pictures (matplotlib, PNG; one GIF).

- `trajectories.png`: one run per environment, robot path over the world, moving obstacles at
  the start with velocity arrows and the traces of their centres (paper Fig. 7);
- `summary_<planner>.png`: path length, runtime, optimality and success per environment,
  coloured by category (paper Fig. 18);
- `compare_<category>.png`: path length and runtime of every planner per environment, static
  vs dynamic (paper Figs. 19-23);
- `animation.gif`: one run step by step with the planner's predicted obstacle trajectories.

The runs drawn are re-run from their key (a run is a pure function of its key), so the records
need not carry trajectories.
"""

from __future__ import annotations

import math
from pathlib import Path
import warnings

from mld_nav.benchmark.runner import RunKey, RunRecord, world_for
import numpy as np
from sim_world.scenario_schema import file_stem

__all__ = ['make_all', 'trajectories_figure', 'summary_figure', 'comparison_figures',
           'animation', 'rerun']

CATEGORY_COLOURS = {'convex': '#4daf4a', 'concave': '#377eb8', 'maze': '#984ea3',
                    'narrow': '#ff7f00', 'mix': '#e41a1c'}
PLANNER_COLOURS = {'mld': '#d62728', 'mld_paper': '#ff9896', 'bug2': '#8c564b',
                   'dwa': '#1f77b4', 'vfh': '#2ca02c', 'vo': '#9467bd', 'prm': '#7f7f7f',
                   'rrt': '#bcbd22', 'rbb': '#17becf', 'gs': '#e377c2'}


def _plt():
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    return plt


def rerun(path: str, key: RunKey, time_cap: float | None = None, **kw):
    """
    Re-run one benchmark run: return (spec, episode, optimal).

    The same world, seed, planner and `time_cap` [s] (the record's cap on the time limit, as the
    runner applies it).
    """
    from mld_nav.harness import run_episode
    from sim_world.optimal import optimal_path
    spec = world_for(path, key, time_cap)
    length, waypoints = optimal_path(spec, to_tolerance=True)
    episode = run_episode(spec, key.planner, optimal_length=length,
                          dynamic=key.mode == 'dynamic', **kw)
    return spec, episode, waypoints


def _first_key(records: dict[RunKey, RunRecord], env: str, planner: str, mode: str):
    keys = sorted(k for k in records if k.scenario == env and k.planner == planner
                  and k.mode == mode)
    return keys[0] if keys else None


def _draw_run(ax, spec, episode, waypoints) -> None:
    from sim_world.render import draw_trajectory, draw_world
    draw_world(ax, spec, optimal=waypoints, arrows=True)
    for name, (xs, ys) in _obstacle_traces(episode).items():
        ax.plot(xs, ys, color='#e67e22', lw=0.6, alpha=0.6, zorder=3)
    tr = episode.trajectory
    colour = '#1a1a1a' if episode.metrics.success else '#d62728'
    draw_trajectory(ax, tr.x, tr.y, color=colour, lw=1.3)


def _obstacle_traces(episode) -> dict[str, tuple[list[float], list[float]]]:
    traces: dict[str, tuple[list[float], list[float]]] = {}
    for _, states in episode.snapshots:
        for s in states:
            if s.dynamic:
                c = s.polygon.centroid
                xs, ys = traces.setdefault(s.name, ([], []))
                xs.append(c.x)
                ys.append(c.y)
    return traces


def _differs(now, recorded) -> bool:
    """
    Return True (and a warning) when a re-run does not reproduce its record.

    The code changed.
    """
    same = now.reason == recorded.reason and abs(now.path_length - recorded.path_length) < 1e-6
    if not same:
        warnings.warn(f'{now.scenario} {now.planner} seed {now.seed}: the re-run for the figure '
                      f'gave {now.reason} / {now.path_length:.2f} m, the record '
                      f'{recorded.reason} / {recorded.path_length:.2f} m (planner code changed '
                      'since the run?); marked (*)', stacklevel=2)
    return not same


def trajectories_figure(out: Path, records, envs: dict[str, str], planner: str,
                        mode: str) -> Path | None:
    """Paper Fig. 7: one run (the first seed) per environment on one sheet."""
    plt = _plt()
    names = [e for e in envs if _first_key(records, e, planner, mode)]
    if not names:
        return None
    cols = min(5, len(names))
    rows = math.ceil(len(names) / cols)
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 3.3 * rows), squeeze=False)
    try:
        for ax in axes.flat[len(names):]:
            ax.axis('off')
        for ax, env in zip(axes.flat, names):
            key = _first_key(records, env, planner, mode)
            spec, ep, waypoints = rerun(envs[env], key, records[key].time_cap,
                                        snapshot_every=5)
            _draw_run(ax, spec, ep, waypoints)
            m = ep.metrics
            stale = _differs(m, records[key].metrics)
            ax.set_title(f'{env} seed {key.seed}: {m.reason}{" (*)" if stale else ""}'
                         f'\nL={m.path_length:.1f} m '
                         f'(opt {m.optimal_length:.1f}), t={m.sim_time:.1f} s', fontsize=7)
            ax.tick_params(labelsize=6)
        fig.suptitle(f'{planner}, moving obstacles {"on" if mode == "dynamic" else "frozen"}: '
                     'robot path (black; red = failed), optimal (dashed), moving obstacles '
                     'at t=0 with 1 s velocity arrows and their traces', fontsize=9)
        fig.tight_layout()
        path = out / f'trajectories_{planner}_{mode}.png'
        fig.savefig(path, dpi=90)
    finally:
        plt.close(fig)
    return path


def _bar_panel(ax, sums, field: str, label: str, pct: bool = False) -> None:
    names = [s.scenario for s in sums]
    vals = [getattr(s, field) for s in sums]
    vals = [100.0 * v if pct else v for v in vals]
    colours = [CATEGORY_COLOURS.get(s.category, '#999999') for s in sums]
    std = {'path_avg': 'path_std', 'runtime_avg': 'runtime_std'}.get(field)
    err = np.nan_to_num([getattr(s, std) for s in sums]) if std else None
    ax.bar(range(len(names)), np.nan_to_num(vals), color=colours, yerr=err, capsize=2)
    if pct:
        ax.set_ylim(0.0, 105.0)
    if field == 'path_avg':
        ax.plot(range(len(names)), [s.optimal_avg for s in sums], 'k_', ms=12, mew=2,
                label='optimal (to the goal disc)')
        ax.legend(fontsize=7)
    ax.set_xticks(range(len(names)), names, rotation=60, fontsize=7, ha='right')
    ax.set_ylabel(label, fontsize=8)
    ax.grid(axis='y', alpha=0.3)


def summary_figure(out: Path, sums, planner: str, mode: str) -> Path | None:
    """Paper Fig. 18: (a) path length, (b) runtime, (c) optimality, (d) success."""
    plt = _plt()
    mine = [s for s in sums if s.planner == planner and s.mode == mode]
    if not mine:
        return None
    fig, axes = plt.subplots(2, 2, figsize=(12, 7))
    try:
        panels = [('path_avg', '(a) path length [m]', False),
                  ('runtime_avg', '(b) planner runtime per run [s]', False),
                  ('optimality_avg', '(c) optimality [%]', True),
                  ('success', '(d) success [%]', True)]
        for ax, (field, label, pct) in zip(axes.flat, panels):
            _bar_panel(ax, mine, field, label, pct)
        fig.suptitle(f'{planner} over {len(mine)} environments ({mode} obstacles, '
                     f'{mine[0].runs} runs each); colours: categories', fontsize=10)
        fig.tight_layout()
        path = out / f'summary_{planner}_{mode}.png'
        fig.savefig(path, dpi=90)
    finally:
        plt.close(fig)
    return path


def _compare_panel(ax, sums, env: str, planners: list[str], field: str) -> None:
    width = 0.8 / max(len(planners), 1)
    for i, planner in enumerate(planners):
        for j, mode in enumerate(('static', 'dynamic')):
            s = next((s for s in sums if s.scenario == env and s.planner == planner
                      and s.mode == mode), None)
            value = getattr(s, field) if s else math.nan
            ax.bar(j + (i - (len(planners) - 1) / 2) * width, 0.0 if math.isnan(value) else
                   value, width, color=PLANNER_COLOURS.get(planner, '#999999'),
                   label=planner if j == 0 else None, edgecolor='black', lw=0.3)
            if s and s.success < 1.0:
                ax.text(j + (i - (len(planners) - 1) / 2) * width, 0.0, f'{100 * s.success:.0f}',
                        fontsize=5, ha='center', va='bottom', rotation=90)
    ax.set_xticks([0, 1], ['static', 'dynamic'], fontsize=7)
    ax.tick_params(labelsize=6)
    ax.grid(axis='y', alpha=0.3)


def comparison_figures(out: Path, sums, envs: dict[str, str]) -> list[Path]:
    """Paper Figs. 19-23: per category, path length and runtime per planner, static/dynamic."""
    plt = _plt()
    planners = sorted({s.planner for s in sums}, key=lambda p: list(PLANNER_COLOURS).index(p)
                      if p in PLANNER_COLOURS else 99)
    by_cat: dict[str, list[str]] = {}
    for env in envs:
        s = next((s for s in sums if s.scenario == env), None)
        if s:
            by_cat.setdefault(s.category or 'custom', []).append(env)
    paths = []
    for cat, names in by_cat.items():
        fig, axes = plt.subplots(2, len(names), figsize=(3.2 * len(names), 5.5), squeeze=False)
        try:
            for col, env in enumerate(names):
                _compare_panel(axes[0, col], sums, env, planners, 'path_avg')
                _compare_panel(axes[1, col], sums, env, planners, 'runtime_avg')
                axes[0, col].set_title(env, fontsize=9)
            axes[0, 0].set_ylabel('path length [m] (successful runs)', fontsize=8)
            axes[1, 0].set_ylabel('planner runtime per run [s]', fontsize=8)
            handles, labels = axes[0, 0].get_legend_handles_labels()
            fig.legend(handles, labels, fontsize=7, loc='center right')
            fig.suptitle(f'{cat}: planners, static vs dynamic (numbers: success % when '
                         'below 100)', fontsize=10)
            fig.tight_layout(rect=(0.0, 0.0, 0.93, 0.96))
            path = out / f'compare_{cat}.png'
            fig.savefig(path, dpi=90)
            paths.append(path)
        finally:
            plt.close(fig)
    return paths


def make_all(out: Path, records: dict[RunKey, RunRecord], sums, envs: dict[str, str],
             planner: str, mode: str, animate_env: str,
             trajectory_planners: tuple[str, ...] = ()) -> dict[str, list[Path]]:
    """Every picture into <out>/figures; returns {'kind': [paths]} for the report."""
    fig_dir = out / 'figures'
    fig_dir.mkdir(parents=True, exist_ok=True)
    drawn = [planner] + [p for p in trajectory_planners if p != planner]
    key = _first_key(records, animate_env, planner, mode) if animate_env in envs else None
    makers = {
        'trajectories': lambda: [trajectories_figure(fig_dir, records, envs, p, mode)
                                 for p in drawn],
        'summary': lambda: [summary_figure(fig_dir, sums, planner, m)
                            for m in ('dynamic', 'static')],
        'compare': lambda: comparison_figures(fig_dir, sums, envs),
        'animation': lambda: ([animation(fig_dir, envs[animate_env], key,
                                         time_cap=records[key].time_cap)] if key else []),
    }
    pics: dict[str, list[Path]] = {}
    for kind, make in makers.items():
        try:
            pics[kind] = [p for p in make() if p]
        except Exception as exc:  # noqa: BLE001 - a picture must not lose the tables
            warnings.warn(f'figure {kind!r} failed: {type(exc).__name__}: {exc}', stacklevel=2)
            pics[kind] = []
    return pics


def animation(out: Path, path: str, key: RunKey, every: int = 2, max_frames: int = 150,
              time_cap: float | None = None) -> Path:
    """
    Write a GIF of one run.

    Obstacles, robot, its path and the predicted obstacle trajectories.
    """
    from mld_nav.benchmark.animation import write_gif
    spec, ep, waypoints = rerun(path, key, time_cap, keep_decisions=True, snapshot_every=1)
    target = out / f'animation_{file_stem(key.scenario)}_{file_stem(key.planner)}.gif'
    return write_gif(target, spec, ep, waypoints, every=every, max_frames=max_frames)
