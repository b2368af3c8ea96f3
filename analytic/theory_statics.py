"""The static deflection under a unit force of a Timoshenko beam with any segments and supports
(the global modes' quasi-static correction; a Rayleigh beam's statics are Euler-Bernoulli's).

The loaded segment is split at the force into two pieces. On every piece the static field is
sum_m c_m v_m exp(rho_m (xi - a_m)), (rho_m, v_m) the eigenpairs of the piece's scaled state
matrix at omega = 0 (:func:`analytic.theory_segments.state_matrix`; the four roots of
S EI r^4 - k EI r^2 + k S = 0 are distinct for k > 0), a_m the end the term grows towards.
The rows are the support conditions, continuity of (w, theta, M, V) between pieces, and at
the force continuity of w, theta, M with the jump V(x+) - V(x-) = -P (from V' = k w - q).

>>> import numpy as np
>>> from cases import from_dict
>>> from analytic import pinned
>>> d = {"beam": {"E": 34e9, "I": 6.3e-3, "mu": 2100.0, "theory": "timoshenko", "A": 0.84, "G": 14.17e9,
...               "shear_coefficient": 0.8333}, "foundation": [{"length": 40.0, "k": 30e6}],
...      "supports": {"left": "pinned", "right": "pinned"}}
>>> case = from_dict(d)
>>> x = np.linspace(0.0, 40.0, 81)
>>> closed = pinned.green(case.beam, 30e6, 40.0, [13.0], x)
>>> bool(np.abs(green(case, [13.0], x) - closed).max() < 1e-8 * np.abs(closed).max())
True
"""
from __future__ import annotations

import numpy as np

from cases import Case, CaseError

from . import theory_segments

# Points x of one load position evaluated at once (bounds the (loads, points, 4) temporary).
_POINT_CHUNK = 2e6


def _basis(beam, k, lengths):
    """rho (B, 4), v (B, 4, 4), anchors (B, 4) of pieces of the given lengths at omega = 0."""
    A = theory_segments.state_matrix(beam.EI, beam.shear_stiffness, beam.rotary_inertia, k, beam.mu,
                                     np.zeros(np.size(lengths)), lengths)
    rho, v = np.linalg.eig(A)
    return rho, v, (rho.real > 0).astype(float)


def _ends(rho, v, a, length, EI):
    """The physical state (B, 4, 4) of each basis function at the piece's two ends."""
    length = np.asarray(length, float)
    f = np.stack([np.ones_like(length), 1.0 / length, EI / length**2, EI / length**3], axis=1)[:, :, None]
    return f * v * np.exp(-rho * a)[:, None, :], f * v * np.exp(rho * (1.0 - a))[:, None, :]


def green(case: Case, x_load, x) -> np.ndarray:
    """Deflection (len(x_load), len(x)) at x (from the left end) under a unit downward force
    at each x_load."""
    x_load = np.atleast_1d(np.asarray(x_load, float))
    x = np.atleast_1d(np.asarray(x, float))
    if case.graded:
        raise CaseError(f"statics: a graded segment needs its staircase first, case {case.name!r}")
    if min(s.k for s in case.foundation) <= 0:
        raise CaseError("statics: a Timoshenko segment without foundation has no exponential static field "
                        "(k = 0); use fem")
    edges = np.asarray(case.edges)
    seg_of = case.segments_at(x_load)
    out = np.zeros((x_load.size, x.size))
    chunk = max(1, int(_POINT_CHUNK // (4 * x.size)))
    for s in np.unique(seg_of):
        sel = np.flatnonzero(seg_of == s)
        for lo in range(0, sel.size, chunk):
            part = sel[lo:lo + chunk]
            out[part] = _loaded_segment(case, int(s), x_load[part], x, edges)
    return out


def _loaded_segment(case, s, x_load, x, edges):
    """The field for loads inside segment s: (len(x_load), len(x))."""
    beam = case.beam
    B = x_load.size
    l = edges[s + 1] - edges[s]
    eps = 1e-9 * l
    left = np.clip(x_load - edges[s], eps, l - eps)
    pieces = []  # (x0 (B,), length (B,), rho, v, a) in order along the beam
    for i, seg in enumerate(case.foundation):
        if i == s:
            for x0, length in ((np.full(B, edges[s]), left), (edges[s] + left, l - left)):
                pieces.append((x0, length) + _basis(beam, seg.k, length))
        else:
            rho, v, a = _basis(beam, seg.k, np.array([seg.length]))
            pieces.append((np.full(B, edges[i]), np.full(B, seg.length), np.repeat(rho, B, 0),
                           np.repeat(v, B, 0), np.repeat(a, B, 0)))
    P = len(pieces)
    ends = [_ends(rho, v, a, length, beam.EI) for (_, length, rho, v, a) in pieces]
    M = np.zeros((B, 4 * P, 4 * P), complex)
    rhs = np.zeros((B, 4 * P), complex)
    row = 0
    for d in theory_segments.BC_ROWS[case.supports.left]:
        M[:, row, 0:4] = ends[0][0][:, d, :]
        row += 1
    for i in range(P - 1):
        for d in range(4):
            M[:, row, 4 * i:4 * i + 4] = ends[i][1][:, d, :]
            M[:, row, 4 * i + 4:4 * i + 8] = -ends[i + 1][0][:, d, :]
            if i == s and d == 3:  # across the force: V(x-) - V(x+) = P = 1
                rhs[:, row] = 1.0
            row += 1
    for d in theory_segments.BC_ROWS[case.supports.right]:
        M[:, row, 4 * P - 4:] = ends[-1][1][:, d, :]
        row += 1
    scale = np.abs(M).max(axis=2)
    coef = np.linalg.solve(M / scale[:, :, None], (rhs / scale)[:, :, None])[:, :, 0]
    out = np.zeros((B, x.size))
    for j, (x0, length, rho, v, a) in enumerate(pieces):
        c = coef[:, 4 * j:4 * j + 4] * v[:, 0, :]  # w-components of the terms
        inside = (x[None, :] >= x0[:, None]) & (x[None, :] <= (x0 + length)[:, None])
        xi = np.clip((x[None, :] - x0[:, None]) / length[:, None], 0.0, 1.0)
        terms = np.einsum("bm,bpm->bp", c, np.exp(rho[:, None, :] * (xi[:, :, None] - a[:, None, :])))
        out = np.where(inside, terms.real, out)
    return out
