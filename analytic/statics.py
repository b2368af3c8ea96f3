"""Exact static deflection of the multi-segment beam on its foundation under a point force.

On the segment holding the force the deflection is the infinite-beam Green's
function of that segment's k (Hetényi's; |r|^3 / (12 EI) where k = 0) plus a
homogeneous solution; elsewhere it is homogeneous. The static stiffness
(omega = 0 in :mod:`analytic.assembly`, factorised once for every load position)
with the Green's function's equivalent nodal forces gives the node
displacements, and every piece follows from its exact basis. Used for the
quasi-static (mode-acceleration) correction of the modal series and as the
v -> 0 reference.

>>> from cases import load
>>> import numpy as np
>>> case = load("homogeneous_pinned")
>>> w = green(case, np.array([100.0]), np.array([100.0]))[0, 0]   # unit force at midspan
>>> beta = (20e6 / (4 * case.beam.EI)) ** 0.25
>>> round(float(w / (beta / (2 * 20e6))), 9)     # long beam: Hetenyi's P beta / (2k)
1.0
"""
from __future__ import annotations

import numpy as np
import scipy.linalg

from cases import Case, CaseError

from . import assembly, segments, theory_statics, uniform_grid


def infinite_green(EI: float, k: float, r, derivative=0, side=None):
    """d^n/dr^n of the static deflection at distance r from a unit force on an infinite beam;
    ``derivative`` a tuple gives a list, one array per order, sharing the exponentials.

    ``side`` (+-1) picks the one-sided limit at r = 0 for odd derivatives.
    """
    orders = (derivative,) if np.isscalar(derivative) else tuple(derivative)
    r = np.asarray(r, float)
    s = np.sign(r) if side is None else np.where(r == 0, side, np.sign(r))
    a = np.abs(r)
    if k == 0.0:
        table = [lambda: a**3 / (12 * EI), lambda: s * a * a / (4 * EI), lambda: a / (2 * EI), lambda: s / (2 * EI)]
    else:
        b = (k / (4 * EI)) ** 0.25
        e = np.exp(-b * a)
        c, sn = np.cos(b * a), np.sin(b * a)
        table = [lambda: b / (2 * k) * e * (c + sn), lambda: -s * b * b / k * e * sn,
                 lambda: -(b**3) / k * e * (c - sn), lambda: s * 2 * b**4 / k * e * c]
    out = [table[n]() for n in orders]
    return out[0] if np.isscalar(derivative) else out


def green(case: Case, x_load, x, derivative: int = 0) -> np.ndarray:
    """Deflection (len(x_load), len(x)) at x (from the left end) under a unit downward force
    at each x_load, or its ``derivative``-th derivative in x (Euler-Bernoulli and Rayleigh:
    rotary inertia does not act statically).

    Parameters
    ----------
    case : cases.Case
        The beam, its foundation (k = 0 segments included) and supports.
    x_load : array_like
        Force positions, m from the left end.
    x : array_like
        Points, m from the left end.
    derivative : int
        0 for G, n for d^n G / dx^n.

    Returns
    -------
    ndarray, shape (len(x_load), len(x))
        m/N (per m^n for a derivative).

    Raises
    ------
    cases.CaseError
        A Timoshenko beam's derivatives (its shear strain enters them).
    """
    x_load = np.atleast_1d(np.asarray(x_load, float))
    x = np.atleast_1d(np.asarray(x, float))
    if case.beam.theory == "timoshenko":
        if derivative:
            raise CaseError("statics: the derivatives of a Timoshenko beam's static field are not available "
                            "(its shear strain enters them); use fem")
        return theory_statics.green(case, x_load, x)
    p, seg, dg, u, lref = _node_solution(case, x_load)
    return _evaluate(case, p, seg, dg, u, lref, x_load, x, (derivative,))[0]


def green_along_load(case: Case, x_load, x, derivatives) -> list[np.ndarray]:
    """d^n G(x, s) / ds^n at s = x_load for each n of ``derivatives``: the static deflection's
    derivatives with respect to the force's position, (len(x_load), len(x)) each. By Maxwell's
    reciprocity G(x, s) = G(s, x), so they are the x-derivatives of the fields of unit forces
    standing at the points x, read at the force positions: what a moving force's quasi-static
    field gains per metre of travel (Euler-Bernoulli and Rayleigh beams)."""
    if case.beam.theory == "timoshenko":
        green(case, x[:1], x_load[:1], 1)  # its refusal
    x, x_load = np.atleast_1d(np.asarray(x, float)), np.atleast_1d(np.asarray(x_load, float))
    p, seg, dg, u, lref = _node_solution(case, x)
    return [g.T for g in _evaluate(case, p, seg, dg, u, lref, x, x_load, tuple(derivatives))]


