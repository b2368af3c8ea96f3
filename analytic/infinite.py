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

import time

import numpy as np

from cases import Beam, Case, CaseError, Run, RunResult, critical_velocity
from cases import numerics as num

from . import steady_state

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


def frequency_grid(EI, mu, k1, k2, c, v, times, omega_max=None, T=None, eta_T=14.0, margin=40.0):
    """The documented choices: (omega_k, eta, d_omega) for the requested times."""
    times = np.atleast_1d(np.asarray(times, float))
    # the radiation starts once the steady-state shapes of both halves reach the junction:
    # start the window where the slowest-decaying of their terms is down by e^-margin
    beam = Beam(E=EI, I=1.0, mu=mu)
    rates = [np.abs(steady_state.roots(beam, k, v, c, radiation=(c == 0))[0].real) for k in (k1, k2)]
    decay = min(r[r > 0].min() for r in rates if np.any(r > 0))
    t_first = min(times.min(), 0.0) - margin / (decay * v)
    T = 3.0 * (max(times.max(), 0.0) - t_first) if T is None else T
    if omega_max is None:
        beta_max = _beta(EI, max(k1, k2))
        omega_max = 8.0 * max(v * beta_max * np.sqrt(2), np.sqrt(max(k1, k2) / mu))
    d_omega = 2 * np.pi / T
    omega = (np.arange(int(np.ceil(omega_max / d_omega))) + 0.5) * d_omega
    return omega, eta_T / T, d_omega


def response(EI, mu, k1, k2, c, v, P, x, times, omega_max=None, T=None, eta_T=14.0, margin=40.0):
    """w(x, t) (len(times), len(x)) for the load crossing x = 0 at t = 0 moving right."""
    x = np.asarray(x, float)
    times = np.atleast_1d(np.asarray(times, float))
    omega, eta, d_omega = frequency_grid(EI, mu, k1, k2, c, v, times, omega_max, T, eta_T, margin)
    B, r = radiation_spectrum(EI, mu, k1, k2, c, v, omega - 1j * eta)
    out = np.empty((times.size, x.size))
    left = x < 0
    for i, t in enumerate(times):
        out[i] = _radiation(B, r, omega - 1j * eta, t, x, left) * d_omega / np.pi
        out[i] += _steady(EI, mu, k1, k2, c, v, 1.0, x, t)
    return P * out


def _radiation(B, r, Omega, t, x, left):
    """Re sum_k B_k exp(r x) exp(i Omega_k t); exp(i Omega t) carries the window's e^(eta t)."""
    phase = np.exp(1j * Omega * t)
    R = np.zeros(x.size)
    for cols, idx in ((np.flatnonzero(left), [0, 1]), (np.flatnonzero(~left), [2, 3])):
        if cols.size:
            coef = B[:, idx] * phase[:, None]
            step = max(1, int(4e6 // max(1, coef.size)))
            for lo in range(0, cols.size, step):
                c = cols[lo:lo + step]
                E = np.exp(r[:, idx][:, :, None] * x[c][None, None, :])
                R[c] = np.einsum("nm,nmx->x", coef, E).real
    return R


def _steady(EI, mu, k1, k2, c, v, P, x, t):
    beam = Beam(E=EI, I=1.0, mu=mu)
    out = np.empty(x.size)
    left = x < 0
    xi = x - v * t
    out[left] = steady_state.deflection(beam, k1, v, c, P, xi[left])
    out[~left] = steady_state.deflection(beam, k2, v, c, P, xi[~left])
    return out


def _beta(EI, k):
    return (k / (4 * EI)) ** 0.25


def solve(case: Case, run: Run, numerics: dict | None = None) -> RunResult:
    """The run contract: the case's two stiffnesses on an infinite beam; lengths set only x."""
    t0 = time.perf_counter()
    if len(case.foundation) != 2:
        raise CaseError(f"{METHOD}: needs exactly two segments (one stiffness change), the case has "
                        f"{len(case.foundation)}")
    opts = num.options(numerics, METHOD, {"points": 4001, "omega_max": None, "window": None})
    points = num.positive_int(opts, "points", METHOD, minimum=2)
    d = case.damping
    if d.kind not in ("none", "viscous"):
        raise CaseError(f"{METHOD}: damping kind {d.kind!r} cannot be represented (none or uniform c)")
    k1, k2 = case.foundation[0].k, case.foundation[1].k
    if min(k1, k2) <= 0:
        raise CaseError(f"{METHOD}: both stiffnesses must be positive, got {k1:g} and {k2:g}")
    vcr = min(critical_velocity(case.beam, k) for k in (k1, k2))
    if d.c == 0.0 and run.v >= vcr:
        raise CaseError(f"{METHOD}: without damping the infinite beam has no steady state at v = {run.v:g} "
                        f">= v_cr = {vcr:g} m/s; add damping c")
    if run.v <= 0:
        raise CaseError(f"{METHOD}: v must be positive, got {run.v!r}")
    dirn = case.load.direction
    x = np.linspace(case.from_left(0.0), case.from_left(case.length), points)
    times = np.array([p / run.v * dirn for p in run.positions])
    EI, mu = case.beam.EI, case.beam.mu
    omega_max = opts["omega_max"]
    window = opts["window"]
    if dirn > 0:
        w = response(EI, mu, k1, k2, d.c, run.v, case.load.P, x, times, omega_max, window)
    else:  # the mirror image: x -> -x swaps the stiffnesses
        w = response(EI, mu, k2, k1, d.c, run.v, case.load.P, -x, times, omega_max, window)
    return RunResult(method=METHOD, v=run.v, x=x, positions=np.asarray(run.positions), w=w,
                     runtime_s=time.perf_counter() - t0, numerics={"points": points})
