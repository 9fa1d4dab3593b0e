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

"""The planner build freezes the start-up heap once: a full collection no longer walks it."""

import json
import os
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]

# run in a process of its own: the heap is frozen once per process, and pytest's is shared
CODE = """
import gc, json, sys
from mld_nav.nodes.build import PlannerBuild


class Cfg:
    planner = 'stand_in'


class Core:
    def __init__(self, cfg):
        self.cycle = [self]  # a reference cycle: only the collector can free it


def tracked(obj):
    return any(o is obj for o in gc.get_objects())


first = PlannerBuild(Core, Cfg, background=False).result()
frozen = gc.get_freeze_count()
again = PlannerBuild(Core, Cfg, background=False).result()
out = {'frozen': frozen, 'first_tracked': tracked(first), 'again_tracked': tracked(again),
       'same_freeze': gc.get_freeze_count() == frozen}
del again
out['later_cycle_collected'] = gc.collect() > 0
json.dump(out, sys.stdout)
"""


def test_first_build_freezes_the_heap_and_later_garbage_is_still_collected():
    done = subprocess.run([sys.executable, '-c', CODE], cwd=ROOT, capture_output=True,
                          text=True, timeout=120, env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert done.returncode == 0, done.stderr
    out = json.loads(done.stdout)
    assert out['frozen'] > 1000  # the imported modules at least
    assert not out['first_tracked']  # out of the collector's way
    assert out['again_tracked'] and out['same_freeze']  # once per process
    assert out['later_cycle_collected']  # what is made later is collected as before
