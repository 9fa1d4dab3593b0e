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
Sampling-based, map-based comparison planners of the paper (Kamil et al. 2017, Figs. 19-24).

PRM (Kavraki et al. 1996), RRT (LaValle 1998), the randomized bridge builder (Hsu et al. 2003)
and Gaussian sampling (Boor, Overmars & van der Stappen 1999). They know the static map at the
start, plan a path against the robot's inflated footprint, follow it with a differential-drive
path tracker and replan when the scan shows the path blocked. See docs/sampling.md.
"""
