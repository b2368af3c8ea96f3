"""The junction of Section 3.2: the unknown force F(t) and moment M(t) that join two half-beams.

F acts downward on the left half and upward on the right one; M is conjugate to the
slope. Half i receives s_i (F phi_J + M phi_J') as modal force (s = +1 left, -1 right).
Unlike eqs (23)-(24), nothing re-sums the force history: the moving load's part of every
modal coordinate is closed-form (:mod:`analytic.half_modes`), and the junction part is
propagated exactly over each step by the damped oscillator's transition for a force held
constant (or linear) over the step, in the modes' complex diagonal form
(:mod:`analytic.diagonal`), so a step costs O(modes).

The displacement and slope at the junction at the constraint time are known + s_i B_i
[F; M], so continuity gives [F; M] = -(B_L + B_R)^-1 (known_L - known_R): one constant
2 x 2 inverse for the whole run.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg.blas import ddot, zaxpy

from cases import Case, CaseError

from . import diagonal, duhamel
from .half_modes import Half, load_coordinates, load_junction_history, local_load

METHOD = "half-beams"
FORCES = ("constant", "linear")
# Snapshot times within this fraction of a step of a step's end belong to that step.
TIME_SLACK = 1e-9


@dataclass(frozen=True)
class Joint:
    """Junction forces and modal coordinates at the requested times."""
    times: np.ndarray
    F: np.ndarray  # junction force on the left half (N, downward); the right half gets -F
    M: np.ndarray  # junction moment on the left half (N m, conjugate to w'); the right gets -M
    q: tuple  # per half: (N_h, T) modal coordinates (load + junction parts)
    steps: int
    dynamic: tuple = ()  # per half: modes stepped dynamically (the rest answer the junction statically)


@dataclass(frozen=True)
class StepOperators:
    """Exact one-step maps of every mode over tau (all arrays (N,)).

    State transition (q, q') -> (qq q + qv q', vq q + vv q') of the free oscillator, and the
    response from rest to a unit force held constant (qc, vc) or rising linearly from 0 to 1
    over tau (qr, vr), from :func:`analytic.duhamel.ramp`.
    """
    qq: np.ndarray
    qv: np.ndarray
    vq: np.ndarray
    vv: np.ndarray
    qc: np.ndarray
    vc: np.ndarray
    qr: np.ndarray
    vr: np.ndarray

    @classmethod
    def over(cls, a, omega2, tau) -> "StepOperators":
        qc, vc = duhamel.ramp(1.0, 0.0, a, omega2, tau)
        qr, vr = duhamel.ramp(0.0, 1.0 / tau, a, omega2, tau)
        return cls(*duhamel.transitions(a, omega2, tau), qc, vc, qr, vr)

    def free(self, q, vel):
        return self.qq * q + self.qv * vel, self.vq * q + self.vv * vel

    def after(self, q, vel, held, rise=None):
        """(q, q') after tau from (q, q'), under the modal forces ``held`` (N,) constant over
        tau plus, if given, ``rise`` (N,) reached linearly from 0 at its end: a snapshot within
        a step of the half-beams' junction or a vehicle's contacts."""
        qn, vn = self.free(q, vel)
        qn, vn = qn + held * self.qc, vn + held * self.vc
        if rise is not None:
            qn, vn = qn + rise * self.qr, vn + rise * self.vr
        return qn, vn


@dataclass(frozen=True)
class _Dynamic:
    """The modes of both halves stepped dynamically, as one vector; the side's sign is folded
    into the junction shapes."""
    a: np.ndarray
    omega2: np.ndarray
    phi_j: np.ndarray
    dphi_j: np.ndarray

    @classmethod
    def of(cls, halves, dyns) -> "_Dynamic":
        signs = (1.0, -1.0)
        return cls(np.concatenate([h.a[d] for h, d in zip(halves, dyns)]),
                   np.concatenate([h.omega2[d] for h, d in zip(halves, dyns)]),
                   np.concatenate([s * h.phi_j[d] for s, h, d in zip(signs, halves, dyns)]),
                   np.concatenate([s * h.dphi_j[d] for s, h, d in zip(signs, halves, dyns)]))

    def force(self, F, M):
        """Modal force of the junction loads F, M."""
        return F * self.phi_j + M * self.dphi_j


def junction_static(h: Half, static: bool, dyn) -> np.ndarray:
    """Exact static flexibility at the junction minus the dynamic modes' share (2, 2)."""
    g = np.stack([h.phi_j, h.dphi_j])
    if not static:  # without the correction, the fast modes still answer quasi-statically
        return (g[:, ~dyn] / h.omega2[~dyn]) @ g[:, ~dyn].T
    flex = np.array([h.static_shapes([h.junction], d)[:, 0] for d in (0, 1)])
    return flex - (g[:, dyn] / h.omega2[dyn]) @ g[:, dyn].T


def _known_and_flexibility(case: Case, halves, dyns, v: float, dt: float, steps: int, static: bool):
    """Junction (w, w') from the load alone, left minus right (2, steps) at the step ends, and
    the static part of the junction flexibility (2, 2)."""
    check = dt * np.arange(1, steps + 1)  # continuity is imposed at the end of each step
    known = np.zeros((2, steps))
    B = np.zeros((2, 2))
    for side, h, dyn in zip((1.0, -1.0), halves, dyns):
        kw = load_junction_history(h, case, v, steps, dt)
        if static:  # the retained modes' static share of the load, replaced by the exact one
            xl, on = local_load(h, case, v, check)
            exact = h.static_shapes(xl[on])  # reciprocity: w_J under P at x is P h_F(x)
            share = np.stack([h.phi_j, h.dphi_j]) @ (h.shapes(xl[on]) / h.omega2[:, None])
            kw[:, on] += case.load.P * (exact - share)
        known += side * kw
        B += junction_static(h, static, dyn)
    return known, B


def integrate(case: Case, halves, v: float, dt: float, times, forces: str = "constant",
              static: bool = True, cut: float | None = None) -> Joint:
    """Step the junction part of both halves over [0, max(times)] and sample it at ``times``.

    The junction forces over a step are

    * ``constant`` (the paper's eqs 23-24, the default): held over the step, fixed by
      continuity at its end. Stable; first order in dt (measured).
    * ``linear``: linear over the step, fixed by continuity at its end. Stable only with the
      fast modes answering quasi-statically (``cut`` = 1 by default), which costs more
      accuracy than the second-order interpolation gains (measured); kept for comparison.

    Modes with omega dt > ``cut`` answer the junction forces quasi-statically (their share
    of the exact static flexibility); the moving load's part stays exact for every mode.
    Without that split the linear scheme's multiplier recursion amplifies by about -2 per
    step wherever the slow modes' mass-like response over a step outweighs the residual
    compliance: it diverges for any useful mode count (measured).
    """
    if forces not in FORCES:
        raise CaseError(f"numerics.{METHOD}.forces: must be one of {', '.join(FORCES)}, got {forces!r}")
    times = np.asarray(times, float)
    steps = int(np.ceil((float(times.max()) if times.size else 0.0) / dt - 1e-9))
    linear = forces == "linear"
    cut = (1.0 if linear else np.inf) if cut is None else cut
    dyns = [h.omega2 * dt * dt <= cut * cut for h in halves]
    known, B = _known_and_flexibility(case, halves, dyns, v, dt, steps, static)
    sub = _Dynamic.of(halves, dyns)
    op = StepOperators.over(sub.a, sub.omega2, dt)
    g = np.stack([sub.phi_j, sub.dphi_j])
    B += (g * (op.qr if linear else op.qc)) @ g.T
    F, M, out_q = _march(sub, op, np.linalg.inv(B), known, times, dt, steps, linear)
    loads = [load_coordinates(h, case, v, times) for h in halves]
    n_left = int(dyns[0].sum())
    loads[0][dyns[0]] += out_q[:n_left]
    loads[1][dyns[1]] += out_q[n_left:]
    grid = dt * np.arange(steps + 1)
    if linear:
        Fs, Ms = np.interp(times, grid, F), np.interp(times, grid, M)
    else:  # the value held over the step that contains each time
        k = np.clip(np.ceil(times / dt - TIME_SLACK).astype(int), 0, steps)
        Fs, Ms = F[k], M[k]
    return Joint(times, Fs, Ms, tuple(loads), steps, tuple(dyns))


def _march(sub: _Dynamic, op: StepOperators, Binv, known, times, dt, steps, linear):
    """The step loop: junction forces F, M (steps + 1,) and the dynamic modes' junction part
    sampled at ``times`` (N_dyn, T).

    ``linear``: F and M hold the values at the grid; otherwise F[k + 1] is step k's value.

    The modes march in their complex diagonal form (:class:`analytic.diagonal.DiagonalForm`):
    a step multiplies the slots y by exp(rate dt), reads the junction's (w, w') as two real
    dot products with Re y, and adds the new forces' responses, each an axpy, so no step makes
    an array.
    """
    form = diagonal.DiagonalForm.of(sub.a, sub.omega2)
    propagator = form.propagator(dt)
    rows = np.ascontiguousarray(form.rows(np.stack([sub.phi_j, sub.dphi_j])))  # rows @ Re y: (w, w')_J
    gain = form.coordinates(*((op.qr, op.vr) if linear else (op.qc, op.vc)))  # per unit modal force
    unit_F, unit_M = form.spread(sub.phi_j, gain), form.spread(sub.dphi_j, gain)
    if linear:  # the step's start values' share: the constant response less the ramp's
        share = form.coordinates(op.qc - op.qr, op.vc - op.vr)
        start_F, start_M = form.spread(sub.phi_j, share), form.spread(sub.dphi_j, share)
    y = np.zeros(form.slots, complex)
    real_parts, slots = y.view(float), form.slots  # Re y: every other float
    (b00, b01), (b10, b11) = -Binv
    known_w, known_slope = known.tolist()
    F, M = [0.0] * (steps + 1), [0.0] * (steps + 1)
    order = np.argsort(times, kind="stable")
    out_q = np.zeros((sub.omega2.size, times.size))
    si = 0
    while si < times.size and times[order[si]] <= 0.0:
        si += 1  # at t = 0 everything is at rest
    next_time = times[order[si]] if si < times.size else np.inf
    for k in range(steps):
        end = dt * (k + 1)
        start = y.copy() if next_time <= end + TIME_SLACK * dt else None
        y *= propagator
        if linear:
            zaxpy(start_F, y, a=F[k])
            zaxpy(start_M, y, a=M[k])
        w = ddot(rows[0], real_parts, slots, 0, 1, 0, 2) + known_w[k]
        slope = ddot(rows[1], real_parts, slots, 0, 1, 0, 2) + known_slope[k]
        F[k + 1], M[k + 1] = force, moment = b00 * w + b01 * slope, b10 * w + b11 * slope
        zaxpy(unit_F, y, a=force)
        zaxpy(unit_M, y, a=moment)
        while si < times.size and times[order[si]] <= end + TIME_SLACK * dt:
            j = order[si]
            tau = min(max(times[j] - dt * k, 1e-300), dt)
            part = StepOperators.over(sub.a, sub.omega2, tau)
            out_q[:, j] = _advance(sub, part, form.physical(start), F[k:k + 2], M[k:k + 2], tau, dt, linear)[0]
            si += 1
            next_time = times[order[si]] if si < times.size else np.inf
    return np.array(F), np.array(M), out_q


def _advance(sub: _Dynamic, op: StepOperators, state, F, M, tau, dt, linear):
    """State after tau in a step starting from ``state``; F, M hold (start, end-or-step) values."""
    g1 = sub.force(F[1], M[1])
    if not linear:
        return op.after(*state, g1)
    g0 = sub.force(F[0], M[0])
    return op.after(*state, g0, (g1 - g0) * (tau / dt))  # the ramp rises by tau / dt of its step's rise
