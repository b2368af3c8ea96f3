"""Refinement ladders: the one estimator behind every method's own error.

A computed value w(h) whose error is C h^p (h a mode spacing, a staircase step, a time
step, an element size), computed again with h multiplied by the ``ratio`` r, gives

- its error, as the correction it misses: e(h) = (w(h) - w(r h)) / (r^p - 1), so that the
  limit is w(h) + e(h), since w(r h) - w(h) = C h^p (r^p - 1);
- Richardson's value, that correction added: R = w(h) + e(h), its h^p term removed;
- the error of R the same way one rung down: (R(h) - R(r h)) / (r^q - 1), q the next order.

The order p is the method's (second-order Newmark, a held force's first order) or is fitted
from three rungs, p = log_r(|w(r h) - w(r^2 h)| / |w(h) - w(r h)|), within the range where
the method's ladder is known to be asymptotic. Each method multiplies its estimate by a safety
factor it declares beside its measurement (``analytic.modal.TRUNCATION_SAFETY``,
``analytic.staircase.SAFETY``, ``analytic.half_beams.RICHARDSON_SAFETY``,
``fem.solve.MESH_SAFETY``). It lives in ``cases`` because the analytic and FE methods both
estimate their errors; the arithmetic is shared, never a solution.

>>> w = lambda h: 1.0 + 0.5 * h**2  # an error of second order
>>> round(richardson(w(0.1), w(0.2), order=2), 12)
1.0
>>> round(error(w(0.1), w(0.2), order=2), 12)  # 1 - w(0.1): the whole correction
-0.005
>>> round(fitted_order(abs(w(0.1) - w(0.2)), abs(w(0.2) - w(0.4)), lowest=1.0, highest=4.0), 9)
2.0
"""
from __future__ import annotations

import numpy as np


def error(fine, coarse, order: float, safety: float = 1.0, ratio: float = 2.0):
    """safety (fine - coarse) / (ratio^order - 1): the error of ``fine`` when ``coarse`` is the
    same computation at ``ratio`` times its step and the error falls like the step^order, as
    the correction fine misses (the limit is about fine + error, for safety 1); signed,
    elementwise, so that the errors of superposed solutions superpose.

    Parameters
    ----------
    fine, coarse : float or ndarray
        The rungs.
    order : float
        p of the error ~ step^p.
    safety : float, optional
        The method's factor over the asymptotic estimate.
    ratio : float, optional
        The coarse step over the fine.

    Returns
    -------
    float or ndarray
        Like ``fine``.
    """
    return safety * (fine - coarse) / (ratio**order - 1.0)


def richardson(fine, coarse, ratio: float = 2.0, order: float = 2.0):
    """``fine`` with its step^order term removed: fine + (fine - coarse) / (ratio^order - 1).

    Parameters
    ----------
    fine, coarse : float or ndarray
        The rungs: the step, and ``ratio`` times it.
    ratio : float, optional
        The coarse step over the fine.
    order : float, optional
        p of the error ~ step^p that is removed.

    Returns
    -------
    float or ndarray
        Like ``fine``.
    """
    return fine + (fine - coarse) / (ratio**order - 1.0)


def fitted_order(fine_change: float, coarse_change: float, lowest: float, highest: float,
                 ratio: float = 2.0) -> float:
    """The order p of an error ~ step^p from two successive changes of a ladder, the change
    between the fine rungs and the change between the coarse rungs (each a largest absolute
    difference): log_ratio(coarse_change / fine_change), within [lowest, highest]; ``lowest``
    where either change is zero (a ladder not yet converging, or converged to rounding).

    Parameters
    ----------
    fine_change, coarse_change : float
        The largest absolute differences w(h) - w(r h) and w(r h) - w(r^2 h).
    lowest, highest : float
        The range of orders the method's ladder is asymptotic in.
    ratio : float, optional
        r.

    Returns
    -------
    float
        p.
    """
    if not (fine_change > 0 and coarse_change > 0):
        return lowest
    return float(min(highest, max(lowest, np.log2(coarse_change / fine_change) / np.log2(ratio))))
