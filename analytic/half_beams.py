"""Section 3.2: two half-beams joined by continuity of displacement and slope.

Each half has its own a-priori modes (:mod:`analytic.half_modes`); the junction force and
moment that join them are found step by step (:mod:`analytic.junction`). The quasi-static
(mode-acceleration) correction replaces the retained modes' static share of the junction
compliance and of the load by the exact static solution of each half. The step error is
removed by Richardson extrapolation in dt, and the correction is the method's own error
estimate.

>>> lam = pinned_free_roots(3)
>>> [round(float(x), 6) for x in lam]      # tan(l) = tanh(l), eq. (17)
[3.926602, 7.068583, 10.210176]
"""
from __future__ import annotations

import numpy as np

from cases import Case, Method, Option, Solution, default_step_bound, ladder, resolution
from cases import default_modes as modes_rule

from . import modal
from .half_modes import Half, build_half, local_load, pinned_free_roots
from .junction import FORCES, Joint, integrate
from .options import MODES_DOC, POINTS, STATIC_CORRECTION

METHOD = "half-beams"
MODE_FACTOR = 6.0  # per half, on the longer half: the global modes' rule
# The held junction forces ring the highest retained mode: dt <= 0.5 / omega_N.
TOP_MODE_STEP = 0.5
# At least this many steps over the passage (found by the property tests on short beams).
PASSAGE_STEPS = 2000
# The held junction forces' error is first order in dt (FORCE_ORDER), their remainder second.
# The error estimate of the extrapolated field is this many times the second-order remainder
# |R - R'| / 3 of the Richardson values at (dt, 2 dt) and (2 dt, 4 dt): 2 |R - R'|.
FORCE_ORDER, REMAINDER_ORDER = 1, 2
RICHARDSON_SAFETY = 6.0

__all__ = ["METHOD", "HalfBeams", "Half", "Joint", "build_half", "default_modes", "default_time_step",
           "field", "integrate", "pinned_free_roots", "solve"]


def default_modes(case: Case, v: float) -> int:
    """Per half: the same wavenumber rule as the global modes (6 x the largest of the static
    and moving-load wavenumbers), on the longer half."""
    return modes_rule(case, v, MODE_FACTOR, max(s.length for s in case.foundation))


def default_time_step(case: Case, v: float, modes: int | None = None) -> float:
    """The smallest of 0.03 / omega_c (omega_c the free-wave frequency at the load's
    wavenumber), 0.5 / omega_N (the highest retained half mode: the held forces' steps ring
    it) and the passage over 2000 steps.

    Measured against global modes on case studies 1 and 2: under 1e-4 of the peak with
    Richardson. The last two bounds were found by the property tests: on light, soft, short
    beams omega_c alone left 3e-3, and 1 / omega_N still 1e-3 at 1.4 v_cr on a stiff one.
    """
    n = default_modes(case, v) if modes is None else modes
    longest = max(s.length for s in case.foundation)
    omega_n = (n * np.pi / longest) ** 2 * np.sqrt(case.beam.EI / case.beam.mu)
    return float(min(default_step_bound(case, v), TOP_MODE_STEP / omega_n, case.length / v / PASSAGE_STEPS))


def field(case: Case, halves, joint: Joint, v: float, x, static: bool = True) -> np.ndarray:
    """w (T, len(x)) on the whole beam (x from the left end) at the joint's times."""
    x = np.asarray(x, float)
    xj = case.edges[1]
    out = np.zeros((joint.times.size, x.size))
    at_junction = np.isclose(x, xj, rtol=0, atol=1e-12 * case.length)
    for i, (sgn, h) in enumerate(zip((1.0, -1.0), halves)):
        # a point on the junction gets the mean of both halves: between step ends their
        # continuity holds only to the step error, and neither half should win
        cols = np.flatnonzero((x < xj) | at_junction) if h.side == "left" else np.flatnonzero((x > xj) | at_junction)
        # local coordinate, clipped: a point on the junction may sit 1e-15 outside a half
        xi = np.clip(x[cols] - (0.0 if h.side == "left" else xj), 0.0, h.length)
        phi = h.shapes(xi)  # (N, X)
        w = joint.q[i].T @ phi
        dyn = joint.dynamic[i]
        ends = np.stack([h.phi_j, h.dphi_j])[:, dyn] / h.omega2[dyn]  # (2, N_dyn)
        if static:
            junction = h.static_shapes(xi) - ends @ phi[dyn]  # (2, X) per unit F, M
        else:  # the fast modes' quasi-static answer to the junction forces
            fast = np.stack([h.phi_j, h.dphi_j])[:, ~dyn] / h.omega2[~dyn]
            junction = fast @ phi[~dyn]
        w += sgn * (np.stack([joint.F, joint.M], axis=1) @ junction)
        if static:
            xl, on = local_load(h, case, v, joint.times)
            if on.any():
                w[on] += case.load.P * modal.residual(h, h.case, xl[on], xi, phi)[0]
        out[:, cols] += np.where(at_junction[cols], 0.5, 1.0) * w
    return out



