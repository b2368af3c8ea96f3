"""Infinite beam with a stiffness change under a moving force, in the frequency domain.

k = k_1 for x < 0 and k_2 for x > 0; the load P moves at v and crosses x = 0 at t = 0.
At each frequency the response in half j is the moving force's particular solution plus
the two homogeneous waves that decay away from the junction, joined by continuity of
W, W', W'', W''' at x = 0. The particular parts are exactly the steady states of
infinite homogeneous beams on k_1 and k_2 (:mod:`analytic.steady_state`); what the
junction adds, the transition radiation, is summed over frequency:

    R(x, t) = e^(eta t) (d omega / pi) Re sum_k B_m(Omega_k) exp(r_m x + i omega_k t),
    Omega_k = omega_k - i eta,   omega_k = (k + 1/2) d omega.

The shift -i eta (the exponential window) makes the sum exact for the causal radiation:
it picks the outgoing waves (the limit c -> 0+ for an undamped beam) and damps the
aliases from later times by e^(-eta T), T = 2 pi / d omega. The window starts before
the radiation does: while the load is far from the junction R is of order
exp(-beta v |t|). Documented choices: T = 3 x (latest time - earliest time), with the
earliest time where the load is 40 decay lengths of the slowest steady-state term
before the junction;
eta T = 14 (aliases below 1e-6); omega up to 8 x the largest of v beta and sqrt(k/mu).

>>> from cases import load
>>> r = solve(load("case_study_2"), load("case_study_2").runs[0], {"points": 201})
>>> r.w.shape
(5, 201)
"""
from __future__ import annotations

import numpy as np

from cases import Beam, Method, Option, Solution
from cases.model import THEORIES

from . import steady_state, uniform_grid
from .options import POINTS

METHOD = "infinite"


def _roots(EI, mu, k, c, Omega):
    """The four roots of EI r^4 + k - mu Omega^2 + i c Omega = 0, (N, 4)."""
    lam = -(k - mu * Omega**2 + 1j * c * Omega) / EI
    base = lam ** 0.25
    return base[:, None] * np.array([1, 1j, -1, -1j])[None, :]


def radiation_spectrum(EI, mu, k1, k2, c, v, Omega):
    """B (N, 4) and r (N, 4): the waves [two growing to the right (left half), two decaying]."""
    D1 = EI * (Omega / v) ** 4 - mu * Omega**2 + k1 + 1j * c * Omega
    D2 = EI * (Omega / v) ** 4 - mu * Omega**2 + k2 + 1j * c * Omega
    A1, A2 = 1.0 / (v * D1), 1.0 / (v * D2)  # particular amplitudes per unit P
    rl = _roots(EI, mu, k1, c, Omega)
    rr = _roots(EI, mu, k2, c, Omega)
    # left half keeps the two roots with Re r > 0, the right half those with Re r < 0
    left = np.take_along_axis(rl, np.argsort(-rl.real, axis=1)[:, :2], axis=1)
    right = np.take_along_axis(rr, np.argsort(rr.real, axis=1)[:, :2], axis=1)
    r = np.concatenate([left, right], axis=1)
    scale = np.abs(r).max(axis=1)
    n = np.arange(4)
    rs = r / scale[:, None]
    Mat = rs[:, None, :] ** n[None, :, None] * np.array([1, 1, -1, -1])[None, None, :]
    s = (-1j * Omega / v) / scale
    rhs = (A2 - A1)[:, None] * s[:, None] ** n[None, :]
    B = np.linalg.solve(Mat, rhs[:, :, None])[:, :, 0]
    return B, r


def theory_radiation_spectrum(beam: Beam, k1, k2, c, v, Omega):
    """:func:`radiation_spectrum` for a Rayleigh or Timoshenko beam: B (N, 4) and r (N, 4).

    At e^(i Omega t) the state y = (w, theta, M, V) obeys y' = A y + b q with
    w' = theta + V / S, theta' = M / EI, M' = -V + J Omega^2 theta, V' = -lambda w - q,
    lambda = mu Omega^2 - i c Omega - k (J and S as in :mod:`analytic.theory_segments`).
    The waves are A's eigenpairs (eigenvectors scaled to w = 1), the two decaying away from
    the junction on each side; the moving force's particular state is
    (r_p - A)^-1 b / v e^(r_p x), r_p = -i Omega / v; the junction keeps the whole state
    continuous (for Timoshenko w'' jumps with k, so w's derivatives would not do)."""
    EI, mu, J, S = beam.EI, beam.mu, beam.rotary_inertia, beam.shear_stiffness
    N = Omega.size
    shear = 0.0 if np.isinf(S) else 1.0 / S
    r_p = -1j * Omega / v
    states, waves = [], []
    for k, keep_right in ((k1, False), (k2, True)):
        lam = mu * Omega**2 - 1j * c * Omega - k
        A = np.zeros((N, 4, 4), complex)
        A[:, 0, 1], A[:, 0, 3], A[:, 1, 2] = 1.0, shear, 1.0 / EI
        A[:, 2, 1], A[:, 2, 3], A[:, 3, 0] = J * Omega**2, -1.0, -lam
        b = np.zeros((N, 4, 1), complex)
        b[:, 3, 0] = -1.0 / v
        particular = np.linalg.solve(r_p[:, None, None] * np.eye(4) - A, b)[:, :, 0]
        r, vec = np.linalg.eig(A)
        order = np.argsort(r.real if keep_right else -r.real, axis=1)[:, :2]  # decaying away from 0
        r = np.take_along_axis(r, order, axis=1)
        vec = np.take_along_axis(vec, order[:, None, :], axis=2)
        vec = vec / vec[:, :1, :]  # w = 1: B are the waves' w amplitudes
        states.append(particular)
        waves.append((r, vec))
    (rl, vl), (rr, vr) = waves
    Mat = np.concatenate([vl, -vr], axis=2)
    rhs = states[1] - states[0]
    scale = np.abs(Mat).max(axis=2)
    B = np.linalg.solve(Mat / scale[:, :, None], (rhs / scale)[:, :, None])[:, :, 0]
    return B, np.concatenate([rl, rr], axis=1)


