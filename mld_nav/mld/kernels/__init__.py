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
Compiled loops of the planner's hot spots (numba, no fastmath: IEEE arithmetic as NumPy's).

Each kernel mirrors a NumPy (or KD-tree) definition, kept readable in the subpackage
`reference` (named in the kernel's docstring), and gives the same numbers, bit for bit
(test_mld_kernels.py, test_mld_kernels_scan.py and test_mld_fast_paths.py check each
against its definition): the same operations in the same order, only without the temporary
arrays and the overhead of many small NumPy calls. A change of a kernel's logic starts in
its reference. sqrt and hypot are the C library's, as NumPy's; cos and sin are the C
library's too, which the tests check against NumPy's (a NumPy built with SIMD versions could
differ); exp and atan2 are left to NumPy. Nearest-point searches use a grid of cells instead
of a KD-tree: the same nearest point (up to exact ties) compared by squared distance as the
KD-tree does. The velocity filter's kernels (filter.py) are the exception: they are the
definition, with the 2x2 algebra written out, and are tested against LAPACK's forms
(`reference.filter`) to rounding; so is the surface memory's update (surfaces.py), whose
behaviour is tested as the memory's. `warm_up` compiles (or loads from numba's cache) every
kernel once per process.
"""

from __future__ import annotations

from mld_nav.mld.kernels.carve import carve_cuts
from mld_nav.mld.kernels.filter import kalman_update, shift_covariances, velocity_measurements
from mld_nav.mld.kernels.grid import footprint_clearance, shape_clearance
from mld_nav.mld.kernels.memory import (line_blocked, memory_update, surface_samples,
                                        wall_costs, wavefront_costs)
from mld_nav.mld.kernels.motion import (bounce_predictions, candidate_gaps, candidate_steps,
                                        clearance_timing, disc_stops, fan_outcome, path_gaps,
                                        rollout)
from mld_nav.mld.kernels.records import new_tracks, segment_arrays, SEGMENTS, TRACKS
from mld_nav.mld.kernels.scan import (align_icp, circle_counts, dropout_marks, scan_points,
                                      second_difference_median, still_residuals,
                                      surface_chords)
from mld_nav.mld.kernels.segments import (body_discs, segment_breaks, segment_stats,
                                          silhouette_flags)
from mld_nav.mld.kernels.surfaces import surface_memory_update
from mld_nav.mld.kernels.sweep import polygon_stops
from mld_nav.mld.kernels.tracks import (association_costs, classify_tracks, compact_tracks,
                                        end_displacements, prune_tracks)
from mld_nav.mld.kernels.wavefront import settle, wavefront_aim, wavefront_state
import numpy as np

__all__ = ['footprint_clearance', 'shape_clearance', 'candidate_steps', 'clearance_timing',
           'rollout', 'fan_outcome', 'disc_stops', 'polygon_stops', 'candidate_gaps',
           'path_gaps', 'bounce_predictions', 'wavefront_state', 'wavefront_aim', 'settle',
           'wavefront_costs', 'wall_costs', 'memory_update', 'line_blocked',
           'surface_samples', 'scan_points', 'dropout_marks', 'second_difference_median',
           'align_icp',
           'still_residuals', 'segment_breaks', 'segment_stats', 'surface_chords',
           'circle_counts', 'prune_tracks', 'compact_tracks', 'classify_tracks', 'body_discs',
           'end_displacements', 'silhouette_flags', 'association_costs', 'carve_cuts',
           'shift_covariances', 'velocity_measurements', 'kalman_update',
           'surface_memory_update', 'TRACKS', 'SEGMENTS', 'new_tracks', 'segment_arrays',
           'warm_up']

_warm = False


def warm_up() -> None:
    """Compile (or load from the cache) every kernel on tiny inputs, once per process."""
    global _warm
    if _warm:
        return
    _warm = True
    pts = np.array([[1.0, 0.0], [1.5, 0.5]])
    footprint_clearance(pts, np.zeros((2, 3)), 0.15, 0.22, 0.1)
    shape_clearance(pts, np.zeros((2, 3)), np.zeros((0, 2)), 0.15, 0.22, 0.1)
    shape_clearance(pts, np.zeros((2, 3)), np.array([[0.2, 0.1], [-0.2, 0.1], [0.0, -0.2]]),
                    0.05, 0.22, 0.1)
    one = np.ones(1)
    poses = rollout(np.zeros((1, 3)), one, one, one, one, 0.1, 0.1, 0.1, 2)[0]
    fan_outcome(poses, np.zeros((1, 2, 2)), one, np.zeros((1, 2), dtype=np.bool_), 0.1)
    disc_stops(pts, one, one, np.ones((1, 2)), 1.0)
    polygon_stops(pts, one, one, np.array([[0.2, 0.1], [-0.2, 0.1], [0.0, -0.2]]),
                  np.array([0.1, 0.0]), 1.0)
    candidate_gaps(np.zeros(2), (1.0, 0.0), (one, one, one, one), (one, one, one),
                   (one, np.zeros((1, 1, 2)), np.ones((1, 1))))
    three = np.ones(3)
    three.flags.writeable = False  # as priority's cached candidate layout
    candidate_steps((one, one, one, one, one), (2, three, three, three), (0.0, 0.0, 0.0, 1.0, 0.0),
                    1.0, 1.0)
    clearance_timing(one, one, 0.0, 0.5, 3.0, 1.0, 3.0, one)
    wave = wavefront_state(np.ones((2, 2)), 0)
    wavefront_aim(wave[0], 2, 0.5, 0.5, 0.5, 0.99)
    settle((np.ones((2, 2)), np.zeros((2, 2), dtype=np.bool_)), tuple(wave), np.arange(4), 0.7,
           1e3)
    ranges = np.array([1.0, np.inf])
    ranges.flags.writeable = False  # as a Scan's
    scan_points(ranges, 0.0, 0.1, 0.0, 0.0, 0.0, 0.05, 6.0)
    for r in (ranges, np.array([1.0, np.inf])):  # a Scan's (read-only), a smoothed copy
        dropout_marks(r, 0.05, 6.0, 0.1, 0.1, 3.0, True, 3)
        second_difference_median(r, 0.05, 6.0, 30)
    rows = np.zeros(2, dtype=np.int64)
    scan = (pts, rows, pts, pts, rows, np.ones(2, dtype=np.bool_))
    align_icp(scan, scan, np.zeros((1, 2)), np.zeros((1, 2)), 1, 0.3, 0.05, 0.3)
    still_residuals(scan, scan, 1, 0.1, np.zeros((1, 2)))
    bounce_predictions(pts, pts, one, one, pts)
    surface_memory_update((np.zeros(0, dtype=np.int64), np.zeros((0, 2)), np.zeros(0)), pts, 0.0,
                          (0.0, 0.0, np.array([0.0, 1.0]), np.ones(2), 0.1), (30.0, 0.1, 0.3, 10))
    path_gaps(one, pts, pts, np.ones(2), 0.1)
    segment_breaks(pts, rows, one, 0.1, 0, 0.1, 3.0)
    segment_stats(pts, rows[:1], np.array([2]), np.ones(1, dtype=np.bool_))
    surface_chords(pts, rows, 0.0, 0.0)
    body_discs(pts, rows[:1], np.array([2]), pts[:1], 0.0, 0.0)
    surface_samples(pts, rows, 0.1, 0.6)
    area = np.zeros((8, 4), dtype=np.int64)
    area.flags.writeable = False  # as sensing_circles' cached table
    circle_counts(pts, one[[0, 0]], 0.0, 0.0, np.ones(4), 8, area)
    wall_costs(np.full((2, 2), 4, dtype=np.int16), 2, np.zeros((2, 2)), 0.25, 1, 2, 0.0, 0.35,
               1e3)
    line_blocked(np.zeros((2, 2), dtype=np.int16), 2, np.zeros(2), 0.25, pts[0], pts[1], 0.2)
    wavefront_costs(np.ones((2, 2)), np.zeros((2, 2)), 0.0, 0.35, 1e3)
    flag, i1, f1, f2 = np.ones(2, dtype=np.bool_), np.zeros(2, dtype=np.int64), np.ones(2), pts
    tracks = new_tracks(2, suspect=np.full((2, 3), np.nan))
    segments = (pts, rows[:1], np.array([2]), pts[:1], one, np.ones((1, 2), dtype=np.bool_))
    compact_tracks(flag, 2, (pts, f1), np.eye(2), tracks, 0.0)
    classify_tracks(tracks, 1.0, 3, 1.25, (0.1, 0.2, 0.05, 0.3))
    end_displacements(segments, (rows[:1], rows[:1]), pts,
                      (rows[:1], np.zeros((1, 2, 2)), np.ones((1, 2), dtype=np.bool_)), 2)
    prune_tracks(np.array([0, -1]), segments, tracks, 0.0, (3, 8))
    association_costs(pts, one[[0, 0]], pts, one[[0, 0]], 0.5)
    line = np.column_stack((np.full(6, 2.0), np.linspace(-0.5, 0.5, 6)))
    carve_cuts((line, np.array([0]), np.array([6]), np.array([[2.0, 0.0]]), np.array([0.5])),
               (np.array([[2.0, -0.3], [2.0, 0.3]]), np.array([0.1, 0.1])), 2,
               (0.1, 0.05, 1.5, 2))
    eye = np.eye(2)[None].repeat(2, axis=0)
    shift_covariances(eye, flag, 1e-4, 1e-4, f1)
    kalman_update((f2.copy(), eye.copy(), i1.copy(), np.ones((2, 3))), i1, (f2, eye),
                  np.ones((2, 3)), 0.1, 2.0)
    velocity_measurements((flag.copy(), f2.copy()), eye, (i1, i1), segments, tracks, f2, 1.0,
                          (1e-4, 1e-4, 100.0, 0.1, 5e-3, 0.25))
    silhouette_flags(rows, one[[0, 0]], rows[:1], np.array([2]), 0, 2, 0.1)
    memory_update((np.zeros((2, 2), dtype=np.int16), np.zeros(2), 0.25, 2),
                  (np.zeros(2), one, one, one), one, 0.3, pts,
                  (np.zeros(4, dtype=np.int64), np.zeros(4, dtype=np.int64),
                   np.zeros(4, dtype=np.bool_)))
