"""Modal superposition under a moving force (eqs 4, 7, 8), for any set of modes
whose shapes are sums of scaled exponentials on each foundation segment.

A :class:`ModeSet` holds, for N modes normalised to unit modal mass
(W_j = 1 in eq. 7), omega_j^2, the modal damping a_j (eq. 9) and, per segment,
the shape terms ``Re sum_m c[j, m] exp(rho[j, m] (xi - anchor[j, m]))`` with
xi the local coordinate. Every term has modulus <= |c| on its segment, so
thousands of modes stay finite.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cases import Case, CaseError, budget, ladder
from cases.steady import entry_sides

from . import duhamel, propagation, statics, uniform_grid

# Elements of the complex temporaries (modes x terms x points or times) evaluated at once:
# 2e6 / 4e6 complex numbers are 32 / 64 MB, far below memory and large enough to vectorise.
SHAPE_CHUNK = 2e6
COORDINATE_CHUNK = 4e6


# arrays of modes x points alive while shapes are evaluated (the result and the terms' exponentials)
SHAPE_WORK = 3


@dataclass(frozen=True)
class SegmentTerms:
    x0: float  # left end of the segment, from the beam's left end
    x1: float
    c: np.ndarray  # (N, m) complex
    rho: np.ndarray  # (N, m) complex
    anchor: np.ndarray  # (N, m) local coordinate where the term has modulus |c|


@dataclass(frozen=True)
class ModeSet:
    """A set of N modes of a beam: their squared frequencies, modal damping and shapes.

    Each shape is kept per segment as scaled exponential terms (:class:`SegmentTerms`), so
    that evaluating it never forms cosh or sinh of a large argument; the shapes have unit
    modal mass. Eq. (8)'s modal coordinates follow from them in closed form.

    Attributes
    ----------
    omega2 : ndarray, shape (N,)
        omega_j^2, (rad/s)^2, ascending.
    a : ndarray, shape (N,)
        The modal damping a_j of eq. (9), 1/s (omega_bj = 2 a_j).
    segments : list of SegmentTerms
        Each segment's terms of every shape.
    """

    omega2: np.ndarray  # (N,)
    a: np.ndarray  # (N,) modal damping, 1/s
    segments: list[SegmentTerms]

    @property
    def count(self) -> int:
        """N, the number of modes."""
        return self.omega2.size

    def truncated(self, n: int) -> "ModeSet":
        """The first n modes (each mode's numbers its own: the same as finding n).

        Parameters
        ----------
        n : int
            How many.

        Returns
        -------
        ModeSet
            Their frequencies, damping and shapes.
        """
        return ModeSet(self.omega2[:n], self.a[:n],
                       [SegmentTerms(s.x0, s.x1, s.c[:n], s.rho[:n], s.anchor[:n])
                        for s in self.segments])

    def shapes(self, x, derivative: int = 0) -> np.ndarray:
        """Mode shapes (or their x-derivatives) at x from the left end: (N, len(x)).

        Parameters
        ----------
        x : array_like
            m from the left end, on the beam (a rounding beyond an end is taken as the end).
        derivative : int, optional
            0 for phi_j, 1 for phi_j', ...

        Returns
        -------
        ndarray
            (N, len(x)), at unit modal mass.
        """
        x = np.asarray(x, float)
        lo, hi = self.segments[0].x0, self.segments[-1].x1
        tol = 1e-12 * (hi - lo)
        x = np.where((x < lo) & (x >= lo - tol), lo, np.where((x > hi) & (x <= hi + tol), hi, x))
        # the shapes, and the terms' temporaries of the same size while one segment is evaluated
        budget.require_array((self.count, x.size, SHAPE_WORK), "points", f"{self.count} mode shapes at {x.size} points")
        out = np.zeros((self.count, x.size))
        for i, seg in enumerate(self.segments):
            last = i == len(self.segments) - 1
            inside = (x >= seg.x0) & ((x <= seg.x1) if last else (x < seg.x1))
            if not inside.any():
                continue
            cols = np.flatnonzero(inside)
            coef = seg.c * seg.rho**derivative
            if uniform_grid.is_uniform(x[cols]):
                out[:, cols] = _factored_terms(coef, seg, x[cols] - seg.x0)
                continue
            step = max(1, int(SHAPE_CHUNK // max(1, coef.size)))  # bound the (N, m, points) temporary
            for lo in range(0, cols.size, step):
                sel = cols[lo:lo + step]
                phase = seg.rho[:, :, None] * ((x[sel] - seg.x0)[None, None, :] - seg.anchor[:, :, None])
                out[:, sel] = np.einsum("nm,nmp->np", coef, np.exp(phase)).real
        return out


def _factored_terms(coef, seg: SegmentTerms, xi) -> np.ndarray:
    """Re sum_m coef exp(rho (xi - anchor)) on a uniform grid xi, (N, P), exactly, from the
    factored exponentials (:func:`analytic.uniform_grid.factored_exponentials`): at point
    c M + m it is Re sum_t (coef near)[n, t, c] far[n, t, m], one real product with inner
    dimension 2 m per mode (Re(a b) = Re a Re b - Im a Im b); 12 x faster than every
    exponential at 1000 modes and 2001 points."""
    near, far, tail = uniform_grid.factored_exponentials(seg.rho, seg.anchor, xi)
    base = coef[:, :, None] * near  # (N, m, C)
    C, M = near.shape[-1], far.shape[-1]
    out = np.empty((coef.shape[0], xi.size))
    left = np.concatenate([base.real, -base.imag], axis=1).transpose(0, 2, 1)  # (N, C, 2 m)
    right = np.concatenate([far.real, far.imag], axis=1)  # (N, 2 m, M)
    out[:, :C * M] = np.matmul(left, right).reshape(coef.shape[0], C * M)
    out[:, C * M:] = np.einsum("nm,nmp->np", coef, tail).real
    return out


def exponential_integral(e, sigma, l):
    """int_0^l exp(e + sigma s) ds for complex arrays, written so that no factor exceeds 1
    when Re e <= 0 and Re(e + sigma l) <= 0 (both ends of a scaled product)."""
    sl = sigma * l
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        small = np.exp(e) * l * duhamel.phi1(np.where(sl.real < 1.0, sl, 0.0))
        large = (np.exp(e + sl) - np.exp(e)) / np.where(sl.real < 1.0, 1.0, sigma)
    return np.where(sl.real < 1.0, small, large)


def square_integral(seg: SegmentTerms) -> np.ndarray:
    """int phi^2 dx over the segment for every mode, in closed form: (N,)."""
    return product_integral(seg, seg)


def product_integral(one: SegmentTerms, other: SegmentTerms) -> np.ndarray:
    """int phi psi dx over a segment for every mode, phi and psi given as terms on the same
    segment, in closed form: (N,).

    Uses Re(A) Re(B) = (Re(AB) + Re(A conj B)) / 2 and the exact integral of
    each product of exponentials, written so that no factor exceeds 1.
    """
    l = one.x1 - one.x0
    c, r, a = one.c, one.rho, one.anchor
    total = np.zeros(c.shape[0])
    for conj in (False, True):
        r2 = np.conj(other.rho) if conj else other.rho
        c2 = np.conj(other.c) if conj else other.c
        sigma = r[:, :, None] + r2[:, None, :]
        e = -(r * a)[:, :, None] - (r2 * other.anchor)[:, None, :]
        total += 0.5 * np.einsum("nm,nk,nmk->n", c, c2, exponential_integral(e, sigma, l)).real
    return total


def projection(modes: ModeSet, mu: float, amp, rho, x_ref: float, lo: float, hi: float) -> np.ndarray:
    """mu int_lo^hi phi_j(x) Re sum_r amp_r exp(rho_r (x - x_ref)) dx for every mode: (N,).

    The modal coordinate of an initial field given as exponentials (unit modal mass), in
    closed form segment by segment with Re(A) Re(B) = (Re(AB) + Re(A conj B)) / 2. Each field
    term must decay away from x_ref over [lo, hi], as the steady state's do on their side.
    """
    amp, rho = np.asarray(amp, complex), np.asarray(rho, complex)
    total = np.zeros(modes.count)
    for seg in modes.segments:
        a, b = max(seg.x0, lo), min(seg.x1, hi)
        if b <= a:
            continue
        for conj in (False, True):
            A, R = (np.conj(amp), np.conj(rho)) if conj else (amp, rho)
            # exponent at x = a: rho_m (a - x0 - anchor_m) + R (a - x_ref); slope rho_m + R
            e = (seg.rho * (a - seg.x0 - seg.anchor))[:, :, None] + (R * (a - x_ref))[None, None, :]
            sigma = seg.rho[:, :, None] + R[None, None, :]
            total += 0.5 * np.einsum("nm,k,nmk->n", seg.c, A, exponential_integral(e, sigma, b - a)).real
    return mu * total


def initial_state(modes: ModeSet, case: Case, v: float) -> tuple[np.ndarray, np.ndarray]:
    """(q, q') of every mode at t = 0: zero from rest; the projection of the steady field and
    its velocity (:func:`cases.steady.entry_sides`) for ``entry = "steady"``, in the units of
    :func:`coordinates` (which carry P)."""
    if case.load.entry != "steady":
        return np.zeros(modes.count), np.zeros(modes.count)
    q0, dq0 = np.zeros(modes.count), np.zeros(modes.count)
    for side in entry_sides(case, v):
        q0 += projection(modes, case.beam.mu, side.amp, side.rho, case.load_start, side.lo, side.hi)
        dq0 += projection(modes, case.beam.mu, side.amp_t, side.rho, case.load_start, side.lo, side.hi)
    return q0, dq0


def modal_damping(case: Case, omega2: np.ndarray, method: str, translational=None) -> np.ndarray:
    """a_j of eq. (9) for the damping kinds that keep the modes uncoupled (the modes of the
    whole beam: a half-beam's junction force would carry a Rayleigh beta K term of its own).

    Dashpots c act on w only: a_j = c int phi_j^2 dx / 2 = (c / 2 mu) times the share of the
    unit modal mass in translation (``translational``, 1 without rotary inertia).
    """
    d = case.damping
    if d.kind == "none":
        return np.zeros_like(omega2)
    if d.kind == "viscous":
        share = 1.0 if translational is None else np.asarray(translational, float)
        return np.full_like(omega2, d.c / (2.0 * case.beam.mu)) * share
    if d.kind == "log_decrement":
        # omega_bj = theta f_j, f_j = omega_j / (2 pi)
        return d.log_decrement * np.sqrt(omega2) / (2.0 * np.pi)
    if d.kind == "rayleigh":
        # C = alpha M + beta K is diagonal in the undamped modes (unit modal mass, modal stiffness
        # omega_j^2, the foundation and any rotary inertia included), so 2 a_j = alpha + beta omega_j^2
        return 0.5 * (d.alpha + d.beta * np.asarray(omega2, float))
    raise CaseError(f"{method}: damping kind {d.kind!r} cannot be represented "
                    f"(use none, c, log_decrement or alpha/beta)")


def load_path(case: Case, v: float):
    """The load's passes over the segments: (segment index, t_in, t_out, xi_in)."""
    edges = np.asarray(case.edges)
    d = case.load.direction
    x = case.load_start
    t = 0.0
    i = case.segment_at(x) if d > 0 else _segment_left_of(case, x)
    passes = []
    while 0 <= i < len(case.foundation):
        x_exit = edges[i + 1] if d > 0 else edges[i]
        dt = abs(x_exit - x) / v
        if dt > 0:
            passes.append((i, t, t + dt, x - edges[i]))
        t += dt
        x = x_exit
        i += d
    return passes


def _segment_left_of(case: Case, x: float) -> int:
    for i, left in enumerate(case.edges[:-1]):
        if x <= case.edges[i + 1] and x > left:
            return i
    return 0


def coordinates(modes: ModeSet, case: Case, v: float, times, velocity: bool = False):
    """Modal coordinates P q_j(t), (N, T), the closed-form eq. (8) segment by segment; with
    ``velocity`` the pair (q, q').

    Each segment contributes its forced response while the load is on it and
    the free vibration from its exit state afterwards (summing states, never
    subtracting large exponentials).
    """
    times = np.atleast_1d(np.asarray(times, float))
    N = modes.count
    a = modes.a[:, None, None]
    w2 = modes.omega2[:, None, None]
    q = np.zeros((N, times.size))
    dq = np.zeros((N, times.size))
    d = case.load.direction
    for i, t_in, t_out, xi_in in load_path(case, v):
        seg = modes.segments[i]
        s = seg.rho * (d * v)
        e0 = seg.rho * (xi_in - seg.anchor)
        span = t_out - t_in
        qe, dqe = duhamel.forced(s, e0, modes.a[:, None], modes.omega2[:, None], span)
        qe = np.einsum("nm,nm->n", seg.c, qe).real
        dqe = np.einsum("nm,nm->n", seg.c, dqe).real
        tau = times - t_in
        on = (tau >= 0) & (tau <= span)
        if on.any():
            chunk = max(1, int(COORDINATE_CHUNK // max(1, N * seg.c.shape[1])))
            idx = np.flatnonzero(on)
            for lo in range(0, idx.size, chunk):
                sel = idx[lo:lo + chunk]
                qq, vv = duhamel.forced(s[:, :, None], e0[:, :, None], a, w2, tau[sel][None, None, :])
                q[:, sel] += np.einsum("nm,nmt->nt", seg.c, qq).real
                if velocity:
                    dq[:, sel] += np.einsum("nm,nmt->nt", seg.c, vv).real
        off = tau > span
        if off.any():
            qf, vf = duhamel.free(qe[:, None], dqe[:, None], modes.a[:, None], modes.omega2[:, None],
                                  tau[off][None, :] - span)
            q[:, off] += qf
            dq[:, off] += vf
    out, dout = case.load.P * q, case.load.P * dq
    if case.load.entry == "steady":  # the track already moving: the initial state vibrates freely
        q0, dq0 = initial_state(modes, case, v)
        fq, fv = duhamel.free(q0[:, None], dq0[:, None], modes.a[:, None], modes.omega2[:, None],
                              np.maximum(times, 0.0)[None, :])
        out += fq
        dout += fv
    return (out, dout) if velocity else out


def load_position(case: Case, v: float, times) -> tuple[np.ndarray, np.ndarray]:
    """Load position from the left end at each time, and whether it is on the beam."""
    times = np.asarray(times, float)
    if v == 0:  # a vehicle standing still: on the beam for good
        return np.full(times.shape, float(case.load_start)), times >= 0
    on = (times >= 0) & (times <= case.load_exit_time * case.load.v / v)
    return case.load_start + case.load.direction * v * times, on


# The truncation estimate compares the series at N, N/2 and N/4 modes: with an error ~ N^-p,
# err(N) ~ |w_N - w_N/2| / (2^p - 1), p from the ratio of the two differences, times
# TRUNCATION_SAFETY. p is kept within [MIN_ORDER, MAX_ORDER]: at most 4, the lowest order the
# corrected series shows on the bundled cases (4.1 to 5.6, benchmarks/global_modes.py), since
# an N/4 series short of the asymptotic range fits too high an order (cantilever, 50 modes:
# 0.5 x the true error unclamped); at least 1 where the series is not converging yet.
MIN_ORDER, MAX_ORDER = 1.0, 4.0
TRUNCATION_SAFETY = 2.0


def field(modes: ModeSet, case: Case, v: float, x, times, static: bool = True,
          estimate: bool = False, green=None, phi=None):
    """w(x, t), (len(times), len(x)), by eqs (4), (8), with the quasi-static correction.

    With ``static`` the retained modes' static part is replaced by the exact static
    deflection of the whole beam (:func:`analytic.statics.green`) under the load's current
    position: w = sum_N phi q + P (G(x, x_P) - sum_N phi(x) phi(x_P) / omega^2), so the
    truncation error at the load falls from O(N^-3) to the dynamic remainder (``green``:
    another static solution with the signature of statics.green). With
    ``estimate`` also returns the method's own estimate of its truncation error as a
    fraction of the peak of abs(w) and its error field (:func:`truncation_estimate` on the series
    cut at N, N/2, N/4): (w, estimate, error).

    Parameters
    ----------
    modes : ModeSet
        The kept modes, their damping included.
    case : cases.Case
        The beam and its load (one force; :func:`analytic.envelope.train_snapshots` sums a train).
    v : float
        m/s.
    x : array_like
        Points, m from the left end.
    times : array_like
        s from the load's entry.
    static : bool
        Whether the quasi-static correction is added.
    estimate : bool
        Whether the truncation estimate and its error field are returned too.
    green : callable, optional
        The static solution, ``green(case, x_load, x)``; default :func:`analytic.statics.green`.
    phi : ndarray, optional
        ``modes.shapes(x)``, if the caller keeps them (``analytic.global_modes.kept_shapes``).

    Returns
    -------
    w : ndarray, shape (len(times), len(x))
        m, downward positive.
    estimate, error : float and ndarray
        Only with ``estimate``.
    """
    x = np.asarray(x, float)
    phi = modes.shapes(x) if phi is None else phi
    q = coordinates(modes, case, v, times)
    counts = [modes.count, max(1, modes.count // 2), max(1, modes.count // 4)] if estimate else [modes.count]
    w = [q[:n].T @ phi[:n] for n in counts]
    if static:
        xp, on = load_position(case, v, times)
        if on.any():
            for wn, r in zip(w, residual(modes, case, xp[on], x, phi, counts, green)):
                wn[on] += case.load.P * r
    if not estimate:
        return w[0]
    return (w[0], *truncation_estimate(*w))


def residual(modes, case: Case, x_load, x, phi=None, counts=None, green=None) -> list[np.ndarray]:
    """The left-out modes' static flexibility R(x, s) = G(x, s) - sum_(j < n) phi_j(x) phi_j(s) /
    omega_j^2 (eq. 8's quasi-static correction per unit force) for every force position s in
    ``x_load`` and point x: (len(x_load), len(x)), one array per mode count n of ``counts``
    (default: all the modes). ``phi`` are the shapes at x if the caller has them; ``green`` a
    static solution with the signature of :func:`analytic.statics.green` (default: it).
    ``modes`` is anything with ``shapes`` and ``omega2`` (a half's modes too)."""
    phi = modes.shapes(x) if phi is None else phi
    share = modes.shapes(x_load) / modes.omega2[:, None]  # (N, S)
    G = (green or statics.green)(case, x_load, x)
    return [G - share[:n].T @ phi[:n] for n in (counts or [modes.omega2.size])]


def truncation_estimate(w_full, w_half, w_quarter) -> tuple[float, np.ndarray]:
    """The error of w_full as a fraction of its peak, from the series at N, N/2 and N/4 modes,
    and the error field it bounds: TRUNCATION_SAFETY (w_N - w_N/2) / (2^p - 1), signed, so that
    the fields of superposed solutions superpose too (:func:`cases.method.superpose`)."""
    zero = np.zeros_like(w_full)
    peak = np.max(np.abs(w_full)) if w_full.size else 0.0
    if peak == 0:
        return 0.0, zero
    d1, d2 = np.max(np.abs(w_full - w_half)), np.max(np.abs(w_half - w_quarter))
    if d1 == 0:
        return 0.0, zero
    order = ladder.fitted_order(d1, d2, MIN_ORDER, MAX_ORDER)
    error = ladder.error(w_full, w_half, order, TRUNCATION_SAFETY)
    return float(np.abs(error).max() / peak), error


def passes(modes: ModeSet, case: Case, v: float, t_start: float = 0.0) -> list[propagation.Pass]:
    """The load's passes over the segments (:func:`load_path`) as the modal forcing's terms,
    the load entering at t_start."""
    d = case.load.direction
    out = []
    for i, t_in, t_out, xi_in in load_path(case, v):
        seg = modes.segments[i]
        out.append(propagation.Pass(seg.c, seg.rho * (d * v), seg.rho * (xi_in - seg.anchor),
                                    t_in + t_start, t_out + t_start))
    return out


def coordinates_on_grid(modes: ModeSet, case: Case, v: float, dt: float, steps: int, project=None,
                        t_start: float = 0.0, velocity: bool = False, first: int = 0):
    """P q_j(t_k) at t_k = k dt, k = 0..steps: the closed forms of :func:`coordinates` by the
    exact moving-force pass over blocks of steps (:func:`analytic.propagation.on_grid`).

    The load enters ``case`` at t_start (0: as the case says); the initial state (at rest, or
    the steady entry's, :func:`initial_state`) belongs to t = 0. With ``project`` (R, N) only
    project @ q is kept: (R, steps + 1). With ``velocity`` the pair (q, q'); from ``first`` on
    only (k = first .. steps), if given.
    """
    return propagation.on_grid(modes, case.load.P, passes(modes, case, v, t_start), dt, steps,
                               initial_state(modes, case, v), project, velocity, first)
