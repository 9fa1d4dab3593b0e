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
import os
from pathlib import Path
import sys
import time

from mld_nav.metrics import RunMetrics
from mld_nav.nodes.picture import draw_run
from mld_nav.nodes.planner_node import PlannerNode
from mld_nav.nodes.recorder_node import RecorderNode
from mld_nav.nodes.runner import CONFIG_ERRORS, install_stop_handlers, STOP
from mld_nav.nodes.scenario_params import (planner_overrides, read_params_file, recorder_overrides,
                                           sim_overrides)
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.signals import SignalHandlerOptions
import rclpy.utilities

__all__ = ['run_scenario', 'main', 'demo_main', 'build_parser']


def config_file(*parts: str) -> Path:
    """Return a file of config/, from the source tree or else the installed share directory."""
    path = Path(__file__).resolve().parents[2].joinpath('config', *parts)
    if path.is_file():
        return path
    from ament_index_python.packages import get_package_share_directory
    return Path(get_package_share_directory('mld_nav')).joinpath('config', *parts)


def run_scenario(scenario: str, seed: int, out_dir: str | Path, *, mode: str = 'lockstep',
                 dynamic: bool = True, planner: str = 'mld', params_file: str | None = None,
                 planner_params: dict | None = None, timeout: float = 300.0,
                 record_bag: bool = True, picture: bool = True,
                 planner_factory=None, namespace: str = '') -> RunMetrics:
    """
    Run one scenario through DDS and return the recorder's metrics.

    `timeout` [s] of wall time ends a run that never finishes (reason 'wall_timeout').
    `planner_factory` replaces the registry (tests use stand-ins); `namespace` puts the
    three nodes' topics under it (all but /clock).
    """
    from sim_world.optimal import optimal_path
    from sim_world.scenario import load_scenario
    from sim_world.sim_world_node import SimWorldNode

    spec = load_scenario(scenario).instantiate(int(seed), dynamic=dynamic)
    optimal = optimal_path(spec, to_tolerance=True)  # runs end on entering the goal disc
    params = read_params_file(params_file) if params_file else {}
    params.update(planner_params or {})
    own_context = not rclpy.ok()
    if own_context:
        rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    nodes = []
    try:
        ns = {'namespace': namespace} if namespace else {}
        sim = SimWorldNode(spec=spec, parameter_overrides=sim_overrides(spec, mode), **ns)
        nodes.append(sim)
        kwargs = {'factory': planner_factory} if planner_factory else {}
        nodes.append(PlannerNode(parameter_overrides=planner_overrides(spec, planner, params),
                                 **kwargs, **ns))
        recorder = RecorderNode(parameter_overrides=recorder_overrides(
            spec, out_dir, planner, optimal[0], dynamic, record_bag), **ns)
        nodes.append(recorder)
        sim.gate = recorder.all_matched  # nothing of the run is lost by the recorder
        _spin_until_done(nodes, recorder, nodes[1], timeout, sim)
    finally:
        for node in reversed(nodes):
            node.stop()
            node.destroy_node()
        if own_context:
            rclpy.try_shutdown()
    if picture:
        draw_run(spec, recorder.run.traj, recorder.result, optimal[1],
                 Path(out_dir) / 'trajectory.png')
    return recorder.result


def _spin_until_done(nodes, recorder: RecorderNode, planner: PlannerNode,
                     timeout: float, sim=None) -> None:
    """
    Spin until the recorder ends the run, then until the planner's last answer (<= 1 s).

    A planner that declared its goal reached or failed answers no more scans; in lock-step the
    world then goes on with a zero command (as the headless harness's base holds one) until
    the run ends on the truth: the goal, a collision, stuck or the time limit.
    """
    executor = SingleThreadedExecutor()
    for node in nodes:
        executor.add_node(node)
    deadline = time.monotonic() + timeout
    try:
        while recorder.result is None:
            if STOP.is_set():  # Ctrl-C: keep what there is
                recorder.finish('interrupted')
                return
            if time.monotonic() > deadline:
                recorder.get_logger().error(f'no end of run after {timeout} s of wall time')
                recorder.finish('wall_timeout')
                return
            if sim is not None and planner.outcome is not None and _caught_up(recorder, sim):
                sim.step_idle()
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


def _caught_up(recorder: RecorderNode, sim) -> bool:
    """
    Tell whether the recorder holds the world's latest sample.

    So a tick more loses nothing.
    """
    t = recorder.run.traj.t
    return bool(t) and abs(t[-1] - sim.world.t) < 1e-9


def build_parser(prog: str, scenario: str | None, out: str | None) -> argparse.ArgumentParser:
    """Return the parser of the options of `bringup` and `mld_nav demo`."""
    ap = argparse.ArgumentParser(prog=prog, description=__doc__.split('\n\n')[0])
    ap.add_argument('--scenario', default=scenario, required=scenario is None,
                    help='scenario file or name (default: %(default)s)')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--out', default=out, required=out is None, help='results folder')
    ap.add_argument('--mode', choices=('lockstep', 'realtime'), default='lockstep')
    ap.add_argument('--planner', default='mld')
    ap.add_argument('--params-file', default=None,
                    help='planner parameters, ROS 2 form (default: config/planner.yaml)')
    ap.add_argument('--static', action='store_true', help='freeze the moving obstacles')
    ap.add_argument('--timeout', type=float, default=300.0, help='[s] wall-clock limit')
    ap.add_argument('--no-bag', action='store_true')
    return ap


def confine_dds() -> None:
    """Unless told otherwise: shared-memory-only Fast DDS and a domain of this process's own."""
    os.environ.setdefault('FASTRTPS_DEFAULT_PROFILES_FILE',
                          str(config_file('dds', 'fastdds_shm_only.xml')))
    os.environ.setdefault('RMW_IMPLEMENTATION', 'rmw_fastrtps_cpp')
    os.environ.setdefault('ROS_DOMAIN_ID', str(1 + os.getpid() % 100))
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')


def _main(argv, prog: str, scenario: str | None, out: str | None) -> int:
    args = build_parser(prog, scenario, out).parse_args(argv)
    confine_dds()
    install_stop_handlers()
    try:
        params_file = args.params_file or str(config_file('planner.yaml'))
        m = run_scenario(args.scenario, args.seed, args.out, mode=args.mode,
                         dynamic=not args.static, planner=args.planner,
                         params_file=params_file, timeout=args.timeout,
                         record_bag=not args.no_bag)
    except CONFIG_ERRORS as exc:
        print(f'{prog}: {exc}', file=sys.stderr)
        return 2
    _print_metrics(m, args.out)
    if m.reason == 'interrupted':
        print(f'{prog}: interrupted; partial metrics in {args.out}', file=sys.stderr)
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
