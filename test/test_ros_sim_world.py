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

"""The simulated-world node: lock-step stepping, real-time command timeout, bad parameters."""

import math
import os

from geometry_msgs.msg import PoseStamped, Twist
from mld_nav.nodes.probe import Probe, spin_until
from mld_nav.types import Twist2D
from msg_adapters import odometry_from_msg, safety_from_msg, twist_to_msg
from nav_msgs.msg import Odometry
import pytest
import rclpy
from rclpy.executors import SingleThreadedExecutor
from rclpy.parameter import Parameter
from rclpy.qos import qos_profile_sensor_data, QoSDurabilityPolicy, QoSProfile
from sensor_msgs.msg import LaserScan
from sim_world.scenario import load_scenario, ScenarioError
from sim_world.sim_world_node import SimWorldNode
from sim_world.world import World
from std_msgs.msg import Float64MultiArray

pytestmark = pytest.mark.ros
NS = f'/h4s{os.getpid()}'  # our own topics, even if another test run shares the domain
LATCHED = QoSProfile(depth=1, durability=QoSDurabilityPolicy.TRANSIENT_LOCAL)


@pytest.fixture
def ros():
    rclpy.init()
    yield
    rclpy.try_shutdown()


def bring(mode, *overrides):
    spec = load_scenario('convex_1').instantiate(0)
    sim = SimWorldNode(spec=spec, parameter_overrides=[Parameter('mode', value=mode),
                                                       *overrides], namespace=NS)
    probe = Probe(namespace=NS)
    ex = SingleThreadedExecutor()
    for node in (sim, probe):
        ex.add_node(node)
    probe.collect(LaserScan, 'scan', qos_profile_sensor_data)
    probe.collect(Odometry, 'odom')
    probe.collect(PoseStamped, 'goal_pose', LATCHED)
    probe.collect(Float64MultiArray, 'sim/safety')
    probe.publisher(Twist, 'cmd_vel')
    assert probe.wait_matched(ex)
    got = probe.got
    assert spin_until(ex, lambda: got['scan'] and got['odom'] and got['goal_pose'])
    return spec, sim, probe, ex


def odom(probe, i=-1):
    return odometry_from_msg(probe.got['odom'][i])


def test_lockstep_takes_one_step_per_command_like_the_world(ros):
    spec, sim, probe, ex = bring('lockstep')
    goal = probe.got['goal_pose'][0].pose.position
    assert (goal.x, goal.y) == spec.goal
    reference = World(spec)
    cmds = [Twist2D(1.0, 0.5), Twist2D(1.0, 0.5), Twist2D(math.nan, 0.0), Twist2D(0.5, -1.0)]
    for k, cmd in enumerate(cmds, start=1):
        msg = Twist()
        msg.linear.x, msg.angular.z = cmd.v, cmd.omega
        probe.pubs['cmd_vel'].publish(msg)
        assert spin_until(ex, lambda: len(probe.got['odom']) == k + 1
                          and len(probe.got['sim/safety']) == k + 1)
        reference.step(Twist2D(0.0, 0.0) if math.isnan(cmd.v) else cmd, sim.dt)
        pose, vel, t = odom(probe)
        assert t == pytest.approx(k * sim.dt, abs=1e-9)
        assert (pose.x, pose.y) == pytest.approx((reference.pose.x, reference.pose.y), abs=1e-12)
        assert vel.v == pytest.approx(reference.velocity.v)
    assert len(probe.got['scan']) == len(cmds) + 1 and sim.steps == len(cmds)
    t, clearance, collision = safety_from_msg(probe.got['sim/safety'][-1])
    assert clearance == pytest.approx(reference.clearance()) and not collision


def test_lockstep_resends_an_unanswered_observation_with_the_same_stamp(ros):
    spec, sim, probe, ex = bring('lockstep', Parameter('resend_period', value=0.3))
    assert spin_until(ex, lambda: len(probe.got['scan']) >= 2)  # nobody answered the first
    stamps = {(m.header.stamp.sec, m.header.stamp.nanosec) for m in probe.got['scan']}
    assert stamps == {(0, 0)} and sim.steps == 0 and sim.world.t == 0.0


def test_realtime_stops_the_robot_when_commands_stop(ros):
    spec, sim, probe, ex = bring('realtime')
    for _ in range(8):  # a fresh command per step for a while
        n = len(probe.got['odom'])
        probe.pubs['cmd_vel'].publish(twist_to_msg(Twist2D(1.0, 0.0)))
        assert spin_until(ex, lambda: len(probe.got['odom']) > n)
    assert odom(probe)[1].v > 0.5
    n_moving = len(probe.got['odom'])
    # no more commands: after cmd_timeout the base brakes to a stop and stays there
    assert spin_until(ex, lambda: odom(probe)[1].v == 0.0, timeout=5.0)
    stopped = odom(probe)[0]
    assert spin_until(ex, lambda: len(probe.got['odom']) > n_moving + 15, timeout=5.0)
    assert odom(probe)[0] == stopped and odom(probe)[1].v == 0.0


def test_bad_parameters_are_refused_with_their_name(ros):
    with pytest.raises(ValueError, match="mode: 'fast' is not one of"):
        SimWorldNode(parameter_overrides=[Parameter('mode', value='fast')])
    with pytest.raises(ScenarioError, match='no_such_world'):
        SimWorldNode(parameter_overrides=[Parameter('scenario', value='no_such_world')])
