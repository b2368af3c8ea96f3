"""Section 3.2: two half-beams joined by continuity of displacement and slope.

Each half has its own a-priori modes: pinned at its outer end and free at the
junction (the rigid rotation about the support, omega_0 = sqrt(k/mu), plus
eq. (17) with C_j of eq. (18)), or clamped at its outer end (eqs 14-15). The
halves are joined by the unknown junction force F(t) and moment M(t) (F acts
downward on the left half and upward on the right one, M is conjugate to the
slope), found step by step from w_L = w_R and w'_L = w'_R at the junction.

Unlike eqs (23)-(24), nothing re-sums the force history: the moving load's
part of every modal coordinate is the closed-form eq. (8) of
:mod:`analytic.modal`, and the junction part is propagated exactly over each
step (the damped oscillator's transition for a force that is constant or
linear over the step), so a step costs O(modes). The quasi-static
(mode-acceleration) correction replaces the retained modes' static share of the
junction compliance and of the load by the exact static solution of each half.

>>> lam = pinned_free_roots(3)
>>> [round(float(x), 6) for x in lam]      # tan(l) = tanh(l), eq. (17)
[3.926602, 7.068583, 10.210176]
"""
from __future__ import annotations

import time
from dataclasses import dataclass, replace

import numpy as np

from cases import Case, CaseError, Load, Run, RunResult, Segment, Supports, load_wavenumber
from cases import numerics as num

from . import duhamel, homogeneous, modal, segments, statics

METHOD = "half-beams"


def pinned_free_roots(n: int) -> np.ndarray:
    """lambda_j of eq. (17), cos(l) sinh(l) = sin(l) cosh(l), as sin(l) - cos(l) tanh(l) = 0.

    lambda_j = (j + 1/4) pi - delta_j with delta_j ~ e^(-2 lambda_j): the asymptotic form
    under eq. (18) is exact in double precision from j = 5 on (delta < 1e-16 lambda).
    """
    lam = (np.arange(1, n + 1) + 0.25) * np.pi
    for _ in range(50):
        th = np.tanh(lam)
        f = np.sin(lam) - np.cos(lam) * th
        df = np.cos(lam) + np.sin(lam) * th - np.cos(lam) * (1 - th * th)
        step = f / df
        lam = lam - step
        if np.all(np.abs(step) <= 4e-16 * lam):
            return lam
    raise RuntimeError(f"{METHOD}: roots of eq. (17) did not converge")


@dataclass
class Half:
    side: str  # "left" or "right"
    case: Case  # the half as a one-segment case (its own x from 0 to length)
    modes: modal.ModeSet  # the exponential modes
    rigid: float | None  # coefficient c of the rigid mode c * (distance from the pin)
    omega2: np.ndarray  # all modes, rigid first
    a: np.ndarray
    phi_j: np.ndarray  # values at the junction (all modes)
    dphi_j: np.ndarray  # slopes at the junction

    @property
    def length(self) -> float:
        return self.case.length

    @property
    def junction(self) -> float:
        return self.length if self.side == "left" else 0.0

    def rigid_shape(self, xi, derivative=0):
        d = xi if self.side == "left" else self.length - xi
        sign = 1.0 if self.side == "left" else -1.0
        return self.rigid * (d if derivative == 0 else sign * np.ones_like(d))

    def shapes(self, xi, derivative=0):
        xi = np.asarray(xi, float)
        phi = self.modes.shapes(xi, derivative)
        if self.rigid is None:
            return phi
        return np.vstack([self.rigid_shape(xi, derivative)[None, :], phi])


def _half_case(case: Case, side: str) -> Case:
    i = 0 if side == "left" else 1
    seg = case.foundation[i]
    sup = Supports(left=case.supports.left, right="free") if side == "left" else \
        Supports(left="free", right=case.supports.right)
    return replace(case, name=f"{case.name}:{side}", foundation=(Segment(seg.length, seg.k),),
                   supports=sup, runs=(), load=Load(P=case.load.P, v=case.load.v))


