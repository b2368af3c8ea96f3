"""The mpmath verification path: natural frequencies at 50 digits from an independent
formulation, the 4S x 4S continuity determinant of Section 3.1.

Each segment's motion is sum_m C_m exp(r_m (x - a_m)) with r_m the four roots of
r^4 = (mu omega^2 - k) / EI (complex where omega^2 < k / mu) and a_m the end
towards which the term grows; the rows are the support conditions and
continuity of w, w', w'', w''' at every interface. Nothing here shares code with
the double-precision solver (:mod:`analytic.global_modes`): it is a check.

>>> from cases import load
>>> from analytic import global_modes
>>> case = load("case_study_2")
>>> om = global_modes.frequencies(case, 3)
>>> max_relative_difference(case, om, [1, 2, 3]) < 1e-12
True
"""
from __future__ import annotations

import mpmath

from cases import Case

DIGITS = 50
_BC = {"pinned": (0, 2), "clamped": (0, 1), "free": (2, 3)}


def _matrix(case: Case, omega):
    mp = mpmath.mp
    EI, mu = mp.mpf(case.beam.E) * mp.mpf(case.beam.I), mp.mpf(case.beam.mu)
    segs = [(mp.mpf(s.length), mp.mpf(s.k)) for s in case.foundation]
    S = len(segs)
    M = mp.matrix(4 * S, 4 * S)
    cols = []
    for l, k in segs:
        b4 = (mu * omega**2 - k) / EI
        root = mp.root(b4, 4) if mp.re(b4) >= 0 else mp.root(-b4 / 4, 4) * (1 + 1j)
        rs = [root * u for u in (1, 1j, -1, -1j)]
        cols.append([(r, l if mp.re(r) > 0 else mp.mpf(0)) for r in rs])

    def value(seg, m, x, d):
        r, a = cols[seg][m]
        return r**d * mp.exp(r * (x - a))

    row = 0
    for d in _BC[case.supports.left]:
        for m in range(4):
            M[row, m] = value(0, m, 0, d)
        row += 1
    for i in range(S - 1):
        l = segs[i][0]
        for d in range(4):
            for m in range(4):
                M[row, 4 * i + m] = value(i, m, l, d)
                M[row, 4 * i + 4 + m] = -value(i + 1, m, 0, d)
            row += 1
    for d in _BC[case.supports.right]:
        for m in range(4):
            M[row, 4 * S - 4 + m] = value(S - 1, m, segs[-1][0], d)
        row += 1
    for i in range(4 * S):  # scale rows: the roots do not move
        big = max(abs(M[i, j]) for j in range(4 * S))
        for j in range(4 * S):
            M[i, j] /= big
    return M


def frequency(case: Case, omega_guess: float) -> float:
    """The natural frequency next to ``omega_guess``, refined by the secant method at 50 digits."""
    with mpmath.workdps(DIGITS):
        x0 = mpmath.mpf(omega_guess) * (1 - mpmath.mpf(10) ** -9)
        x1 = mpmath.mpf(omega_guess) * (1 + mpmath.mpf(10) ** -9)
        f0, f1 = mpmath.det(_matrix(case, x0)), mpmath.det(_matrix(case, x1))
        for _ in range(60):
            if f1 == f0:
                break
            x0, x1 = x1, x1 - f1 * (x1 - x0) / (f1 - f0)
            f0, f1 = f1, mpmath.det(_matrix(case, x1))
            if abs(x1 - x0) <= mpmath.mpf(10) ** (10 - DIGITS) * abs(x1):
                break
        else:
            raise ArithmeticError(f"precision: the secant method did not converge near {omega_guess!r}")
        if abs(x1 - omega_guess) > 1e-6 * omega_guess or abs(mpmath.im(x1)) > 1e-20 * omega_guess:
            raise ArithmeticError(f"precision: the 50-digit root left the guess {omega_guess!r} ({x1})")
        return float(mpmath.re(x1))


def max_relative_difference(case: Case, omega, modes) -> float:
    """Largest |omega_double - omega_mp| / omega_mp over the given 1-based mode numbers."""
    worst = 0.0
    for n in modes:
        w = float(omega[n - 1])
        ref = frequency(case, w)
        worst = max(worst, abs(w - ref) / ref)
    return worst