def _node_solution(case: Case, x_load):
    """The exact static stiffness's solution for each load: the segments' exponents p, the
    segment holding each load, its Green's function's end DOFs dg and the node displacements u
    (in l_ref units: lref)."""
    ks = [s.k for s in case.foundation]
    sup = (case.supports.left, case.supports.right)
    if max(ks) == 0.0 and "clamped" not in sup and sup != ("pinned", "pinned"):
        raise CaseError(f"statics: a {sup[0]}-{sup[1]} beam without foundation has no static solution")
    ls = np.diff(np.asarray(case.edges))
    lref = float(ls.min())
    K, _, p = assembly.assemble(case.beam.EI, ks, ls, np.array([-min(ks)]), sup, lref)
    keep = assembly.free_dofs(len(ks) + 1, sup)
    seg = case.segments_at(x_load)
    dg, Fg = _particular_ends(case, x_load, seg)
    f = _nodal_forces(case, p, seg, dg, Fg, lref)
    u = np.zeros_like(f)
    if keep.size:
        u[:, keep] = scipy.linalg.solve(K[0], f[:, keep].T, assume_a="sym").T
    return p, seg, dg, u, lref


# Load positions per call when a theory's solver gives only whole matrices (green_at_load).
GREEN_BLOCK = 256


def green_at_load(case: Case, x_load) -> np.ndarray:
    """G(x, x): the static deflection under a unit force at each x, at the force itself (the
    diagonal of :func:`green`, without the matrix: one basis evaluation per load)."""
    return green_pairs(case, x_load, x_load)


def green_pairs(case: Case, x_load, x) -> np.ndarray:
    """G(x_i, x_load_i): the deflection at x[i] under a unit force at x_load[i], pair by pair
    (the diagonal of :func:`green`, without the matrix: one basis evaluation per pair).

    >>> from cases import load
    >>> case = load("case_study_2")
    >>> xl, x = np.array([90.0, 101.0]), np.array([95.0, 99.0])
    >>> bool(np.allclose(green_pairs(case, xl, x), np.diagonal(green(case, xl, x)), rtol=1e-12, atol=0))
    True
    """
    x_load = np.atleast_1d(np.asarray(x_load, float))
    x = np.broadcast_to(np.asarray(x, float), x_load.shape)
    if case.beam.theory == "timoshenko":
        out = np.empty(x_load.size)
        for lo in range(0, x_load.size, GREEN_BLOCK):
            out[lo:lo + GREEN_BLOCK] = np.diagonal(theory_statics.green(case, x_load[lo:lo + GREEN_BLOCK],
                                                                        x[lo:lo + GREEN_BLOCK]))
        return out
    p, seg, dg, u, lref = _node_solution(case, x_load)
    EI, edges = case.beam.EI, np.asarray(case.edges)
    xseg = case.segments_at(x)
    out = np.zeros(x_load.size)
    for i, s in enumerate(case.foundation):
        rows = np.flatnonzero(xseg == i)
        if rows.size == 0:
            continue
        l = edges[i + 1] - edges[i]
        same = seg[rows] == i  # the force on this segment too: its infinite-beam part
        coef = _homogeneous_coefficients(i, l, p, seg, dg, u, lref, rows)  # (B, 4)
        vals = segments.basis(p[:, i], np.clip((x[rows] - edges[i]) / l, 0.0, 1.0))[0]  # (4, B)
        out[rows] = np.einsum("bi,ib->b", coef, vals) + \
            np.where(same, infinite_green(EI, s.k, x[rows] - x_load[rows]), 0.0)
    return out


def _particular_ends(case: Case, x_load, seg):
    """The infinite-beam Green's function's end DOFs (w, l w') and end forces on the segment
    holding each load: (B, 4) each."""
    EI, edges = case.beam.EI, np.asarray(case.edges)
    a = x_load - edges[seg]
    dg = np.zeros((x_load.size, 4))
    Fg = np.zeros((x_load.size, 4))
    for i, s in enumerate(case.foundation):
        sel = seg == i
        if not sel.any():
            continue
        l = edges[i + 1] - edges[i]
        r0, r1 = -a[sel], l - a[sel]
        # a force on an end node: the shear limit from outside, so the segment carries it
        g = [(infinite_green(EI, s.k, r0, d, -1.0), infinite_green(EI, s.k, r1, d, 1.0)) for d in range(4)]
        dg[sel] = np.stack([g[0][0], l * g[1][0], g[0][1], l * g[1][1]], axis=1)
        Fg[sel] = EI * np.stack([g[3][0], -g[2][0], -g[3][1], g[2][1]], axis=1)
    return dg, Fg