def build_half(case: Case, side: str, n: int) -> Half:
    hc = _half_case(case, side)
    outer = hc.supports.left if side == "left" else hc.supports.right
    L, mu, EI, k = hc.length, case.beam.mu, case.beam.EI, hc.foundation[0].k
    rigid = None
    if outer == "clamped":
        ms = homogeneous.modes(hc, n, METHOD)
        omega2, a = ms.omega2, ms.a
    else:
        lam = pinned_free_roots(n)
        kappa = lam / L
        e2 = np.exp(-2 * lam)
        sl = np.sin(lam)
        # sin z + (sin l / sinh l) sinh z, the hyperbolic part as decaying exponentials
        c = np.stack([np.full(n, -1j), sl / (1 - e2) + 0j, -sl * np.exp(-lam) / (1 - e2) + 0j], axis=1)
        rho = np.stack([1j * kappa, kappa + 0j, -kappa + 0j], axis=1)
        anchor = np.stack([np.zeros(n), np.full(n, L), np.zeros(n)], axis=1)
        if side == "right":
            rho, anchor = -rho, L - anchor
        seg = modal.SegmentTerms(0.0, L, c, rho, anchor)
        norm = np.sqrt(mu * modal.square_integral(seg))
        seg.c = seg.c / norm[:, None]
        om2 = kappa**4 * EI / mu + k / mu
        ms = modal.ModeSet(om2, modal.modal_damping(hc, om2, METHOD), [seg])
        rigid = float(np.sqrt(3.0 / (mu * L**3)))  # unit modal mass of c x on [0, L]
        omega2 = np.concatenate([[k / mu], om2])
        a = modal.modal_damping(hc, omega2, METHOD)
    half = Half(side, hc, ms, rigid, omega2, a, np.zeros(0), np.zeros(0))
    xj = np.array([half.junction])
    half.phi_j = half.shapes(xj)[:, 0]
    half.dphi_j = half.shapes(xj, 1)[:, 0]
    return half


# -- static solution of a half under end loads at the junction ----------------------
def _static_end(half: Half):
    """Coefficients (2, 4) of the static shapes under a unit junction force and moment, and p."""
    EI, l, k = half.case.beam.EI, half.length, half.case.foundation[0].k
    p = np.array([-k * l**4 / EI])
    K = segments.stiffness(p)[0] * EI / l**3  # on (w0, l w0', w1, l w1') with (F, M/l)
    outer = half.case.supports.left if half.side == "left" else half.case.supports.right
    fixed = {"pinned": (0,), "clamped": (0, 1)}[outer]
    if half.side == "right":
        fixed = tuple(2 + d for d in fixed)
    keep = [i for i in range(4) if i not in fixed]
    jw, jt = (2, 3) if half.side == "left" else (0, 1)
    loads = np.zeros((4, 2))
    loads[jw, 0] = 1.0  # unit force
    loads[jt, 1] = 1.0 / l  # unit moment, as M / l on the l w' DOF
    d = np.zeros((4, 2))
    d[keep] = np.linalg.solve(K[np.ix_(keep, keep)], loads[keep])
    D, _ = segments.end_matrices(p)
    return np.linalg.solve(D[0], d).T, p


def _static_shapes(half: Half, coef, p, xi, derivative=0):
    """Static deflection (2, X) (or its x-derivative) under unit junction force / moment."""
    l = half.length
    vals = segments.basis(p, np.clip(np.asarray(xi, float) / l, 0, 1), derivative)[0] / l**derivative
    return coef @ vals


# -- closed-form responses over a step -------------------------------------------
def _ramp_response(alpha, beta, a, omega2, tau):
    """(q, q') from rest under the force alpha + beta tau."""
    C, S = duhamel.damped_pair(a, omega2, tau)
    q1 = (1 - C - a * S) / omega2
    q = alpha * q1 + beta * (tau / omega2 - 2 * a / omega2**2 * (1 - C - a * S) - S / omega2)
    dq = alpha * S + beta * q1
    return q, dq


def _step_operators(a, omega2, tau):
    """Free transition and the responses to a unit force held constant / rising 0 -> 1 over tau."""
    C, S = duhamel.damped_pair(a, omega2, tau)
    qc, vc = _ramp_response(1.0, 0.0, a, omega2, tau)
    qr, vr = _ramp_response(0.0, 1.0 / tau, a, omega2, tau)
    return C + a * S, S, -omega2 * S, C - a * S, qc, vc, qr, vr


