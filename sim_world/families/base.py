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
What every family shares: the seeded draw, robot, lidar, level, redraws and `WorldSpec`.

The seeded draw gives the robot and lidar per seed and the difficulty level; the redraw loop
retries failed layouts, and the result is assembled into a `WorldSpec`.

A family's seed gives one `numpy.random.Generator(PCG64(SeedSequence([crc32(name), seed])))`
(seed 5 of two families are unrelated draws). From it, in this order: the robot profile, the
lidar profile and the level ('easy' | 'medium' | 'hard', uniformly), then the layout. A layout
that fails the solvability check (`sim_world.families.check`) is redrawn from the same
generator, at most `MAX_ATTEMPTS` times; then a `FamilyError` says why the last one failed. So
the same family and seed give the same WorldSpec, bit for bit. `Family.instantiate` keeps the
last DRAW_CACHE worlds (a WorldSpec and its polygons are immutable; the benchmark asks for a
run's world twice), `Family.draw` always draws.

The world's name records the draw, `<family>_<level>_<robot>_<lidar>_<seed, 6 digits>`
(`crossing_hard_jackal_hokuyo_720_000123`; `name_parts` reads it back); its category is the
family name. Its time limit is `TIME_FACTOR` times the optimal length over the robot's top
speed, plus `TIME_SLACK`, rounded up to a whole second.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
import functools
import math
import numbers
from typing import Callable
import zlib

from mld_nav.types import Pose2D
import numpy as np
from shapely.geometry import Polygon
from sim_world.families.check import freeze, world_problem
from sim_world.families.profiles import ARENA_SCALE, LIDAR_PROFILES, ROBOT_PROFILES
from sim_world.optimal import optimal_lengths
from sim_world.spec import DynamicObstacleSpec, LidarSpec, RobotSpec, WorldSpec

__all__ = ['Family', 'FamilyError', 'Context', 'Draft', 'Reject', 'name_parts', 'LEVELS',
           'MAX_ATTEMPTS', 'TIME_FACTOR', 'TIME_SLACK', 'KEEP_CLEAR', 'MARGIN']

LEVELS = ('easy', 'medium', 'hard')
MAX_ATTEMPTS = 60  # layouts drawn per seed before giving up
TIME_FACTOR = 2.5  # time limit = TIME_FACTOR * optimal length / max_v + TIME_SLACK
TIME_SLACK = 10.0  # [s]
KEEP_CLEAR = 1.0  # [m] at arena scale 1: movers keep this far from the start and the goal
MARGIN = 0.1  # [m] start and goal keep circumradius + this from walls and static obstacles
DRAW_CACHE = 64  # worlds kept by `Family.instantiate` (frozen: safe to share)


class FamilyError(ValueError):
    """A family cannot give a world: a bad seed, or no solvable layout in MAX_ATTEMPTS."""


class Reject(Exception):
    """This layout failed while being drawn; the message says why (redraw)."""


@dataclass(frozen=True, eq=False)
class Context:
    """What a family's layout is drawn with: the generator, robot, lidar and level of a seed."""

    rng: np.random.Generator
    level: str  # easy | medium | hard
    robot_name: str
    robot: RobotSpec
    lidar_name: str
    lidar: LidarSpec

    @property
    def scale(self) -> float:
        """Linear size of the arena relative to the jackal's (profiles.ARENA_SCALE)."""
        return ARENA_SCALE[self.robot_name]

    @property
    def r(self) -> float:
        """Return the robot's circumradius [m]."""
        return self.robot.circumradius

    @property
    def v(self) -> float:
        """Return the robot's top speed [m/s]."""
        return self.robot.max_v

    @property
    def keep_clear(self) -> float:
        """[m] movers keep this far from the start and the goal (KEEP_CLEAR at this scale)."""
        return KEEP_CLEAR * self.scale

    def uniform(self, lo: float, hi: float) -> float:
        """One uniform draw in [lo, hi]."""
        return float(self.rng.uniform(lo, hi))

    def by_level(self, ranges: dict[str, tuple[float, float]]) -> float:
        """Draw uniformly from this level's (lo, hi)."""
        return self.uniform(*ranges[self.level])

    def count(self, ranges: dict[str, tuple[int, int]]) -> int:
        """Draw an integer uniformly from this level's [lo, hi] (inclusive)."""
        lo, hi = ranges[self.level]
        return int(self.rng.integers(lo, hi + 1))


@dataclass
class Draft:
    """A layout: what a family's build function returns (checked and assembled by Family)."""

    bounds: tuple[float, float, float, float]  # [m]
    start: Pose2D
    goal: tuple[float, float]  # [m]
    statics: list[Polygon] = field(default_factory=list)
    movers: list[DynamicObstacleSpec] = field(default_factory=list)


def name_parts(name: str) -> dict:
    """Return the draw a family world's name records: family, level, robot, lidar and seed."""
    for robot in ROBOT_PROFILES:
        for lidar in LIDAR_PROFILES:
            for level in LEVELS:
                mid = f'_{level}_{robot}_{lidar}_'
                head, sep, tail = name.rpartition(mid)
                if sep and head and tail.isdigit():
                    return {'family': head, 'level': level, 'robot': robot, 'lidar': lidar,
                            'seed': int(tail)}
    raise ValueError(f'{name!r}: not the name of a family world '
                     '(<family>_<level>_<robot>_<lidar>_<seed>)')


def goal_tolerance(robot: RobotSpec) -> float:
    """[m] the goal disc: 1.5 circumradii, at least 0.2 m."""
    return max(0.2, 1.5 * robot.circumradius)


@functools.lru_cache(maxsize=DRAW_CACHE)
def _draw(family: Family, seed: int) -> WorldSpec:
    """Return the world of a family's seed, drawn once for the last DRAW_CACHE asked."""
    return family.draw(seed)


def _generator(name: str, seed: int) -> np.random.Generator:
    return np.random.Generator(np.random.PCG64(
        np.random.SeedSequence([zlib.crc32(name.encode()), int(seed)])))


@dataclass(frozen=True, eq=False)
class Family:
    """
    A procedural world family: a seeded generator of solvable worlds.

    `instantiate(seed, dynamic=True)` has the interface of `Scenario.instantiate`: the same
    seed gives the same WorldSpec; dynamic=False freezes the movers as they are at t = 0
    (`sim_world.families.check.freeze`).
    """

    name: str
    description: str
    levels: str  # what the difficulty level draws (for the docs)
    build: Callable[[Context], Draft] = field(repr=False)

    def _check_seed(self, seed) -> None:
        if not isinstance(seed, numbers.Integral) or isinstance(seed, bool) or seed < 0:
            raise FamilyError(f'{self.name}: seed: must be an integer >= 0, got {seed!r}')

    def context(self, seed: int) -> Context:
        """Return the generator of `seed`, with the robot, lidar and level drawn from it."""
        self._check_seed(seed)
        rng = _generator(self.name, seed)
        robot_name = tuple(ROBOT_PROFILES)[int(rng.integers(len(ROBOT_PROFILES)))]
        lidar_name = tuple(LIDAR_PROFILES)[int(rng.integers(len(LIDAR_PROFILES)))]
        level = LEVELS[int(rng.integers(len(LEVELS)))]
        return Context(rng, level, robot_name, ROBOT_PROFILES[robot_name], lidar_name,
                       LIDAR_PROFILES[lidar_name])

    def instantiate(self, seed: int, dynamic: bool = True) -> WorldSpec:
        """Return the solvable world of `seed`; dynamic=False freezes the movers."""
        self._check_seed(seed)
        spec = _draw(self, int(seed))
        return spec if dynamic else freeze(spec)

    def draw(self, seed: int) -> WorldSpec:
        """Draw the world of `seed` anew (dynamic; `instantiate` keeps recent ones)."""
        ctx = self.context(seed)
        why = ''
        for _ in range(MAX_ATTEMPTS):
            try:
                return self._assemble(ctx, self.build(ctx), int(seed))
            except Reject as exc:
                why = str(exc)
        raise FamilyError(f'{self.name}: seed {seed}: no solvable world in {MAX_ATTEMPTS} '
                          f'attempts; last: {why}')

    def _assemble(self, ctx: Context, draft: Draft, seed: int) -> WorldSpec:
        """Return the WorldSpec of a draft, checked; its time limit from the optimal length."""
        spec = WorldSpec(
            name=f'{self.name}_{ctx.level}_{ctx.robot_name}_{ctx.lidar_name}_{seed:06d}',
            category=self.name,
            bounds=tuple(float(b) for b in draft.bounds), start=draft.start,
            goal=(float(draft.goal[0]), float(draft.goal[1])),
            goal_tolerance=goal_tolerance(ctx.robot), time_limit=1.0, robot=ctx.robot,
            lidar=ctx.lidar, static_obstacles=tuple(draft.statics),
            dynamic_obstacles=tuple(draft.movers), seed=seed)
        why = world_problem(spec, ctx.keep_clear, MARGIN)
        if why:
            raise Reject(why)
        length = optimal_lengths(spec)[0]
        if not math.isfinite(length):
            raise Reject('no optimal path (the visibility graph found none)')
        limit = math.ceil(TIME_FACTOR * length / ctx.v + TIME_SLACK)
        return replace(spec, time_limit=float(limit))