def _nodal_forces(case: Case, p, seg, dg, Fg, lref):
    """Equivalent nodal forces K_i d_g - F_g, as (F, M / l), then on the assembly's
    (w, l_ref w') conjugates (F, M / l_ref) in its l_ref^3 / EI units: (B, 2 (S + 1))."""
    EI, ls = case.beam.EI, np.diff(np.asarray(case.edges))
    f = np.zeros((seg.size, 2 * (len(ls) + 1)))
    for i, l in enumerate(ls):
        sel = np.flatnonzero(seg == i)
        if sel.size == 0:
            continue
        Ki = segments.stiffness(p[:, i])[0]  # EI / l^3 units on (w, l w')
        fi = (EI / l**3) * dg[sel] @ Ki - Fg[sel] * np.array([1.0, 1.0 / l, 1.0, 1.0 / l])
        f[sel, 2 * i:2 * i + 4] += fi * np.array([1.0, l / lref, 1.0, l / lref]) * (lref**3 / EI)
    return f


def _homogeneous_coefficients(i: int, l: float, p, seg, dg, u, lref, rows=slice(None)) -> np.ndarray:
    """Segment i's homogeneous part in its exact basis, (B, 4), for each load (of ``rows``):
    the node displacements u of its ends, less the infinite-beam Green's function's end DOFs
    dg where the load is on the segment itself."""
    d = u[rows, 2 * i:2 * i + 4] * np.array([1.0, l / lref, 1.0, l / lref])
    d = d - np.where((seg[rows] == i)[:, None], dg[rows], 0.0)
    D, _ = segments.end_matrices(p[:, i])
    return np.linalg.solve(D[0], d.T).T


def _evaluate(case: Case, p, seg, dg, u, lref, x_load, x, derivatives=(0,)) -> list[np.ndarray]:
    """w's x-derivatives of the orders ``derivatives`` (0: w itself) at x from the node
    displacements u, one (len(x_load), len(x)) array each: each segment's homogeneous part in
    its exact basis, plus the infinite-beam Green's function on the segment holding the load."""
    EI, edges = case.beam.EI, np.asarray(case.edges)
    out = [np.zeros((x_load.size, x.size)) for _ in derivatives]
    xseg = case.segments_at(x)
    for i, s in enumerate(case.foundation):
        cols = _as_slice(np.flatnonzero(xseg == i))
        if cols is None:
            continue
        l = edges[i + 1] - edges[i]
        coef = _homogeneous_coefficients(i, l, p, seg, dg, u, lref)  # (B, 4)
        xi = np.clip((x[cols] - edges[i]) / l, 0.0, 1.0)
        for field, n in zip(out, derivatives):
            # the basis is in the local coordinate x / l: each x-derivative brings 1 / l
            field[:, cols] = coef @ (segments.basis(p[:, i], xi, n)[0] / l**n)
        rows = _as_slice(np.flatnonzero(seg == i))
        if rows is not None:
            near = _near_block(EI, s.k, x[cols], x_load[rows], derivatives)
            block = (rows, cols) if isinstance(rows, slice) and isinstance(cols, slice) else \
                np.ix_(np.arange(x_load.size)[rows], np.arange(x.size)[cols])
            for field, part in zip(out, near):
                field[block] += part
    return out


# Fewest loads and points of a block worth a table of their differences (below: every one).
LATTICE_POINTS = 16
# Relative distance from an integer within which a ratio of two spacings is one: the grids'
# own uniformity tolerance (analytic.uniform_grid.spacing).
LATTICE_TOLERANCE = uniform_grid.UNIFORM_SPACING


