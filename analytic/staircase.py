"""A graded segment as a staircase of uniform sub-segments, for the global modes.

The global modes (Section 3.1) are exact for piecewise-constant k: every segment has its
closed-form basis and Wittrick-Williams count. A segment whose k varies is cut into ``steps``
equal sub-segments, each at the k of its midpoint, and the staircase is refined until the
response converges.

Why the midpoint. Over a sub-segment of length s the staircase's k differs from the graded
k(x) by k'(x_m)(x - x_m) + O(s^2): its first moment vanishes, so the error of the response,
which feels k through int k w phi dx, is O(s^2) = O(steps^-2) as long as the grading is
smooth inside the segment (both shapes are). Richardson's extrapolation from steps and
steps / 2, w + (w - w_half) / 3, removes that term.

>>> from cases import Beam, Case, Segment, Supports
>>> case = Case("wedge", Beam(210e9, 6110e-8, 119.87),
...             (Segment(100.0, 20e6), Segment(20.0, 20e6, k_end=40e6), Segment(100.0, 40e6)), Supports())
>>> [round(s.k / 1e6, 1) for s in staircase(case, 4).foundation]
[20.0, 22.5, 27.5, 32.5, 37.5, 40.0]
>>> staircase(case, 4).origin == case.origin
True
"""
from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from cases import Case, Segment, budget, ladder, load_wavenumber

# Sub-segments of a graded segment per shortest wavelength 2 pi / kappa of the load (the
# default rule): measured on case study 2's stiffnesses with a 20 m linear wedge (the closing
# note of the design issue), 8 a wavelength leave ~1e-4 of the peak before extrapolation.
STEPS_PER_WAVELENGTH = 8
MIN_STEPS = 4  # fewest sub-segments of any graded segment
# The midpoint staircase's error is even in the step: O(steps^-2), then O(steps^-4).
ORDER, NEXT_ORDER = 2, 4
# The extrapolated staircase's own error estimate assumes the next term, O(steps^-4); measured
# rates before the asymptotic range run from 3 to 5, and this factor covers the slower.
SAFETY = 2.0
# bytes a sub-segment takes as a Segment (a dataclass instance in a tuple), for the memory budget
SEGMENT_BYTES = 200


def staircase(case: Case, steps: int) -> Case:
    """The case with every graded segment cut into ``steps`` uniform sub-segments (k at each
    one's midpoint); the origin of positions, and so the load's start, is kept."""
    if not case.graded:
        return case
    graded = sum(seg.graded for seg in case.foundation)
    budget.require_array((steps * graded, SEGMENT_BYTES / budget.ITEM), "staircase",
                         f"{steps} sub-segments on each of {graded} graded segments")
    out: list[Segment] = []
    for seg in case.foundation:
        if not seg.graded:
            out.append(seg)
            continue
        mid = seg.length * (np.arange(steps) + 0.5) / steps
        out.extend(Segment(seg.length / steps, float(k)) for k in seg.k_at(mid))
    stepped = replace(case, foundation=tuple(out))
    if case.load is not None and case.load.start is not None and stepped.origin != case.origin:
        # a graded first segment: its first sub-step becomes the first change; keep x
        stepped = stepped.with_load(start=case.load.start + case.origin - stepped.origin)
    return stepped


def default_steps(case: Case, v: float, per_wavelength: float = STEPS_PER_WAVELENGTH) -> int:
    """``per_wavelength`` sub-segments per load wavelength over the longest graded segment,
    at least MIN_STEPS, and even (so that the Richardson partner at steps / 2 exists)."""
    longest = max((s.length for s in case.foundation if s.graded), default=0.0)
    wavelength = 2.0 * math.pi / load_wavenumber(case, v)
    steps = max(MIN_STEPS, math.ceil(per_wavelength * longest / wavelength))
    return steps + steps % 2


def richardson(fine: np.ndarray, coarse: np.ndarray, ratio: float = 2.0) -> np.ndarray:
    """The O(steps^-ORDER) term removed (:func:`cases.ladder.richardson`): fine at n steps,
    coarse at n / ratio."""
    return ladder.richardson(fine, coarse, ratio, ORDER)
