"""Sums of exponentials on a uniform grid: exact at every S-th point, quintic Hermite between.

A vehicle's march needs, at every step, the mode shapes at the contact point and the weight's
modal response over the step: for every mode n,

    f_n(j) = Re sum_m coef_nm exp(e0_nm + rate_nm j),   j = 0 .. count - 1,

a few exponentials sampled on a grid that is uniform in position (or time). Evaluated directly
that is modes x terms x steps complex exponentials, which dominated the march. Between two
nodes S grid points apart, f_n is an entire function whose sixth derivative is at most
max|rate S|^6 times its terms' size, so the quintic Hermite interpolant from the exact f, f'
and f'' at the nodes errs by at most (max|rate| S)^6 / 46080 of that size (the remainder
f^(6) / 6! (u (1 - u))^3 on the unit interval, whose maximum is 1/64). REACH = 0.2 keeps it
below 1.4e-9, far under the march's own step error (1e-4 to 1e-3). The interpolation itself is
one real matrix product: the six Hermite weights at the S points within an interval are the
same for every interval and every mode.

>>> import numpy as np
>>> rate = np.array([[0.01j, -0.02]]); e0 = np.zeros((1, 2)); coef = np.array([[1.0, 2.0]])
>>> exact = (coef[:, :, None] * np.exp(e0[:, :, None] + rate[:, :, None] * np.arange(500))).sum(1).real
>>> bool(np.abs(grid_sum(coef, e0, rate, 500).T - exact).max() < 2e-9 * 3)  # the bound: REACH^6 / 46080 of the terms' size, 3
True
"""
from __future__ import annotations

import numpy as np

# max |rate| S: the interval between exact nodes, as a phase (error bound REACH^6 / 46080).
REACH = 0.2


def hermite_weights(points: int) -> np.ndarray:
    """The quintic Hermite weights at u = i / points (i < points) for the data (f0, f0', f0'',
    f1, f1', f1'') of an interval of unit length: (6, points)."""
    u = np.arange(points) / points
    u3, u4, u5 = u**3, u**4, u**5
    return np.array([1 - 10 * u3 + 15 * u4 - 6 * u5,
                     u - 6 * u3 + 8 * u4 - 3 * u5,
                     0.5 * u**2 - 1.5 * u3 + 1.5 * u4 - 0.5 * u5,
                     10 * u3 - 15 * u4 + 6 * u5,
                     -4 * u3 + 7 * u4 - 3 * u5,
                     0.5 * u3 - u4 + 0.5 * u5])


def grid_sum(coef: np.ndarray, e0: np.ndarray, rate: np.ndarray, count: int) -> np.ndarray:
    """Re sum_m coef exp(e0 + rate j) for j < count: (..., count, N), the grid point first (a
    march reads one point's N values at a time); e0 and rate are (N, m), coef (..., N, m):
    several coefficient sets share the exponentials. Callers keep Re(e0 + rate j) bounded over
    the grid (the segments' anchored terms do)."""
    shape = coef.shape[:-2]
    N = coef.shape[-2]
    if count == 0:
        return np.zeros(shape + (0, N))
    largest = float(np.abs(rate).max())
    span = int(max(1, min(count, REACH / largest))) if largest > 0 else count
    if span < 4:  # too few points between nodes to gain: every point exactly
        j = np.arange(count)
        return np.moveaxis((coef[..., None] * np.exp(e0[:, :, None] + rate[:, :, None] * j)).sum(-2).real, -1, -2)
    intervals = -(-count // span)
    # exp(rate S) to the i-th power by repeated products (a complex exponential costs 30 ns, a
    # product 2; the rounding grows as i eps, 1e-14 over the hundred nodes of a block)
    powers = np.empty(rate.shape + (intervals + 1,), complex)
    powers[:, :, 0] = np.exp(e0)
    powers[:, :, 1:] = np.exp(rate * span)[:, :, None]
    terms = coef[..., None] * np.cumprod(powers, axis=2)  # (..., N, m, nodes)
    scaled = rate[:, :, None] * span  # d/du on an interval of unit length
    data = np.stack([terms.sum(-2).real, (terms * scaled).sum(-2).real, (terms * scaled**2).sum(-2).real], -1)
    # (..., N, intervals, 6): each interval's (f0, f0', f0'', f1, f1', f1'')
    ends = np.concatenate([data[..., :-1, :], data[..., 1:, :]], axis=-1)
    # (span, 6) @ (..., intervals, 6, N) -> (..., intervals, span, N): the points in grid order
    values = hermite_weights(span).T @ np.moveaxis(ends, -3, -1)
    return values.reshape(shape + (-1, N))[..., :count, :]
