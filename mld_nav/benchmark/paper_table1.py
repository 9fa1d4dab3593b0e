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
The paper's Table 1 as data (Kamil et al. 2017; restored in MLD_PAPER_DIGEST.md).

Runtime in seconds (MATLAB R2013a, 2.30 GHz Core i7), lengths in world units (we read them as
metres), failure and optimality as fractions. None marks a cell the paper leaves empty ('-').
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ['PaperRow', 'PAPER_TABLE1', 'PAPER_ABSTRACT']


@dataclass(frozen=True)
class PaperRow:
    """One row of the paper's Table 1."""

    runtime_avg: float | None  # [s]
    runtime_std: float | None  # [s]
    optimal_length: float | None  # [units]
    actual_avg: float | None  # [units]
    actual_std: float | None  # [units]
    failure: float | None  # fraction of runs
    optimality: float | None  # optimal / actual


def _row(*values) -> PaperRow:
    return PaperRow(*values)


PAPER_TABLE1 = {
    'convex_1': _row(1.66, 0.39, 13.12, 13.25, 0.63, 0.0, 0.9901),
    'convex_2': _row(2.13, 0.34, 12.15, 12.95, 0.61, 0.0, 0.9382),
    'convex_3': _row(2.17, 0.37, 13.16, 13.21, 0.44, 0.0, 0.9962),
    'convex_4': _row(4.41, 0.35, 13.01, 13.62, 0.80, 0.0, 0.9552),
    'concave_1': _row(3.14, 0.35, 12.90, 13.64, 0.66, 0.0, 0.9457),
    'concave_2': _row(5.03, 0.33, 13.38, 17.24, 0.86, 0.0, 0.7761),
    'concave_3': _row(2.30, 0.29, 11.44, 13.02, 0.51, 0.0, 0.8786),
    'concave_4': _row(1.74, 0.31, 7.56, 9.65, 0.85, 0.0, 0.7834),
    'maze_1': _row(15.25, 0.15, 15.89, 28.84, 0.65, 0.0, 0.5509),
    'maze_2': _row(14.28, 0.47, 45.67, 51.18, 0.70, 0.0, 0.8923),
    'maze_3': _row(7.35, 0.35, 12.33, 17.67, 0.61, 0.0, 0.6977),
    'maze_4': _row(4.68, 0.20, 8.88, 12.35, 0.48, 0.0, 0.7190),
    'narrow_1': _row(7.03, 0.33, 20.61, 23.82, 0.40, 0.0, 0.8652),
    'narrow_2': _row(7.09, 0.30, 14.94, 15.32, 0.35, 0.0, 0.9751),
    'narrow_3': _row(2.04, 0.15, 8.75, 9.19, None, 0.0, 0.9512),
    'narrow_4': _row(4.22, 0.28, 9.65, 10.83, 0.78, 0.0, 0.8910),
    'mix_1': _row(2.15, 0.16, 9.59, 11.30, 0.32, 0.0, 0.8486),
    'mix_2': _row(2.21, 0.15, 12.04, 12.95, 0.60, 0.0, 0.9297),
    'mix_3': _row(2.24, 0.22, 12.40, 13.06, 0.82, 0.0, 0.9494),
    'mix_4': _row(13.98, None, 23.20, 26.53, 0.29, 0.0, 0.8744),
}

# the abstract's overall figures (they differ a little from the row means of the table)
PAPER_ABSTRACT = {'path_length_avg': 16.51, 'path_length_std': 0.49, 'optimality': 0.8979,
                  'runtime_avg': 4.74, 'runtime_std': 0.26, 'failure': 0.0}
