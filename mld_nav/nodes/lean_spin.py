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
A single-node spin loop on one rcl wait set: what rclpy's executor does, with less Python.

rclpy's `SingleThreadedExecutor` spends about 0.2 ms of Python per wake-up on a 2-core machine
(a generator, a context manager per handle, a new wait set, a Task per callback); the planner
wakes two or three times per scan (odometry, scan, watchdog timer), and the wake-up before the
scan callback is part of the scan -> cmd_vel latency. `LeanLoop` keeps one wait set, fills it
from the node's entities on each wait, and calls the ready callbacks in rclpy's order (timers,
subscriptions in creation order, guard conditions, services, then waitables such as QoS
events), so a node behaves as under the executor. Only for a node that has no service clients
and no coroutine callbacks (the planner node); anything else is refused when the loop starts.
"""

from __future__ import annotations

import inspect

from rclpy.impl.implementation_singleton import rclpy_implementation as _rclpy
from rclpy.subscription import Subscription
from rclpy.waitable import NumberOfEntities

__all__ = ['LeanLoop']

_WITH_INFO = Subscription.CallbackType.WithMessageInfo


class LeanLoop:
    """Wait on one node's entities and run the ready callbacks, one wait set reused."""

    def __init__(self, node) -> None:
        if any(True for _ in node.clients):
            raise ValueError('LeanLoop: a node with service clients needs an rclpy executor')
        self._node = node
        self._context = node.context
        self._wait_set = None
        self._key: tuple = ()

    def _entities(self) -> tuple:
        node = self._node
        entities = (list(node.subscriptions), list(node.timers), list(node.services),
                    list(node.guards), list(node.waitables))
        key = tuple(map(len, entities))
        if key != self._key:  # the node made or destroyed an entity: check, a new wait set
            self._wait_set = self._new_wait_set(*entities)
            self._key = key
        return entities

    def _new_wait_set(self, subs, timers, services, guards, waitables):
        for entity in (*subs, *timers, *services, *guards):
            if inspect.iscoroutinefunction(entity.callback):
                raise ValueError(f'LeanLoop: a coroutine callback ({entity.callback!r}) needs '
                                 'an rclpy executor')
        extra = NumberOfEntities()
        for waitable in waitables:
            extra += waitable.get_num_entities()
        return _rclpy.WaitSet(len(subs) + extra.num_subscriptions,
                              len(guards) + extra.num_guard_conditions,
                              len(timers) + extra.num_timers, extra.num_clients,
                              len(services) + extra.num_services, extra.num_events,
                              self._context.handle)

    def _fill(self, subs, timers, services, guards, waitables):
        ws = self._wait_set
        ws.clear_entities()
        for sub in subs:
            ws.add_subscription(sub.handle)
        for srv in services:
            ws.add_service(srv.handle)
        for tmr in timers:
            ws.add_timer(tmr.handle)
        for gc in guards:
            ws.add_guard_condition(gc.handle)
        for waitable in waitables:
            waitable.add_to_wait_set(ws)
        return ws

    def spin_once(self, timeout_sec: float) -> None:
        """Wait up to `timeout_sec` [s] for work, then run every ready callback once."""
        subs, timers, services, guards, waitables = entities = self._entities()
        ws = self._fill(*entities)
        ws.wait(int(timeout_sec * 1e9))
        if not self._context.ok():
            return
        ready_timers = set(ws.get_ready_entities('timer'))
        ready_subs = set(ws.get_ready_entities('subscription'))
        ready_guards = set(ws.get_ready_entities('guard_condition'))
        ready_services = set(ws.get_ready_entities('service'))
        ready_waitables = [w for w in waitables if w.is_ready(ws)]
        for tmr in timers:
            if tmr.handle.pointer in ready_timers and tmr.handle.is_timer_ready():
                tmr.handle.call_timer()
                tmr.callback()
        for sub in subs:
            if sub.handle.pointer in ready_subs:
                self._take(sub)
        for gc in guards:
            if gc.handle.pointer in ready_guards:
                gc.callback()
        for srv in services:
            if srv.handle.pointer in ready_services:
                request, header = srv.handle.service_take_request(srv.srv_type.Request)
                if header is not None:
                    srv.send_response(srv.callback(request, srv.srv_type.Response()), header)
        for waitable in ready_waitables:
            _run(waitable.execute(waitable.take_data()))

    @staticmethod
    def _take(sub) -> None:
        taken = sub.handle.take_message(sub.msg_type, sub.raw)
        if taken is None:
            return  # nothing after all (a best-effort sample already replaced)
        if sub._callback_type is _WITH_INFO:
            sub.callback(*taken)
        else:
            sub.callback(taken[0])


def _run(coroutine) -> None:
    """Run a coroutine that does not suspend (a waitable's `execute`) to its end."""
    try:
        coroutine.send(None)
    except StopIteration:
        return
    coroutine.close()
    raise RuntimeError('LeanLoop: a waitable suspended; it needs an rclpy executor')