def _near_block(EI: float, k: float, x, s, derivatives) -> list[np.ndarray]:
    """infinite_green(EI, k, x[None, :] - s[:, None], derivatives): (len(s), len(x)) each.

    Where the loads s and the points x are uniform grids whose spacings are integer multiples
    of one u (an envelope's: load steps of 0.025 m, points 0.1 m apart), x_i - s_j =
    (x_0 - s_0) + (q_x i - q_s j) u takes about q_x X + q_s U distinct values, not U X: the
    Green's function is evaluated on that lattice once and the block is a strided view of it
    (block[j, i] = table[q_x i - q_s j - m_min]). A difference that is zero one way may round
    to 1e-17 m the other, so the lattice serves the derivatives up to the second, which are
    continuous at r = 0 (the third jumps by the force)."""
    lattice = _difference_lattice(x, s) if max(derivatives) <= 2 else None
    if lattice is None:
        return infinite_green(EI, k, x[None, :] - s[:, None], derivatives)
    r, offset, qx, qs = lattice
    out = []
    for table in infinite_green(EI, k, r, derivatives):
        item = table.itemsize
        out.append(np.lib.stride_tricks.as_strided(table[offset:], shape=(s.size, x.size),
                                                   strides=(-qs * item, qx * item), writeable=False))
    return out


def _difference_lattice(x, s):
    """(r, offset, q_x, q_s) for _near_block, or None: r the lattice of x_i - s_j, offset the
    index of x_0 - s_0 in it, q_x and q_s the grids' spacings in units of the lattice's."""
    if x.size < LATTICE_POINTS or s.size < LATTICE_POINTS:
        return None
    dx, ds = uniform_grid.spacing(x), uniform_grid.spacing(s)
    if dx is None or ds is None:
        return None
    ratio = dx / ds
    if abs(ratio) >= 1.0 and abs(ratio - round(ratio)) <= LATTICE_TOLERANCE * abs(ratio):
        unit, qx, qs = ds, int(round(ratio)), 1
    elif abs(ratio) < 1.0 and abs(1.0 / ratio - round(1.0 / ratio)) <= LATTICE_TOLERANCE / abs(ratio):
        unit, qx, qs = dx, 1, int(round(1.0 / ratio))
    else:
        return None
    corners = [qx * i - qs * j for i in (0, x.size - 1) for j in (0, s.size - 1)]
    m_min, m_max = min(corners), max(corners)
    if m_max - m_min + 1 > x.size * s.size // 4:
        return None
    r = (x[0] - s[0]) + unit * np.arange(m_min, m_max + 1)
    return r, -m_min, qx, qs


def loaded(case: Case, x_load, weights, x) -> np.ndarray:
    """sum_u weights[t, u] G(x, x_load[u]): the static deflection at x (from the left end) of T
    sets of forces at the positions x_load, weights (T, U) dense or sparse: (T, len(x)), without
    the (U, len(x)) matrix of G (Euler-Bernoulli and Rayleigh beams; Timoshenko by blocks of G).

    G is, on each segment, a homogeneous part coef(s) @ basis(x) (:func:`_evaluate`), which
    sums as its coefficients, (weights @ coef) @ basis, plus the infinite-beam Green's function
    g(x - s) of the segment holding the force, summed by :func:`_near_sum` in one sweep over
    the sorted forces and points: O(U + X) per set, not O(U X).

    Parameters
    ----------
    case : cases.Case
        The beam, foundation and supports.
    x_load : array_like, shape (U,)
        Force positions, m from the left end.
    weights : array_like or sparse matrix, shape (T, U)
        N: each set's force at each position.
    x : array_like, shape (X,)
        Points, m from the left end.

    Returns
    -------
    ndarray, shape (T, X)
        m, downward positive.

    Examples
    --------
    >>> from cases import load
    >>> case = load("case_study_2")
    >>> xl, x, W = np.array([60.0, 99.5, 100.0, 130.0]), np.linspace(0.0, 200.0, 9), np.array([[1.0, 2.0, 0.5, 3.0]])
    >>> ref = W @ green(case, xl, x)
    >>> bool(np.abs(loaded(case, xl, W, x) - ref).max() <= 1e-12 * np.abs(ref).max())
    True
    """
    x_load = np.atleast_1d(np.asarray(x_load, float))
    x = np.atleast_1d(np.asarray(x, float))
    dense = weights.toarray() if hasattr(weights, "toarray") else np.asarray(weights, float)
    if case.beam.theory == "timoshenko":
        out = np.zeros((dense.shape[0], x.size))
        for lo in range(0, x_load.size, GREEN_BLOCK):
            out += dense[:, lo:lo + GREEN_BLOCK] @ theory_statics.green(case, x_load[lo:lo + GREEN_BLOCK], x)
        return out
    p, seg, dg, u, lref = _node_solution(case, x_load)
    EI, edges = case.beam.EI, np.asarray(case.edges)
    out = np.zeros((dense.shape[0], x.size))
    xseg = case.segments_at(x)
    for i, s in enumerate(case.foundation):
        cols = np.flatnonzero(xseg == i)
        if cols.size == 0:
            continue
        l = edges[i + 1] - edges[i]
        coef = _homogeneous_coefficients(i, l, p, seg, dg, u, lref)  # (U, 4)
        xi = np.clip((x[cols] - edges[i]) / l, 0.0, 1.0)
        out[:, cols] = (dense @ coef) @ segments.basis(p[:, i], xi)[0]
        own = np.flatnonzero(seg == i)
        if own.size:
            out[:, cols] += _near_sum(EI, s.k, x_load[own] - edges[i], dense[:, own], x[cols] - edges[i])
    return out


