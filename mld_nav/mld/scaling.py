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
The paper-tuned lengths of MLDConfig, scaled down for a smaller, slower robot (our addition).

The defaults were tuned for the paper robot: a 0.3 m square (circumradius 0.21 m) with steps
of 1.2 m (2 m/s x `step_time`). Applied as they are to a 0.1 m TurtleBot3 whose steps are
0.13 m, the escape's grid cell (0.25 m) is wider than the gaps the robot fits through and than
its steps, so a candidate's end falls in the robot's own cell and gains nothing on waiting; the
command's 5 cm braking allowance is longer than its shortest admissible steps, which are then
chosen and never driven; and the score's weights in metres (a narrow step's penalty, the
commitment term) outweigh the progress a step can make. The robot stood still.

`robot_scaled` gives the planner its effective parameters: the lengths that belong to the
robot's size (`SIZE_LENGTHS`) are multiplied by min(1, circumradius / `reference_radius`), and
the score's weights in metres (`STEP_WEIGHTS`) by min(1, top step / `reference_step`). A robot
as large and as fast as the paper's, or larger, keeps every value. The margins that stand for
the range noise (`min_margin`, `shield_margin`) and the tracker's and the moving obstacles'
parameters are not scaled.
"""

from __future__ import annotations

from mld_nav.mld.config import MLDConfig

__all__ = ['SIZE_LENGTHS', 'STEP_WEIGHTS', 'robot_scaled', 'size_scale', 'step_scale']

# lengths [m] proportional to the robot's size: static clearance, braking allowance, the
# escape's grid and wall band and extent, the progress memory, the slow-down distances
SIZE_LENGTHS = ('safety_margin', 'stop_distance', 'memory_cell', 'memory_soft',
                'memory_padding', 'stall_progress', 'stall_radius', 'slow_distance',
                'goal_slowdown')
# the score's weights in metres of progress (priority 1 counts metres gained per step)
STEP_WEIGHTS = ('w_narrow', 'w_turn')


def size_scale(cfg: MLDConfig, limits) -> float:
    """min(1, the robot's circumradius / `reference_radius`); 1 when it is off (0)."""
    if cfg.reference_radius <= 0.0:
        return 1.0
    return min(1.0, float(limits.radius) / cfg.reference_radius)


def step_scale(cfg: MLDConfig, limits) -> float:
    """min(1, max_v x `step_time` / `reference_step`); 1 when it is off (0)."""
    if cfg.reference_step <= 0.0:
        return 1.0
    return min(1.0, float(limits.max_v) * cfg.step_time / cfg.reference_step)


def robot_scaled(cfg: MLDConfig, limits) -> MLDConfig:
    """Return the parameters for `limits`' robot (`cfg` itself when nothing scales)."""
    size, step = size_scale(cfg, limits), step_scale(cfg, limits)
    if size == 1.0 and step == 1.0:
        return cfg
    changes = {name: getattr(cfg, name) * size for name in SIZE_LENGTHS}
    changes.update({name: getattr(cfg, name) * step for name in STEP_WEIGHTS})
    # the reduced margin never exceeds the full one (MLDConfig's own rule)
    changes['safety_margin'] = max(changes['safety_margin'], cfg.min_margin)
    changes['memory_cell'] = max(changes['memory_cell'], 0.02)  # the field's own floor
    return cfg.replace(**changes)
