"""Gauss-Legendre collocation for M u'' + C u' + K u = g(t): order 2s in s stages, A-stable,
without numerical damping, and with the stage systems of one banded matrix each.

The s-stage method (Butcher 1964) takes the stage velocities V_i at t_n + c_i dt, c_i the
Gauss points of [0, 1], with

    U = 1 u_n + dt A V,   V = 1 v_n + dt A a,   M a_i + C V_i + K U_i = g_i,
    u_(n+1) = u_n + dt b^T V,   v_(n+1) = v_n + dt b^T a,

(A, b the collocation weights, stacked over the stages). With a = A^-1 (V - 1 v_n) / dt and
A = T Lambda T^-1, the transformed stages Vt = T^-1 V decouple: mu_k = lambda_k dt,

    (M + mu_k C + mu_k^2 K) Vt_k = e_k (M v_n - mu_k K u_n) + mu_k (T^-1 g)_k,   e = T^-1 1,

one banded system per eigenvalue, factored once (Cholesky for a real mu_k > 0, where the
matrix is symmetric positive definite; banded LU for a complex one, whose conjugate partner's
stage is the conjugate: real data). The step's end needs only the Vt_k:

    u_(n+1) = u_n + dt (b^T T) Vt,   v_(n+1) = (1 - b^T A^-1 1) v_n + (b^T A^-1 T) Vt.

The amplification of a mode of frequency omega is the (s, s) Pade approximant of exp(i theta),
theta = omega dt, of modulus 1: its phase errs by C_s theta^(2 s + 1) per step
(:func:`cases.resolution.pade_phase_error`: the trapezoidal rule's 1/12 for s = 1, 1/720 for
s = 2, 1/100800 for s = 3), so a ringing's phase drifts by omega T C_s theta^(2 s) over a time T.

>>> import numpy as np
>>> rule = GaussLegendre.of(2)
>>> bool(np.allclose(rule.c, [0.5 - np.sqrt(3) / 6, 0.5 + np.sqrt(3) / 6]))
True
>>> theta = 0.3   # one undamped mode (M = K = 1) after one step dt = theta from (1, 0)
>>> u, v = rule.amplification(theta)
>>> bool(abs(np.arctan2(-v, u) - (theta - pade_phase_error(2) * theta**5)) < 1e-7), round(u * u + v * v, 12)
(True, 1.0)
>>> u, v = GaussLegendre.of(3).amplification(theta)   # order 6: 2e-9 off
>>> bool(abs(u - np.cos(theta)) < 1e-8 and abs(v + np.sin(theta)) < 1e-8)
True
"""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.linalg import cholesky_banded, lapack

from cases.resolution import pade_phase_error  # noqa: F401 (the docstring example uses it)

from .assembly import BAND, to_banded

# The stage counts offered: 2 (order 4) and 3 (order 6).
STAGES = (2, 3)


@dataclass(frozen=True)
class GaussLegendre:
    """The s-stage tableau (c, b, A) and its eigen-decomposition A = T Lambda T^-1, reduced to
    one eigenvalue per conjugate pair (``weight`` 2: the partner's stage is the conjugate)."""

    stages: int
    c: np.ndarray
    b: np.ndarray
    A: np.ndarray
    lam: np.ndarray  # the eigenvalues kept (real ones, and one of each complex pair)
    T: np.ndarray  # (s, kept): their columns of T
    Tinv: np.ndarray  # (kept, s): their rows of T^-1
    weight: np.ndarray  # (kept,): 1 for a real eigenvalue, 2 for a pair (sum = 2 Re)

    @classmethod
    def of(cls, stages: int) -> "GaussLegendre":
        x, w = np.polynomial.legendre.leggauss(stages)
        c, b = 0.5 * (1.0 + x), 0.5 * w
        powers = np.arange(1, stages + 1)
        # collocation: sum_j a_ij c_j^(k - 1) = c_i^k / k, k = 1 .. s
        A = (c[:, None] ** powers / powers) @ np.linalg.inv(np.vander(c, stages, increasing=True))
        lam, T = np.linalg.eig(A)
        Tinv = np.linalg.inv(T)
        keep = np.flatnonzero(lam.imag >= -1e-12 * np.abs(lam))  # real, or the upper of a pair
        weight = np.where(np.abs(lam[keep].imag) > 1e-12 * np.abs(lam[keep]), 2.0, 1.0)
        return cls(stages, c, b, A, lam[keep], T[:, keep], Tinv[keep], weight)

    @property
    def ones(self) -> np.ndarray:
        """e = T^-1 1 for the kept eigenvalues."""
        return self.Tinv.sum(axis=1)

    @property
    def end_velocity_share(self) -> float:
        """1 - b^T A^-1 1: the start velocity's share in v_(n+1) (R(infinity) = (-1)^s)."""
        return float(1.0 - self.b @ np.linalg.solve(self.A, np.ones(self.stages)))

    def amplification(self, theta: float):
        """(u, v) of the undamped unit oscillator after one step dt = theta from (1, 0): a check
        of the transformed stages against the tableau (M = K = 1)."""
        mu = self.lam * theta
        stage = self.ones * (-mu) / (1.0 + mu**2)  # Vt_k: (1 + mu^2) Vt = e (0 - mu 1)
        u = 1.0 + theta * np.sum(self.weight * ((self.b @ self.T) * stage).real)
        v = np.sum(self.weight * ((self.b @ np.linalg.solve(self.A, self.T)) * stage).real)
        return round(float(u), 12), round(float(v), 12)


