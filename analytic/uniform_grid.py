"""Sums of exponentials on a uniform grid: exactly by factoring (:func:`factored_exponentials`),
or exact at every S-th point and quintic Hermite between (:func:`grid_sum`).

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


class Scratch:
    """Work arrays reused from one call to the next (a march's blocks, which repeat the same
    sizes): a large array made fresh at every block costs more in page faults than in
    arithmetic, the kernel zeroing each page it hands back (case study 2's vehicle at 300 km/h:
    9 s of system time in 21 s). :meth:`array` gives a view of a buffer kept under its name,
    grown when a call needs more; a name's previous contents are overwritten, so one Scratch
    serves one thread, and a result that must outlive the next call is copied out.

    >>> scratch = Scratch()
    >>> a = scratch.array("terms", (2, 3)); b = scratch.array("terms", (3,))
    >>> bool(np.shares_memory(a, b))
    True
    """

    def __init__(self):
        self._buffers: dict = {}

    def array(self, name: str, shape, dtype=float) -> np.ndarray:
        size = int(np.prod(shape))
        key = (name, np.dtype(dtype))
        buffer = self._buffers.get(key)
        if buffer is None or buffer.size < size:
            buffer = self._buffers[key] = np.empty(size, dtype)
        return buffer[:size].reshape(shape)


def powers(e0: np.ndarray, rate: np.ndarray, count: int, out: np.ndarray | None = None) -> np.ndarray:
    """exp(e0 + rate i) for i < count, (m, count, N) from e0 and rate (N, m): the filled run
    doubled by products, p[n:2n] = p[:n] exp(rate n) (a complex exponential costs 30 ns, a product
    2; the rounding grows as (i + log2 i) eps, 2e-13 over a block's thousand points); into
    ``out`` if given."""
    if out is None:
        out = np.empty((rate.shape[1], count, rate.shape[0]), complex)
    out[:, 0] = np.exp(e0).T
    factor = np.exp(rate).T[:, None, :]
    filled = 1
    while filled < count:
        take = min(filled, count - filled)
        np.multiply(out[:, :take], factor, out=out[:, filled:filled + take])
        filled += take
        factor = factor * factor
    return out


def grid_sum(coef: np.ndarray, e0: np.ndarray, rate: np.ndarray, count: int, out: np.ndarray | None = None,
             scratch: Scratch | None = None) -> np.ndarray:
    """Re sum_m coef exp(e0 + rate j) for j < count: (..., count, N), the grid point first (a
    march reads one point's N values at a time); e0 and rate are (N, m), coef (..., N, m):
    several coefficient sets share the exponentials. Callers keep Re(e0 + rate j) bounded over
    the grid (the segments' anchored terms do). Into ``out`` if given, its work arrays from
    ``scratch`` (default: fresh ones)."""
    shape = coef.shape[:-2]
    N, m = coef.shape[-2], rate.shape[1]
    if out is None:
        out = np.empty(shape + (count, N))
    if count == 0:
        return out
    scratch = scratch or Scratch()
    largest = float(np.abs(rate).max())
    span = int(max(1, min(count, REACH / largest))) if largest > 0 else count
    by_term = np.swapaxes(coef, -1, -2)[..., :, None, :]  # (..., m, 1, N): the terms' sums are slab sums
    if span < 2:  # no points between nodes to gain: every point exactly
        exact = powers(e0, rate, count, scratch.array("powers", (m, count, N), complex))
        out[...] = 0.0
        for term in range(m):
            out += (by_term[..., term, :, :] * exact[term]).real
        return out
    intervals = -(-count // span)
    nodes = powers(e0, rate * span, intervals + 1, scratch.array("powers", (m, intervals + 1, N), complex))
    terms = np.multiply(by_term, nodes, out=scratch.array("terms", shape + (m, intervals + 1, N), complex))
    scaled = (rate.T * span)[:, None, :]  # d/du on an interval of unit length
    data = scratch.array("data", shape + (intervals + 1, 3, N))  # f, f', f'' at the nodes
    summed = scratch.array("summed", shape + (intervals + 1, N), complex)
    for derivative in range(3):
        if derivative:
            terms *= scaled
        data[..., derivative, :] = np.sum(terms, axis=-3, out=summed).real
    # (..., intervals, 6, N): each interval's (f0, f0', f0'', f1, f1', f1'')
    ends = scratch.array("ends", shape + (intervals, 6, N))
    ends[..., :3, :] = data[..., :-1, :, :]
    ends[..., 3:, :] = data[..., 1:, :, :]
    # (span, 6) @ (..., intervals, 6, N) -> (..., intervals, span, N): the points in grid order
    values = np.matmul(hermite_weights(span).T, ends, out=scratch.array("values", shape + (intervals, span, N)))
    out[...] = values.reshape(shape + (-1, N))[..., :count, :]
    return out


# Relative spread of a grid's spacings within which it is uniform (linspace's rounding is 1e-16).
UNIFORM_SPACING = 1e-9
# Fewest points a factored evaluation is worth: below, every exponential is cheaper.
FACTORED_POINTS = 16


def spacing(x) -> float | None:
    """The constant step of x (P,), ascending or descending (to UNIFORM_SPACING), or None: the
    mean step, whose rounding is an ulp of x's values over its length (one gap's is an ulp of
    its ends, which a lattice of thousands of steps would multiply)."""
    x = np.asarray(x, float)
    if x.size < 2:
        return None
    step = (x[-1] - x[0]) / (x.size - 1)
    if step == 0.0 or np.any(np.abs(np.diff(x) - step) > UNIFORM_SPACING * abs(step)):
        return None
    return float(step)


def is_uniform(x) -> bool:
    """Whether x (P,) ascends with one spacing (:func:`spacing`), FACTORED_POINTS or more."""
    if np.size(x) < FACTORED_POINTS:
        return False
    step = spacing(x)
    return step is not None and step > 0


def factored_exponentials(rate, anchor, x):
    """exp(rate (x_p - anchor)) on a uniform ascending grid x (P,), as near[..., c] far[..., m]
    for p = c M + m < C M, and the last points' exponentials whole: (near, far, tail) of shapes
    rate.shape + (C,), (M,) and (P - C M,).

    Exact, not interpolated: with chunks of M ~ sqrt(P) points, x_p = a_c + d_m, a_c a point of
    chunk c and d_m the same offsets in every chunk (the grid's spacing), so the exponential
    factors; K (C + M) exponentials replace K P, and the sums over terms become products.
    A term that grows along x (Re rate > 0) takes a_c at its chunk's last point and d_m <= 0,
    any other its first point and d_m >= 0: where every term has modulus <= 1 on the grid, both
    factors do too, nothing overflows, and the product loses one rounding. The offsets are the
    first chunk's; the grid's own rounding (an ulp of x) moves a phase as much in either form.
    """
    rate = np.asarray(rate)
    anchor = np.broadcast_to(np.asarray(anchor, float), rate.shape)
    P = x.size
    M = max(1, int(np.ceil(np.sqrt(P))))
    C = P // M
    grows = (rate.real > 0)[..., None]
    offsets = x[:M] - x[0]
    base = np.where(grows, x[M - 1:C * M:M], x[0:C * M:M])  # (..., C)
    near = np.exp(rate[..., None] * (base - anchor[..., None]))
    far = np.exp(rate[..., None] * np.where(grows, offsets - offsets[-1], offsets))
    tail = np.exp(rate[..., None] * (x[C * M:] - anchor[..., None]))
    return near, far, tail
