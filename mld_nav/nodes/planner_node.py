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
The planner node: /scan + /odom + /goal_pose in, /cmd_vel out, for a simulated or real robot.

One planner step per scan, with the latest odometry (or, with `sync_odom`, the odometry of the
scan's own time step: lock-step simulation). Publishes the planner's status
(`planner_status`, diagnostic_msgs/DiagnosticArray) and its view (`planner_markers`).
Safe behaviours: a malformed message or an error of the core is logged and answered with a
zero Twist; stamps, blind scans and odometry jumps follow `planner_inputs` (dropped with a
log, zero Twist, or a restart of the planner's run); no scan or odometry used for
`watchdog_timeout` -> zero Twist until data returns; Ctrl-C (or SIGTERM) -> a last zero
Twist, then a clean exit.
"""

from __future__ import annotations

from collections.abc import Callable
import dataclasses
import functools
import math
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from mld_nav.input_gate import blind_reason
from mld_nav.nodes.build import PlannerBuild, same_goal
from mld_nav.nodes.frames import BaseFrame, tf2_buffer, TransformError, Transforms
from mld_nav.nodes.params import declare_table, in_range, ParamSpec
from mld_nav.nodes.planner_inputs import NodeInputs
from mld_nav.nodes.planner_params import (config_from_values, DYNAMIC_NAMES, planner_table,
                                          PlannerNodeConfig)
from mld_nav.nodes.quick_log import QuickThrottle
from mld_nav.nodes.runner import run_node
from mld_nav.planner_base import make_planner, Planner
from mld_nav.types import Decision, Goal, Pose2D, Scan, Status, Twist2D
from msg_adapters import (AdapterError, goal_from_msg, odometry_from_msg, planner_markers,
                          scan_from_msg, status_to_msg, twist_stamped_to_msg, twist_to_msg)
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import SetParametersResult
from rclpy.duration import Duration
from rclpy.event_handler import SubscriptionEventCallbacks
from rclpy.node import Node
from rclpy.qos import (qos_profile_sensor_data, QoSDurabilityPolicy, QoSProfile,
                       QoSReliabilityPolicy)
from sensor_msgs.msg import LaserScan
from visualization_msgs.msg import MarkerArray

__all__ = ['PlannerNode', 'default_factory', 'main']

ZERO = Twist2D(0.0, 0.0)
STARTING = 'starting: building the planner (numba compiles its kernels once per install)'
STATUS_QOS = QoSProfile(depth=1, durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)
ODOM_QOS = qos_profile_sensor_data  # best effort matches reliable and best-effort bases
# the newest scan only: a node that fell behind answers the scan that came last, not the oldest
# of a queue (each of which would delay the answer to the next one)
SCAN_QOS = QoSProfile(depth=1, reliability=QoSReliabilityPolicy.BEST_EFFORT)
# goals: a reliable subscription (no goal lost to a reliable publisher) and a best-effort one
# (the only kind a best-effort publisher reaches); a message seen by both is taken once
GOAL_QOS_BEST_EFFORT = QoSProfile(depth=10, reliability=QoSReliabilityPolicy.BEST_EFFORT)


def default_factory(cfg: PlannerNodeConfig) -> Planner:
    """Build the configured planner from the registry (MLD parameters validated first)."""
    if cfg.planner == 'mld':
        from mld_nav.mld.config import MLDConfig
        MLDConfig(**cfg.core_params)  # raises ConfigError (a ValueError) naming the field
    return make_planner(cfg.planner, cfg.limits, seed=cfg.seed, **cfg.core_params)


class PlannerNode(Node):
    """Thin node around a `Planner`: convert, step, convert back, publish."""

    def __init__(self, factory: Callable[[PlannerNodeConfig], Planner] = default_factory,
                 background: bool = False, managed: bool = False, **node_kwargs) -> None:
        super().__init__('planner', **node_kwargs)
        self._factory, self._background = factory, background
        if not managed:  # a managed node sets up in on_configure (lifecycle_node.py)
            self._setup()

    def _setup(self) -> None:
        """Parameters, the planner (built in the background when asked), topics, timer."""
        name = self._declared('planner', 'mld')
        self._table = planner_table(name)
        values = declare_table(self, self._table[1:])
        values['planner'] = name
        self.cfg = config_from_values(values)
        self.planner: Planner | None = None
        self._build = PlannerBuild(self._factory, self.cfg, self._background)
        self.planner = self._build.result()  # None while a background build runs
        self._caps = (self.cfg.limits.max_v, self.cfg.limits.max_omega)
        self._tolerance = self.cfg.xy_goal_tolerance
        self._base = BaseFrame(self.cfg.base_frame)
        buffer, latest = tf2_buffer(self)
        self.tf = Transforms(self.cfg.odom_frame, self.cfg.scan_mount, self.cfg.goal_frames,
                             buffer, latest)
        self._goal: Goal | None = None
        self._pending: Scan | None = None
        self._odom: tuple[Pose2D, Twist2D, float] | None = None
        self.outcome: Status | None = None  # how the last goal ended (None: none ended yet)
        # warnings repeated on every scan while a condition lasts: throttled before rclpy
        # spends its caller lookup on them (quick_log.py)
        self._log = QuickThrottle(self.get_logger())
        self.inputs = NodeInputs(self.cfg, self._log)
        self._stale = False
        self.bad_messages = 0
        self._wire()
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self.get_logger().info(f'planner {self.cfg.planner!r}, {self.cfg.limits}, frames '
                               f'from {self.tf.source}')
        self._startup_goal = Goal(*self.cfg.goal, self._tolerance) if self.cfg.goal else None
        if self.planner is not None:
            self._ready()
        else:
            self._publish_status(None, STARTING, 0.0)

    def _declared(self, name: str, default):
        """
        Return a parameter's value, declared first unless it is.

        Already declared: a managed node reconfigured.
        """
        if self.has_parameter(name):
            return self.get_parameter(name).value
        return self.declare_parameter(name, default).value

    def _ready(self) -> None:
        """
        Finish start-up once the planner exists.

        Pursue the goal from the parameters, or publish the idle status.
        """
        if self._startup_goal is not None:  # the status is the last thing set-up does
            self._set_goal(self._startup_goal)
        elif self._goal is not None:  # a goal that came while the planner was being built
            self._set_goal(self._goal)
        else:
            self._publish_status(None, 'waiting for a goal', 0.0)

    def _planner_ready(self) -> bool:
        """Whether the planner exists; picks up a finished background build."""
        if self.planner is not None:
            return True
        try:
            self.planner = self._build.result()
        except ValueError as exc:
            self._log.error(f'the planner could not be built: {exc}', throttle_duration_sec=5.0)
            return False
        if self.planner is None:
            return False
        self.get_logger().info(f'planner {self.cfg.planner!r} ready '
                               f'({self._build.seconds:.1f} s to build)')
        self._ready()
        return True

    def _wire(self) -> None:
        cmd_type = TwistStamped if self.cfg.cmd_vel_stamped else Twist
        self.cmd_pub = self.create_publisher(cmd_type, 'cmd_vel', 10)
        self.status_pub = self.create_publisher(DiagnosticArray, 'planner_status', STATUS_QOS)
        self.marker_pub = self.create_publisher(MarkerArray, 'planner_markers', 10)
        self.create_subscription(LaserScan, 'scan', self._on_scan, SCAN_QOS)
        self.create_subscription(Odometry, 'odom', self._on_odom, ODOM_QOS)
        quiet = SubscriptionEventCallbacks(incompatible_qos=lambda event: None)
        self.create_subscription(PoseStamped, 'goal_pose', self._on_goal, 10,
                                 event_callbacks=quiet)  # best-effort publishers: see below
        self.create_subscription(PoseStamped, 'goal_pose', self._on_goal, GOAL_QOS_BEST_EFFORT)
        # restarted by every step: it wakes the node only when a scan is late (or none comes)
        self._watchdog_timer = self.create_timer(self.cfg.limits.control_period, self._watchdog)

    # -- callbacks: every one converts, and answers bad input with a zero Twist --
    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    def _clock_now(self) -> float:
        """Return the node clock [s]; a clock gone back restarts the planner's run."""
        now = self._now()
        why = self.inputs.clock(now)
        if why:
            self._pending = None  # a scan of the old time line
            self._restart(why)
        return now

    def _on_scan(self, msg: LaserScan) -> None:
        if self.tf.source == 'tf2' and not self._base.known:
            return  # the base frame (to look the scanner up in) comes with the odometry
        try:
            mount = self.tf.scan_mount(msg.header.frame_id, self._base.name)
            scan = scan_from_msg(msg, mount, self.cfg.scan_frame)
        except (AdapterError, TransformError) as exc:
            return self._reject('scan', exc)
        if not self._planner_ready():
            self.publish_cmd(ZERO, scan.stamp)  # answered: no motion until the planner is up
            self._publish_status(None, STARTING, scan.stamp)
            return
        scan = self.inputs.scan(scan, self._clock_now())
        if scan is not None:
            self._pending = scan
            self._try_step()

    def _on_odom(self, msg: Odometry) -> None:
        try:
            pose, velocity, stamp = odometry_from_msg(msg, self.cfg.odom_frame)
            why = self._base.check(msg.child_frame_id)
            if why:
                raise AdapterError(why)
        except AdapterError as exc:
            return self._reject('odometry', exc)
        verdict = self.inputs.odom(pose, stamp, self._clock_now())
        if not verdict.use:
            return
        self._odom = (pose, velocity, verdict.stamp)
        if verdict.reset:
            self._restart(verdict.reason)
        self._try_step()  # a scan may be waiting for (this step's) odometry

    def _on_goal(self, msg: PoseStamped, info) -> None:
        if not self.inputs.new_goal(info):
            return  # the same message through the other subscription
        frame = msg.header.frame_id or self.cfg.odom_frame
        try:
            given = goal_from_msg(msg, self._tolerance, (frame,))
            goal = Goal(*self.tf.goal_in_odom(frame, given.x, given.y), given.tolerance)
        except (AdapterError, TransformError) as exc:
            return self._reject('goal', exc)
        if self._goal is not None and same_goal(goal, self._goal):
            return  # the same goal again (a client that repeats it): the run goes on
        if self.planner is None:
            self._goal = goal  # set once the planner is built
            return
        self._set_goal(goal)
        self._try_step()

    def _restart(self, why: str) -> None:
        """Odometry jump or clock back: the planner forgets its run (same goal); zero Twist."""
        self.inputs.restarted(why)
        if self._goal is not None and self.planner is not None:
            try:
                self.planner.reset(self._goal)
            except Exception as exc:  # noqa: BLE001 - callback boundary (docs/design.md rule 5)
                self.get_logger().error(f'planner core refused the goal: {exc}')
                self._goal = None
        self.publish_cmd(ZERO)

    def _reject(self, what: str, exc: Exception) -> None:
        self.bad_messages += 1
        self._log.warning(f'ignored a malformed {what} message: {exc}', throttle_duration_sec=1.0)
        self.publish_cmd(ZERO)

    def _set_goal(self, goal: Goal) -> None:
        try:
            self.planner.reset(goal)
        except Exception as exc:  # noqa: BLE001 - callback boundary (docs/design.md rule 5)
            self.get_logger().error(f'planner core refused the goal: {exc}')
            self.publish_cmd(ZERO)
            return
        self._goal = goal
        self.outcome = None
        self.get_logger().info(f'new goal ({goal.x:.2f}, {goal.y:.2f}) +- {goal.tolerance} m')
        self._publish_status(Status.RUNNING, '', self._odom[2] if self._odom else 0.0)

    # -- the step --
    def _try_step(self) -> None:
        if self._goal is None or self._pending is None or self._odom is None \
                or self.planner is None:
            return
        scan = self._pending
        pose, velocity, odom_t = self._odom
        if not self.inputs.pairs(scan, odom_t):
            return  # the odometry of this scan's step (with sync_odom) is still on its way
        if self.inputs.stale(self._now()):
            return  # a stream is stale: the watchdog's zero Twist stands, the scan waits
        self._pending = None
        self.inputs.gate.stepped(scan.stamp)
        self._decide(scan, pose, velocity, max(odom_t, scan.stamp))
        self._watchdog_timer.reset()

    def _decide(self, scan: Scan, pose: Pose2D, velocity: Twist2D, t: float) -> None:
        cov, factor = self.inputs.coverage(scan)
        if cov.blind:  # nothing to plan on: stop and say why
            self.planner.sent(self.publish_cmd(ZERO, scan.stamp), t)
            return self._publish_status(Status.RUNNING, blind_reason(cov), scan.stamp)
        t0 = time.perf_counter()
        try:
            # the step's time is now: the pose's (the scan may be older, by the sensor latency)
            decision = self.planner.step(scan, pose, velocity, t)
        except Exception as exc:  # noqa: BLE001 - callback boundary (docs/design.md rule 5)
            self._log.error(f'planner core raised {type(exc).__name__}: {exc}; '
                            'answering with a zero Twist', throttle_duration_sec=1.0)
            decision = Decision(ZERO, Status.RUNNING, f'core error: {exc}')
        elapsed = time.perf_counter() - t0
        running = decision.status is Status.RUNNING
        cmd, reason = self.inputs.slowed(decision.cmd, decision.reason, cov, factor)
        sent = self.publish_cmd(cmd if running else ZERO, scan.stamp)  # latency first
        self.planner.sent(sent, t)
        self._publish_status(decision.status, reason, scan.stamp, decision.debug.mode, elapsed)
        # the view is built for a listener only: it costs more CPU than the rest of the answer
        if self.cfg.publish_markers and self.marker_pub.get_subscription_count():
            self.marker_pub.publish(planner_markers(decision, pose, scan.stamp, self.cfg.limits,
                                                    self.cfg.odom_frame))
        if not running:
            log = self.get_logger().info if decision.status is Status.REACHED \
                else self.get_logger().error
            log(f'goal {decision.status.value}'
                f'{": " + decision.reason if decision.reason else ""}')
            self._goal = None
            self.outcome = decision.status

    def _watchdog(self) -> None:
        if self.planner is None and not self._planner_ready():
            return  # (a finished background build is picked up here, scans or not)
        if self._goal is None or not self.inputs.arrived:
            return
        age = self.inputs.stale(self._clock_now())
        if age:
            if not self._stale:
                last = self.inputs.last_drop
                self.get_logger().warning(
                    f'no scan or odometry used for {age:.2f} s'
                    f'{" (last dropped: " + last + ")" if last else ""}: '
                    'zero Twist until data returns')
            self._stale = True
            self.publish_cmd(ZERO)
        elif self._stale:
            self._stale = False
            self.get_logger().info('scan and odometry are back')

    # -- output --
    def publish_cmd(self, cmd: Twist2D, stamp: float | None = None) -> Twist2D:
        """Publish a command, capped by the run-time speed limits; return what was sent."""
        v_cap, w_cap = self._caps
        v = min(max(cmd.v, self.cfg.limits.min_v), v_cap)
        w = min(max(cmd.omega, -w_cap), w_cap)
        if not (math.isfinite(v) and math.isfinite(w)):
            v = w = 0.0
        out = Twist2D(v, w)
        if self.cfg.cmd_vel_stamped:
            t = self._now() if stamp is None else stamp
            self.cmd_pub.publish(twist_stamped_to_msg(out, max(t, 0.0), self._base.name))
        else:
            self.cmd_pub.publish(twist_to_msg(out))
        return out

    def _publish_status(self, status: Status | None, reason: str, t: float, mode: str = '',
                        step_time: float = math.nan) -> None:
        self.status_pub.publish(status_to_msg(status, reason, max(t, 0.0), mode, step_time))

    def _on_set_parameters(self, params) -> SetParametersResult:
        specs: dict[str, ParamSpec] = {s.name: s for s in self._table}
        for p in params:
            if p.name not in DYNAMIC_NAMES:
                continue  # read-only ones are refused by rclpy itself
            why = in_range(specs[p.name], p.value)
            if not why and p.name in ('max_vel_x', 'max_vel_theta'):
                built = self.cfg.limits.max_v if p.name == 'max_vel_x' \
                    else self.cfg.limits.max_omega
                if p.value > built:
                    why = f'{p.name}={p.value} exceeds the {built} the planner was built with'
            if why:
                return SetParametersResult(successful=False, reason=why)
        for p in params:
            if p.name == 'max_vel_x':
                self._caps = (float(p.value), self._caps[1])
            elif p.name == 'max_vel_theta':
                self._caps = (self._caps[0], float(p.value))
            elif p.name == 'xy_goal_tolerance':
                self._tolerance = float(p.value)
            elif p.name in ('watchdog_timeout', 'publish_markers'):
                self.cfg = dataclasses.replace(self.cfg, **{p.name: p.value})
                self.inputs.cfg = self.cfg
        return SetParametersResult(successful=True)

    @property
    def active(self) -> bool:
        """Tell whether a goal is being pursued."""
        return self._goal is not None and self.planner is not None

    def stop(self) -> None:
        """Last words on shutdown: a zero Twist, delivered before the node goes."""
        self.publish_cmd(ZERO)
        self.cmd_pub.wait_for_all_acked(Duration(seconds=2.0))  # returns once acknowledged


def main(args: list[str] | None = None) -> int:
    """`ros2 run mld_nav planner` (the planner is built while the node already answers)."""
    return run_node(functools.partial(PlannerNode, background=True), args, lean=True)
