"""
From a LaserScan to obstacle points in the odometry frame (paper section II.D, "robot sensing").

The scan's own angle fields and mount pose are used, so any field of view, beam count and
mounting works. Beams that are NaN, +-inf, <= 0, below range_min or beyond range_max are not
obstacle points (a beam at or beyond range_max is free space up to range_max).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from mld_nav.types import Pose2D, Scan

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
    """Valid returns of `scan` as odometry-frame points (beam order kept)."""
    r = scan.ranges
    n = r.size
    inc = abs(scan.angle_increment)
    rmin = max(scan.range_min, 1e-6)
    sensor = pose.compose(scan.mount)
    angles = scan.angles + sensor.theta  # odometry frame
    finite = np.isfinite(r)
    valid = finite & (r >= rmin) & (r < scan.range_max)
    # free space along each usable beam: up to the hit, or to range_max for no return
    usable = (finite & (r >= rmin)) | np.isposinf(r)
    free_r = np.minimum(np.where(np.isposinf(r), scan.range_max, r), scan.range_max)[usable]
    idx = np.flatnonzero(valid)
    a = angles[idx]
    rv = r[idx]
    xy = np.empty((idx.size, 2))
    xy[:, 0] = sensor.x + rv * np.cos(a)
    xy[:, 1] = sensor.y + rv * np.sin(a)
    full = inc * n >= 2.0 * math.pi - 1e-6
    return ScanPoints(xy, rv, idx, inc, full, (sensor.x, sensor.y), angles[usable], free_r, t,
                      n)