@dataclass(frozen=True)
class Window:
    """Columns of a stage matrix's inverse on the DOFs lo .. lo + len(values) - 1 (zero outside)."""

    lo: int
    values: np.ndarray  # (window, 4)

    def at(self, dofs: np.ndarray) -> np.ndarray:
        """The columns' rows at ``dofs`` (any shape): dofs.shape + (4,), zero outside the window."""
        index = dofs - self.lo
        if index.min() >= 0 and index.max() < self.values.shape[0]:
            return self.values[index]  # as a rule: a step's contacts lie well inside the window
        inside = (index >= 0) & (index < self.values.shape[0])
        out = np.zeros(dofs.shape + (4,), self.values.dtype)
        out[inside] = self.values[index[inside]]
        return out


class StageMatrices:
    """The factored M + mu_k C + mu_k^2 K of every kept eigenvalue for one step dt, and their
    inverses' columns at an element's four DOFs (a moving load's response), cached.

    Those columns decay exponentially away from the element, within a few times
    sqrt(|mu_k|) (EI / mu)^(1/4) (the stage matrix's K / M over a step: some 0.1 m on case study
    2), so each is solved on a window of the DOFs around it, the window doubled until the
    columns at both its cut ends are below WINDOW_CUT of their peak: the Dirichlet cut then
    changes them by about that much (on case study 2 they are the whole beam's solve to 2.2e-14
    of their peak, rounding), and a solve costs the window, not the beam (there the whole beam's
    four columns took 1.9 ms, some 0.3 ms a step at 200 m/s, and reach subnormal numbers far from
    the element, whose arithmetic is six times as slow)."""

    # Elements whose columns are kept (every stage of every axle within one step, with room).
    CACHED_ELEMENTS = 16
    # The columns' size at a window's cut ends, relative to their peak, below which it stands.
    WINDOW_CUT = 1e-17
    # The first window's DOFs on either side of the element.
    FIRST_WINDOW = 48
    # Distinct factored windows kept (each segment's interior one, and those near its ends).
    CACHED_WINDOWS = 64

    def __init__(self, rule: GaussLegendre, M, C, K, dt: float, band: int):
        self.rule, self.band, self.n = rule, band, K.shape[0]
        self.mu = rule.lam * dt
        self.factors, self.bands = [], []
        for mu in self.mu:
            S = sp.csr_matrix(M + mu * mu * K if C is None else M + mu * C + mu * mu * K)
            if abs(mu.imag) == 0.0:
                ab = to_banded(S.real, band)
                self.bands.append(ab)
                self.factors.append(("real", cholesky_banded(ab, lower=False)))
            else:
                ab = _general_band(S, band)
                self.bands.append(ab)
                self.factors.append(("complex", _band_lu(ab, band)))
        self._columns = [OrderedDict() for _ in self.mu]
        self._half = [self.FIRST_WINDOW for _ in self.mu]
        self._window_factors = OrderedDict()
        # Each band column's content as an integer: a window's matrix is known by its columns'
        # ids, without copying it. Inside a segment of equal elements every window is the same
        # matrix, and an element's columns there are the same numbers as its neighbour's, two
        # DOFs on: they are solved once per distinct window, not once per element crossed.
        self._column_ids = [_column_ids(ab) for ab in self.bands]
        self._solutions = [OrderedDict() for _ in self.mu]

    def solve(self, k: int, rhs: np.ndarray) -> np.ndarray:
        kind, factor = self.factors[k]
        if kind == "real":
            out, _ = lapack.dpbtrs(factor, rhs.real, lower=0)
            return out
        out, _ = lapack.zgbtrs(factor[0], self.band, self.band, rhs, factor[1])
        return out

    def columns(self, k: int, element: int, dofs: np.ndarray) -> Window:
        """Matrix k's inverse at the element's DOFs (``dofs`` on the free DOFs, -1 where
        constrained: a zero column), on its window."""
        cache = self._columns[k]
        if element in cache:
            cache.move_to_end(element)
            return cache[element]
        free = dofs >= 0
        first, last = int(dofs[free].min()), int(dofs[free].max())
        while True:
            lo, hi = max(0, first - self._half[k]), min(self.n, last + 1 + self._half[k])
            values = self._window_solution(k, lo, hi, dofs, free)
            peak = np.abs(values).max()
            cut = max(np.abs(values[0]).max() if lo > 0 else 0.0, np.abs(values[-1]).max() if hi < self.n else 0.0)
            if cut <= self.WINDOW_CUT * peak:
                break
            self._half[k] *= 2  # and keep it: the decay is the matrix's, the same everywhere
        if not free.all():  # a constrained DOF's column (its unit load was 0 already)
            values = values.copy(order="K")  # its layout kept: the products round alike
            values[:, ~free] = 0.0
        window = Window(lo, values)
        cache[element] = window
        if len(cache) > self.CACHED_ELEMENTS:
            cache.popitem(last=False)
        return window

    def _window_solution(self, k: int, lo: int, hi: int, dofs: np.ndarray, free: np.ndarray) -> np.ndarray:
        """The window's solve for unit loads at ``dofs``, once per distinct window matrix and
        relative position of the loaded DOFs (the same bytes in, the same bytes out)."""
        key = (self._column_ids[k][lo:hi].tobytes(), (dofs[free] - lo).tobytes(), free.tobytes())
        solutions = self._solutions[k]
        if key in solutions:
            solutions.move_to_end(key)
            return solutions[key]
        rhs = np.zeros((hi - lo, 4))
        rhs[dofs[free] - lo, np.flatnonzero(free)] = 1.0
        values = self._solve_window(k, lo, hi, rhs)
        values.setflags(write=False)  # shared by every element with this window
        solutions[key] = values
        if len(solutions) > self.CACHED_WINDOWS:
            solutions.popitem(last=False)
        return values

    def _solve_window(self, k: int, lo: int, hi: int, rhs: np.ndarray) -> np.ndarray:
        """S_k restricted to the DOFs lo .. hi - 1 (its band cut there), solved for ``rhs``."""
        factor = self._window_factor(k, lo, hi)
        if self.factors[k][0] == "real":
            out, _ = lapack.dpbtrs(factor, rhs, lower=0)
            return out
        out, _ = lapack.zgbtrs(factor[0], self.band, self.band, rhs.astype(complex), factor[1])
        return out

    def _window_factor(self, k: int, lo: int, hi: int):
        """The factored window of S_k, factored once per distinct window: inside a segment of
        equal elements every window is the same matrix (the same column ids, so the same bytes
        once its band is cut at the window's ends), so the march factors a few windows (near
        the ends and the changes), not one per element it crosses."""
        key = (k, self._column_ids[k][lo:hi].tobytes())
        factors = self._window_factors
        if key in factors:
            factors.move_to_end(key)
            return factors[key]
        band, ab = self.band, self.bands[k][:, lo:hi].copy()
        size = hi - lo
        rows = np.arange(ab.shape[0])[:, None]
        cols = np.arange(size)[None, :]
        real = self.factors[k][0] == "real"
        if real:  # upper storage: ab[band + i - j, j]
            ab[(cols + rows - band < 0)] = 0.0
        else:  # general storage: ab[2 band + i - j, j]
            i = cols + rows - 2 * band
            ab[(i < 0) | (i >= size)] = 0.0
        factor = cholesky_banded(ab, lower=False) if real else _band_lu(ab, band)
        factors[key] = factor
        if len(factors) > self.CACHED_WINDOWS:
            factors.popitem(last=False)
        return factor


