"""What the planner reports about one step (DebugInfo): mode, tracks, candidates, heading."""

from __future__ import annotations

import math

from mld_nav.types import Candidate, DebugInfo

__all__ = ['build_debug']


def build_debug(levels: int, mode: str, frame, cands, admissible, score, best,
                reading=None) -> DebugInfo:
    """One Candidate per heading (its fastest step), the chosen heading, the circle verdict."""
    step = slice(0, cands.heading.size - 1, levels)
    ok = admissible[step].tolist()
    static = cands.static_ok[step].tolist()
    heading = cands.heading[step].tolist()
    value = score[step].tolist() if score is not None else [math.inf] * len(ok)
    out = [Candidate(h, a, s if a else math.inf, '' if a else ('static' if not st else 'dynamic'))
           for h, a, s, st in zip(heading, ok, value, static)]
    extra = ()
    if reading is not None:
        extra = (('circles_' + reading.verdict, 1.0), ('inside_r1', float(reading.inside_r1)),
                 ('circles_changed_areas', float(len(reading.changed_areas))))
    chosen = float(cands.heading[best]) if best is not None else None
    return DebugInfo(mode, frame.tracks, tuple(out), chosen, (), extra)
