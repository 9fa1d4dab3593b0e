"""What the planner reports about one step (DebugInfo): mode, tracks, candidates, heading."""

from __future__ import annotations

import math

from mld_nav.types import Candidate, DebugInfo

__all__ = ['build_debug']


def build_debug(levels: int, mode: str, frame, cands, admissible, score, best,
                reading=None) -> DebugInfo:
    """One Candidate per heading (its fastest step), the chosen heading, the circle verdict."""
    out = []
    for k in range(0, cands.heading.size - 1, levels):
        ok = bool(admissible[k])
        s = float(score[k]) if score is not None and ok else math.inf
        reason = '' if ok else ('static' if not cands.static_ok[k] else 'dynamic')
        out.append(Candidate(float(cands.heading[k]), ok, s, reason))
    extra = ()
    if reading is not None:
        extra = (('circles_' + reading.verdict, 1.0), ('inside_r1', float(reading.inside_r1)),
                 ('circles_changed_areas', float(len(reading.changed_areas))))
    chosen = float(cands.heading[best]) if best is not None else None
    return DebugInfo(mode, frame.tracks, tuple(out), chosen, (), extra)
