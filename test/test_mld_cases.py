"""Named closed-loop cases: paper Fig. 2, head-on, crossing traffic, a U-trap, a corridor."""

import math

import pytest
from shapely.geometry import LineString, Point

from mld_nav.harness import run_episode
from mld_nav.types import Pose2D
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


def test_fig2_robot_leaves_the_obstacles_trajectory():
    """The robot does not trail in the obstacle's wake: it moves off its line (priority 2)."""
    ep = run_episode(CASES['fig2_same_speed_ahead'], 'mld')
    assert ep.metrics.success
    assert max(abs(y - 5.0) for y in ep.trajectory.y) > 0.3
