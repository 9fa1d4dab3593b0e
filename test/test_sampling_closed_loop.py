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

"""Sampling planners in the simulated world: every paper environment, closed loops, movers."""

from __future__ import annotations

from mld_nav.harness import limits_for, run_episode
from mld_nav.planner_base import make_planner
from mld_nav.types import Goal, Pose2D, Status, Twist2D
import numpy as np
import pytest
import shapely
from shapely.geometry import box
from sim_world.scenario import load_scenario, PAPER_ENVIRONMENTS, scenario_path, ScenarioError
from sim_world.spec import DynamicObstacleSpec, LidarSpec, MotionSpec, RobotSpec, WorldSpec
from sim_world.world import World

PLANNERS = ('prm', 'rrt', 'rbb', 'gs')
CHORD = 5e-4  # [m] the buffered obstacles' polygonal arcs cut up to 0.3 mm into the circle
SEEDS = (0, 1, 2)


def _scenario(name: str):
    try:
        path = scenario_path(name)
    except ScenarioError as exc:  # the 20 files are written in parallel (H2)
        pytest.skip(str(exc))
    return load_scenario(path)


@pytest.mark.parametrize('env', PAPER_ENVIRONMENTS)
def test_every_planner_plans_a_free_path_in_every_static_environment(env):
    scenario = _scenario(env)
    for seed in SEEDS:
        spec = scenario.instantiate(seed, dynamic=False)
        world = World(spec)
        static_map = world.static_map()
        limits = limits_for(spec)
        for name in PLANNERS:
            planner = make_planner(name, limits, seed=seed)
            planner.reset(Goal(*spec.goal, spec.goal_tolerance), static_map)
            decision = planner.step(world.scan(), world.pose, world.velocity, 0.0)
            assert decision.status is Status.RUNNING, f'{env} seed {seed}: {decision.reason}'
            path = planner.plans[-1].path
            line = shapely.LineString(path)
            # the start may sit inside the planning margin: the first segment keeps the radius
            clearance = min(line.distance(o) for o in spec.static_obstacles)
            assert clearance >= limits.radius - CHORD, f'{name} {env} seed {seed}'
            inner = shapely.LineString(path[1:-1]) if len(path) > 3 else None
            if inner is not None:
                assert min(inner.distance(o) for o in spec.static_obstacles) >= \
                    limits.radius + planner.config.margin - CHORD


@pytest.mark.parametrize('name', PLANNERS)
def test_closed_loop_reaches_the_goal_through_the_narrow_passages(name):
    spec = _scenario('narrow_1').instantiate(0, dynamic=False)
    episode = run_episode(spec, name, dynamic=False)
    m = episode.metrics
    assert m.success, m.reason
    assert m.collisions == 0 and m.min_clearance > 0.0
    assert m.path_length < 1.5 * np.hypot(spec.goal[0] - spec.start.x,
                                          spec.goal[1] - spec.start.y) + 10.0


def _corridor(dynamic: tuple[DynamicObstacleSpec, ...]) -> WorldSpec:
    """Return a 12 x 6 m room: start left, goal right, one pillar and the given movers."""
    return WorldSpec(name='corridor', category='custom', bounds=(0.0, 0.0, 12.0, 6.0),
                     start=Pose2D(1.0, 3.0, 0.0), goal=(11.0, 3.0), goal_tolerance=0.2,
                     time_limit=40.0, robot=RobotSpec(), lidar=LidarSpec(),
                     static_obstacles=(box(3.0, 0.0, 3.4, 1.5),),
                     dynamic_obstacles=dynamic, seed=0)


@pytest.mark.parametrize('name', PLANNERS)
def test_an_unmapped_obstacle_on_the_path_makes_it_replan_around(name):
    block = DynamicObstacleSpec(box(-0.5, -0.5, 0.5, 0.5), 6.0, 3.0, MotionSpec(kind='static'))
    episode = run_episode(_corridor((block,)), name, keep_decisions=True)
    m = episode.metrics
    assert m.success and m.collisions == 0, m.reason
    modes = [d.debug.mode for d in episode.decisions]
    assert 'waiting' in modes and 'replanned' in modes
    final = episode.decisions[-1].debug
    assert dict(final.extra)['plans'] >= 2
    assert shapely.LineString(final.path).distance(block.shape.buffer(0).centroid) > 0.5


@pytest.mark.parametrize('name', ('prm', 'rrt'))
def test_a_mover_crossing_ahead_is_waited_for_without_collision(name):
    mover = DynamicObstacleSpec(shapely.Point(0.0, 0.0).buffer(0.3), 8.0, 4.5,
                                MotionSpec(kind='patrol', speed=0.5, waypoints=((8.0, 0.5),),
                                           loop=False))
    episode = run_episode(_corridor((mover,)), name, keep_decisions=True)
    m = episode.metrics
    assert m.success and m.collisions == 0, m.reason
    assert 'waiting' in [d.debug.mode for d in episode.decisions]
    assert m.min_clearance > 0.05


def test_step_after_the_goal_reports_reached_and_stands_still():
    spec = _corridor(())
    planner = make_planner('gs', limits_for(spec))
    planner.reset(Goal(1.1, 3.0, 0.2), World(spec).static_map())
    decision = planner.step(World(spec).scan(), Pose2D(1.0, 3.0, 0.0), Twist2D(0.5, 0.0), 0.0)
    assert decision.status is Status.REACHED and decision.cmd == Twist2D(0.0, 0.0)
