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
The robots and lidars a family world is drawn with (`ROBOT_PROFILES`, `LIDAR_PROFILES`).

Robots:
- 'turtlebot3': a 0.2 m disc (footprint 'circle', radius 0.1 m) at 0.22 m/s forwards and
  backwards, 2.84 rad/s, 2.5 m/s^2 and 3.2 rad/s^2 (TurtleBot3 Burger's limits), wheels
  0.16 m apart;
- 'jackal': a 0.51 x 0.43 m rectangle centred on base_link (footprint 'polygon') at 1 m/s
  forwards and backwards. The
  driver allows more (2 m/s, 4 rad/s); the limits here are the navigation limits commonly
  configured for it and chosen for this suite: 2.0 rad/s, 2.0 m/s^2, 4.0 rad/s^2, wheels
  0.37 m apart;
- 'paper': `RobotSpec()`, the paper's 0.3 m square at 2 m/s.
`side` of the round and the rectangular robot is sqrt(2) times the circumradius: the square
whose circumcircle is the robot's, so that code which still models the robot as the disc of
a square's circumradius (the planners' `RobotLimits`, built from `side`) sees the robot's own
circumcircle.

Lidars, all at 10 Hz (the closed loop's control rate), mounted at base_link, range noise
sigma 0.01 m:
- 'lds': 360 beams over 360 deg, 0.12-3.5 m (TurtleBot3's LDS-01);
- 'hokuyo_720': 720 beams over 270 deg, 0.06-30 m;
- 'hokuyo_1081': 1081 beams over 270 deg, 0.06-30 m (Hokuyo UST-10LX, 0.25 deg steps).

`ARENA_SCALE` sizes the arenas per robot (lengths relative to the jackal's), so that a slow
robot's run stays short: the TurtleBot3's worlds are half as long, the paper robot's a
quarter longer.
"""

from __future__ import annotations

import math

from sim_world.spec import LidarSpec, RobotSpec

__all__ = ['ROBOT_PROFILES', 'LIDAR_PROFILES', 'ARENA_SCALE', 'SCAN_RATE']

SCAN_RATE = 10.0  # [Hz] every profile's scan rate, the closed loop's control rate

_JACKAL_HALF = (0.255, 0.215)  # [m] half length and half width of the jackal's rectangle

_SQRT2 = math.sqrt(2.0)

ROBOT_PROFILES: dict[str, RobotSpec] = {
    'turtlebot3': RobotSpec(footprint='circle', radius=0.1, side=0.1 * _SQRT2, max_v=0.22,
                            min_v=-0.22, max_omega=2.84, acc_v=2.5, acc_omega=3.2,
                            wheel_separation=0.16),
    'jackal': RobotSpec(footprint='polygon', side=math.hypot(*_JACKAL_HALF) * _SQRT2,
                        max_v=1.0, min_v=-1.0, max_omega=2.0, acc_v=2.0, acc_omega=4.0,
                        wheel_separation=0.37,
                        points=tuple((sx * _JACKAL_HALF[0], sy * _JACKAL_HALF[1])
                                     for sx, sy in ((1, 1), (-1, 1), (-1, -1), (1, -1)))),
    'paper': RobotSpec(),
}

_HOKUYO = {'fov': math.radians(270.0), 'angle_min': math.radians(-135.0), 'range_min': 0.06,
           'range_max': 30.0, 'noise_std': 0.01, 'rate': SCAN_RATE}

LIDAR_PROFILES: dict[str, LidarSpec] = {
    'lds': LidarSpec(beams=360, fov=2.0 * math.pi, angle_min=-math.pi, range_min=0.12,
                     range_max=3.5, noise_std=0.01, rate=SCAN_RATE),
    'hokuyo_720': LidarSpec(beams=720, **_HOKUYO),
    'hokuyo_1081': LidarSpec(beams=1081, **_HOKUYO),
}

ARENA_SCALE: dict[str, float] = {'turtlebot3': 0.5, 'jackal': 1.0, 'paper': 1.25}
