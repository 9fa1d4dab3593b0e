"""
All three nodes in one process and one executor: sim_world + planner + recorder.

`ros2 run mld_nav bringup --scenario mix_1 --seed 0` (or `mld_nav demo`) builds the world of
the scenario and seed, starts the nodes on one single-threaded executor (they still talk
through DDS, over shared memory), waits for the recorder to declare the run over, writes the
metrics, the bag and a trajectory picture to `--out`, prints the metrics and exits 0 when the
run succeeded, 1 when it failed, 2 on bad arguments. The planner is configured from
`--params-file` (default: config/planner.yaml), then given the scenario's robot, goal
tolerance and scan rate, exactly as the headless harness configures it.
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import rclpy
import rclpy.utilities
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.signals import SignalHandlerOptions

from mld_nav.metrics import RunMetrics
from mld_nav.nodes.planner_node import PlannerNode
from mld_nav.nodes.recorder_node import RecorderNode
from mld_nav.nodes.runner import CONFIG_ERRORS, interrupt_on_sigterm
from mld_nav.nodes.scenario_params import (planner_overrides, read_params_file,
                                           recorder_overrides, sim_overrides)

__all__ = ['run_scenario', 'main', 'demo_main', 'build_parser']

DEFAULT_PARAMS = Path(__file__).resolve().parents[2] / 'config' / 'planner.yaml'


def run_scenario(scenario: str, seed: int, out_dir: str | Path, *, mode: str = 'lockstep',
                 dynamic: bool = True, planner: str = 'mld', params_file: str | None = None,
                 planner_params: dict | None = None, timeout: float = 300.0,
                 record_bag: bool = True, picture: bool = True,
                 planner_factory=None) -> RunMetrics:
    """
    Run one scenario through DDS and return the recorder's metrics.

    `timeout` [s] of wall time ends a run that never finishes (reason 'wall_timeout').
    `planner_factory` replaces the registry (tests use stand-ins).
    """
    from sim_world.optimal import optimal_path
    from sim_world.scenario import load_scenario
    from sim_world.sim_world_node import SimWorldNode

    spec = load_scenario(scenario).instantiate(int(seed), dynamic=dynamic)
    optimal = optimal_path(spec)
    params = read_params_file(params_file) if params_file else {}
    params.update(planner_params or {})
    own_context = not rclpy.ok()
    if own_context:
        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    nodes = []
    try:
        sim = SimWorldNode(spec=spec, parameter_overrides=sim_overrides(spec, mode))
        nodes.append(sim)
        kwargs = {'factory': planner_factory} if planner_factory else {}
        nodes.append(PlannerNode(parameter_overrides=planner_overrides(
            spec, planner, params, mode), **kwargs))
        recorder = RecorderNode(parameter_overrides=recorder_overrides(
            spec, out_dir, planner, optimal[0], dynamic, record_bag))
        nodes.append(recorder)
        sim.gate = recorder.all_matched  # nothing of the run is lost by the recorder
        _spin_until_done(nodes, recorder, nodes[1], timeout)
    finally:
        for node in reversed(nodes):
            node.stop()
            node.destroy_node()
        if own_context:
            rclpy.try_shutdown()
    if picture:
        _draw(spec, recorder, optimal[1], Path(out_dir) / 'trajectory.png')
    return recorder.result


def _spin_until_done(nodes, recorder: RecorderNode, planner: PlannerNode,
                     timeout: float) -> None:
    """Spin until the recorder ends the run, then until the planner's last answer (<= 1 s)."""
    executor = SingleThreadedExecutor()
    for node in nodes:
        executor.add_node(node)
    deadline = time.monotonic() + timeout
    try:
        while recorder.result is None:
            if time.monotonic() > deadline:
                recorder.get_logger().error(f'no end of run after {timeout} s of wall time')
                recorder.finish('wall_timeout')
                return
            executor.spin_once(timeout_sec=0.05)
        grace = time.monotonic() + 1.0
        while planner.active and time.monotonic() < grace:
            executor.spin_once(timeout_sec=0.01)
        quiet = time.monotonic() + 0.2  # deliver what was just published (to the bag)
        while time.monotonic() < min(quiet, grace + 1.0):
            seen = recorder.received
            executor.spin_once(timeout_sec=0.02)
            if recorder.received != seen:
                quiet = time.monotonic() + 0.2
    finally:
        executor.shutdown()