def _local_case(half: Half, case: Case, v: float):
    """The half as a case whose load enters where and when the real one does: (case, t_in, t_out, xi_in)."""
    passes = [p for p in modal.load_path(case, v) if p[0] == (0 if half.side == "left" else 1)]
    if not passes:
        return None
    _, t_in, t_out, xi_in = passes[0]
    local = replace(half.case, load=Load(P=case.load.P, v=v, start=xi_in - 0.5 * half.length,
                                         direction=case.load.direction))
    return local, t_in, t_out, xi_in


def _rigid_coordinate(half: Half, case: Case, v: float, times, pass_):
    """The rigid mode's load part: the force P c (distance from the pin) is linear in time."""
    _, t_in, t_out, xi_in = pass_
    d = case.load.direction
    tau = np.asarray(times, float) - t_in
    dist0 = xi_in if half.side == "left" else half.length - xi_in
    rate = d * v if half.side == "left" else -d * v
    span = t_out - t_in
    a0, w0 = half.a[0], half.omega2[0]
    alpha, beta = case.load.P * half.rigid * dist0, case.load.P * half.rigid * rate
    out = np.zeros(tau.size)
    on = (tau >= 0) & (tau <= span)
    out[on] = _ramp_response(alpha, beta, a0, w0, tau[on])[0]
    off = tau > span
    if off.any():
        qe, ve = _ramp_response(alpha, beta, a0, w0, span)
        out[off] = duhamel.free(qe, ve, a0, w0, tau[off] - span)[0]
    return out


def _load_coordinates(half: Half, case: Case, v: float, times) -> np.ndarray:
    """The moving load's part of every modal coordinate (all modes, rigid first): (N, T)."""
    out = np.zeros((half.omega2.size, np.size(times)))
    lc = _local_case(half, case, v)
    if lc is None:
        return out
    q = modal.coordinates(half.modes, lc[0], v, np.asarray(times, float) - lc[1])
    if half.rigid is None:
        return q
    return np.vstack([_rigid_coordinate(half, case, v, times, lc)[None, :], q])


def _load_junction_history(half: Half, case: Case, v: float, steps: int, dt: float) -> np.ndarray:
    """Junction (w, w') (2, steps) at t_1 .. t_steps from the moving load alone, all modes,
    propagated step by step (:func:`analytic.modal.coordinates_on_grid`)."""
    lc = _local_case(half, case, v)
    if lc is None:
        return np.zeros((2, steps))
    r = 1 if half.rigid is not None else 0
    project = np.stack([half.phi_j[r:], half.dphi_j[r:]])
    out = modal.coordinates_on_grid(half.modes, lc[0], v, dt, steps, project, t_start=lc[1])[:, 1:]
    if r:
        qr = _rigid_coordinate(half, case, v, dt * np.arange(1, steps + 1), lc)
        out = out + np.outer([half.phi_j[0], half.dphi_j[0]], qr)
    return out


def _local_load(half: Half, case: Case, v: float, times):
    """Load position on the half (local) and whether it is there (left: x < x_J, right: x >= x_J)."""
    x, on = modal.load_position(case, v, times)
    xj = case.edges[1]
    inside = on & ((x < xj) if half.side == "left" else (x >= xj))
    x0 = 0.0 if half.side == "left" else xj
    return np.clip(x - x0, 0, half.length), inside


# -- the joint solution ---------------------------------------------------------------
def _check(case: Case):
    if len(case.foundation) != 2:
        raise CaseError(f"{METHOD}: needs exactly one stiffness change, the case has "
                        f"{len(case.foundation)} segments; use global-modes for any number")
    for side in ("left", "right"):
        s = getattr(case.supports, side)
        if s not in ("pinned", "clamped"):
            raise CaseError(f"{METHOD}: the {side} support must be pinned or clamped (Section 3.2), got {s!r}")
    modal.modal_damping(case, np.ones(1), METHOD)


