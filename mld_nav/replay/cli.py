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
`mld_nav replay` (also the `replay` console script and `ros2 run mld_nav replay`).

    replay [run] BAG [--planner mld] [--goal X Y] [--out DIR] ...   offline evaluation, no DDS
    replay metrics BAG [--goal X Y] [--json FILE]                   the run metrics of a bag
    replay publish BAG [--rate 2.0]                                 /scan, /odom, /clock on DDS
    replay reindex BAG                                              metadata.yaml after a kill

Exit status: 0 done; 1 the bag is damaged (CRC or record errors, messages missing; the
outputs are written all the same; with --recover 0); 2 a bad argument or a bag that cannot
be read, with one line on stderr.
"""

from __future__ import annotations

import argparse
import json
import math
from pathlib import Path
import sys

from mld_nav.planner_base import RobotLimits
from mld_nav.replay.errors import ReplayError
from mld_nav.replay.reader import resolve_bag_path, TopicNames
from mld_nav.types import Goal, Pose2D

__all__ = ['main', 'run_main', 'metrics_main', 'publish_main', 'reindex_main', 'ArgParser',
           'finite', 'positive']

SUBCOMMANDS = ('run', 'metrics', 'publish', 'reindex')


class ArgParser(argparse.ArgumentParser):
    """argparse, but a bad argument is a ReplayError: one line on stderr, exit status 2."""

    def error(self, message: str):
        """Raise instead of printing the usage and exiting."""
        raise ReplayError(f'{message} (see {self.prog} --help)')


def finite(text: str) -> float:
    """Return an argparse type: a finite number."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f'not a number: {text!r}') from None
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f'must be finite, got {text!r}')
    return value


def positive(text: str) -> float:
    """Return an argparse type: a finite number > 0."""
    value = finite(text)
    if value <= 0.0:
        raise argparse.ArgumentTypeError(f'must be > 0, got {text!r}')
    return value


def _topic_args(p: argparse.ArgumentParser) -> None:
    d = TopicNames()
    for role in ('scan', 'odom', 'cmd_vel', 'clock', 'goal', 'safety'):
        p.add_argument(f'--{role.replace("_", "-")}-topic', dest=f'{role}_topic',
                       default=getattr(d, role), help=f'topic of the {role} (default %(default)s)')


def _topics(a) -> TopicNames:
    return TopicNames(scan=a.scan_topic, odom=a.odom_topic, cmd_vel=a.cmd_vel_topic,
                      clock=a.clock_topic, goal=a.goal_topic, safety=a.safety_topic)


def _goal_args(p: argparse.ArgumentParser) -> None:
    p.add_argument('--goal', nargs=2, type=finite, metavar=('X', 'Y'),
                   help='goal in the odometry frame [m] (default: first message on the goal '
                        'topic)')
    p.add_argument('--goal-tolerance', type=positive, default=0.2, help='[m] (default 0.2)')
    p.add_argument('--use-log-time', action='store_true',
                   help='time messages by the bag log time, not header stamps')
    p.add_argument('--recover', action='store_true',
                   help='read a truncated MCAP (killed recording) up to its last whole record')


def _goal(a) -> Goal | None:
    return Goal(a.goal[0], a.goal[1], a.goal_tolerance) if a.goal else None


def _robot_args(p: argparse.ArgumentParser) -> None:
    d = RobotLimits()
    for name, help_text in (('footprint_side', '[m]'), ('max_v', '[m/s]'),
                            ('max_omega', '[rad/s]'), ('acc_v', '[m/s^2]'),
                            ('acc_omega', '[rad/s^2]'), ('control_period', '[s]')):
        p.add_argument(f'--{name.replace("_", "-")}', type=positive, default=getattr(d, name),
                       help=f'robot limit {help_text} (default %(default)s)')


def _limits(a) -> RobotLimits:
    return RobotLimits(footprint_side=a.footprint_side, max_v=a.max_v, max_omega=a.max_omega,
                       acc_v=a.acc_v, acc_omega=a.acc_omega, control_period=a.control_period)


def _params(items: list[str]) -> dict:
    out = {}
    for item in items:
        key, sep, value = item.partition('=')
        if not sep:
            raise ReplayError(f'--param {item!r}: expected NAME=VALUE')
        try:
            out[key] = json.loads(value)
        except json.JSONDecodeError:
            out[key] = value
    return out


