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
Rosbag replay for evaluation (docs/design.md): a planner run over a recorded rosbag2, without DDS.

`reader` streams a bag (rosbag2 directory with MCAP or sqlite3 storage, or one .mcap/.db3
file), `pairing` matches each scan with its odometry and its recorded command, `offline` steps
a planner through the recording, `outputs` writes the per-step CSV, the annotated bag and the
picture, `bag_metrics` computes the run metrics from a bag's /odom, and `cli` is the command.
Nothing here imports ROS; messages become core types in `msg_adapters.rosbags_adapters`.
"""

from mld_nav.replay.errors import ReplayError

__all__ = ['ReplayError']