def default_modes(case: Case, v: float) -> int:
    """Per half: the same wavenumber rule as the global modes (6 x the largest of the static
    and moving-load wavenumbers), on the longer half."""
    kappa = load_wavenumber(case, v)
    return int(max(50, np.ceil(6.0 * kappa * max(s.length for s in case.foundation) / np.pi)))


def default_time_step(case: Case, v: float, modes: int | None = None) -> float:
    """The smallest of 0.03 / omega_c (omega_c the free-wave frequency at the load's
    wavenumber), 0.5 / omega_N (the highest retained half mode: the held forces' steps ring
    it) and the passage over 2000 steps.

    Measured against global modes on case studies 1 and 2: under 1e-4 of the peak with
    Richardson. The last two bounds were found by the property tests: on light, soft, short
    beams omega_c alone left 3e-3, and 1 / omega_N still 1e-3 at 1.4 v_cr on a stiff one.
    """
    kmax = max(s.k for s in case.foundation)
    kappa = load_wavenumber(case, v)
    n = default_modes(case, v) if modes is None else modes
    longest = max(s.length for s in case.foundation)
    omega_n = (n * np.pi / longest) ** 2 * np.sqrt(case.beam.EI / case.beam.mu)
    return float(min(0.03 / np.sqrt((case.beam.EI * kappa**4 + kmax) / case.beam.mu),
                     0.5 / omega_n, case.length / v / 2000))


@dataclass
class Joint:
    """Junction forces and modal coordinates at the requested times."""
    times: np.ndarray
    F: np.ndarray  # junction force on the left half (N, downward); the right half gets -F
    M: np.ndarray  # junction moment on the left half (N m, conjugate to w'); the right gets -M
    q: tuple  # per half: (N_h, T) modal coordinates (load + junction parts)
    steps: int
    dynamic: tuple = ()  # per half: modes stepped dynamically (the rest answer the junction statically)


def _junction_static(h: Half, static: bool, dyn):
    """Exact static flexibility at the junction minus the dynamic modes' share (2, 2)."""
    g = np.stack([h.phi_j, h.dphi_j])
    if not static:  # without the correction, the fast modes still answer quasi-statically
        return (g[:, ~dyn] / h.omega2[~dyn]) @ g[:, ~dyn].T
    coef, p = _static_end(h)
    flex = np.array([_static_shapes(h, coef, p, [h.junction], d)[:, 0] for d in (0, 1)])
    return flex - (g[:, dyn] / h.omega2[dyn]) @ g[:, dyn].T


FORCES = ("constant", "linear")


