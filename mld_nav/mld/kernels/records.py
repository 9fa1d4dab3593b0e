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
The tuples of arrays the kernels take as one argument, and builders for them.

numba types a tuple of arrays as one record (fields by position, unpacked at the top of a
kernel), which keeps the compiled code as it is with one argument per array; plain tuples,
not namedtuples, because numba's dispatcher types a plain tuple of arrays in its fast path.
The field names below document the positions.
"""

from __future__ import annotations

import numpy as np

__all__ = ['TRACKS', 'SEGMENTS', 'new_tracks', 'segment_arrays']

# The tracker's arrays, one row per track (ObstacleTracker), as (name, dtype, row shape): id,
# centre [m], velocity [m/s] and its covariance, radius [m], age and missed [scans], moving,
# still (this scan agrees with the last, unmoved), unmoved run [scans], the run's anchor
# (x, y, t), suspect velocity and its variance, scans coasted hidden in clutter, last seen [s].
TRACKS = (('ids', np.int64, ()), ('centre', np.float64, (2,)), ('vel', np.float64, (2,)),
          ('cov', np.float64, (2, 2)), ('radius', np.float64, ()), ('age', np.int64, ()),
          ('missed', np.int64, ()), ('dynamic', np.bool_, ()), ('still', np.bool_, ()),
          ('still_run', np.int64, ()), ('anchor', np.float64, (3,)),
          ('suspect', np.float64, (3,)), ('coast', np.int64, ()), ('seen', np.float64, ()))
# A scan's segments (segmentation.Segments): the points (n, 2) in segment order, each
# segment's first point and count, centroid (m, 2), radius and free ends (m, 2) bool.
SEGMENTS = ('xy', 'start', 'count', 'centroid', 'radius', 'end_free')


def new_tracks(m: int, **arrays) -> tuple:
    """
    Return a TRACKS tuple of `m` rows: the named `arrays` where given, zeros elsewhere.

    A KeyError names a field TRACKS does not have.
    """
    names = [name for name, _, _ in TRACKS]
    for name in arrays:
        if name not in names:
            raise KeyError(f'{name!r} is no track field (fields: {", ".join(names)})')
    return tuple(np.asarray(arrays[name], dtype) if name in arrays else
                 np.zeros((m,) + shape, dtype) for name, dtype, shape in TRACKS)


def segment_arrays(seg) -> tuple:
    """Return the SEGMENTS tuple of a segmentation.Segments (its arrays, not copies)."""
    return seg.xy, seg.start, seg.count, seg.centroid, seg.radius, seg.end_free