def _run_parser() -> argparse.ArgumentParser:
    p = ArgParser(prog='mld_nav replay [run]',
                  description='evaluate a planner on a recorded rosbag2, no DDS')
    p.add_argument('bag', help='rosbag2 directory (MCAP or sqlite3), or one .mcap/.db3 file')
    p.add_argument('--planner', default='mld', help='registered planner, or one installed '
                   "under the 'mld_nav.planners' entry points (default mld)")
    p.add_argument('--param', action='append', default=[], metavar='NAME=VALUE',
                   help='planner parameter (JSON value), repeatable')
    p.add_argument('--seed', type=int, default=0)
    p.add_argument('--out', default='results/replay', help='output folder')
    p.add_argument('--no-bag', action='store_true', help='skip the annotated output bag')
    p.add_argument('--bag-storage', choices=('mcap', 'sqlite3'), default='mcap')
    p.add_argument('--no-picture', action='store_true', help='skip the PNG')
    p.add_argument('--scan-mount', nargs=3, type=finite, default=(0.0, 0.0, 0.0),
                   metavar=('X', 'Y', 'YAW'), help='sensor pose in the base frame [m, m, rad]')
    p.add_argument('--scenario', help='a simulated run: take the robot limits, scan mount, '
                   'goal, tolerance and seed from this scenario (name or file) ...')
    p.add_argument('--scenario-seed', type=int, default=0, help='... drawn with this seed')
    _goal_args(p)
    _robot_args(p)
    _topic_args(p)
    return p


def _config(a):
    """
    Return the ReplayConfig of the arguments.

    --scenario replaces robot, mount, goal and seed.
    """
    from mld_nav.replay.offline import ReplayConfig
    kwargs = {'limits': _limits(a), 'goal': _goal(a), 'seed': a.seed,
              'scan_mount': Pose2D(*a.scan_mount)}
    if a.scenario:
        from mld_nav.harness import limits_for
        from sim_world.scenario import load_scenario, ScenarioError
        try:
            spec = load_scenario(a.scenario).instantiate(a.scenario_seed)
        except (ScenarioError, OSError) as exc:
            raise ReplayError(f'--scenario {a.scenario}: {exc}') from exc
        kwargs.update(limits=limits_for(spec), seed=spec.seed, scan_mount=spec.lidar.mount,
                      goal=_goal(a) or Goal(spec.goal[0], spec.goal[1], spec.goal_tolerance))
    return ReplayConfig(planner=a.planner, planner_params=_params(a.param),
                        goal_tolerance=a.goal_tolerance, topics=_topics(a),
                        copy_all=not a.no_bag, use_log_time=a.use_log_time,
                        recover=a.recover, **kwargs)


def run_main(argv: list[str]) -> int:
    """Offline evaluation; writes steps.csv, summary.json, annotated/ and replay.png."""
    from mld_nav.replay.offline import replay_bag
    from mld_nav.replay.outputs import AnnotatedBagSink, CsvSink, PictureSink, write_json
    a = _run_parser().parse_args(argv)
    resolve_bag_path(a.bag)  # a missing bag is reported before any output is made
    config = _config(a)
    out = Path(a.out)
    if out.exists() and not out.is_dir():
        raise ReplayError(f'--out {out}: exists and is not a directory')
    out.mkdir(parents=True, exist_ok=True)
    annotated = out / 'annotated'
    if not a.no_bag and annotated.exists():
        raise ReplayError(f'output bag {annotated} exists already; remove it or use --out')
    sinks = [CsvSink(out / 'steps.csv')]
    if not a.no_bag:
        sinks.append(AnnotatedBagSink(annotated, storage=a.bag_storage))
    if not a.no_picture:
        sinks.append(PictureSink(out / 'replay.png'))
    try:
        result = replay_bag(a.bag, config, sinks)
    except BaseException:
        for sink in sinks:
            getattr(sink, 'abort', lambda: None)()
        raise
    write_json(out / 'summary.json', result.summary())
    _print_result(result, out)
    return _damage_status(result.integrity_line, a.recover)


def _damage_status(line: str, recover: bool) -> int:
    """Exit status for a bag's integrity: 1 when damaged, unless --recover was given."""
    if not line:
        return 0
    if recover:
        print(f'bag damaged, read around it (--recover): {line}', file=sys.stderr)
        return 0
    print(f'mld_nav replay: bag damaged: {line}; results may miss data, --recover reads '
          'around the damage', file=sys.stderr)
    return 1