def integrate(case: Case, halves, v: float, dt: float, times, forces: str = "constant",
              static: bool = True, cut: float | None = None) -> Joint:
    """Step the junction part of both halves over [0, max(times)] and sample it at ``times``.

    Half i receives s_i (F phi_J + M phi_J') as modal force (s = +1 left, -1 right). The
    junction forces over a step are

    * ``constant`` (the paper's eqs 23-24, the default): held over the step, fixed by
      continuity at its end. Stable; first order in dt (measured).
    * ``linear``: linear over the step, fixed by continuity at its end. Stable only with the
      fast modes answering quasi-statically (``cut`` = 1 by default), which costs more
      accuracy than the second-order interpolation gains (measured); kept for comparison.

    The displacement and slope at the junction at the constraint time are known + s_i B_i
    [F; M], so continuity gives [F; M] = -(B_L + B_R)^-1 (known_L - known_R): one constant
    2 x 2 inverse for the whole run.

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
    grid = dt * np.arange(steps + 1)
    linear = forces == "linear"
    cut = (1.0 if linear else np.inf) if cut is None else cut
    check = grid[1:]  # continuity is imposed at the end of each step
    P = case.load.P
    dyns = [h.omega2 * dt * dt <= cut * cut for h in halves]
    known = np.zeros((2, steps))  # junction (w, w') from the load: left minus right
    B = np.zeros((2, 2))
    for side, h, dyn in zip((1.0, -1.0), halves, dyns):
        kw = _load_junction_history(h, case, v, steps, dt)
        if static:  # the retained modes' static share of the load, replaced by the exact one
            coef, p = _static_end(h)
            xl, on = _local_load(h, case, v, check)
            exact = _static_shapes(h, coef, p, xl[on])  # reciprocity: w_J under P at x is P h_F(x)
            share = np.stack([h.phi_j, h.dphi_j]) @ (h.shapes(xl[on]) / h.omega2[:, None])
            kw[:, on] += P * (exact - share)
        known += side * kw
        B += _junction_static(h, static, dyn)
    # one modal vector for both halves; the side's sign folded into its junction shapes
    sub = _Sub(np.concatenate([h.a[d] for h, d in zip(halves, dyns)]),
               np.concatenate([h.omega2[d] for h, d in zip(halves, dyns)]),
               np.concatenate([s * h.phi_j[d] for s, h, d in zip((1.0, -1.0), halves, dyns)]),
               np.concatenate([s * h.dphi_j[d] for s, h, d in zip((1.0, -1.0), halves, dyns)]))
    op = _step_operators(sub.a, sub.omega2, dt)
    qq, qv, vq, vv, qc, vc, qr, vr = op
    g = np.stack([sub.phi_j, sub.dphi_j])
    B += (g * (qr if linear else qc)) @ g.T
    Binv = np.linalg.inv(B)
    c_prev_q, c_prev_v = qc - qr, vc - vr  # linear: the share of the step's starting value
    q = np.zeros(sub.omega2.size)
    vel = np.zeros(sub.omega2.size)
    F = np.zeros(steps + 1)  # linear: values at the grid; otherwise F[k + 1] holds step k's value
    M = np.zeros(steps + 1)
    order = np.argsort(times, kind="stable")
    out_q = np.zeros((sub.omega2.size, times.size))
    si = 0
    while si < times.size and times[order[si]] <= 0.0:
        si += 1  # at t = 0 everything is at rest
    gain_q, gain_v = (qr, vr) if linear else (qc, vc)
    for k in range(steps):
        qn = qq * q + qv * vel
        vn = vq * q + vv * vel
        if linear:
            g0 = F[k] * sub.phi_j + M[k] * sub.dphi_j
            qn += g0 * c_prev_q
            vn += g0 * c_prev_v
        F[k + 1], M[k + 1] = -Binv @ (g @ qn + known[:, k])
        g1 = F[k + 1] * sub.phi_j + M[k + 1] * sub.dphi_j
        q_old, v_old = q, vel
        q = qn + g1 * gain_q
        vel = vn + g1 * gain_v
        while si < times.size and times[order[si]] <= grid[k + 1] + 1e-9 * dt:
            j = order[si]
            tau = min(max(times[j] - grid[k], 1e-300), dt)
            opt = _step_operators(sub.a, sub.omega2, tau)
            out_q[:, j] = _advance(sub, opt, (q_old, v_old), 1.0, F[k:k + 2], M[k:k + 2], tau, dt, linear)[0]
            si += 1
    loads = [_load_coordinates(h, case, v, times) for h in halves]
    n_left = int(dyns[0].sum())
    loads[0][dyns[0]] += out_q[:n_left]
    loads[1][dyns[1]] += out_q[n_left:]
    if linear:
        Fs, Ms = np.interp(times, grid, F), np.interp(times, grid, M)
    else:  # the value held over the step that contains each time
        k = np.clip(np.ceil(times / dt - 1e-9).astype(int), 0, steps)
        Fs, Ms = F[k], M[k]
    return Joint(times, Fs, Ms, tuple(loads), steps, tuple(dyns))


@dataclass
class _Sub:
    a: np.ndarray
    omega2: np.ndarray
    phi_j: np.ndarray
    dphi_j: np.ndarray





def _advance(h, op, state, side, F, M, tau, dt, linear):
    """State after tau in a step starting from ``state``; F, M hold (start, end-or-step) values."""
    qq, qv, vq, vv, qc, vc, qr, vr = op
    q, vel = state
    qn, vn = qq * q + qv * vel, vq * q + vv * vel
    g1 = side * (F[1] * h.phi_j + M[1] * h.dphi_j)
    if not linear:
        return qn + g1 * qc, vn + g1 * vc
    g0 = side * (F[0] * h.phi_j + M[0] * h.dphi_j)
    f = tau / dt  # the ramp reaches f of its rise at tau; qr, vr are per unit rise over tau
    return qn + g0 * (qc - f * qr) + g1 * f * qr, vn + g0 * (vc - f * vr) + g1 * f * vr


def field(case: Case, halves, joint: Joint, v: float, x, static: bool = True) -> np.ndarray:
    """w (T, len(x)) on the whole beam (x from the left end) at the joint's times."""
    x = np.asarray(x, float)
    xj = case.edges[1]
    out = np.zeros((joint.times.size, x.size))
    at_junction = np.isclose(x, xj, rtol=0, atol=1e-12 * case.length)
    for i, (sgn, h) in enumerate(zip((1.0, -1.0), halves)):
        # a point on the junction gets the mean of both halves: between step ends their
        # continuity holds only to the step error, and neither half should win
        cols = np.flatnonzero((x < xj) | at_junction) if h.side == "left" else np.flatnonzero((x > xj) | at_junction)
        # local coordinate, clipped: a point on the junction may sit 1e-15 outside a half
        xi = np.clip(x[cols] - (0.0 if h.side == "left" else xj), 0.0, h.length)
        phi = h.shapes(xi)  # (N, X)
        w = joint.q[i].T @ phi
        if static:
            coef, p = _static_end(h)
        dyn = joint.dynamic[i]
        ends = np.stack([h.phi_j, h.dphi_j])[:, dyn] / h.omega2[dyn]  # (2, N_dyn)
        if static:
            junction = _static_shapes(h, coef, p, xi) - ends @ phi[dyn]  # (2, X) per unit F, M
        else:  # the fast modes' quasi-static answer to the junction forces
            fast = np.stack([h.phi_j, h.dphi_j])[:, ~dyn] / h.omega2[~dyn]
            junction = fast @ phi[~dyn]
        w += sgn * (np.stack([joint.F, joint.M], axis=1) @ junction)
        if static:
            xl, on = _local_load(h, case, v, joint.times)
            if on.any():
                G = statics.green(h.case, xl[on], xi)
                share = (h.shapes(xl[on]) / h.omega2[:, None]).T @ phi
                w[on] += case.load.P * (G - share)
        out[:, cols] += np.where(at_junction[cols], 0.5, 1.0) * w
    return out