def _column_ids(ab: np.ndarray) -> np.ndarray:
    """An integer per column of the band storage ``ab``, equal where the columns' bytes are."""
    columns = np.ascontiguousarray(ab.T)
    rows = columns.view(np.dtype((np.void, columns.dtype.itemsize * columns.shape[1]))).ravel()
    return np.unique(rows, return_inverse=True)[1].astype(np.int64)


def _band_lu(ab: np.ndarray, band: int):
    lub, piv, info = lapack.zgbtrf(ab, band, band)
    if info != 0:
        raise np.linalg.LinAlgError(f"stage matrix singular (zgbtrf info {info})")
    return lub, piv


def _general_band(S: sp.spmatrix, band: int) -> np.ndarray:
    """LAPACK's general band storage with room for the LU's fill: ab[2 band + i - j, j] = S[i, j]."""
    S = S.tocoo()
    keep = np.abs(S.row - S.col) <= band
    ab = np.zeros((3 * band + 1, S.shape[0]), complex)
    np.add.at(ab, (2 * band + S.row[keep] - S.col[keep], S.col[keep]), S.data[keep])
    return ab


@dataclass(frozen=True)
class StageStep:
    """The transformed stages' coefficients for one step dt, per kept eigenvalue k (real
    numbers where lambda_k is real, so that its stage and the arithmetic on it stay real):

        S_k Vt_k = from_velocity_k M v_n - from_displacement_k K u_n + sum_j loading_kj g_j,
        u_(n+1) = u_n + Re sum_k end_u_k Vt_k,   v_(n+1) = share v_n + Re sum_k end_v_k Vt_k,

    (the module docstring's e_k, e_k mu_k, mu_k Tinv_kj, dt w_k (b^T T)_k, w_k (b^T A^-1 T)_k
    and 1 - b^T A^-1 1, w_k the pair's weight), S_k = M + mu_k C + mu_k^2 K."""

    from_velocity: list
    from_displacement: list
    loading: np.ndarray  # (kept, s)
    end_u: list
    end_v: list
    share: float

    @classmethod
    def of(cls, rule: GaussLegendre, dt: float) -> "StageStep":
        mu = rule.lam * dt
        return cls(_real_where_real(rule, rule.ones), _real_where_real(rule, rule.ones * mu),
                   mu[:, None] * rule.Tinv, _real_where_real(rule, dt * rule.weight * (rule.b @ rule.T)),
                   _real_where_real(rule, rule.weight * (rule.b @ np.linalg.solve(rule.A, rule.T))),
                   rule.end_velocity_share)


