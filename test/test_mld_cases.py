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

"""Named closed-loop cases: paper Fig. 2, head-on, crossing traffic, a U-trap, a corridor."""

import math

from mld_nav.harness import run_episode
from mld_nav.types import Pose2D
import pytest
from shapely.geometry import LineString, Point
from sim_world.spec import DynamicObstacleSpec, LidarSpec, MotionSpec, RobotSpec, WorldSpec

MIN_CLEARANCE = 0.05  # [m] footprint to any obstacle, over the whole run


def wall(a, b, thickness=0.2):
    return LineString([a, b]).buffer(thickness / 2, cap_style='flat')


def ball(x, y, heading, speed, r=0.3, kind='bounce', waypoints=()):
    return DynamicObstacleSpec(Point(0, 0).buffer(r, 24), x, y,
                               MotionSpec(kind, speed=speed, heading=heading,
                                          waypoints=waypoints, loop=False), name='mover')


def world(name, movers=(), static=(), bounds=(0, -5, 30, 15), start=(1, 5), goal=(14, 5)):
    return WorldSpec(name, 'custom', bounds, Pose2D(*start, 0.0), goal, 0.2, 40.0, RobotSpec(),
                     LidarSpec(), tuple(static), tuple(movers), seed=7)


CASES = {
    # paper Fig. 2: an obstacle ahead moving with the robot's speed in the robot's direction
    'fig2_same_speed_ahead': world('fig2', [ball(3.0, 5.0, 0.0, 2.0, kind='patrol',
                                                 waypoints=((28.0, 5.0),))]),
    'head_on': world('head_on', [ball(12.0, 5.0, math.pi, 1.5)]),
    # crossers timed to meet the robot where its straight path crosses theirs
    'crossing_from_left': world('cross_left', [ball(7.0, 10.0, -math.pi / 2, 1.5)]),
    'crossing_from_right': world('cross_right', [ball(7.0, 0.0, math.pi / 2, 1.5)]),
    'u_trap': world('u_trap', static=[wall((8, 3), (8, 7)), wall((5, 3), (8.1, 3)),
                                      wall((5, 7), (8.1, 7))], start=(2, 5), goal=(12, 5)),
    'corridor_oncoming': world(
        'corridor', [ball(12.0, 5.0, math.pi, 1.0, r=0.25, kind='patrol',
                          waypoints=((2.0, 5.0),))],
        static=[wall((3, 4), (13, 4)), wall((3, 6), (13, 6))], start=(1, 5), goal=(15, 5)),
}


@pytest.mark.parametrize('name', sorted(CASES))
def test_named_case_reaches_the_goal_safely(name):
    m = run_episode(CASES[name], 'mld').metrics
    assert m.success, m.reason
    assert m.collisions == 0
    assert m.min_clearance >= MIN_CLEARANCE, m.min_clearance


def test_fig2_obstacle_velocity_is_predicted_and_the_path_left_to_priority():
    """
    Paper Fig. 2: the obstacle's velocity is estimated and the robot turns to priority.

    While the obstacle's predicted trajectory lies on the way to the goal, the robot is in the
    priority behaviour, not driving straight at the goal (Fig. 6 'intersects the path?').
    """
    ep = run_episode(CASES['fig2_same_speed_ahead'], 'mld', keep_decisions=True)
    assert ep.metrics.success
    movers = [[t for t in d.debug.tracks if t.dynamic] for d in ep.decisions[5:40]]
    assert all(len(m) == 1 for m in movers)
    assert all(abs(m[0].vx - 2.0) < 0.1 and abs(m[0].vy) < 0.1 for m in movers)
    assert all(d.debug.mode == 'priority' for d in ep.decisions[5:40])


def test_turtlebot3_profile_leaves_a_u_trap_past_a_slow_walker():
    """The TurtleBot3 profile (0.18 m, 0.22 m/s, 3.5 m LDS) in a small world scaled to it."""
    import pathlib

    from mld_nav.harness import limits_for
    from mld_nav.mld.config import MLDConfig
    from mld_nav.mld.planner import MLDPlanner
    from shapely.geometry import box

    robot = RobotSpec(side=0.18, max_v=0.22, max_omega=2.84, acc_v=2.5, acc_omega=3.2,
                      wheel_separation=0.16)
    lidar = LidarSpec(beams=360, range_max=3.5, range_min=0.12, noise_std=0.01)
    static = (wall((2.5, 1.2), (2.5, 2.8), 0.1), wall((1.6, 1.2), (2.55, 1.2), 0.1),
              wall((1.6, 2.8), (2.55, 2.8), 0.1), box(4.0, 0.3, 4.3, 0.8))
    walker = ball(4.5, 3.0, -math.pi / 2, 0.15, r=0.1, kind='patrol', waypoints=((4.5, 0.5),))
    spec = WorldSpec('tb3', 'custom', (0, 0, 6, 4), Pose2D(0.5, 2.0, 0.0), (5.5, 2.0), 0.1,
                     120.0, robot, lidar, static, (walker,), seed=1)
    root = pathlib.Path(__file__).resolve().parents[1]
    cfg = MLDConfig.from_yaml(root / 'config' / 'mld_turtlebot3.yaml')
    m = run_episode(spec, MLDPlanner(limits_for(spec), config=cfg)).metrics
    assert m.success, m.reason
    assert m.min_clearance >= 0.03


def test_debug_read_after_the_run_equals_the_debug_read_at_each_step():
    """
    Debug records read after the run are those read at each step, and the run is the same.

    The debug records are built when first read (debug.Deferred), from a snapshot of their
    step.
    """
    from mld_nav.harness import limits_for
    from mld_nav.mld.planner import MLDPlanner

    class Eager(MLDPlanner):
        def step(self, scan, pose, velocity, t):
            d = super().step(scan, pose, velocity, t)
            self.read.append((tuple(d.debug.tracks), tuple(d.debug.candidates),
                              tuple(d.debug.extra)))
            return d

    spec = CASES['crossing_from_left']
    eager = Eager(limits_for(spec))
    eager.read = []
    now = run_episode(spec, eager)
    later = run_episode(spec, 'mld', keep_decisions=True)
    assert later.trajectory == now.trajectory and now.metrics.success
    read = [(tuple(d.debug.tracks), tuple(d.debug.candidates), tuple(d.debug.extra))
            for d in later.decisions]
    assert read == eager.read
    moving = [t for tracks, _, _ in read for t in tracks if t.dynamic and t.predicted]
    assert len(moving) > 10 and all(len(t.predicted) > 5 for t in moving)
    verdicts = {name for _, _, extra in read for name, _ in extra if name.startswith('circ')}
    assert {'circles_approaching', 'circles_receding'} <= verdicts
    assert later.decisions[20].debug.tracks == read[20][0]  # compares as the tuple
