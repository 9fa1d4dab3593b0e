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
The readable NumPy (and KD-tree, shapely, scipy) definitions the numba kernels mirror.

Each function here is the definition of a kernel of mld_nav.mld.kernels or of the planner
function that calls it, written with whole-array NumPy (or a KD-tree) as plainly as the
numbers allow; the kernel gives the same numbers bit for bit (the filter's textbook form:
to rounding), which the tests (test_mld_kernels*.py, test_mld_fast_paths.py) check on random
and edge inputs. A change of a kernel's logic is made here first. The planner never imports
this package: it is for the tests and for reading.
"""
