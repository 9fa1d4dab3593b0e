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
The simulated-world node: a `World` behind /scan, /odom, /clock and /cmd_vel.

Publishes /scan (sensor-data QoS, frame base_scan), /odom (odom -> base_link), /clock, the
scenario's goal on /goal_pose (transient local), the obstacles on sim/obstacles (MarkerArray)
and the ground truth the recorder needs: sim/ground_truth (nav_msgs/Odometry, the true pose
and velocity) and sim/safety (std_msgs/Float64MultiArray [t, clearance, collision]).

The world ticks at its control period (`sim_world.simulation.Simulation`): every tick publishes
/clock, /odom (the robot's odometry, which may drift from the truth) and the ground truth; a
scan is published at the tick it is delivered (after the lidar's latency), stamped when it was
taken.

Modes (parameter `mode`):
- 'lockstep': a command received steps the world one tick, then on through the ticks without a
  new scan (the base holds that command) up to the next scan, as fast as the planner answers;
  the run stops at a collision, the goal or the time limit, like the headless harness, so the
  same scenario and seed give the same run. An observation not answered within
  `resend_period` [s] of wall time is sent again (same stamps; receivers drop repeats).
- 'realtime': one tick per control period of wall time with the latest command; commands older
  than `cmd_timeout` [s] stop the robot, as real bases do.
Both wait, before t = 0, until the planner (and `min_recorders` ground-truth subscribers)
are matched.
"""

from __future__ import annotations

import math
import signal
import sys
import threading
import time

from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from mld_nav.types import Goal, Twist2D
from msg_adapters import (AdapterError, clock_to_msg, goal_to_msg, obstacles_to_markers,
                          odometry_to_msg, safety_to_msg, scan_to_msg, twist_from_msg)
from msg_adapters.transforms import tf_message, tf_message_type, transform_to_msg
from nav_msgs.msg import Odometry
import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data, QoSDurabilityPolicy, QoSProfile
from rclpy.signals import SignalHandlerOptions
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import LaserScan
from sim_world.scenario import load_scenario
from sim_world.simulation import Simulation
from sim_world.spec import WorldSpec
from std_msgs.msg import Float64MultiArray
from visualization_msgs.msg import MarkerArray

__all__ = ['SimWorldNode', 'main', 'SIM_PARAMETERS']

LATCHED = QoSProfile(depth=1, durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)
MODES = ('lockstep', 'realtime')

# name -> (default, description); ranges are checked in _validate
SIM_PARAMETERS = {
    'scenario': ('mix_1', 'scenario file path, or a name in config/scenarios'),
    'seed': (0, 'seed the world is drawn with (obstacles, noise)'),
    'dynamic': (True, 'false freezes the moving obstacles (static comparison)'),
    'mode': ('lockstep', 'lockstep (one step per command) or realtime (scan rate)'),
    'cmd_timeout': (0.5, '[s] realtime: commands older than this stop the robot'),
    'resend_period': (1.0, '[s] lockstep: re-send an unanswered observation after this'),
    'cmd_vel_stamped': (False, 'subscribe geometry_msgs/TwistStamped instead of Twist'),
    'min_recorders': (0, 'recorders (ground-truth and goal subscribers) to wait for at t = 0'),
    'obstacles_every': (1, 'publish sim/obstacles every this many steps (0: never)'),
    'odom_frame': ('odom', 'odometry frame'),
    'base_frame': ('base_link', 'robot base frame'),
    'scan_frame': ('base_scan', 'laser frame'),
}


class SimWorldNode(Node):
    """A simulated differential-drive robot with a lidar, among static and moving obstacles."""

    def __init__(self, spec: WorldSpec | None = None, **node_kwargs) -> None:
        super().__init__('sim_world', **node_kwargs)
        p = {name: self.declare_parameter(name, default).value
             for name, (default, _) in SIM_PARAMETERS.items()}
        self.p = _validate(p)
        if spec is None:
            spec = load_scenario(p['scenario']).instantiate(int(p['seed']), bool(p['dynamic']))
        self.spec = spec
        self.sim = Simulation(spec)
        self.world = self.sim.world
        self.dt = self.sim.period  # [s] one control tick
        self.goal = Goal(spec.goal[0], spec.goal[1], spec.goal_tolerance)
        self.started = False
        self.finished = ''  # why the lock-step run stopped ('' while running)
        self.steps = 0
        self._collided = False
        self._cmd = Twist2D()
        self._cmd_wall = -math.inf
        self._sent_wall = 0.0
        self._observation: list = []
        self._scan_sent = False  # the last observation published carried a new scan
        self.gate = lambda: True  # an extra start condition (the bring-up's recorder check)
        self._wire()
        self.get_logger().info(f'{spec.name} seed {spec.seed}, {p["mode"]}, dt {self.dt} s')

    def _wire(self) -> None:
        self.pub = {
            'clock': self.create_publisher(Clock, '/clock', 10),  # global, as ROS expects
            'sim/ground_truth': self.create_publisher(Odometry, 'sim/ground_truth', 10),
            'sim/safety': self.create_publisher(Float64MultiArray, 'sim/safety', 10),
            'sim/obstacles': self.create_publisher(MarkerArray, 'sim/obstacles', 10),
            'odom': self.create_publisher(Odometry, 'odom', 10),
            'scan': self.create_publisher(LaserScan, 'scan', qos_profile_sensor_data),
        }
        self.goal_pub = self.create_publisher(PoseStamped, 'goal_pose', LATCHED)
        # /tf (odom -> base) and /tf_static (base -> scan) where tf2_msgs is installed; not
        # in self.pub: the start does not wait for their subscribers
        tf = tf_message_type()
        self.tf_pub = self.create_publisher(tf, '/tf', 100) if tf is not None else None
        if tf is not None:
            mount, f = self.world.spec.lidar.mount, self.p
            self.tf_static_pub = self.create_publisher(tf, '/tf_static', LATCHED)
            self.tf_static_pub.publish(tf_message([transform_to_msg(
                mount, 0.0, f['base_frame'], f['scan_frame'])]))
        cmd_type = TwistStamped if self.p['cmd_vel_stamped'] else Twist
        self.create_subscription(cmd_type, 'cmd_vel', self._on_cmd, 10)
        self._ready_timer = self.create_timer(0.02, self._start_when_ready)

    def _start_when_ready(self) -> None:
        recorders = self.p['min_recorders']
        planner = {'scan': 1, 'odom': 1}
        ready = (all(pub.get_subscription_count() >= recorders + planner.get(topic, 0)
                     for topic, pub in self.pub.items())
                 and self.goal_pub.get_subscription_count() >= 1 + recorders
                 and self.gate())
        if not ready:
            return
        self._ready_timer.cancel()
        self.started = True
        self.goal_pub.publish(goal_to_msg(self.goal, 0.0, self.p['odom_frame']))
        self._publish_observation()
        self._hold_until_scan()
        if self.p['mode'] == 'realtime':
            self.create_timer(self.dt, self._realtime_tick)
        else:
            self.create_timer(min(self.p['resend_period'], 0.25), self._resend)

    # -- stepping --
    def _on_cmd(self, msg) -> None:
        try:
            cmd = twist_from_msg(msg)
        except AdapterError as exc:
            self.get_logger().warning(f'malformed command, stopping: {exc}',
                                      throttle_duration_sec=1.0)
            cmd = Twist2D()
        self._cmd, self._cmd_wall = cmd, time.monotonic()
        if self.p['mode'] == 'lockstep' and self.started and not self.finished:
            self._step(cmd)

    def step_idle(self) -> None:
        """Lock-step: one tick with a zero command, for a planner that no longer answers."""
        if self.p['mode'] == 'lockstep' and self.started and not self.finished:
            self._cmd = Twist2D()
            self._step(self._cmd)

    def _realtime_tick(self) -> None:
        fresh = time.monotonic() - self._cmd_wall <= self.p['cmd_timeout']
        self._step(self._cmd if fresh else Twist2D())

    def _step(self, cmd: Twist2D) -> None:
        self._tick(cmd)
        self._hold_until_scan()

    def _tick(self, cmd: Twist2D) -> None:
        self._collided = self.sim.step(cmd)
        self.steps += 1
        self._publish_observation()

    def _hold_until_scan(self) -> None:
        """Lock-step: the ticks without a new scan hold the last command (nothing to answer)."""
        if self.p['mode'] != 'lockstep':
            return
        while not self.finished and not self._scan_sent:
            self._tick(self._cmd)

    def _resend(self) -> None:
        if self.finished or time.monotonic() - self._sent_wall < self.p['resend_period']:
            return
        for topic, msg in self._observation:
            self.pub[topic].publish(msg)
        self._sent_wall = time.monotonic()

    # -- output --
    def _publish_observation(self) -> None:
        w, f = self.world, self.p
        seen = self.sim.observe()
        t = w.t
        obs = [('clock', clock_to_msg(t)),
               ('sim/ground_truth', odometry_to_msg(w.pose, w.velocity, t, f['odom_frame'],
                                                    f['base_frame'])),
               ('sim/safety', safety_to_msg(t, w.clearance(), self._collided))]
        every = f['obstacles_every']
        if every and self.steps % every == 0:
            obs.append(('sim/obstacles', obstacles_to_markers(w.obstacle_states(), t,
                                                              f['odom_frame'])))
        obs.append(('odom', odometry_to_msg(seen.pose, seen.velocity, t, f['odom_frame'],
                                            f['base_frame'])))
        self._scan_sent = seen.fresh
        if seen.fresh:
            obs.append(('scan', scan_to_msg(seen.scan, f['scan_frame'])))
        for topic, msg in obs:
            self.pub[topic].publish(msg)
        if self.tf_pub is not None:
            self.tf_pub.publish(tf_message([transform_to_msg(w.pose, t, f['odom_frame'],
                                                             f['base_frame'])]))
        self._observation = obs
        self._sent_wall = time.monotonic()
        self._check_end()

    def _check_end(self) -> None:
        """Apply the harness's end rules (the recorder adds 'stuck'); lock-step stops stepping."""
        w = self.world
        if self._collided:
            why = 'collision'
        elif w.pose.distance_to(self.goal.x, self.goal.y) <= self.goal.tolerance:
            why = 'reached'
        elif w.t >= self.spec.time_limit - 1e-9:
            why = 'timeout'
        else:
            return
        if self.p['mode'] == 'lockstep' and not self.finished:
            self.finished = why
            self.get_logger().info(f'run over at t = {w.t:.2f} s: {why}')

    def stop(self) -> None:
        """Nothing to say on shutdown: the robot stops with the simulation."""


def _validate(p: dict) -> dict:
    """Refuse parameter values the node cannot run with (ValueError naming the parameter)."""
    if p['mode'] not in MODES:
        raise ValueError(f'mode: {p["mode"]!r} is not one of {MODES}')
    for name in ('cmd_timeout', 'resend_period'):
        if not (math.isfinite(p[name]) and p[name] > 0.0):
            raise ValueError(f'{name}: must be > 0, got {p[name]!r}')
    for name in ('seed', 'min_recorders', 'obstacles_every'):
        if p[name] < 0:
            raise ValueError(f'{name}: must be >= 0, got {p[name]!r}')
    return p


def _spin_until_signal(node: Node, stop: threading.Event) -> None:
    """Spin until `stop` is set (by SIGINT / SIGTERM), checking it between callbacks."""
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while rclpy.ok() and not stop.is_set():
            executor.spin_once(timeout_sec=0.1)
    finally:
        executor.shutdown(timeout_sec=1.0)


def main(args: list[str] | None = None) -> int:
    """`ros2 run mld_nav sim_world` (STYLE.md's main, Ctrl-C without a traceback)."""
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):  # set even if inherited ignored
        signal.signal(sig, lambda signum, frame: stop.set())
    node = None
    status = 0
    try:
        node = SimWorldNode()
        _spin_until_signal(node, stop)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (ValueError, rclpy.exceptions.ParameterException) as exc:  # ScenarioError too
        if node is not None:
            raise
        print(f'sim_world: bad parameter: {exc}', file=sys.stderr)
        status = 2
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return status