def _draw(spec, recorder: RecorderNode, optimal, path: Path) -> None:
    """The trajectory over the world at t = 0 (sim_world.render helpers)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    from sim_world.render import draw_trajectory, draw_world

    traj = recorder.run.traj
    fig, ax = plt.subplots(figsize=(7, 7))
    draw_world(ax, spec, optimal=optimal)
    draw_trajectory(ax, traj.x, traj.y)
    m = recorder.result
    ax.set_title(f'{spec.name} seed {spec.seed}: {m.reason}, {m.path_length:.2f} m, '
                 f'{m.sim_time:.1f} s')
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110, bbox_inches='tight')
    plt.close(fig)


def build_parser(prog: str, scenario: str | None, out: str | None) -> argparse.ArgumentParser:
    """The options of `bringup` and `mld_nav demo`."""
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split('\n\n')[0])
    ap.add_argument('--scenario', default=scenario, required=scenario is None,
                    help='scenario file or name (default: %(default)s)')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--out', default=out, required=out is None, help='results folder')
    ap.add_argument('--mode', choices=('lockstep', 'realtime'), default='lockstep')
    ap.add_argument('--planner', default='mld')
    ap.add_argument('--params-file', default=str(DEFAULT_PARAMS),
                    help='planner parameters, ROS 2 form (default: %(default)s)')
    ap.add_argument('--static', action='store_true', help='freeze the moving obstacles')
    ap.add_argument('--timeout', type=float, default=300.0, help='[s] wall-clock limit')
    ap.add_argument('--no-bag', action='store_true')
    return ap


def _main(argv, prog: str, scenario: str | None, out: str | None) -> int:
    args = build_parser(prog, scenario, out).parse_args(argv)
    interrupt_on_sigterm()
    params_file = args.params_file if Path(args.params_file).is_file() else None
    try:
        m = run_scenario(args.scenario, args.seed, args.out, mode=args.mode,
                         dynamic=not args.static, planner=args.planner,
                         params_file=params_file, timeout=args.timeout,
                         record_bag=not args.no_bag)
    except KeyboardInterrupt:
        print(f'{prog}: interrupted; partial metrics in {args.out}', file=sys.stderr)
        return 1
    except CONFIG_ERRORS as exc:
        print(f'{prog}: {exc}', file=sys.stderr)
        return 2
    _print_metrics(m, args.out)
    return 0 if m.success else 1


def _print_metrics(m: RunMetrics, out: str) -> None:
    def fmt(v):
        return f'{v:.4g}' if isinstance(v, float) and math.isfinite(v) else str(v)
    keys = ('scenario', 'seed', 'planner', 'success', 'reason', 'path_length',
            'optimal_length', 'optimality', 'arrival_time', 'sim_time', 'steps',
            'step_time_p50', 'step_time_p99', 'min_clearance', 'collisions', 'runtime_total')
    for key in keys:
        print(f'{key:>16}: {fmt(getattr(m, key))}')
    print(f'{"results":>16}: {out}/metrics.json, metrics.csv, bag/, trajectory.png')


def main(argv: list[str] | None = None) -> int:
    """`ros2 run mld_nav bringup --scenario NAME [--seed N] --out DIR`."""
    argv = rclpy.utilities.remove_ros_args(sys.argv[1:] if argv is None else argv)
    return _main(argv, 'bringup', None, None)


def demo_main(argv: list[str] | None = None) -> int:
    """`mld_nav demo`: mix_1 through DDS into results/demo."""
    return _main(argv, 'mld_nav demo', 'mix_1', 'results/demo')
