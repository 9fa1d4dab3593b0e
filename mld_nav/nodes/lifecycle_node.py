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
The planner as a managed (lifecycle) node, as Nav2 brings its nodes up and down.

`ros2 run mld_nav managed_planner` starts it unconfigured; a lifecycle manager (or
`ros2 lifecycle set /planner configure`, then `activate`) brings it up. Transitions:

- configure: parameters, the planner (built in the background: the transition returns at
  once and the node answers zero Twist until the build is done), topics and the watchdog;
- activate: scans, odometry and goals are acted on;
- deactivate: a zero Twist, then everything received is ignored (the last goal is kept);
- cleanup: the topics and the planner go (configure again re-reads the parameters that may
  change at run time; the read-only ones keep their values);
- shutdown: a zero Twist if it was configured.

With `autostart: true` the node configures and activates itself (no manager needed).
`ros2 run mld_nav planner` remains the plain node.
"""

from __future__ import annotations

from mld_nav.nodes.params import ParameterError
from mld_nav.nodes.planner_node import default_factory, PlannerNode, ZERO
from mld_nav.nodes.runner import run_node
from rclpy.lifecycle import LifecycleNode, State, TransitionCallbackReturn

__all__ = ['ManagedPlannerNode', 'main']

OK, FAIL = TransitionCallbackReturn.SUCCESS, TransitionCallbackReturn.FAILURE


class ManagedPlannerNode(PlannerNode, LifecycleNode):
    """PlannerNode whose set-up and activity follow the lifecycle transitions."""

    def __init__(self, factory=default_factory, background: bool = True, **node_kwargs) -> None:
        self._enabled = False
        self._configured = False
        super().__init__(factory=factory, background=background, managed=True, **node_kwargs)
        if self.declare_parameter('autostart', False).value:
            self.trigger_configure()
            self.trigger_activate()

    # -- transitions --
    def on_configure(self, state: State) -> TransitionCallbackReturn:
        """Parameters, planner, topics; FAILURE (with the reason logged) on a bad parameter."""
        try:
            self._setup()
        except (ParameterError, ValueError) as exc:
            self.get_logger().error(f'cannot configure: {exc}')
            self._teardown()
            return FAIL
        self._configured = True
        return OK

    def on_activate(self, state: State) -> TransitionCallbackReturn:
        """Act on what arrives."""
        self._enabled = True
        return super().on_activate(state)

    def on_deactivate(self, state: State) -> TransitionCallbackReturn:
        """Publish a zero Twist, then ignore what arrives."""
        self._enabled = False
        self._pending = None
        self.publish_cmd(ZERO)
        return super().on_deactivate(state)

    def on_cleanup(self, state: State) -> TransitionCallbackReturn:
        """Drop the topics, the timer and the planner."""
        self._teardown()
        return OK

    def on_shutdown(self, state: State) -> TransitionCallbackReturn:
        """Publish a zero Twist if there is a publisher for it."""
        if self._configured:
            self.publish_cmd(ZERO)
        self._enabled = False
        return OK

    def _teardown(self) -> None:
        for sub in list(self.subscriptions):
            self.destroy_subscription(sub)
        for timer in list(self.timers):
            self.destroy_timer(timer)
        for name in ('cmd_pub', 'status_pub', 'marker_pub'):
            pub = self.__dict__.pop(name, None)
            if pub is not None:
                self.destroy_publisher(pub)
        callback = getattr(self, '_on_set_parameters', None)
        if callback is not None and callback in self._on_set_parameters_callbacks:
            self.remove_on_set_parameters_callback(callback)
        self.planner = None
        self._configured = False

    # -- the plain node's callbacks, gated by the state --
    def _on_scan(self, msg) -> None:
        if self._enabled:
            super()._on_scan(msg)

    def _on_odom(self, msg) -> None:
        if self._enabled:
            super()._on_odom(msg)

    def _on_goal(self, msg, info) -> None:
        if self._enabled:
            super()._on_goal(msg, info)

    def _watchdog(self) -> None:
        if self._enabled:
            super()._watchdog()

    @property
    def lifecycle_state(self) -> str:
        """'unconfigured', 'inactive' or 'active' (from what the transitions did)."""
        if self._enabled:
            return 'active'
        return 'inactive' if self._configured else 'unconfigured'

    def stop(self) -> None:
        """Last words: a zero Twist when there is a publisher."""
        if self._configured:
            super().stop()


def main(args: list[str] | None = None) -> int:
    """`ros2 run mld_nav managed_planner`."""
    return run_node(ManagedPlannerNode, args)