class HalfBeams(Method):
    """Section 3.2: two half-beams, each with its own modes, joined at the stiffness change by
    the junction force and moment; O(modes) work per step, the quasi-static correction, and
    Richardson extrapolation in the time step. Exactly one stiffness change."""

    name = METHOD
    summary = ("Section 3.2: two half-beams with their own modes joined by junction force and moment; "
               "O(modes) per step, quasi-static correction, Richardson in dt")
    style = dict(color="tab:blue", lw=1.2, ls="--")
    entries = frozenset({"rest", "steady"})
    segments = (2, 2)
    supports = frozenset((a, b) for a in ("pinned", "clamped") for b in ("pinned", "clamped"))
    instead = ("outer ends pinned or clamped and one stiffness change (Section 3.2); use global-modes "
               "for any number of segments and supports")
    options = (Option("modes", "int", None, MODES_DOC.format(factor=MODE_FACTOR) + ", per half", minimum=1),
               Option("dt", "float", None, "time step, s (default: min(0.03 / omega_c, 0.5 / omega_N, "
                      "passage / 2000))", positive=True),
               POINTS,
               Option("forces", "choice", "constant", "junction forces over a step", choices=FORCES),
               STATIC_CORRECTION,
               Option("extrapolate", "bool", True, "Richardson extrapolation in dt (also the error estimate)"))

    def _applicability(self, case, v, options=None):
        # each half is a beam free at the junction: on k = 0 it has a rigid-body mode and no
        # static solution, so its quasi-static correction (and its modes' sum) does not exist
        bare = [i for i, s in enumerate(case.foundation) if s.k == 0 and not s.graded]
        if bare:
            side = "left" if bare[0] == 0 else "right"
            return (f"{METHOD}: the {side} half has k = 0: free at the junction it has a rigid-body mode and no "
                    "static solution (Section 3.2 needs a foundation under both halves); use global-modes or fem")
        return None

    def _solve(self, case, run, options, times, prepared):
        count = options["modes"] or default_modes(case, run.v)
        dt = options["dt"] or default_time_step(case, run.v, count)
        forces, static, extrapolate = options["forces"], options["static_correction"], options["extrapolate"]
        x = np.linspace(0.0, case.length, options["points"])
        halves = [build_half(case, side, count) for side in ("left", "right")]
        levels = (4 * dt, 2 * dt, dt) if extrapolate else (dt,)
        joints = {step: integrate(case, halves, run.v, step, times, forces, static) for step in levels}
        w = {step: field(case, halves, joint, run.v, x, static) for step, joint in joints.items()}
        w, change, error = _extrapolated(w, dt, forces) if extrapolate else (w[dt], None, None)
        longest = max(s.length for s in case.foundation)
        warned = resolution.modes(case, run.v, count, longest, METHOD) + \
            resolution.time_step(case, run.v, dt, METHOD)
        return Solution(x=x, w=w, convergence=change, error=error, warnings=warned,
                        numerics={"modes": count, "dt": dt, "steps": joints[dt].steps, "forces": forces,
                                  "static_correction": static, "extrapolate": extrapolate,
                                  "points": options["points"]})


def _extrapolated(w: dict, dt: float, forces: str):
    """Richardson in dt and its error estimate, from the fields at 4 dt, 2 dt and dt.

    The held (``constant``) junction forces are first order: R = 2 w(dt) - w(2 dt) removes the
    O(dt) term; the same at (2 dt, 4 dt) gives R', and the remainder of R is about |R - R'| / 3
    for a second-order remainder. The estimate is RICHARDSON_SAFETY times that
    (:func:`cases.ladder.error`), as a fraction of
    the peak: it measures the time step only (the half modes' truncation cancels between
    levels; it is bounded by the mode count rule, see ``default_modes``). The ``linear`` forces
    are not extrapolated; their estimate is |w(dt) - w(2 dt)|. Returns (w, estimate, error
    field), the field signed so that superposed solutions superpose it too.
    """
    w1, w2, w4 = w[dt], w[2 * dt], w[4 * dt]
    peak = np.abs(w1).max()
    if forces != "constant":
        best, error = w1, w1 - w2
    else:
        best = ladder.richardson(w1, w2, order=FORCE_ORDER)
        error = ladder.error(best, ladder.richardson(w2, w4, order=FORCE_ORDER), REMAINDER_ORDER, RICHARDSON_SAFETY)
    return best, (float(np.abs(error).max() / peak) if peak > 0 else 0.0), error


solve = HalfBeams().solve
