"""Section 3.1: the global modes of a beam on a foundation with stiffness changes.

Any number of segments, lengths and supports, in ordinary double precision (the
paper needed 60-digit Maple and stopped at 350 modes).

* Counting: the Wittrick-Williams number J = sum_m J_m + s{K} of natural
  frequencies below a trial frequency, from the exact dynamic stiffness
  (:mod:`analytic.segments`, :mod:`analytic.assembly`). Mode n is bracketed by
  bisection on J, so no root is missed or repeated and every index is exact;
  afterwards every gap between consecutive roots is counted again.
* Refinement: the Illinois method on the determinant of the continuity matrix
  (boundary conditions and continuity of w, w', w'', w''' at the interfaces, in
  the scaled segment bases): it has no poles and vanishes only at the natural
  frequencies. Relative accuracy 1e-14 in the frequency excess below.
* Variable: the excess t = mu omega^2 - k_min. Modes confined to the soft part
  sit just above sqrt(k_min / mu), where omega itself would lose the digits that
  decide the shape.
* Shapes: the null vector of the continuity matrix gives every segment's
  coefficients; the modal mass (eq. 7) is integrated in closed form.
* Many segments (a graded zone's staircase, from :data:`analytic.assembly.BANDED_SEGMENTS`):
  the count, the determinant and the null vector come from banded factorisations (LDL^T of
  the stiffness, LU of the continuity matrix), O(S) a frequency where the dense ones are
  O(S^3); below it the dense ones, which are as fast there.

>>> from cases import load
>>> m = find(load("case_study_1"), 5)
>>> m.omega.size, bool((m.omega[1:] > m.omega[:-1]).all())
(5, True)
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.linalg import lapack

from cases import Case, CaseError, EnvelopeSolution, Method, NotApplicable, Option, Solution, budget, ladder, resolution
from cases.method import VEHICLE_OPTIONS, delayed_weights, unit_case
from cases.vehicle import passage_time
from cases import default_modes as modes_rule
from cases.model import THEORIES, free_wave_frequency

from . import assembly, envelope, modal, segments, staircase, theory_modes, vehicle_modes
from .options import MODES_DOC, POINTS, STATIC_CORRECTION

REL_TOL = 1e-14
# Mode n lies between the free-free beam's (n - 2.618) pi / L and the clamped-clamped
# beam's (n + 1.382) pi / L wavenumbers (the free-free beam has two rigid modes and its
# roots approach (j - 1/2) pi, the clamped one's (j + 1/2) pi); the offsets sit off the
# multiples of pi/2 where simple beams have their roots, and BRACKET_SLACK widens both.
BRACKET_BELOW, BRACKET_ABOVE, BRACKET_SLACK = 2.618, 1.382, 1e-9
_BC_ROWS = {"pinned": (0, 2), "clamped": (0, 1), "free": (2, 3)}


@dataclass(frozen=True)
class Modes:
    """The global modes found: their frequencies, and their shapes and damping when asked for."""

    omega: np.ndarray  # rad/s, ascending
    n_below_kmax: int  # modes with omega^2 < max(k) / mu
    modes: modal.ModeSet | None  # shapes (unit modal mass), when asked for
    excess: np.ndarray | None = None  # t = mu omega^2 - k_min, N/m^2
    translational: np.ndarray | None = None  # share of each unit modal mass in mu w^2 (None: all of it)
    branch: np.ndarray | None = None  # "bending" or "shear" per mode (Timoshenko; None: all bending)
    staircase: int | None = None  # a graded case's: the sub-segments per graded segment they are of

    @property
    def branches(self) -> np.ndarray:
        """"bending" or "shear" for each mode (all bending but on a Timoshenko beam's shear branch)."""
        return np.full(self.omega.size, "bending") if self.branch is None else self.branch

    def truncated(self, n: int) -> "Modes":
        """The first n of these modes: the same numbers as finding n (each mode is its own root
        of the Wittrick-Williams count, and its shape and damping are its own)."""
        def cut(values):
            return None if values is None else values[:n]
        return replace(self, omega=self.omega[:n], modes=None if self.modes is None else self.modes.truncated(n),
                       excess=cut(self.excess), translational=cut(self.translational), branch=cut(self.branch))


class _Beam:
    def __init__(self, case: Case):
        if case.graded:  # the exact segment bases hold for uniform k only
            raise CaseError(f"{METHOD}: a graded segment needs its staircase first (analytic.staircase), "
                            f"case {case.name!r}")
        self.EI, self.mu = case.beam.EI, case.beam.mu
        self.ks = [s.k for s in case.foundation]
        self.ls = [s.length for s in case.foundation]
        self.kmin = min(self.ks)
        self.supports = (case.supports.left, case.supports.right)
        self.lref = min(self.ls)

    def count(self, t):
        return assembly.count_below(self.EI, self.ks, self.ls, t, self.supports, self.lref)[0]

    def p(self, t):
        t = np.atleast_1d(np.asarray(t, float))
        return np.stack([(t + (self.kmin - k)) * l**4 / self.EI for k, l in zip(self.ks, self.ls)], 1)

    def omega(self, t):
        return np.sqrt((np.asarray(t) + self.kmin) / self.mu)

    def excess(self, omega):
        return self.mu * np.asarray(omega, float) ** 2 - self.kmin


def _euler(case: Case) -> bool:
    """The exact Euler-Bernoulli path (this module); other theories go to analytic.theory_modes."""
    return case.beam.theory == "euler-bernoulli"


def count_below(case: Case, omega) -> np.ndarray:
    """J(omega): how many natural frequencies lie strictly below each omega."""
    if not _euler(case):
        beam = theory_modes.Beam(case)
        return beam.count(case.beam.mu * np.asarray(omega, float) ** 2 - beam.kmin)
    beam = _Beam(case)
    return beam.count(beam.excess(omega))


def frequencies(case: Case, modes: int) -> np.ndarray:
    """The first ``modes`` natural frequencies (rad/s)."""
    kmin = min(s.k for s in case.foundation)
    return np.sqrt((excesses(case, modes) + kmin) / case.beam.mu)


# float64 numbers per mode and segment that the search and the shapes hold at once, for the
# memory budget: the banded path's stored rows, LAPACK's band and the count's blocks come to
# about 120 (stop 41's measurement; the dense path it replaced held 16 S a segment)
WORK_PER_MODE_SEGMENT = 120


def size_modes(case: Case, modes: int) -> None:
    """Refuse ``modes`` global modes whose work arrays would exceed the memory budget."""
    budget.require_array((modes, len(case.foundation), WORK_PER_MODE_SEGMENT), "modes",
                         f"{modes} global modes of {len(case.foundation)} segments")


def excesses(case: Case, modes: int) -> np.ndarray:
    """t_n = mu omega_n^2 - k_min for n = 1..modes, each to 1e-14 relative."""
    size_modes(case, modes)
    if not _euler(case):
        return theory_modes.excesses(case, modes)
    if modes < 1:
        raise CaseError(f"global-modes: number of modes must be >= 1, got {modes!r}")
    beam = _Beam(case)
    n = np.arange(1, modes + 1)
    # rigorous brackets: free-free on k_min below, clamped-clamped on k_max above
    EI, L = beam.EI, case.length
    lo = EI * (np.clip(n - BRACKET_BELOW, 0, None) * np.pi / L) ** 4 * (1 - BRACKET_SLACK) \
        - BRACKET_SLACK * EI * (np.pi / L) ** 4
    hi = (EI * ((n + BRACKET_ABOVE) * np.pi / L) ** 4 + (max(beam.ks) - beam.kmin)) * (1 + BRACKET_SLACK)
    Jlo, Jhi = beam.count(lo), beam.count(hi)
    if np.any(Jlo > n - 1) or np.any(Jhi < n):
        raise RuntimeError("global-modes: frequency bounds do not bracket the modes (a bug)")
    for _ in range(200):  # bisection on J until each bracket holds exactly mode n
        idx = np.flatnonzero(Jhi - Jlo != 1)
        if idx.size == 0:
            break
        narrow = (hi[idx] - lo[idx]) <= 4 * np.finfo(float).eps * np.maximum(np.abs(hi[idx]), 1e-6 * EI * (np.pi / L) ** 4)
        if narrow.any():
            raise CaseError(f"global-modes: modes {_ranges(n[idx[narrow]])} cannot be separated "
                            "in double precision (a multiple frequency)")
        mid = 0.5 * (lo[idx] + hi[idx])
        Jm = beam.count(mid)
        up = Jm >= n[idx]
        hi[idx[up]], Jhi[idx[up]] = mid[up], Jm[up]
        lo[idx[~up]], Jlo[idx[~up]] = mid[~up], Jm[~up]
    else:
        raise RuntimeError("global-modes: bisection did not isolate the modes")
    lo, hi, series = _fix_basis(beam, lo, hi, n)
    t = _illinois(beam, lo, hi, series, n)
    _verify_count(beam, t)
    return t


def _fix_basis(beam, lo, hi, n):
    """Bisect further until no segment's p changes sign or crosses +-16 inside a bracket,
    so each mode is refined in one fixed, valid basis per segment."""
    def regime(p):
        return np.where(np.abs(p) <= segments.SERIES_LIMIT, 0, np.sign(p))

    for _ in range(200):
        rlo, rhi = regime(beam.p(lo)), regime(beam.p(hi))
        mixed = np.flatnonzero((rlo != rhi).any(axis=1))
        if mixed.size == 0:
            return lo, hi, rlo == 0
        mid = 0.5 * (lo[mixed] + hi[mixed])
        up = beam.count(mid) >= n[mixed]
        hi[mixed[up]] = mid[up]
        lo[mixed[~up]] = mid[~up]
    raise RuntimeError("global-modes: could not separate a mode from a regime boundary")


def _verify_count(beam, t):
    """Every gap between consecutive roots holds the right count: none missed or repeated."""
    first = 0.5 * t[0] - 0.5 * beam.EI * (np.pi / sum(beam.ls)) ** 4  # below mode 1, even at t = 0
    probes = np.concatenate([[first], 0.5 * (t[1:] + t[:-1])])
    bad = np.flatnonzero(beam.count(probes) != np.arange(t.size)) + 1
    if bad.size or np.any(np.diff(t) <= 0):
        raise CaseError(f"global-modes: mode count check failed near modes {_ranges(bad)}")


def continuity_rows(beam: "_Beam", t, series):
    """The continuity matrix's rows as stored entries: ``values`` (B, 4S, W) at the columns
    ``columns`` (4S, W), of which ``present`` (4S, W) exist, rows scaled to unit max.

    Columns are each segment's basis functions (Krylov where ``series`` (B, S), else the
    anchored exponentials); rows are two conditions per support and continuity of w and
    its first three x-derivatives at each interface (segment i's four columns there, minus
    segment i + 1's: W = 8 entries a row, of which a support's row has four).
    """
    p = beam.p(t)
    B, S = p.shape
    # every segment's basis at both ends in one evaluation, d/dx = (d/dxi) / l
    at_ends = segments.basis_derivatives(p.ravel(), np.array([0.0, 1.0]), series=series.ravel())
    powers = np.array([[l**d for l in beam.ls] for d in range(4)])  # each l**d as Python computes it
    at_ends = at_ends.reshape(4, B, S, 4, 2) / powers[:, None, :, None, None]  # (derivative, B, S, function, end)
    width = min(8, 4 * S)
    values = np.zeros((B, 4 * S, width))
    first = np.zeros(4 * S, int)  # a row's first stored column
    present = np.zeros((4 * S, width), bool)
    left, right = _BC_ROWS[beam.supports[0]], _BC_ROWS[beam.supports[1]]
    values[:, 0:2, 0:4] = np.moveaxis(at_ends[left, :, 0, :, 0], 0, 1)
    present[0:2, 0:4] = True
    if S > 1:
        rows = 2 + 4 * np.arange(S - 1)[:, None] + np.arange(4)[None, :]  # (interface, derivative)
        values[:, rows, 0:4] = np.moveaxis(at_ends[:, :, :-1, :, 1], 0, 2)
        values[:, rows, 4:8] = -np.moveaxis(at_ends[:, :, 1:, :, 0], 0, 2)
        first[rows] = 4 * np.arange(S - 1)[:, None]
        present[rows] = True
    first[-2:] = 4 * S - width
    values[:, -2:, width - 4:] = np.moveaxis(at_ends[right, :, -1, :, 1], 0, 1)
    present[-2:, width - 4:] = True
    columns = first[:, None] + np.arange(width)[None, :]
    return values / np.abs(values).max(axis=2, keepdims=True), columns, present


def continuity_matrix(case_or_beam, t, series):
    """Boundary and continuity conditions (B, 4S, 4S) at excess t, rows scaled to unit max
    (:func:`continuity_rows`, dense)."""
    beam = case_or_beam if isinstance(case_or_beam, _Beam) else _Beam(case_or_beam)
    values, columns, present = continuity_rows(beam, t, series)
    rows = np.broadcast_to(np.arange(columns.shape[0])[:, None], columns.shape)
    M = np.zeros((values.shape[0], columns.shape[0], columns.shape[0]))
    M[:, rows[present], columns[present]] = values[:, present]
    return M


def _banded(n_segments: int) -> bool:
    """Whether the continuity matrix is factored banded (:data:`analytic.assembly.BANDED_SEGMENTS`)."""
    return n_segments >= assembly.BANDED_SEGMENTS


def _factored_bands(beam: "_Beam", t, series):
    """Every frequency's continuity matrix in LAPACK's band storage, factored by banded LU
    with partial pivoting: yields (lu, pivots, lower, upper) per frequency.

    Each row reaches at most five columns either side of the diagonal (a support's two rows,
    then four at each interface over the eight columns of its two segments), so the LU of 4S
    columns costs O(S) per frequency, where the dense one cost (4S)^3 / 3: on a staircase of
    70 segments, 280 columns, some 25 times as much.
    """
    values, columns, present = continuity_rows(beam, t, series)
    rows = np.broadcast_to(np.arange(columns.shape[0])[:, None], columns.shape)
    r, c = rows[present], columns[present]
    lower, upper = int((r - c).max()), int((c - r).max())
    # LAPACK's ab[kl + ku + i - j, j], stored transposed so that each band is Fortran-ordered
    band = np.zeros((values.shape[0], columns.shape[0], 2 * lower + upper + 1))
    band[:, c, lower + upper + r - c] = values[:, present]
    for b in range(values.shape[0]):  # LAPACK factors one band at a time, in place
        lu, pivots, _ = lapack.dgbtrf(band[b].T, lower, upper, overwrite_ab=True)
        yield lu, pivots, lower, upper


def continuity_determinant(beam: "_Beam", t, series) -> np.ndarray:
    """det of the continuity matrix (B,) at excess t: by banded LU (:func:`_factored_bands`)
    from assembly.BANDED_SEGMENTS segments, else dense (as fast there, and a uniform case's modes keep
    their bits). The banded LU pivots and rounds otherwise than the dense one, so the value
    differs by rounding (measured: 2.6e-13 of it at most on the bundled staircases), its sign
    not."""
    if not _banded(len(beam.ls)):
        return np.linalg.det(continuity_matrix(beam, t, series))
    diagonals, swaps = [], []
    for lu, pivots, lower, upper in _factored_bands(beam, t, series):
        diagonals.append(lu[lower + upper])  # U's diagonal (an exact zero where singular)
        swaps.append(np.count_nonzero(pivots != np.arange(pivots.size)))
    return np.prod(diagonals, axis=1) * np.where(np.array(swaps) % 2, -1.0, 1.0)


# The start of the inverse iteration for the continuity matrix's null vector: fixed, and with
# no special relation to the matrix (a start orthogonal to the left null vector would fail).
_NULL_START_SEED = 20261224


def continuity_null_vectors(beam: "_Beam", t, series) -> np.ndarray:
    """Unit null vectors (B, 4S) of the continuity matrix M at its roots t: the right singular
    vector of its least singular value, by SVD (dense), or from assembly.BANDED_SEGMENTS by
    inverse iteration on M^T M with M's banded LU, x <- M^-1 M^-T x, which converges to that
    vector by (sigma_min / sigma_2)^2 a step (some 1e-20 at a root). Inverse iteration on M
    alone would converge to M's eigenvector of its least eigenvalue instead, which at a root
    known to 1e-14 differs from it by 1e-9 (measured). Two steps: the SVD's vector to 3.7e-14
    (measured on design_soft_soil's 120 modes), but for the sign, which neither defines."""
    if not _banded(len(beam.ls)):
        return np.linalg.svd(continuity_matrix(beam, t, series))[2][:, -1, :]
    start = np.random.default_rng(_NULL_START_SEED).standard_normal(4 * len(beam.ls))[:, None]
    vectors = []
    for lu, pivots, lower, upper in _factored_bands(beam, t, series):
        diagonal = lu[lower + upper]  # a view: U's diagonal
        # a root found so well that a pivot is an exact zero (drawn by the property tests, a
        # 32-step staircase's mode 13): a pivot of rounding's size instead, M perturbed by it
        diagonal[diagonal == 0.0] = np.finfo(float).eps * np.abs(diagonal).max()
        x = start
        for _ in range(2):
            y, _ = lapack.dgbtrs(lu, lower, upper, x, pivots, trans=1)
            x, _ = lapack.dgbtrs(lu, lower, upper, y, pivots)
            x = x / np.linalg.norm(x)
        vectors.append(x[:, 0])
    return np.array(vectors)


def _illinois(beam, a, b, series, n):
    """Illinois (modified regula falsi) on the continuity determinant, one root in [a, b]."""
    def f(t, sel):
        return continuity_determinant(beam, t, series[sel])

    scale = beam.EI * (np.pi / sum(beam.ls)) ** 4  # t of the first bending mode: tolerance floor
    fa, fb = f(a, np.arange(a.size)), f(b, np.arange(a.size))
    # A bracket end within ~1e-9 of a root (its own or a neighbour's) can get a count from
    # the floating-point inertia of K and a determinant sign that disagree. Nudge that end
    # inwards, then outwards, by growing steps; _verify_count re-checks the whole sequence.
    for step in 1e-12 * 4.0 ** np.arange(14):
        for sign_in in (1.0, -1.0):
            same = np.flatnonzero(np.sign(fa) == np.sign(fb))
            if same.size == 0:
                break
            g = step * (np.abs(b[same]) + scale)
            for end in ("hi", "lo"):
                same = same[np.sign(fa[same]) == np.sign(fb[same])]
                if same.size == 0:
                    break
                g = step * (np.abs(b[same]) + scale)
                if end == "hi":
                    b2 = b[same] - sign_in * g
                    f2 = f(b2, same)
                    ok = (np.sign(f2) != np.sign(fa[same])) & (b2 > a[same])
                    b[same[ok]], fb[same[ok]] = b2[ok], f2[ok]
                else:
                    a2 = a[same] + sign_in * g
                    f2 = f(a2, same)
                    ok = (np.sign(f2) != np.sign(fb[same])) & (a2 < b[same])
                    a[same[ok]], fa[same[ok]] = a2[ok], f2[ok]
    same = np.sign(fa) == np.sign(fb)
    if same.any():
        raise CaseError(f"global-modes: no sign change of the continuity determinant for modes "
                        f"{_ranges(n[same])} (a multiple root?)")
    done = (fa == 0) | (fb == 0)
    root = np.where(fa == 0, a, b)
    for _ in range(100):
        act = np.flatnonzero(~done)
        if act.size == 0:
            break
        A, B, FA, FB = a[act], b[act], fa[act], fb[act]
        c = B - FB * (B - A) / (FB - FA)
        c = np.where((c > np.minimum(A, B)) & (c < np.maximum(A, B)), c, 0.5 * (A + B))
        fc = f(c, act)
        flip = np.sign(fc) != np.sign(FB)
        A = np.where(flip, B, A)
        FA = np.where(flip, FB, 0.5 * FA)
        B, FB = c, fc
        a[act], b[act], fa[act], fb[act] = A, B, FA, FB
        root[act] = c
        done[act] = (np.abs(B - A) <= REL_TOL * np.maximum(np.abs(B), 1e-3 * scale)) | (fc == 0)
    if not done.all():
        raise CaseError(f"global-modes: refinement of modes {_ranges(n[~done])} did not reach "
                        f"{REL_TOL:g} relative accuracy")
    return root


def _ranges(values) -> str:
    values = list(map(int, values))
    return ", ".join(str(v) for v in values[:10]) + (" ..." if len(values) > 10 else "")


def shapes(case: Case, t: np.ndarray) -> modal.ModeSet:
    """Unit-modal-mass shapes at the excesses t (modal damping zero: solvers set it)."""
    if not _euler(case):
        return theory_modes.shapes(case, t)[0]
    beam = _Beam(case)
    t = np.asarray(t, float)
    N, S = t.size, len(beam.ks)
    p = beam.p(t)
    flat = np.abs(p) < 1e-12  # beta l < 1e-3: omega^2 = k/mu on a segment (a rigid-body-like mode)
    if flat.any():
        bad = np.flatnonzero(flat.any(axis=1)) + 1
        raise CaseError(f"global-modes: modes {_ranges(bad)} have omega^2 = k/mu on a segment to "
                        "1e-12 (a rigid-body-like mode); their shape is a cubic the exponential "
                        "Duhamel engine cannot represent (perturb k, or use fem)")
    series = np.abs(p) <= segments.SERIES_LIMIT
    coef = continuity_null_vectors(beam, t, series).reshape(N, S, 4)
    edges = case.edges
    segs = []
    for i, l in enumerate(beam.ls):
        a = coef[:, i, :].copy()
        sel = series[:, i]
        if sel.any():  # re-express Krylov coefficients in the exponential basis
            Ds, _ = segments.end_matrices(p[sel, i], series=np.ones(sel.sum(), bool))
            De, _ = segments.end_matrices(p[sel, i], series=np.zeros(sel.sum(), bool))
            a[sel] = np.linalg.solve(De, Ds @ a[sel][:, :, None])[:, :, 0]
        segs.append(_terms(a, p[:, i], l, edges[i], edges[i + 1]))
    ms = modal.ModeSet((t + beam.kmin) / beam.mu, np.zeros(N), segs)
    norm = np.sqrt(beam.mu * sum(modal.square_integral(s) for s in segs))
    bad = ~np.isfinite(norm) | (norm == 0)
    if bad.any():
        raise CaseError(f"global-modes: shapes of modes {_ranges(np.flatnonzero(bad) + 1)} are not finite")
    for s in segs:
        s.c[...] = s.c / norm[:, None]  # in place: ms holds these very terms
    return ms


def _terms(a, p, l, x0, x1) -> modal.SegmentTerms:
    """Exponential-basis coefficients a (N, 4) -> complex terms; Re/Im pairs share one term."""
    N = a.shape[0]
    rho, anchor, _ = segments.exponential_terms(p)
    pos = p > 0
    c = np.zeros((N, 3), complex)
    r = np.zeros((N, 3), complex)
    an = np.zeros((N, 3))
    c[:, 0] = a[:, 0] - 1j * a[:, 1]  # a_re Re(z) + a_im Im(z) = Re((a_re - i a_im) z)
    r[:, 0], an[:, 0] = rho[:, 0], anchor[:, 0]
    c[:, 1] = np.where(pos, a[:, 2], a[:, 2] - 1j * a[:, 3])
    r[:, 1], an[:, 1] = rho[:, 2], anchor[:, 2]
    c[:, 2] = np.where(pos, a[:, 3], 0.0)
    r[:, 2], an[:, 2] = np.where(pos, rho[:, 3], 0.0), np.where(pos, anchor[:, 3], 0.0)
    return modal.SegmentTerms(x0, x1, c, r / l, an * l)


def branches(case: Case, t: np.ndarray) -> np.ndarray:
    """"bending" or "shear" for each mode at the excesses t (all bending but for Timoshenko)."""
    if case.beam.theory != "timoshenko":
        return np.full(np.size(t), "bending")
    return theory_modes.shapes(case, t)[2]


def find(case: Case, modes: int, with_shapes: bool = True) -> Modes:
    """The first ``modes`` global modes: frequencies, and shapes unless ``with_shapes`` is false."""
    size_modes(case, modes)
    if not _euler(case):
        beam = theory_modes.Beam(case)
        t = theory_modes.excesses(case, modes)
        below = int(beam.count([max(beam.ks) - beam.kmin])[0])
        ms, share, branch = theory_modes.shapes(case, t) if with_shapes else (None, None, None)
        return Modes(np.sqrt(beam.omega2(t)), below, ms, t, share, branch)
    beam = _Beam(case)
    t = excesses(case, modes)
    below = int(beam.count([max(beam.ks) - beam.kmin])[0])
    return Modes(beam.omega(t), below, shapes(case, t) if with_shapes else None, t)


METHOD = "global-modes"
# Modes up to this multiple of the load wavenumber. Measured (static correction on, against
# 6000 modes): case study 1 reaches 5e-6 of the peak at 188.65 m/s and 2e-6 at 377.3 m/s,
# case study 2 about 1e-5 (benchmarks/).
MODE_FACTOR = 6.0


def default_modes(case: Case, v: float) -> int:
    """Modes up to 6 times the largest of the static and moving-load wavenumbers."""
    return modes_rule(case, v, MODE_FACTOR, case.length)


def damped_modes(case: Case, modes: int) -> Modes:
    """The first ``modes`` global modes, their shapes carrying the case's modal damping (eq. 9)."""
    found = find(case, modes)
    a = modal.modal_damping(case, found.modes.omega2, METHOD, found.translational)
    return replace(found, modes=replace(found.modes, a=a))


def _default_staircase(case: Case) -> int | None:
    """A graded case's default sub-segments at its load's speed (0 without a load); None if uniform."""
    return staircase.default_steps(case, case.load.v if case.load else 0.0) if case.graded else None


def _stepped(case: Case) -> Case:
    """The case, or a graded case's default staircase at its load's speed (0 without a load)."""
    return case if not case.graded else staircase.staircase(case, _default_staircase(case))


def modes_below(case: Case, omega: float) -> int:
    """How many modes lie below omega (rad/s): the Wittrick-Williams count at that frequency,
    no mode found (a graded case counts on its staircase)."""
    stepped = _stepped(case)
    beam = _Beam(stepped) if _euler(stepped) else theory_modes.Beam(stepped)
    return int(beam.count([stepped.beam.mu * omega**2 - beam.kmin])[0])


def resolved_speed(v: float, options: dict) -> float:
    """The speed the default numerics are resolved at: ``resolve_at`` if set (a sweep's fastest,
    so that all its speeds share one set of modes and one staircase), else the run's own."""
    return options.get("resolve_at") or v


def staircase_steps(case: Case, v: float, options: dict) -> int:
    """The sub-segments per graded segment: ``staircase``, or ``staircase_density`` per shortest
    load wavelength at the resolved speed (:func:`analytic.staircase.default_steps`)."""
    return options["staircase"] or staircase.default_steps(case, resolved_speed(v, options),
                                                           options["staircase_density"])


def mode_count(case: Case, v: float, options: dict, default: int | None = None) -> int:
    """The modes a run keeps: ``modes``, or those up to ``frequency_cutoff`` Hz (the EN 1991-2
    practice for bridges: max(30 Hz, 1.5 n0, n3)), or the default (``default``, else
    :func:`default_modes` at the resolved speed); a cutoff below the first mode, or both
    settings, refused."""
    cutoff = options.get("frequency_cutoff")
    if cutoff is None:
        return options["modes"] or default or default_modes(case, resolved_speed(v, options))
    if options["modes"] is not None:
        raise CaseError(f"numerics.{METHOD}.frequency_cutoff: keeps the modes up to {cutoff:g} Hz, so modes "
                        f"cannot be set too (modes = {options['modes']}); set one of them")
    count = modes_below(case, 2.0 * np.pi * cutoff)
    if count == 0:
        n0 = find(case, 1, with_shapes=False).omega[0] / (2.0 * np.pi) if not case.graded else float("nan")
        raise CaseError(f"numerics.{METHOD}.frequency_cutoff: {cutoff:g} Hz lies below the first mode "
                        f"(n0 = {n0:.4g} Hz): no mode would be kept")
    return count


def sampled_frequency(case: Case, v: float, options: dict) -> float | None:
    """The frequency (rad/s) an envelope samples ``period_samples`` times a period: the free
    wave's (None), or with a frequency cutoff the higher of it and the cutoff (the highest the
    kept modes carry: a bridge's free vibration, far above the free wave at the load's speed)."""
    cutoff = options.get("frequency_cutoff")
    if cutoff is None:
        return None
    return max(free_wave_frequency(case, v), 2.0 * np.pi * cutoff)


# The rates' estimate is the deflection's times this: an envelope's extreme is a max over its
# samples, whose series differences decay less regularly than a snapshot's. Measured on the
# bundled 20 m span (HSLM-A1, 300 km/h, 50 modes): the acceleration's error against 100 and
# 200 modes 2.4e-5 and 2.3e-5, the plain estimate 1.2e-5. Where the series does not converge
# (a force entering at a pinned end of case study 2: 508 modes against 2032 differ by 12 % of
# the peak) the estimate falls short too, at 8 %, but far above RATES_TOLERANCE: it warns.
RATES_SAFETY = 2.0


def rate_estimates(levels) -> dict:
    """Each quantity's own estimate, a fraction of its peak (:func:`analytic.modal.
    truncation_estimate` on the envelopes of the series at N, N/2 and N/4 modes, down and up
    together): ``levels`` are envelope()'s (down, up, t_down, t_up, rates) at each count."""
    def stacked(level, quantity):
        down, up, _, _, rates = level
        if quantity != "deflection":
            down, up = rates[quantity][:2]
        return np.concatenate([down, up])
    quantities = ("deflection",) + tuple(levels[0][4])
    return {q: modal.truncation_estimate(*(stacked(level, q) for level in levels))[0] *
            (1.0 if q == "deflection" else RATES_SAFETY) for q in quantities}


def _cutoff(options: dict) -> dict:
    """The frequency cutoff for a result's numerics, if one was set."""
    return {} if options.get("frequency_cutoff") is None else {"frequency_cutoff": options["frequency_cutoff"]}


def kept_modes(prepared, case: Case, modes: int) -> Modes:
    """damped_modes(case, modes), kept in the preparation (:class:`cases.method.Prepared`):
    found once for the most modes asked so far, fewer being its truncation. Keyed by what the
    modes depend on, so a train's unit case and a staircase's steps find their own once."""
    key = ("damped modes", case.beam, case.foundation, case.supports, case.damping)
    have = prepared.stored(key)
    if have is None or have.omega.size < modes:
        have = damped_modes(case, modes)
        prepared.replace_kept(key, have)
    return have if have.omega.size == modes else have.truncated(modes)


# Shapes kept in a preparation hold at most this share of the memory budget each: the registry
# keeps 16 stores (compare.methods.PREPARED_KEPT), so that what they keep together stays within
# it; larger ones are made for every call, as a fresh call makes them (the same numbers).
KEPT_SHAPES_SHARE = 1.0 / 16


def kept_shapes(prepared, case: Case, modes: modal.ModeSet, x: np.ndarray) -> np.ndarray:
    """modes.shapes(x), kept in the preparation by the points and what the modes depend on:
    found once for the most modes asked, fewer being its first rows (each row is its own
    mode's, so the numbers are those of a fresh call); not kept above KEPT_SHAPES_SHARE of the
    memory budget."""
    key = ("shapes", case.beam, case.foundation, case.supports, case.damping, x.tobytes())
    have = prepared.stored(key)
    if have is not None and have.shape[0] >= modes.count:
        return have[:modes.count]
    have = modes.shapes(x)
    if have.nbytes <= KEPT_SHAPES_SHARE * budget.budget_bytes():
        prepared.replace_kept(key, have)
    return have


def unit_solves(prepared, stepped: Case, count: int, case: Case, v: float) -> dict:
    """The unit axle's modal coordinates by phase at speed v (the ``cache`` of
    :func:`analytic.envelope.train_series`), kept for the latest speed only: the trains of
    one speed share them (a sweep's trains share phases), and a new speed starts afresh, so
    memory holds one speed's. Keyed by the modes (their case and count) and the unit axle's path."""
    unit = unit_case(case).load
    key = ("unit solves", stepped.beam, stepped.foundation, stepped.supports, stepped.damping, count,
           unit.start, unit.direction, unit.entry)
    have = prepared.stored(key)
    if have is None or have[0] != v:
        have = (v, {})
        prepared.replace_kept(key, have)
    return have[1]


class GlobalModes(Method):
    """Section 3.1: the exact global modes of the whole multi-segment beam.

    The modes are found by the Wittrick-Williams count on the exact segment stiffnesses, in
    double precision, for any number of modes and segments. Eq. (8)'s Duhamel integrals are
    taken in closed form, with the quasi-static correction by the exact static solution. A
    graded segment becomes an extrapolated staircase; trains are summed inside the series.
    The declarations below (``options``, ``damping``, ...) say what it can represent.

    Examples
    --------
    >>> from cases import load
    >>> from compare import methods
    >>> r = methods.solve(load("case_study_2"), "global-modes", v=100.0, positions=[0.0], points=11)
    >>> r.w.shape, r.numerics["modes"] > 0
    ((1, 11), True)
    """

    name = METHOD
    summary = ("Section 3.1: exact global modes of the multi-segment beam (Wittrick-Williams, double "
               "precision, any number of modes and segments), closed-form Duhamel, quasi-static correction; "
               "a graded segment as a refined staircase")
    style = dict(color="k", lw=1.6, ls="-")
    entries = frozenset({"rest", "steady"})
    damping = frozenset({"none", "viscous", "log_decrement", "rayleigh"})  # modal: analytic.modal.modal_damping
    envelopes = True
    graded = True  # a staircase of uniform sub-segments (analytic.staircase), Richardson in its count
    theories = frozenset(THEORIES)  # Rayleigh and Timoshenko segments in analytic.theory_modes
    options = (Option("modes", "int", None, MODES_DOC.format(factor=MODE_FACTOR) + f"; under a vehicle "
                      f"{vehicle_modes.VEHICLE_MODE_FACTOR} times that", minimum=1), POINTS,
               STATIC_CORRECTION,
               Option("frequency_cutoff", "float", None, "keep the modes up to this frequency, Hz, as EN 1991-2 "
                      "does for bridges (max(30 Hz, 1.5 n0, n3)); the count kept is reported as modes (default: the "
                      "modes option's rule; refused below the first mode or beside modes)", positive=True),
               Option("rates", "bool", False, "envelopes: also the velocity and acceleration envelopes (the "
                      "modal coordinates' derivatives and the static correction's, v dR/ds and v^2 d^2R/ds^2; "
                      "twice the envelope's cost)"),
               Option("period_samples", "int", envelope.SAMPLES_PER_PERIOD, "envelope samples per free-wave "
                      "period 2 pi / omega_c (HSLM-A1 on case study 2: 12 leave 2e-3 of the peak, 24 leave 2e-4)",
                      minimum=4),
               Option("staircase", "int", None, "uniform sub-segments per graded segment (default: "
                      "staircase_density per shortest load wavelength over the longest, at least "
                      f"{staircase.MIN_STEPS}, even)", minimum=2),
               Option("staircase_density", "float", staircase.STEPS_PER_WAVELENGTH, "the default staircase's "
                      "sub-segments per shortest load wavelength (with Richardson, 4 leave ~1e-3 of the peak "
                      "on a 20 m wedge, 8 ~1e-4)", positive=True),
               Option("resolve_at", "float", None, "resolve the default modes and staircase at this speed, m/s, "
                      "instead of each run's (a sweep's fastest: every speed then shares one preparation)",
                      positive=True),
               Option("richardson", "bool", True, "extrapolate a graded segment's staircase from its count and "
                      "half of it (removes the O(count^-2) error), a vehicle run from its steps and half of them "
                      "(removes the held contact force's O(dt) error)"),
               Option("dt", "float", None, "vehicle runs: time step, s (default: the passage in an even number "
                      "of steps of at most 0.03 / omega, omega the larger of the wheel's and the free wave's "
                      "frequency)", positive=True)) + VEHICLE_OPTIONS
    vehicles = True  # coupled to the modes, the contact force held over each step (analytic.vehicle_modes)
    traces = True  # w at any points and times (a single constant force)

    def _applicability(self, case, v, options=None):
        if case.load.vehicle is not None and case.graded:
            return (f"{METHOD}: a vehicle on a graded segment would need the staircase's Richardson through the "
                    "contact's coupling; use fem, or uniform segments")
        if case.load.vehicle is not None and options and options.get("static_correction") is False:
            return (f"{METHOD}: a vehicle run keeps the static correction (the held contact force needs the "
                    "left-out modes' flexibility to stay stable)")
        if case.beam.theory != "euler-bernoulli" and case.damping.kind == "viscous":
            # modes orthogonal in mu w w + J theta theta are not orthogonal in c w w
            return (f"{METHOD}: viscous dashpots couple the modes of a {case.beam.theory} beam (its rotary "
                    "inertia enters their orthogonality, the dashpots act on w only); use fem, or a log decrement")
        return None

    def _solve(self, case, run, options, times, prepared, field=modal.field):
        if case.load.vehicle is not None:
            return self._solve_vehicle(case, run, options, times, prepared)
        count = mode_count(case, run.v, options)
        x = np.linspace(0.0, case.length, options["points"])
        static = options["static_correction"]

        def solve(stepped):
            found = kept_modes(prepared, stepped, count)
            w, change, error = field(found.modes, stepped, run.v, x, times, static=static, estimate=True,
                                     phi=kept_shapes(prepared, stepped, found.modes, x))  # every speed's points
            return w, error, found.n_below_kmax

        (w, error, below), numerics, warnings = self._graded(case, run.v, options, solve)
        peak = np.abs(w).max() if w.size else 0.0
        return Solution(x=x, w=w, convergence=float(np.abs(error).max() / peak) if peak > 0 else 0.0, error=error,
                        numerics={"modes": count, **_cutoff(options), "points": options["points"], "static_correction": static,
                                  "n_below_kmax": below, **numerics},
                        warnings=resolution.modes(case, run.v, count, case.length, METHOD) + warnings)

    def _train(self, case, run, options, times, prepared):
        """A train's snapshots with its axles summed inside the series (:func:`analytic.envelope.
        train_snapshots`): the superposition of unit snapshots, without their rows."""
        if case.load.vehicle is not None:
            return super()._train(case, run, options, times, prepared)
        sol = self._solve(case, run, options, times, prepared, field=envelope.train_snapshots)
        unique, _ = delayed_weights(case, times, run.v)
        return replace(sol, numerics={**sol.numerics, "axles": len(case.load.axle_set), "unit_times": int(unique.size)})

    def _solve_vehicle(self, case, run, options, times, prepared):
        default = vehicle_modes.default_count(case, default_modes(case, resolved_speed(run.v, options)))
        count = mode_count(case, run.v, options, default)
        fewer = (f"{METHOD}: {count} modes under a vehicle, fewer than its default {default} "
                 f"({vehicle_modes.VEHICLE_MODE_FACTOR} x the constant force's): the contact force converges "
                 "in the modes like N^-2.5 and may be off by percents of its range",) if count < default else ()
        x = np.linspace(0.0, case.length, options["points"])
        t_end = passage_time(case, run.v)
        steps = vehicle_modes.default_steps(case, run.v) if options["dt"] is None else \
            2 * int(np.ceil(t_end / options["dt"] / 2.0))
        vehicle_modes.size(case, steps)
        found = kept_modes(prepared, case, count)
        w, trace, estimate, numerics = vehicle_modes.run(found.modes, case, run.v, x, times, steps,
                                                         options["sample"], options["richardson"])
        return Solution(x=x, w=w, convergence=estimate, vehicle=trace,
                        numerics={"modes": count, **_cutoff(options), "points": options["points"], "static_correction": True,
                                  "n_below_kmax": found.n_below_kmax, "sample": options["sample"], **numerics},
                        warnings=resolution.modes(case, run.v, count, case.length, METHOD) + fewer +
                        resolution.time_step(case, run.v, numerics["dt"], METHOD) +
                        (resolution.contact_force_change(numerics["force_change"], numerics["dt"],
                                                         numerics["force_change_exclude"], METHOD)
                         if "force_change" in numerics else ()))

    def _envelope(self, case, v, options, t_first, t_last, prepared, x=None):
        count = mode_count(case, v, options)
        frequency = sampled_frequency(case, v, options)
        step, samples = envelope.sampling(case, v, t_first, t_last, options["period_samples"], frequency)
        envelope.size(samples, count, step, options["period_samples"])  # before any mode is found
        x = np.linspace(0.0, case.length, options["points"]) if x is None else x
        static = options["static_correction"]
        step = []

        rates = 2 if options["rates"] else 0
        # the rates' own estimate: the series cut at N, N/2 and N/4 (modal.truncation_estimate);
        # none under a frequency cutoff, whose series is the standard's by definition
        levels = [count] + ([max(1, count // 2), max(1, count // 4)] if rates and options.get("frequency_cutoff")
                            is None else [])
        estimates = {}

        def solve(stepped):
            ms = kept_modes(prepared, stepped, count).modes
            phi = kept_shapes(prepared, stepped, ms, x)
            shared = unit_solves(prepared, stepped, ms.count, case, v) if case.load.is_train else None
            out = []
            for n in levels:
                down, up, t_down, t_up, travel, *more = envelope.envelope(
                    ms if n == count else ms.truncated(n), stepped, v, x, t_first, t_last, static,
                    per_period=options["period_samples"], phi=phi if n == count else phi[:n],
                    cache=shared if n == count else None, rates=rates, frequency=frequency)
                out.append((down, up, t_down, t_up, (more[0] if more else {})))
                if n == count:
                    step.append(travel)
            if len(levels) > 1:
                estimates.update(rate_estimates(out))
            return out[0]

        (down, up, t_down, t_up, found), numerics, warnings = self._graded(case, v, options, solve, envelopes=True)
        return EnvelopeSolution(x=x, down=down, up=up, t_down=t_down, t_up=t_up, rates=found,
                                numerics={"modes": count, **_cutoff(options), "points": options["points"], "static_correction": static,
                                          "travel_step": step[0], "period_samples": options["period_samples"],
                                          "axles": len(case.load.axle_set),
                                          **({"estimate": estimates} if estimates else {}), **numerics},
                                warnings=resolution.modes(case, v, count, case.length, METHOD) +
                                resolution.envelope_sampling(options["period_samples"], METHOD) +
                                (resolution.envelope_rates_estimate(estimates, METHOD) if estimates else
                                 resolution.envelope_rates(options["rates"] and options.get("frequency_cutoff") is None,
                                                           METHOD)) + warnings)

    def _size_envelope(self, case, v, options, t_first, t_last, points):
        """The modes of the (fine) staircase and the envelope's samples x modes, against the budget."""
        count = mode_count(case, v, options)
        stepped = case
        if case.graded:
            stepped = staircase.staircase(case, staircase_steps(case, v, options))
        size_modes(stepped, count)
        per_period = options["period_samples"]
        step, samples = envelope.sampling(stepped, v, t_first, t_last, per_period, sampled_frequency(case, v, options))
        envelope.size(samples * (3 if options["rates"] else 1), count, step, per_period)

    def _trace(self, case, v, options, x, times, prepared):
        """w at the points and times: the modal coordinates by the exact moving-force pass where
        the times are a uniform grid from the entry (:func:`analytic.modal.coordinates_on_grid`),
        else in closed form (:func:`analytic.modal.coordinates`; the two agree within 1e-12),
        with the quasi-static correction if ``static_correction``. No own estimate: a trace
        is what a sweep's maxima are taken from, at the numerics it chose."""
        if case.graded:
            raise NotApplicable(f"{METHOD}: traces of a graded case would need the staircase's Richardson "
                                "on every sample; ask for an envelope or a run")
        count = mode_count(case, v, options)
        # the modal coordinates and their velocities at every time, before any mode is found
        budget.require_array((count, times.size, 2), "times", f"{count} modal coordinates at {times.size} times")
        ms = kept_modes(prepared, case, count).modes
        if options["static_correction"]:
            w = modal.field(ms, case, v, x, times, static=True)
        else:
            grid = times.size > 1 and times[0] == 0.0 and np.ptp(np.diff(times)) <= 1e-12 * times[1]
            q = modal.coordinates_on_grid(ms, case, v, times[1], times.size - 1) if grid else \
                modal.coordinates(ms, case, v, times)
            w = q.T @ kept_shapes(prepared, case, ms, x)
        return w, resolution.modes(case, v, count, case.length, METHOD)

    def _modes(self, prepared, count):
        """The first ``count`` damped global modes; a graded case's are its default staircase's at
        the load's speed (as :func:`modes_below` counts them), whose frequencies carry the
        staircase's O(steps^-2) error."""
        if count is None:
            raise CaseError(f"count: {METHOD} has infinitely many modes; ask for a number of them")
        found = kept_modes(prepared, _stepped(prepared.case), count)
        return found if not prepared.case.graded else replace(found, staircase=_default_staircase(prepared.case))

    @staticmethod
    def _graded(case, v, options, solve, envelopes=False):
        """``solve(stepped_case)`` on the case itself, or for a graded case on its staircase and
        (with Richardson) on the staircase of half as many steps, extrapolated: (results,
        numerics, warnings). Envelopes are extrapolated point by point, their times kept from
        the fine staircase. A snapshot also solves a quarter of the steps: the two
        extrapolations R (from n, n/2) and R' (from n/2, n/4) give R's error as
        STAIRCASE_SAFETY (R - R') / (2^4 - 1) (the next term of the midpoint staircase's even
        expansion), signed, added to the modal truncation's error field."""
        if not case.graded:
            return solve(case), {}, ()
        steps = staircase_steps(case, v, options)
        fine = solve(staircase.staircase(case, steps))
        numerics = {"staircase": steps, "richardson": options["richardson"]}
        warnings = resolution.staircase(case, v, steps, METHOD)
        if not options["richardson"]:
            return fine, numerics, warnings
        half = steps // 2
        coarse = solve(staircase.staircase(case, half))
        value, other = fine[0], coarse[0]
        peak = np.abs(value).max() if value.size else 0.0
        numerics["staircase_change"] = float(np.abs(value - other).max() / peak) if peak > 0 else 0.0
        if envelopes:  # the rates' extremes extrapolated the same way, their times the fine staircase's
            down, up, t_down, t_up, rates = fine
            rates = {name: (staircase.richardson(d, coarse[4][name][0], steps / half),
                            staircase.richardson(u, coarse[4][name][1], steps / half), td, tu)
                     for name, (d, u, td, tu) in rates.items()}
            return (staircase.richardson(down, coarse[0], steps / half),
                    staircase.richardson(up, coarse[1], steps / half), t_down, t_up, rates), numerics, warnings
        w = staircase.richardson(value, other, steps / half)
        if half < 2:  # no quarter level: the unextrapolated value's error bounds the extrapolated one
            return (w, fine[1] + ladder.error(value, other, staircase.ORDER, ratio=steps / half), fine[2]), \
                numerics, warnings
        quarter = half // 2
        coarsest = solve(staircase.staircase(case, quarter))
        previous = staircase.richardson(other, coarsest[0], half / quarter)
        error = fine[1] + ladder.error(w, previous, staircase.NEXT_ORDER, staircase.SAFETY, steps / half)
        return (w, error, fine[2]), numerics, warnings


solve = GlobalModes().solve