def solve(case: Case, run: Run, numerics: dict | None = None) -> RunResult:
    """Snapshots of w(x) at the run's load positions (the ``run`` contract)."""
    t0 = time.perf_counter()
    _check(case)
    opts = num.options(numerics, METHOD, {"modes": None, "dt": None, "points": 4001,
                                          "forces": "constant", "static_correction": True,
                                          "extrapolate": True})
    n = num.positive_int(opts, "modes", METHOD, default=default_modes(case, run.v))
    dt = num.positive_float(opts, "dt", METHOD, default=default_time_step(case, run.v, n))
    points = num.positive_int(opts, "points", METHOD, minimum=2)
    forces = num.choice(opts, "forces", METHOD, FORCES)
    static = bool(opts["static_correction"])
    extrapolate = bool(opts["extrapolate"])
    if run.v <= 0:
        raise CaseError(f"{METHOD}: v must be positive, got {run.v!r}")
    x = np.linspace(0.0, case.length, points)
    times = np.array([case.time_at(p, run.v) for p in run.positions])
    halves = [build_half(case, side, n) for side in ("left", "right")]
    w = None
    for step in ((2 * dt, dt) if extrapolate else (dt,)):
        joint = integrate(case, halves, run.v, step, times, forces, static)
        w_prev, w = w, field(case, halves, joint, run.v, x, static)
    peak = np.abs(w).max()
    change = None
    if extrapolate:
        # the time-step error of the first-order scheme: Richardson's correction, reported
        # as the method's own (conservative) error estimate
        change = float(np.abs(w - w_prev).max() / peak) if peak > 0 else 0.0
        w = 2 * w - w_prev if forces == "constant" else w
    return RunResult(method=METHOD, v=run.v, x=case.from_left(x), positions=np.asarray(run.positions),
                     w=w, runtime_s=time.perf_counter() - t0,
                     numerics={"modes": n, "dt": dt, "steps": joint.steps, "forces": forces,
                               "static_correction": static, "extrapolate": extrapolate,
                               "points": points},
                     convergence=change)
