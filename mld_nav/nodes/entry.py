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
Console-script entry points of the planner nodes that obey a signal even while they import.

Importing rclpy, NumPy and the planner takes about a second; a SIGINT or SIGTERM in that time
would end the process with a traceback or by the signal. Until the node's runner installs its
own handlers (runner.install_stop_handlers), a signal ends the process at once with status 0:
there is no node yet, so nothing to say.
"""

import os
import signal


def _early_exit() -> None:
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda signum, frame: os._exit(0))


def planner() -> int:
    """`ros2 run mld_nav planner`."""
    _early_exit()
    from mld_nav.nodes.planner_node import main
    return main()


def managed_planner() -> int:
    """`ros2 run mld_nav managed_planner`."""
    _early_exit()
    from mld_nav.nodes.lifecycle_node import main
    return main()