# The sweep of _near_sum restarts its running sum every NEAR_SPAN / beta metres of forces: the
# growing factors e^(beta (s - s0)) of a stretch stay below e^NEAR_SPAN (no overflow; the
# running sum's rounding stays relative to its largest terms, which dominate the result).
NEAR_SPAN = 30.0


def _near_sum(EI: float, k: float, s, W, x) -> np.ndarray:
    """sum_u W[:, u] g(x - s_u), g the infinite-beam Green's function (:func:`infinite_green`),
    for forces at s and points x (local coordinates of one segment): (T, len(x)).

    k > 0: g(r) = b / (2k) Re((1 - i) e^(-beta |r|)), beta = (1 - i) b. Split at each point
    into the forces on its left (s <= x) and on its right: the left sum at x is
    C_n e^(-beta (x - s_n)), C_n = sum_(m <= n) W_m e^(-beta (s_n - s_m)) the running sum at the
    last force s_n <= x, made by cumulative sums anchored every NEAR_SPAN / b metres; the right
    sum is the left sum of the mirrored problem. k = 0: g = |r|^3 / (12 EI), and the sums of
    W s^p (p <= 3) on each side give it by the binomial expansion of (x - s)^3.
    """
    order = np.argsort(s, kind="stable")
    s, W = s[order], W[:, order]
    if k == 0.0:
        moments = np.stack([W * s**p for p in range(4)])  # (4, T, U)
        prefix = np.concatenate([np.zeros(moments.shape[:2] + (1,)), np.cumsum(moments, axis=2)], axis=2)
        n = np.searchsorted(s, x, side="right")  # forces at s <= x: the first n
        left, right = prefix[:, :, n], prefix[:, :, -1:] - prefix[:, :, n]
        binom = (1.0, -3.0, 3.0, -1.0)  # (x - s)^3 = x^3 - 3 x^2 s + 3 x s^2 - s^3
        total = sum(c * x ** (3 - p) * (left[p] - right[p]) for p, c in enumerate(binom))
        return total / (12.0 * EI)
    b = (k / (4.0 * EI)) ** 0.25
    beta = (1.0 - 1.0j) * b
    z = _left_sweep(beta, b, s, W, x) + _left_sweep(beta, b, -s[::-1], W[:, ::-1], -x, strict=True)
    return b / (2.0 * k) * ((1.0 - 1.0j) * z).real


def _left_sweep(beta: complex, b: float, s, W, x, strict: bool = False) -> np.ndarray:
    """sum over s_u <= x (< x if ``strict``) of W[:, u] e^(-beta (x - s_u)), s ascending."""
    C = np.zeros(W.shape, complex)
    carry, last = np.zeros(W.shape[0], complex), None
    stretch = np.floor(b * (s - s[0]) / NEAR_SPAN).astype(int) if s.size else np.zeros(0, int)
    for g in np.unique(stretch):
        sel = np.flatnonzero(stretch == g)
        s0 = s[sel[0]]
        if last is not None:
            carry = carry * np.exp(-beta * (s0 - last))
        grow = np.exp(beta * (s[sel] - s0))  # |.| <= e^NEAR_SPAN
        C[:, sel] = (carry[:, None] + np.cumsum(W[:, sel] * grow, axis=1)) / grow
        carry, last = C[:, sel[-1]], s[sel[-1]]
    n = np.searchsorted(s, x, side="left" if strict else "right") - 1  # the last force on the left
    out = np.zeros((W.shape[0], x.size), complex)
    has = n >= 0
    out[:, has] = C[:, n[has]] * np.exp(-beta * (x[has] - s[n[has]]))
    return out


def _as_slice(index: np.ndarray):
    """A run of consecutive indices as a slice (a view, added to in place), any other set as
    itself, none as None."""
    if index.size == 0:
        return None
    if index[-1] - index[0] + 1 == index.size:
        return slice(int(index[0]), int(index[-1]) + 1)
    return index
