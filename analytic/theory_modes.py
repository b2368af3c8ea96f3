"""Section 3.1's global modes for Rayleigh and Timoshenko beams: any segments and supports.

* Counting: Wittrick-Williams, J = sum_m J0_m + s{K}, with each segment's exact dynamic
  stiffness and J0 from :mod:`analytic.theory_segments`. The count includes the Timoshenko
  shear branch, so mode n is the n-th frequency of both branches merged.
* Refinement: bisection on J alone (no determinant), batched over all modes, down to
  BISECTION_TOL relative in the excess t = mu omega^2 - k_min. Every mode is bracketed
  between counts n - 1 and n, so none is missed or repeated.
* Upper brackets: mode n of the Euler-Bernoulli beam (clamped ends, stiffest k) bounds it
  from above, since rotary inertia and shear only lower the Rayleigh quotient (min-max).
* Shapes: each segment's field is sum_m c_m v_m exp(rho_m (xi - a_m)) with (rho_m, v_m) the
  eigenpairs of the segment's scaled state matrix A l (state (w, l theta, l^2 M / EI,
  l^3 V / EI)) and a_m the end towards which term m grows; the null vector of the
  boundary and state-continuity matrix gives the c_m. The modal mass is
  int (mu w^2 + J theta^2) dx, in closed form; a mode's branch is "shear" where its
  sections turn against the slope (int theta w' dx <= 0), "bending" where they follow it.

>>> from cases import from_dict
>>> from analytic import pinned
>>> d = {"beam": {"E": 34e9, "I": 6.3e-3, "mu": 2100.0, "theory": "timoshenko", "A": 0.84, "G": 14.17e9,
...               "shear_coefficient": 0.8333}, "foundation": [{"length": 30.0, "k": 50e6}],
...      "supports": {"left": "pinned", "right": "pinned"}}
>>> case = from_dict(d)
>>> t = excesses(case, 20)
>>> exact = pinned.modes(case.beam, 50e6, 30.0, 20).omega
>>> bool(np.allclose(np.sqrt(Beam(case).omega2(t)), exact, rtol=1e-12))
True
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from cases import Case, CaseError

from . import assembly, modal, theory_segments

BISECTION_TOL = 1e-14
_BC_ROWS = theory_segments.BC_ROWS
BRACKET_ABOVE, BRACKET_SLACK = 1.382, 1e-9  # as analytic.global_modes (clamped-clamped on k_max)


class Beam:
    """The multi-segment beam of a Rayleigh or Timoshenko case."""

    def __init__(self, case: Case):
        if case.graded:
            raise CaseError(f"global-modes: a graded segment needs its staircase first, case {case.name!r}")
        b = case.beam
        self.EI, self.S, self.J, self.mu = b.EI, b.shear_stiffness, b.rotary_inertia, b.mu
        self.ks = [s.k for s in case.foundation]
        self.ls = [s.length for s in case.foundation]
        self.kmin = min(self.ks)
        self.supports = (case.supports.left, case.supports.right)
        self.lref = min(self.ls)
        self.length = case.length

    def omega2(self, t):
        return (np.asarray(t, float) + self.kmin) / self.mu

    def stiffness(self, t) -> tuple[np.ndarray, np.ndarray]:
        """Reduced global dynamic stiffness (B, n, n) on (w, l_ref theta) and sum J0 (B,)."""
        omega2 = np.atleast_1d(self.omega2(t))
        B, S = omega2.size, len(self.ks)
        K = np.zeros((B, 2 * (S + 1), 2 * (S + 1)))
        J0 = np.zeros(B, int)
        for i, (k, l) in enumerate(zip(self.ks, self.ls)):
            Ki, Ji = theory_segments.stiffness(self.EI, self.S, self.J, k, self.mu, l, omega2)
            r = np.array([1.0, l / self.lref, 1.0, l / self.lref])
            K[:, 2 * i:2 * i + 4, 2 * i:2 * i + 4] += Ki * np.outer(r, r) * (self.lref / l) ** 3
            J0 += Ji
        keep = assembly.free_dofs(S + 1, self.supports)
        return K[:, keep][:, :, keep], J0

    def count(self, t) -> np.ndarray:
        """Wittrick-Williams: the modes below each excess t (the stiffness's inertia as
        :func:`analytic.assembly.count_below` takes it: banded LDL^T on a staircase)."""
        K, J0 = self.stiffness(t)
        if len(self.ks) >= assembly.BANDED_SEGMENTS:
            return J0 + assembly.negative_pivots(assembly.upper_band(K, assembly.STIFFNESS_BAND))
        return J0 + ((np.linalg.eigvalsh(K) < 0).sum(axis=1) if K.shape[1] else 0)


def excesses(case: Case, modes: int) -> np.ndarray:
    """t_n = mu omega_n^2 - k_min for n = 1..modes, both Timoshenko branches merged."""
    if modes < 1:
        raise CaseError(f"global-modes: number of modes must be >= 1, got {modes!r}")
    beam = Beam(case)
    n = np.arange(1, modes + 1)
    EI, L = beam.EI, beam.length
    lo = np.full(modes, -beam.kmin, float)  # omega = 0: no mode below
    hi = (EI * ((n + BRACKET_ABOVE) * np.pi / L) ** 4 + (max(beam.ks) - beam.kmin)) * (1 + BRACKET_SLACK)
    if np.any(beam.count(hi) < n):
        raise RuntimeError("global-modes: the Euler-Bernoulli bound does not bracket the modes (a bug)")
    scale = EI * (np.pi / L) ** 4
    for _ in range(400):
        open_ = np.flatnonzero(hi - lo > BISECTION_TOL * np.maximum(np.abs(hi), 1e-3 * scale))
        if open_.size == 0:
            break
        mid = 0.5 * (lo[open_] + hi[open_])
        up = beam.count(mid) >= n[open_]
        hi[open_[up]] = mid[up]
        lo[open_[~up]] = mid[~up]
    else:
        raise RuntimeError("global-modes: bisection did not converge")
    t = 0.5 * (lo + hi)
    probes = np.concatenate([[lo[0]], 0.5 * (t[1:] + t[:-1])])
    bad = np.flatnonzero(beam.count(probes) != np.arange(modes)) + 1
    if bad.size:
        raise CaseError(f"global-modes: modes {', '.join(map(str, bad[:10]))} cannot be separated in "
                        "double precision (a multiple frequency)")
    return t


def _pure_shear(beam: Beam, t) -> np.ndarray:
    """The pinned-pinned Timoshenko beam's mode w = 0, psi = const at omega^2 = S / J exactly
    (the foundation does not feel it; every segment's characteristic roots are double zeros)."""
    if not np.isfinite(beam.S) or beam.supports != ("pinned", "pinned"):
        return np.zeros(np.size(t), bool)
    return np.abs(beam.J * beam.omega2(t) / beam.S - 1.0) <= 1e3 * BISECTION_TOL


# Two roots closer than this (relative to 1 + |rho|) make their eigenvectors nearly parallel;
# their columns are replaced by a well-conditioned basis of their invariant subspace (_near_pair).
PAIR_GAP = 1e-2
# Two roots closer than this (relative to 1 + |rho|) cannot be split into exponential terms.
PAIR_SPLIT_LIMIT = 1e-7


@dataclass
class Basis:
    """One segment's modal basis at N frequencies, on the scaled state (w, l theta, l^2 M / EI,
    l^3 V / EI) and xi = x / l: the 4 basis functions' states at xi = 0 and 1 (E0, E1:
    (N, 4, 4), columns), and their expansion in exponential terms: term k is
    amp[:, :, k] exp(rho_k (xi - anchor_k)) with coefficient (to_terms @ z)_k for basis
    coefficients z."""

    rho: np.ndarray  # (N, 4) complex
    anchor: np.ndarray  # (N, 4) in {0, 1}
    amp: np.ndarray  # (N, 4, 4) complex: state vector of each term (columns)
    to_terms: np.ndarray  # (N, 4, 4) complex
    E0: np.ndarray
    E1: np.ndarray


def _bases(beam: Beam, t) -> list[Basis]:
    """Per segment: the eigenvector basis, anchored, with near-coincident root pairs fixed."""
    omega2 = beam.omega2(t)
    out = []
    for k, l in zip(beam.ks, beam.ls):
        A = theory_segments.state_matrix(beam.EI, beam.S, beam.J, k, beam.mu, omega2, l)
        rho, v = np.linalg.eig(A)
        a = (rho.real > 0).astype(float)
        N = rho.shape[0]
        to_terms = np.broadcast_to(np.eye(4, dtype=complex), (N, 4, 4)).copy()
        E0 = v * np.exp(-rho * a)[:, None, :]
        E1 = v * np.exp(rho * (1.0 - a))[:, None, :]
        basis = Basis(rho, a, v, to_terms, E0, E1)
        gaps = np.abs(rho[:, :, None] - rho[:, None, :]) / (1.0 + np.abs(rho)[:, :, None])
        gaps[:, np.arange(4), np.arange(4)] = np.inf
        for n in np.flatnonzero(gaps.min(axis=(1, 2)) < PAIR_GAP):
            _near_pair(basis, n, A[n])
        out.append(basis)
    return out


def _near_pair(basis: Basis, n: int, A: np.ndarray) -> None:
    """Replace the two closest roots' columns of mode n by U expm(R (xi - a)) e_1, e_2, with U an
    orthonormal basis of their invariant subspace (ordered Schur form) and R = U^H A U; a is
    the end the pair grows towards. The terms follow from R = W diag(rho) W^-1."""
    rho = basis.rho[n]
    gaps = np.where(np.eye(4, dtype=bool), np.inf, np.abs(rho[:, None] - rho[None, :]))
    i, j = np.unravel_index(np.argmin(gaps), gaps.shape)
    if gaps[i, j] <= PAIR_SPLIT_LIMIT * (1.0 + abs(rho[i])):
        raise CaseError(f"global-modes: a mode sits where two characteristic roots coincide "
                        f"({rho[i]:.6g}, {rho[j]:.6g}); its shape is not a sum of exponentials (perturb k, or use fem)")
    centre = 0.5 * (rho[i] + rho[j])
    radius = 0.5 * gaps[i, j] * (1 + 1e-6) + 1e-14 * (1 + abs(centre))
    T, Z, sdim = scipy.linalg.schur(A.astype(complex), output="complex",
                                    sort=lambda z: abs(z - centre) <= radius * 1.5)
    if sdim != 2:
        raise CaseError("global-modes: could not isolate a pair of near-coincident characteristic roots")
    U = Z[:, :2]
    R = T[:2, :2]
    anchor = 1.0 if centre.real > 0 else 0.0
    lam, W = np.linalg.eig(R)
    cols = [i, j]
    basis.E0[n][:, cols] = U @ scipy.linalg.expm(-R * anchor)
    basis.E1[n][:, cols] = U @ scipy.linalg.expm(R * (1.0 - anchor))
    basis.rho[n, cols] = lam
    basis.anchor[n, cols] = anchor
    basis.amp[n][:, cols] = U @ W
    basis.to_terms[n][np.ix_(cols, cols)] = np.linalg.inv(W)


def _physical(l, EI):
    """Factors taking the scaled state (w, l theta, l^2 M / EI, l^3 V / EI) to (w, theta, M, V)."""
    return np.array([1.0, 1.0 / l, EI / l**2, EI / l**3])


def continuity(beam: Beam, t, bases=None) -> np.ndarray:
    """Support conditions and continuity of (w, theta, M, V) at every interface: (N, 4S, 4S)
    complex, columns each segment's basis functions, rows scaled to unit max."""
    bases = bases or _bases(beam, t)
    N, S = np.atleast_1d(t).size, len(beam.ls)
    ends = []
    for b, l in zip(bases, beam.ls):
        f = _physical(l, beam.EI)[None, :, None]
        ends.append((f * b.E0, f * b.E1))
    M = np.zeros((N, 4 * S, 4 * S), complex)
    row = 0
    for d in _BC_ROWS[beam.supports[0]]:
        M[:, row, 0:4] = ends[0][0][:, d, :]
        row += 1
    for i in range(S - 1):
        for d in range(4):
            M[:, row, 4 * i:4 * i + 4] = ends[i][1][:, d, :]
            M[:, row, 4 * i + 4:4 * i + 8] = -ends[i + 1][0][:, d, :]
            row += 1
    for d in _BC_ROWS[beam.supports[1]]:
        M[:, row, 4 * S - 4:] = ends[-1][1][:, d, :]
        row += 1
    return M / np.abs(M).max(axis=2, keepdims=True)


def shapes(case: Case, t) -> tuple[modal.ModeSet, np.ndarray, np.ndarray]:
    """Unit-modal-mass shapes at the excesses t (modal damping zero), the share of each mode's
    modal mass in translation (mu int w^2), and each mode's branch."""
    beam = Beam(case)
    t = np.atleast_1d(np.asarray(t, float))
    pure = _pure_shear(beam, t)
    if pure.any():  # w = 0 there: no terms, all of the modal mass in rotation
        ms, share, branch = shapes(case, t[~pure]) if (~pure).any() else (None, np.zeros(0), np.zeros(0, str))
        full = [modal.SegmentTerms(x0, x1, np.zeros((t.size, 4), complex), np.zeros((t.size, 4), complex),
                                   np.zeros((t.size, 4))) for x0, x1 in zip(case.edges[:-1], case.edges[1:])]
        if ms is not None:
            for f, part in zip(full, ms.segments):
                f.c[~pure], f.rho[~pure], f.anchor[~pure] = part.c, part.rho, part.anchor
        out_share, out_branch = np.zeros(t.size), np.full(t.size, "shear", dtype=object)
        out_share[~pure], out_branch[~pure] = share, branch
        return modal.ModeSet(beam.omega2(t), np.zeros(t.size), full), out_share, out_branch.astype(str)
    N = t.size
    bases = _bases(beam, t)
    _, _, vt = np.linalg.svd(continuity(beam, t, bases))
    coef = np.conj(vt[:, -1, :]).reshape(N, len(beam.ls), 4)
    w_terms, theta_terms = [], []
    edges = case.edges
    for i, (b, l) in enumerate(zip(bases, beam.ls)):
        c = np.einsum("nij,nj->ni", b.to_terms, coef[:, i, :])
        w_terms.append(modal.SegmentTerms(edges[i], edges[i + 1], c * b.amp[:, 0, :], b.rho / l, b.anchor * l))
        theta_terms.append(modal.SegmentTerms(edges[i], edges[i + 1], c * b.amp[:, 1, :] / l, b.rho / l,
                                              b.anchor * l))
    translational = beam.mu * sum(modal.square_integral(s) for s in w_terms)
    rotary = beam.J * sum(modal.square_integral(s) for s in theta_terms)
    norm = np.sqrt(translational + rotary)
    if np.any(~np.isfinite(norm) | (norm == 0)):
        raise CaseError("global-modes: a mode shape is not finite")
    slope_terms = [modal.SegmentTerms(s.x0, s.x1, s.c * s.rho, s.rho, s.anchor) for s in w_terms]
    turning = sum(modal.product_integral(th, sl) for th, sl in zip(theta_terms, slope_terms))
    for s in w_terms:
        s.c[...] = s.c / norm[:, None]
    branch = np.where(turning > 0, "bending", "shear")
    return (modal.ModeSet(beam.omega2(t), np.zeros(N), w_terms), translational / norm**2, branch)