def _print_result(result, out: Path) -> None:
    st, dv, m = result.step_time, result.divergence, result.metrics
    print(f'{result.bag}: {result.steps} steps of {result.planner}; statuses {result.statuses}')
    if st:
        print(f'step time p50 {st["p50"] * 1e3:.3f} ms, p90 {st["p90"] * 1e3:.3f} ms, '
              f'p99 {st["p99"] * 1e3:.3f} ms, max {st["max"] * 1e3:.3f} ms')
    if dv.get('steps_compared'):
        print(f'vs recorded /cmd_vel over {dv["steps_compared"]} steps: agree '
              f'{dv["agree_fraction"]:.1%}, mean |dv| {dv["mean_abs_dv"]:.4f} m/s, '
              f'mean |dw| {dv["mean_abs_domega"]:.4f} rad/s')
    print(f'recorded run: {m.reason}, path {m.path_length:.3f} m, arrival {m.arrival_time} s, '
          f'min clearance {m.min_clearance:.3f} m, time near {m.time_near:.2f} s')
    if result.dropped:
        print(f'dropped: {result.dropped}')
    print(f'outputs in {out}/')


def metrics_main(argv: list[str]) -> int:
    """Print (and optionally save) a bag's run metrics as JSON."""
    from mld_nav.replay.bag_metrics import metrics_from_bag
    p = ArgParser(prog='mld_nav replay metrics',
                  description="the recorder's run metrics from a bag's /odom")
    p.add_argument('bag')
    p.add_argument('--no-scan', action='store_true', help='ignore /scan (clearance unknown)')
    p.add_argument('--footprint-side', type=positive, default=RobotLimits().footprint_side)
    p.add_argument('--planner', default='', help='label for the metrics record')
    p.add_argument('--json', help='also write the metrics to this file')
    _goal_args(p)
    _topic_args(p)
    a = p.parse_args(argv)
    from mld_nav.replay.integrity import check_bag
    from mld_nav.replay.reader import resolve_bag_path
    integrity = check_bag(resolve_bag_path(a.bag))
    m = metrics_from_bag(a.bag, topics=_topics(a), goal=_goal(a),
                         goal_tolerance=a.goal_tolerance, footprint_side=a.footprint_side,
                         use_scan=not a.no_scan, use_log_time=a.use_log_time,
                         recover=a.recover,
                         planner=a.planner, scenario=Path(a.bag).name)
    text = json.dumps(m.to_dict(), indent=2, sort_keys=True)
    print(text)
    if a.json:
        Path(a.json).write_text(text + '\n')
    return _damage_status(integrity.describe() if integrity.damaged else '', a.recover)


def publish_main(argv: list[str]) -> int:
    """Replay a bag's /scan, /odom and /clock onto DDS (needs rclpy)."""
    from mld_nav.nodes.replay_publisher_node import main as node_main
    return node_main(argv)


def reindex_main(argv: list[str]) -> int:
    """Rebuild metadata.yaml (and a whole MCAP) of a bag whose recorder was killed."""
    from mld_nav.replay.reindex import reindex_bag
    p = ArgParser(prog='mld_nav replay reindex',
                  description='rebuild metadata.yaml and a whole MCAP of a killed recording')
    p.add_argument('bag', help='rosbag2 directory holding one .mcap file')
    p.add_argument('--force', action='store_true', help='rewrite a complete bag too')
    a = p.parse_args(argv)
    r = reindex_bag(a.bag, force=a.force)
    if r.original is None:
        print(f'{r.bag}: complete, {r.messages} messages; nothing to do (--force rewrites it)')
        return 0
    print(f'{r.bag}: {r.messages} messages on {len(r.topics)} topics rewritten with '
          f'metadata.yaml; original kept as {r.original.name}')
    if r.damage:
        print(f'damaged stretches were skipped: {r.damage}')
    return 0


def main(argv: list[str] | None = None) -> int:
    """Dispatch; a first argument that is not a subcommand means `run`."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in SUBCOMMANDS:
        name, argv = argv[0], argv[1:]
    else:
        name = 'run'
    handler = {'run': run_main, 'metrics': metrics_main, 'publish': publish_main,
               'reindex': reindex_main}[name]
    try:
        return handler(argv)
    except (ReplayError, OSError) as exc:  # OSError: an output that cannot be written
        print(f'mld_nav replay: error: {_one_line(exc)}', file=sys.stderr)
        return 2


def _one_line(exc: Exception) -> str:
    text = str(exc) if not isinstance(exc, OSError) or not exc.filename else \
        f'{exc.filename}: {exc.strerror}'
    return ' '.join(text.split())


if __name__ == '__main__':
    sys.exit(main())