def _real_where_real(rule: GaussLegendre, values) -> list:
    """Per kept eigenvalue, its factor as a real number where the eigenvalue is real (weight 1):
    its stage and the arithmetic on it then stay real."""
    return [x.real if w == 1.0 else x for x, w in zip(values, rule.weight)]


def march(sysm, load, dt: float, t_end: float, observers, stages: int, initial=None) -> int:
    """Moving loads (``load.table``, as :func:`fem.newmark.march` takes them) over [0, t_end]
    in steps dt by the s-stage collocation: the loads at the stage times t_n + c_i dt enter
    every transformed stage's right-hand side (:class:`StageStep`), one banded solve per kept
    eigenvalue a step. From rest, or from ``initial`` = (u, v) on the free DOFs; every
    observer's ``step(t1, dt, u, v, u_new, v_new)`` after each step (snapshots by the cubic
    Hermite interpolant of the step's ends, fourth order like two stages; the envelope at the
    step ends). Returns the number of steps.

    Its error falls by 5 to 11 a halving of the step, not 2^(2 s): the load's vector switches
    elements as it crosses the nodes, a forcing the stage polynomials do not resolve. Its gain
    over Newmark is the phase: 1/720 theta^5 a step for two stages against 1/12 theta^3, which
    under a train's long passage sets Newmark's step (tests/test_fem.py, the train case file)."""
    rule = GaussLegendre.of(stages)
    matrices = StageMatrices(rule, sysm.M, sysm.C, sysm.K, dt, BAND)
    coefficients = StageStep.of(rule, dt)
    n = sysm.K.shape[0]
    steps = int(np.ceil(t_end / dt - 1e-6))
    stage_times = (np.arange(steps)[:, None] + rule.c[None, :]) * dt
    index, value = load.table(stage_times.ravel())  # unused slots point at the sink n
    index = index.reshape(steps, -1)
    value = value.reshape(steps, stages, -1)
    u, vel = (np.zeros(n), np.zeros(n)) if initial is None else (np.array(initial[0]), np.array(initial[1]))
    for obs in observers:
        if hasattr(obs, "start"):
            obs.start(u, vel)
    # each stage force's share in Vt_k, real where lambda_k is (as StageStep keeps the others)
    loading = [row if np.iscomplexobj(f) else row.real for row, f in zip(coefficients.loading,
                                                                       coefficients.from_velocity)]
    forces = [np.zeros(n + 1, row.dtype) for row in loading]  # the last slot: the sink of unused entries
    for k in range(steps):
        Mv, Ku = sysm.M @ vel, sysm.K @ u
        u_new, v_new = u.copy(), coefficients.share * vel
        for j, (force, weights) in enumerate(zip(forces, loading)):
            force[:] = 0.0
            np.add.at(force, index[k], (weights[:, None] * value[k]).ravel())  # several loads may share a DOF
            rhs = coefficients.from_velocity[j] * Mv - coefficients.from_displacement[j] * Ku + force[:n]
            stage = matrices.solve(j, rhs)
            u_new += (coefficients.end_u[j] * stage).real
            v_new += (coefficients.end_v[j] * stage).real
        for obs in observers:
            obs.step((k + 1) * dt, dt, u, vel, u_new, v_new)
        u, vel = u_new, v_new
    return steps
