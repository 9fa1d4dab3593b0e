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

"""QuickThrottle: rclpy's throttle semantics, judged before rclpy's logger is called."""

from mld_nav.nodes.quick_log import QuickThrottle


class Recorder:
    """A logger that records what reaches it; `enabled` False answers as rclpy does."""

    def __init__(self, enabled=True):
        self.calls = []
        self.enabled = enabled

    def _record(self, severity, message, **kwargs):
        self.calls.append((severity, message, kwargs))
        return self.enabled

    def info(self, message, **kwargs):
        return self._record('info', message, **kwargs)

    def warning(self, message, **kwargs):
        return self._record('warning', message, **kwargs)

    def error(self, message, **kwargs):
        return self._record('error', message, **kwargs)

    def debug(self, message, **kwargs):
        return self._record('debug', message, **kwargs)


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def warn_at(log, text):
    return log.warning(text, throttle_duration_sec=1.0)


def test_a_repeated_warning_reaches_the_logger_once_per_interval_without_the_filter():
    rec, clock = Recorder(), Clock()
    log = QuickThrottle(rec, clock)
    assert warn_at(log, 'a') is True  # the first is logged
    clock.t += 0.5
    assert warn_at(log, 'b') is False  # within the interval: not passed on at all
    clock.t += 0.49
    assert warn_at(log, 'c') is False
    clock.t += 0.02  # 1.01 s after the first
    assert warn_at(log, 'd') is True
    assert rec.calls == [('warning', 'a', {}), ('warning', 'd', {})]  # no throttle kwarg left


def test_call_sites_are_throttled_apart_and_unthrottled_calls_always_pass():
    rec, clock = Recorder(), Clock()
    log = QuickThrottle(rec, clock)
    for _ in range(3):
        log.warning('here', throttle_duration_sec=2.0)
        log.error('there', throttle_duration_sec=2.0)
        log.info('always')
    assert [c[:2] for c in rec.calls] == [('warning', 'here'), ('error', 'there'),
                                          ('info', 'always'), ('info', 'always'),
                                          ('info', 'always')]


def test_a_message_below_the_loggers_level_does_not_start_an_interval():
    rec, clock = Recorder(enabled=False), Clock()
    log = QuickThrottle(rec, clock)
    warn_at(log, 'hidden')
    rec.enabled = True  # the level lowered at run time
    assert warn_at(log, 'shown') is True
    assert [c[1] for c in rec.calls] == ['hidden', 'shown']
