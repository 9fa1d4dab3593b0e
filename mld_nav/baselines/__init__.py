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
Classic sensor-based local planners, the paper's comparison baselines.

Each one implements `mld_nav.planner_base.Planner` and is registered by name there:
`bug2` (Lumelsky & Stepanov 1987), `dwa` (Fox, Burgard & Thrun 1997), `vfh` (VFH+, Ulrich &
Borenstein 1998) and `vo` (velocity obstacles, Fiorini & Shiller 1998). Parameters and how they
were tuned: docs/baselines.md.
"""
