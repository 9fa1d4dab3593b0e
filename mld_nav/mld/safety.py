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
The safety checks around moving obstacles (paper Fig. 6 'intersects the path?' and eq. 16).

`evaluate_dynamic`: each candidate's clearance to the predicted obstacles;
`crosses_predictions`: whether the predicted trajectories cut the straight way to the goal;
`braking_room`: the free distance the command layer may use to stop.
"""

from __future__ import annotations

import math

from mld_nav.mld.config import MLDConfig
from mld_nav.mld.geometry import points_to_segment
from mld_nav.mld.priority import (CandidateSet, dynamic_clearance, footprint_free_distance,
                                  free_distance)
from mld_nav.planner_base import RobotLimits
import numpy as np

__all__ = ['evaluate_dynamic', 'crosses_predictions', 'braking_room']


def evaluate_dynamic(cfg: MLDConfig, lim: RobotLimits, cands: CandidateSet, centre: np.ndarray,
                     theta: float, v0: float, frame) -> np.ndarray:
    """
    Return the min clearance [m] of each candidate to the predicted obstacles (eq. 16).

    Time-synchronised; the obstacles' radii grown by `prediction_growth * speed * t`.
    """
    speed = np.hypot(frame.dyn_velocity[:, 0], frame.dyn_velocity[:, 1])
    base = frame.dyn_radius * cfg.obstacle_inflation + lim.radius
    radius = base[:, None] + cfg.prediction_growth * speed[:, None] * frame.times[None, :]
    return dynamic_clearance(cands, centre, theta, v0, lim, cfg.turn_in_place,
                             frame.dyn_future, radius, frame.times)


def crosses_predictions(cfg: MLDConfig, lim: RobotLimits, frame, centre: np.ndarray,
                        goal: np.ndarray) -> bool:
    """Fig. 6 'intersects the path?': the predicted trajectories cut the way to the goal."""
    if frame.dyn_future.shape[0] == 0:
        return False
    d_goal = float(np.hypot(*(goal - centre)))
    reach = min(d_goal, lim.max_v * cfg.prediction_horizon)
    end = centre + (goal - centre) * (reach / max(d_goal, 1e-9))
    pts = frame.dyn_future.reshape(-1, 2)
    radius = np.repeat(frame.dyn_radius * cfg.obstacle_inflation, frame.times.size)
    gap = points_to_segment(pts, centre, end)
    return bool(np.any(gap < radius + lim.radius + cfg.dynamic_margin))


def braking_room(cfg: MLDConfig, lim: RobotLimits, frame, static_xy: np.ndarray,
                 centre: np.ndarray, headings: np.ndarray) -> float:
    """
    Return the free distance [m] for the braking rule.

    To static points, and to each predicted moving obstacle's disc grown by the way it covers while
    the robot turns around (it may stop or bounce back at us).
    """
    radius, reach = lim.radius + cfg.min_margin, lim.max_v * 2.0
    room = footprint_free_distance(lim, static_xy, centre, headings, cfg.min_margin,
                                   reach).min()
    if frame.dyn_centre.shape[0]:
        speed = np.hypot(*frame.dyn_velocity.T)
        turn_time = math.pi / max(lim.max_omega, 1e-6)
        disc = radius + frame.dyn_radius * cfg.obstacle_inflation + speed * turn_time
        room = min(room, free_distance(frame.dyn_centre, centre, headings, disc, reach).min())
    return float(max(room, 0.0))
