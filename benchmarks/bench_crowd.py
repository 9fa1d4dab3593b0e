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
Speed of the crowd's social force model (`sim_world.crowd`): milliseconds per 0.1 s step.

Budget: 40 pedestrians in a walled room with pillars, a robot driving through it, cost well
under 1 ms per 0.1 s advance (two sub-steps of 0.05 s), median. Printed for several crowd
sizes: the median and 90th percentile wall time of one advance, and the process CPU time per
advance (on a shared machine the wall time also holds the waits for a core).

    PYTHONPATH=. .venv/bin/python benchmarks/bench_crowd.py [--sizes 10,20,40,80] [--steps N]
"""

from __future__ import annotations

import argparse
import math
import statistics
import time

import numpy as np
import shapely
from sim_world.crowd import Crowd, SocialForceParams
from sim_world.geometry import circle, polygon_segments, rectangle, wall_polygons
from sim_world.spec import DynamicObstacleSpec, MotionSpec

BUDGET = 1e-3  # [s] median advance of 0.1 s, 40 pedestrians
SIDE = 15.0  # [m] the room
RADIUS = 0.25  # [m] the pedestrians' bodies


def room() -> tuple[np.ndarray, shapely.Geometry]:
    """Return a 15 x 15 m walled room with four round pillars and a slanted block; their union."""
    polys = list(wall_polygons((0.0, 0.0, SIDE, SIDE), 0.1))
    polys += [circle(x, y, 0.5, 64) for x in (4.0, 11.0) for y in (4.0, 11.0)]
    polys.append(rectangle(7.5, 7.5, 1.2, 0.8, 0.4))
    return polygon_segments(polys), shapely.union_all(polys)


def crowd(n: int, union) -> list[DynamicObstacleSpec]:
    """Return n pedestrians on a circle, each looping to the far side and back across the room."""
    rng = np.random.default_rng(7)
    members = []
    for k in range(n):
        a = 2.0 * math.pi * k / n
        x, y = 7.5 + 6.3 * math.cos(a), 7.5 + 6.3 * math.sin(a)
        far = (7.5 - 6.0 * math.cos(a + 0.3), 7.5 - 6.0 * math.sin(a + 0.3))
        if union.distance(shapely.Point(far)) < 0.6:
            far = (7.5 - 5.0 * math.cos(a + 0.6), 7.5 - 5.0 * math.sin(a + 0.6))
        motion = MotionSpec('social', float(rng.uniform(0.9, 1.4)), waypoints=(far,), loop=True)
        members.append(DynamicObstacleSpec(shapely.Point(0.0, 0.0).buffer(RADIUS), x, y, motion))
    return members


def measure(n: int, steps: int, dt: float) -> tuple[float, float, float]:
    """Median and p90 wall time and mean CPU time [s] of one 0.1 s advance of n pedestrians."""
    segs, union = room()
    c = Crowd(crowd(n, union), [RADIUS] * n, segs, SocialForceParams(dt=dt))
    robot, t, h = np.array([1.0, 7.0]), 0.0, 0.1
    walls, cpu0 = [], 0.0
    for i in range(steps + 50):  # the first 50 warm up
        if i == 50:
            cpu0 = time.process_time()
        start = time.perf_counter()
        c.advance(t, t + h, tuple(robot), (0.8, 0.0), 0.2)
        walls.append(time.perf_counter() - start)
        t += h
        robot[0] = 1.0 + (robot[0] - 1.0 + 0.08) % (SIDE - 2.0)
    cpu = (time.process_time() - cpu0) / steps
    walls = walls[50:]
    return statistics.median(walls), float(np.percentile(walls, 90)), cpu


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('--sizes', default='10,20,40,80', help='crowd sizes, comma-separated')
    ap.add_argument('--steps', type=int, default=600, help='advances of 0.1 s per size')
    ap.add_argument('--dt', type=float, default=SocialForceParams().dt, help='sub-step [s]')
    args = ap.parse_args()
    print(f'crowd advance of 0.1 s (sub-steps <= {args.dt:g} s), {args.steps} steps, '
          f'{len(room()[0])} wall segments')
    print(f'{"pedestrians":>11} {"median ms":>10} {"p90 ms":>8} {"cpu ms":>8}')
    for n in [int(s) for s in args.sizes.split(',')]:
        med, p90, cpu = measure(n, args.steps, args.dt)
        verdict = ''
        if n == 40:
            verdict = '  within budget' if med <= BUDGET else f'  OVER {BUDGET * 1e3:g} ms'
        print(f'{n:>11} {med * 1e3:>10.3f} {p90 * 1e3:>8.3f} {cpu * 1e3:>8.3f}{verdict}')


if __name__ == '__main__':
    main()
