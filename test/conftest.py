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
Session-wide test set-up.

DDS stays on this machine: the shared-memory-only Fast DDS profile and a ROS_DOMAIN_ID chosen
per test session (docs/design.md), set before anything imports rclpy.
"""

import math
import os
import pathlib

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[1]

DDS_PROFILE = ROOT / 'config' / 'dds' / 'fastdds_shm_only.xml'
os.environ['FASTRTPS_DEFAULT_PROFILES_FILE'] = str(DDS_PROFILE)
os.environ['RMW_IMPLEMENTATION'] = 'rmw_fastrtps_cpp'
os.environ.setdefault('ROS_DOMAIN_ID', str(1 + os.getpid() % 100))
os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
os.environ.setdefault('MPLBACKEND', 'Agg')


@pytest.fixture
def fixed_planner():
    """
    Return a stub Planner class for the node tests.

    It answers every scan with (0.4 m/s, -0.2 rad/s) and keeps the stamps of the scans it
    stepped on (`stamps`) and the commands the node says it sent (`sent_cmds`).
    """
    from mld_nav.planner_base import Planner
    from mld_nav.types import Decision, Twist2D

    class Fixed(Planner):
        name = 'fixed'

        def __init__(self, cfg):
            self.goal, self.stamps, self.sent_cmds = None, [], []

        def reset(self, goal, static_map=None):
            self.goal = goal

        def step(self, scan, pose, velocity, t):
            self.stamps.append(scan.stamp)
            return Decision(Twist2D(0.4, -0.2))

        def sent(self, cmd, t):
            self.sent_cmds.append((cmd.v, cmd.omega))

    return Fixed


@pytest.fixture
def circles_scan():
    """
    Return a function: the Scan of discs (cx, cy, r) seen from a pose, ray-cast by sim_world.

    `circles_scan(pose, circles, fov=2 pi, beams=360)`: `fov` centred ahead, range 6 m, no
    return beyond it (+inf).
    """
    import numpy as np
    from mld_nav.types import Scan
    from sim_world.geometry import circle, polygon_segments
    from sim_world.lidar import cast_rays

    def scan(pose, circles, fov: float = 2.0 * math.pi, beams: int = 360) -> Scan:
        inc = fov / beams
        amin = -0.5 * fov + 0.5 * inc
        segs = polygon_segments([circle(cx, cy, r) for cx, cy, r in circles])
        ranges = cast_rays(pose.x, pose.y, pose.theta, segs, beams, amin, inc, 6.0,
                           fov >= 2.0 * math.pi - 1e-9)
        ranges[ranges > 6.0] = np.inf
        return Scan(ranges, amin, inc, 0.05, 6.0)

    return scan
