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
From a LaserScan to obstacle points in the odometry frame (paper section II.D, "robot sensing").

The scan's own angle fields and mount pose are used, so any field of view, beam count and
mounting works. Beams that are NaN, +-inf, <= 0, below range_min or beyond range_max are not
obstacle points (a beam at or beyond range_max is free space up to range_max).
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from mld_nav.mld import kernels
from mld_nav.types import Pose2D, Scan
import numpy as np

__all__ = ['ScanPoints', 'scan_problem', 'scan_to_points']


@dataclass(frozen=True, eq=False)
class ScanPoints:
    """Valid returns of one scan, in beam order, with the geometry needed downstream."""

    xy: np.ndarray  # [m] (n, 2) obstacle points in the odometry frame
    ranges: np.ndarray  # [m] (n,) their ranges
    beam: np.ndarray  # (n,) index of the beam each point came from
    increment: float  # [rad] |angle_increment|
    full_circle: bool  # the beams cover 360 deg (first and last beam are neighbours)
    origin: tuple[float, float]  # [m] sensor position in the odometry frame
    free_angles: np.ndarray  # [rad] odometry-frame angles of every finite/max-range beam
    free_ranges: np.ndarray  # [m] free distance along those beams
    t: float  # [s]
    beams: int = 0  # beams in the scan (returns or not)

    def __len__(self) -> int:
        return int(self.ranges.size)


def scan_problem(scan: Scan) -> str:
    """Why a scan cannot be used at all ('' when it can): metadata that does not fit."""
    n = len(scan)
    if n == 0:
        return 'empty scan'
    inc, amin = scan.angle_increment, scan.angle_min
    if not (math.isfinite(inc) and math.isfinite(amin)) or inc == 0.0:
        return f'bad angle metadata (angle_min={amin}, angle_increment={inc})'
    if abs(inc) * (n - 1) > 2.0 * math.pi + 1e-6:
        return f'angle metadata does not match {n} ranges (increment {inc} spans > 360 deg)'
    if not (math.isfinite(scan.range_max) and scan.range_max > 0.0):
        return f'bad range_max {scan.range_max}'
    if not math.isfinite(scan.range_min) or scan.range_min >= scan.range_max:
        return f'bad range_min {scan.range_min}'
    return ''


def scan_to_points(scan: Scan, pose: Pose2D, t: float) -> ScanPoints:
    """
    Return the valid returns of `scan` as odometry-frame points (beam order kept).

    Compiled: kernels.scan_points; its definition, in NumPy, is
    `kernels.reference.scan.scan_to_points`.
    """
    r = np.ascontiguousarray(scan.ranges, dtype=float)
    inc = abs(scan.angle_increment)
    sensor = pose.compose(scan.mount)
    xy, rv, idx, free_angles, free_r = kernels.scan_points(
        r, float(scan.angle_min), float(scan.angle_increment), float(sensor.theta),
        float(sensor.x), float(sensor.y), float(max(scan.range_min, 1e-6)),
        float(scan.range_max))
    full = inc * r.size >= 2.0 * math.pi - 1e-6
    return ScanPoints(xy, rv, idx, inc, full, (sensor.x, sensor.y), free_angles, free_r, t,
                      r.size)