# The documented window choices (module docstring): aliases damped by e^-ETA_T, the window
# opening where the slowest steady-state term is down by e^-MARGIN, a period of PERIOD_FACTOR
# times the span of requested times, frequencies up to OMEGA_FACTOR times the largest of
# v beta sqrt(2) and sqrt(k / mu).
ETA_T = 14.0
RADIATION_CHUNK = 4e6  # complex elements (frequencies x waves x points) evaluated at once
MARGIN = 40.0
PERIOD_FACTOR = 3.0
OMEGA_FACTOR = 8.0


def frequency_grid(beam: Beam, k1, k2, c, v, times, omega_max=None, T=None, eta_T=ETA_T, margin=MARGIN):
    """The documented choices: (omega_k, eta, d_omega) for the requested times."""
    times = np.atleast_1d(np.asarray(times, float))
    EI, mu = beam.EI, beam.mu
    # the radiation starts once the steady-state shapes of both halves reach the junction:
    # start the window where the slowest-decaying of their terms is down by e^-margin
    t_first = min(times.min(), 0.0) - quiet_time(beam, k1, k2, c, v, margin)
    T = PERIOD_FACTOR * (max(times.max(), 0.0) - t_first) if T is None else T
    if omega_max is None:
        beta_max = _beta(EI, max(k1, k2))
        omega_max = OMEGA_FACTOR * max(v * beta_max * np.sqrt(2), np.sqrt(max(k1, k2) / mu))
    d_omega = 2 * np.pi / T
    omega = (np.arange(int(np.ceil(omega_max / d_omega))) + 0.5) * d_omega
    return omega, eta_T / T, d_omega


def quiet_time(beam: Beam, k1, k2, c, v, margin=MARGIN) -> float:
    """How long before the crossing the radiation is below e^-margin (s): the time the load
    takes to come margin decay lengths of the slowest steady-state term from the junction."""
    rates = [np.abs(steady_state.roots(beam, k, v, c, radiation=(c == 0))[0].real) for k in (k1, k2)]
    decay = min(r[r > 0].min() for r in rates if np.any(r > 0))
    return margin / (decay * v)


def response(beam: Beam, k1, k2, c, v, P, x, times, omega_max=None, T=None, eta_T=ETA_T, margin=MARGIN):
    """w(x, t) (len(times), len(x)) for the load crossing x = 0 at t = 0 moving right.

    Times more than :func:`quiet_time` before the crossing carry no radiation (below
    e^-margin): they take the steady parts alone and do not widen the frequency grid (a
    train's trailing axles, seconds before their crossing, would otherwise refine it)."""
    x = np.asarray(x, float)
    times = np.atleast_1d(np.asarray(times, float))
    out = np.empty((times.size, x.size))
    left = x < 0
    loud = times >= -quiet_time(beam, k1, k2, c, v, margin)
    for i in np.flatnonzero(~loud):
        out[i] = _steady(beam, k1, k2, c, v, x, times[i])
    if loud.any():
        omega, eta, d_omega = frequency_grid(beam, k1, k2, c, v, times[loud], omega_max, T, eta_T, margin)
        if beam.theory == "euler-bernoulli":
            B, r = radiation_spectrum(beam.EI, beam.mu, k1, k2, c, v, omega - 1j * eta)
        else:
            B, r = theory_radiation_spectrum(beam, k1, k2, c, v, omega - 1j * eta)
        rows = np.flatnonzero(loud)
        out[rows] = _radiation(B, r, omega - 1j * eta, times[rows], x, left) * d_omega / np.pi
        for i in rows:
            out[i] += _steady(beam, k1, k2, c, v, x, times[i])
    return P * out


def _radiation(B, r, Omega, times, x, left):
    """Re sum_k B_k exp(r x) exp(i Omega_k t) at every time, (T, X); exp(i Omega t) carries the
    window's e^(eta t). Each half sums its own two waves (:func:`_wave_sum`)."""
    times = np.atleast_1d(np.asarray(times, float))
    phase = np.exp(1j * Omega[None, :] * times[:, None])  # (T, N)
    R = np.zeros((times.size, x.size))
    for cols, idx in ((np.flatnonzero(left), [0, 1]), (np.flatnonzero(~left), [2, 3])):
        if cols.size:
            coef = (phase[:, :, None] * B[None, :, idx]).reshape(times.size, -1)  # (T, N * 2)
            R[:, cols] = _wave_sum(coef, r[:, idx].reshape(-1), x[cols])
    return R


