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
Fault presets: what the benchmark does to a world's sensing and actuation on top of its own.

`apply_faults(spec, preset)` returns a copy of the WorldSpec (`dataclasses.replace`) with the
preset's faults combined with what the spec already has; nothing else changes (not its name,
its obstacles or its seed). The presets (`FAULT_PRESETS`):
- `clean`: nothing (the spec itself is returned);
- `dropout20_noise5cm`: 20 % of the beams return nothing, and 0.05 m of Gaussian range noise;
- `delay100ms`: every command takes effect 100 ms after it is sent;
- `odom_drift1pct`: odometry over-reports distance and rotation by 1 %;
- `all`: the three together.
How a fault combines with the spec's own value (a clean value of 0 gives the preset's value
exactly):
- dropout: independent losses, 1 - (1 - d) (1 - d_fault) = d + d_fault - d d_fault;
- range noise: independent Gaussian errors, sqrt(sigma^2 + sigma_fault^2) (a lidar with
  sigma 0.01 m then has 0.051 m);
- control delay: delays add;
- odometry scale: scale errors compose, (1 + e) (1 + e_fault) - 1 = e + e_fault + e e_fault,
  for v_scale and omega_scale.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math

from sim_world.spec import WorldSpec

__all__ = ['Fault', 'FAULT_PRESETS', 'apply_faults']


@dataclass(frozen=True)
class Fault:
    """A fault preset: each field 0 leaves its part of the spec alone."""

    description: str
    dropout: float = 0.0  # probability a beam returns nothing
    noise_std: float = 0.0  # [m] added range noise (standard deviation)
    control_delay: float = 0.0  # [s] added command delay
    odom_scale: float = 0.0  # relative over-report of odometry's distance and rotation


_DROPOUT = Fault('20 % beam dropout and 0.05 m range noise', dropout=0.2, noise_std=0.05)
_DELAY = Fault('the command applied 100 ms late', control_delay=0.1)
_DRIFT = Fault('odometry over-reports distance and rotation by 1 %', odom_scale=0.01)

FAULT_PRESETS: dict[str, Fault] = {
    'clean': Fault("no fault beyond the world's own"),
    'dropout20_noise5cm': _DROPOUT,
    'delay100ms': _DELAY,
    'odom_drift1pct': _DRIFT,
    'all': Fault('dropout20_noise5cm, delay100ms and odom_drift1pct together',
                 dropout=_DROPOUT.dropout, noise_std=_DROPOUT.noise_std,
                 control_delay=_DELAY.control_delay, odom_scale=_DRIFT.odom_scale),
}


def _compose(e: float, fault: float) -> float:
    """Two relative errors one after the other: (1 + e) (1 + fault) - 1."""
    return e + fault + e * fault


def apply_faults(spec: WorldSpec, preset: str) -> WorldSpec:
    """Return the world with the faults of `preset` added (see the module docstring)."""
    if not isinstance(preset, str) or preset not in FAULT_PRESETS:
        raise ValueError(f'faults: must be one of {", ".join(FAULT_PRESETS)}, got {preset!r}')
    f = FAULT_PRESETS[preset]
    lidar, robot, odom = spec.lidar, spec.robot, spec.odometry
    if f.dropout:
        lidar = replace(lidar, dropout=lidar.dropout + f.dropout - lidar.dropout * f.dropout)
    if f.noise_std:
        lidar = replace(lidar, noise_std=math.hypot(lidar.noise_std, f.noise_std))
    if f.control_delay:
        robot = replace(robot, control_delay=robot.control_delay + f.control_delay)
    if f.odom_scale:
        odom = replace(odom, v_scale=_compose(odom.v_scale, f.odom_scale),
                       omega_scale=_compose(odom.omega_scale, f.odom_scale))
    if lidar is spec.lidar and robot is spec.robot and odom is spec.odometry:
        return spec
    return replace(spec, lidar=lidar, robot=robot, odometry=odom)
