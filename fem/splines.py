"""Smooth-spline (isogeometric, C^(p-1) B-spline) beam discretisation (Cottrell et al.,
ref. [11] of the paper): the same foundation, damping and moving loads as the Hermite
model, but a spectrum without the Hermite element's optical branch.

Open uniform knot vectors per segment joined with full smoothness, so the control
points at the ends interpolate w (pinned: first control point fixed; clamped: the first
two). Matrices are scipy.sparse, half-bandwidth p.

>>> from cases import load
>>> s = system(load("homogeneous_pinned"), 1.0)
>>> s.K.shape[0] == s.space.size - 2     # pinned ends fix the two end control points
True
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.interpolate import BSpline

from cases import Case, free_dofs

from . import mesh as meshing
from .assembly import System, damping
from .mesh import Mesh


@dataclass
class SplineSpace:
    knots: np.ndarray
    degree: int
    breaks: np.ndarray  # distinct knots (element ends), from the left end

    @property
    def size(self) -> int:
        return self.knots.size - self.degree - 1

    def evaluate(self, x, derivative: int = 0) -> sp.csr_matrix:
        """Basis functions (or derivatives) at x: (len(x), size)."""
        x = np.clip(np.asarray(x, float), self.knots[0], self.knots[-1])
        return sp.csr_matrix(BSpline.design_matrix(x, self.knots, self.degree).toarray()
                             if derivative == 0 else _derivative_matrix(self, x, derivative))


def _derivative_matrix(space: SplineSpace, x, derivative):
    """(len(x), size): every basis function's derivative at once (identity coefficients)."""
    spline = BSpline(space.knots, np.eye(space.size), space.degree)
    return spline.derivative(derivative)(x)


def space(case: Case, h: float, degree: int = 3) -> SplineSpace:
    """Elements of size at most h on each segment (a break at every stiffness change)."""
    breaks, _, _ = meshing.breaks(case, h)
    knots = np.concatenate([np.full(degree, breaks[0]), breaks, np.full(degree, breaks[-1])])
    return SplineSpace(knots, degree, breaks)


def system(case: Case, h: float, degree: int = 3, gauss: int | None = None) -> System:
    """K (bending + foundation), M and C on the free control points, as a fem System."""
    sp_ = space(case, h, degree)
    g, wg = np.polynomial.legendre.leggauss(gauss or degree + 2)
    a, b = sp_.breaks[:-1], sp_.breaks[1:]
    xq = ((a + b)[:, None] / 2 + (b - a)[:, None] / 2 * g[None, :]).ravel()
    wq = ((b - a)[:, None] / 2 * wg[None, :]).ravel()
    kq = case.k_at(xq)  # a graded k is sampled where the rule needs it (exact for linear k)
    B0 = sp_.evaluate(xq)
    B2 = sp.csr_matrix(_derivative_matrix(sp_, xq, 2))
    W = sp.diags(wq)
    Kb = (B2.T @ W @ B2) * case.beam.EI
    Kf = B0.T @ sp.diags(wq * kq) @ B0
    M = (B0.T @ W @ B0) * case.beam.mu
    C = damping(case, M, Kb + Kf, lambda c: M * (c / case.beam.mu))
    n = sp_.size
    # the spline's end control points: w on the outermost, the slope set by the next one in
    free = free_dofs(n, (case.supports.left, case.supports.right), right=(n - 1, n - 2))

    def pick(A):
        return None if A is None else sp.csr_matrix(A)[free][:, free].tocsr()

    mesh = Mesh(x=sp_.breaks, h=np.diff(sp_.breaks), k=np.zeros(sp_.breaks.size - 1),
                segment=np.zeros(sp_.breaks.size - 1, int))
    observe = sp_.evaluate(sp_.breaks)[:, free].tocsr()
    slope = sp.csr_matrix(_derivative_matrix(sp_, sp_.breaks, 1))[:, free].tocsr()
    return System(mesh, pick(Kb + Kf), pick(M), pick(C), free, {"element": "spline", "degree": degree},
                  observe, slope, sp_)


class SplineLoad:
    """The moving force on the spline space: P times the p + 1 basis functions at its position."""

    def __init__(self, case: Case, sysm: System, v: float):
        self.space, self.v = sysm.space, v
        self.P, self.start, self.d = case.load.P, case.load_start, case.load.direction
        self.t_exit = abs((case.length if self.d > 0 else 0.0) - self.start) / v
        self.n_free = sysm.free.size
        self.to_free = sysm.to_free

    def table(self, times):
        times = np.asarray(times, float)
        on = (times >= 0) & (times <= self.t_exit * (1 + 1e-12))
        x = np.clip(self.start + self.d * self.v * times, self.space.knots[0], self.space.knots[-1])
        B = BSpline.design_matrix(x, self.space.knots, self.space.degree).tocsr()
        p1 = self.space.degree + 1
        # design_matrix stores exactly p + 1 entries a row: reshape instead of looping over times
        cols = B.indices.reshape(times.size, p1)
        vals = B.data.reshape(times.size, p1)
        mapped = self.to_free[cols]
        ok = (mapped >= 0) & on[:, None]
        idx = np.where(ok, mapped, self.n_free)
        val = np.where(ok, self.P * vals, 0.0)
        return idx, val