def _wave_sum(coef, rates, x) -> np.ndarray:
    """Re sum_k coef[t, k] exp(rates_k x_p), (T, P), for waves that decay away from x = 0 on
    the points' side (|exp(rates x)| <= 1 there).

    The exponentials are the cost (frequencies x points of them). On a uniform grid they are
    factored (:func:`analytic.uniform_grid.factored_exponentials`): exp(rates x_(c M + m)) =
    near[k, c] far[k, m], and the sum over waves is one matrix product of (coef far) by near.
    Any other grid takes every exponential."""
    T, K, P = coef.shape[0], rates.size, x.size
    order = np.argsort(x, kind="stable")
    xs = x[order]
    out = np.empty((T, P))
    if not uniform_grid.is_uniform(xs):
        step = max(1, int(RADIATION_CHUNK // max(1, K)))
        for lo in range(0, P, step):
            out[:, lo:lo + step] = (coef @ np.exp(rates[:, None] * xs[None, lo:lo + step])).real
    else:
        near, far, tail = uniform_grid.factored_exponentials(rates, 0.0, xs)
        C, M = near.shape[1], far.shape[1]
        rows = max(1, int(RADIATION_CHUNK // max(1, K * M)))  # times a block: (rows M, K) complex
        for lo in range(0, T, rows):
            c = coef[lo:lo + rows]
            scaled = (c[:, None, :] * far.T[None, :, :]).reshape(-1, K)  # (t M, K)
            block = (scaled @ near).real.reshape(c.shape[0], M, C)  # [t, m, c]: point c M + m
            out[lo:lo + rows, :C * M] = block.transpose(0, 2, 1).reshape(c.shape[0], C * M)
        out[:, C * M:] = (coef @ tail).real
    result = np.empty_like(out)
    result[:, order] = out
    return result


def _steady(beam: Beam, k1, k2, c, v, x, t):
    """The particular parts per unit load: each half's own steady state."""
    out = np.empty(x.size)
    left = x < 0
    xi = x - v * t
    out[left] = steady_state.deflection(beam, k1, v, c, 1.0, xi[left])
    out[~left] = steady_state.deflection(beam, k2, v, c, 1.0, xi[~left])
    return out


def _beta(EI, k):
    return (k / (4 * EI)) ** 0.25


class InfiniteBeam(Method):
    """The infinite beam with the case's stiffness change, solved in the frequency domain with
    an exponential window; the particular parts are closed-form steady states. No supports:
    the reference for how long a finite model must be."""

    name = METHOD
    summary = ("infinite beam with the case's stiffness change, frequency domain with an exponential "
               "window, particular parts as closed-form steady states")
    style = dict(color="tab:green", lw=1.0, ls="-.")
    judged = False  # a beam without supports: a reference, not the same problem
    segments = (2, 2)
    damping = frozenset({"none", "viscous"})
    entries = frozenset({"rest", "steady"})  # an infinite beam is in the steady state at any entry
    unbounded = True
    theories = frozenset(THEORIES)  # theory_radiation_spectrum: the waves and junction of each theory
    options = (POINTS,
               Option("omega_max", "float", None, "highest frequency summed, rad/s (default: 8 x max(v beta "
                      "sqrt 2, sqrt(k/mu)))", positive=True),
               Option("window", "float", None, "period T of the frequency grid, s (default: 3 x the span "
                      "of requested times)", positive=True))

    def _applicability(self, case, v, options=None):
        ks = [s.k for s in case.foundation]
        if min(ks) <= 0:
            return f"{METHOD}: both stiffnesses must be positive, got {ks[0]:g} and {ks[1]:g}"
        if v is not None and case.damping.c == 0.0:
            for k in ks:
                why = steady_state.steady_state_exists(case.beam, k, v, 0.0)
                if why:
                    return (f"{METHOD}: without damping the infinite beam has no steady state at "
                            f"v = {v:g} m/s ({why}); add damping c")
        return None

    def _solve(self, case, run, options, times, prepared):
        k1, k2 = case.foundation[0].k, case.foundation[1].k
        dirn = case.load.direction
        x = np.linspace(case.from_left(0.0), case.from_left(case.length), options["points"])
        # this method's clock: the load crosses x = 0 (the change) at t = 0
        times = np.asarray(times, float) + (case.load_start - case.origin) * dirn / run.v
        args = (case.damping.c, run.v, case.load.P)
        grid = (options["omega_max"], options["window"])
        if dirn > 0:
            w = response(case.beam, k1, k2, *args, x, times, *grid)
        else:  # the mirror image: x -> -x swaps the stiffnesses
            w = response(case.beam, k2, k1, *args, -x, times, *grid)
        return Solution(x=x, w=w, x_relative=True, numerics={"points": options["points"]})


solve = InfiniteBeam().solve
