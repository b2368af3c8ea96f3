"""The half-beams of Section 3.2, each with its own a-priori modes.

A half is pinned at its outer end and free at the junction (the rigid rotation about the
support, omega_0 = sqrt(k/mu), plus eq. (17) with C_j of eq. (18)), or clamped at its outer
end (eqs 14-15). This module holds the modes, their values at the junction, the exact
static solution of a half under unit junction loads, and the moving load's part of every
modal coordinate; :mod:`analytic.junction` joins the halves.

>>> lam = pinned_free_roots(3)
>>> [round(float(x), 6) for x in lam]      # tan(l) = tanh(l), eq. (17)
[3.926602, 7.068583, 10.210176]
"""
from __future__ import annotations

from dataclasses import dataclass, replace
from functools import cached_property

import numpy as np

from cases import Case, Load, Segment, Supports, free_dofs
from cases.steady import entry_sides

from . import duhamel, homogeneous, modal, segments

METHOD = "half-beams"


def pinned_free_roots(modes: int) -> np.ndarray:
    """lambda_j of eq. (17), cos(l) sinh(l) = sin(l) cosh(l), as sin(l) - cos(l) tanh(l) = 0.

    lambda_j = (j + 1/4) pi - delta_j with delta_j ~ e^(-2 lambda_j): the asymptotic form
    under eq. (18) is exact in double precision from j = 5 on (delta < 1e-16 lambda).
    """
    lam = (np.arange(1, modes + 1) + 0.25) * np.pi
    for _ in range(50):
        th = np.tanh(lam)
        f = np.sin(lam) - np.cos(lam) * th
        df = np.cos(lam) + np.sin(lam) * th - np.cos(lam) * (1 - th * th)
        step = f / df
        lam = lam - step
        if np.all(np.abs(step) <= 4e-16 * lam):
            return lam
    raise RuntimeError(f"{METHOD}: roots of eq. (17) did not converge")


@dataclass(frozen=True)
class Half:
    side: str  # "left" or "right"
    case: Case  # the half as a one-segment case (its own x from 0 to length)
    modes: modal.ModeSet  # the exponential modes
    rigid: float | None  # coefficient c of the rigid mode c * (distance from the pin)
    omega2: np.ndarray  # all modes, rigid first
    a: np.ndarray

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

    @cached_property
    def phi_j(self) -> np.ndarray:
        """Every mode's value at the junction (rigid first)."""
        return self.shapes(np.array([self.junction]))[:, 0]

    @cached_property
    def dphi_j(self) -> np.ndarray:
        """Every mode's slope at the junction."""
        return self.shapes(np.array([self.junction]), 1)[:, 0]

    @cached_property
    def static_end(self):
        """Static shapes under a unit junction force and moment: coefficients (2, 4) and p (1,)."""
        return _static_end(self)

    def static_shapes(self, xi, derivative=0) -> np.ndarray:
        """Static deflection (2, X) (or its x-derivative) under unit junction force / moment."""
        coef, p = self.static_end
        l = self.length
        vals = segments.basis(p, np.clip(np.asarray(xi, float) / l, 0, 1), derivative)[0] / l**derivative
        return coef @ vals


def _half_case(case: Case, side: str) -> Case:
    i = 0 if side == "left" else 1
    seg = case.foundation[i]
    sup = Supports(left=case.supports.left, right="free") if side == "left" else \
        Supports(left="free", right=case.supports.right)
    return replace(case, name=f"{case.name}:{side}", foundation=(Segment(seg.length, seg.k),),
                   supports=sup, runs=(), load=Load(P=case.load.P, v=case.load.v))


def build_half(case: Case, side: str, modes: int) -> Half:
    """One half of ``case`` with ``modes`` modes of its own (plus the rigid rotation if pinned)."""
    hc = _half_case(case, side)
    outer = hc.supports.left if side == "left" else hc.supports.right
    L, mu, EI, k = hc.length, case.beam.mu, case.beam.EI, hc.foundation[0].k
    rigid = None
    if outer == "clamped":
        ms = homogeneous.modes(hc, modes, METHOD)
        omega2, a = ms.omega2, ms.a
    else:
        lam = pinned_free_roots(modes)
        kappa = lam / L
        e2 = np.exp(-2 * lam)
        sl = np.sin(lam)
        # sin z + (sin l / sinh l) sinh z, the hyperbolic part as decaying exponentials
        c = np.stack([np.full(modes, -1j), sl / (1 - e2) + 0j, -sl * np.exp(-lam) / (1 - e2) + 0j], axis=1)
        rho = np.stack([1j * kappa, kappa + 0j, -kappa + 0j], axis=1)
        anchor = np.stack([np.zeros(modes), np.full(modes, L), np.zeros(modes)], axis=1)
        if side == "right":
            rho, anchor = -rho, L - anchor
        norm = np.sqrt(mu * modal.square_integral(modal.SegmentTerms(0.0, L, c, rho, anchor)))
        seg = modal.SegmentTerms(0.0, L, c / norm[:, None], rho, anchor)
        om2 = kappa**4 * EI / mu + k / mu
        ms = modal.ModeSet(om2, modal.modal_damping(hc, om2, METHOD), [seg])
        rigid = float(np.sqrt(3.0 / (mu * L**3)))  # unit modal mass of c x on [0, L]
        omega2 = np.concatenate([[k / mu], om2])
        a = modal.modal_damping(hc, omega2, METHOD)
    return Half(side, hc, ms, rigid, omega2, a)


# -- static solution of a half under end loads at the junction ----------------------
def _static_end(half: Half):
    """Coefficients (2, 4) of the static shapes under a unit junction force and moment, and p."""
    EI, l, k = half.case.beam.EI, half.length, half.case.foundation[0].k
    p = np.array([-k * l**4 / EI])
    K = segments.stiffness(p)[0] * EI / l**3  # on (w0, l w0', w1, l w1') with (F, M/l)
    keep = free_dofs(4, (half.case.supports.left, half.case.supports.right))
    jw, jt = (2, 3) if half.side == "left" else (0, 1)
    loads = np.zeros((4, 2))
    loads[jw, 0] = 1.0  # unit force
    loads[jt, 1] = 1.0 / l  # unit moment, as M / l on the l w' DOF
    d = np.zeros((4, 2))
    d[keep] = np.linalg.solve(K[np.ix_(keep, keep)], loads[keep])
    D, _ = segments.end_matrices(p)
    return np.linalg.solve(D[0], d).T, p


def local_case(half: Half, case: Case, v: float):
    """The half as a case whose load enters where and when the real one does: (case, t_in, t_out, xi_in)."""
    passes = [p for p in modal.load_path(case, v) if p[0] == (0 if half.side == "left" else 1)]
    if not passes:
        return None
    _, t_in, t_out, xi_in = passes[0]
    local = replace(half.case, load=Load(P=case.load.P, v=v, start=xi_in - 0.5 * half.length,
                                         direction=case.load.direction))
    return local, t_in, t_out, xi_in


def rigid_coordinate(half: Half, case: Case, v: float, times, pass_):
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
    out[on] = duhamel.ramp(alpha, beta, a0, w0, tau[on])[0]
    off = tau > span
    if off.any():
        qe, ve = duhamel.ramp(alpha, beta, a0, w0, span)
        out[off] = duhamel.free(qe, ve, a0, w0, tau[off] - span)[0]
    return out


def load_coordinates(half: Half, case: Case, v: float, times) -> np.ndarray:
    """The moving load's part of every modal coordinate (all modes, rigid first), with the
    free vibration of the initial state: (N, T)."""
    times = np.asarray(times, float)
    out = initial_vibration(half, case, v, times)
    lc = local_case(half, case, v)
    if lc is None:
        return out
    q = modal.coordinates(half.modes, lc[0], v, times - lc[1])
    if half.rigid is None:
        return out + q
    return out + np.vstack([rigid_coordinate(half, case, v, times, lc)[None, :], q])


def load_junction_history(half: Half, case: Case, v: float, steps: int, dt: float) -> np.ndarray:
    """Junction (w, w') (2, steps) at t_1 .. t_steps from the moving load and the initial
    state alone, all modes, the load's part propagated step by step
    (:func:`analytic.modal.coordinates_on_grid`)."""
    grid = dt * np.arange(1, steps + 1)
    out = _junction_projection(half, initial_vibration(half, case, v, grid))
    lc = local_case(half, case, v)
    if lc is None:
        return out
    r = 1 if half.rigid is not None else 0
    project = np.stack([half.phi_j[r:], half.dphi_j[r:]])
    out = out + modal.coordinates_on_grid(half.modes, lc[0], v, dt, steps, project, t_start=lc[1])[:, 1:]
    if r:
        qr = rigid_coordinate(half, case, v, grid, lc)
        out = out + np.outer([half.phi_j[0], half.dphi_j[0]], qr)
    return out


def _junction_projection(half: Half, q: np.ndarray) -> np.ndarray:
    return np.stack([half.phi_j, half.dphi_j]) @ q


# Times evaluated at once in the initial state's free vibration (bounds the (N, T) temporary).
FREE_CHUNK = 2048


def initial_vibration(half: Half, case: Case, v: float, times) -> np.ndarray:
    """Free vibration (N, T) of the half's projection of the state at t = 0 (zero from rest)."""
    times = np.asarray(times, float)
    out = np.zeros((half.omega2.size, times.size))
    if case.load.entry != "steady":
        return out
    q0, dq0 = initial_coordinates(half, case, v)
    for lo in range(0, times.size, FREE_CHUNK):
        t = np.maximum(times[lo:lo + FREE_CHUNK], 0.0)
        out[:, lo:lo + FREE_CHUNK] = duhamel.free(q0[:, None], dq0[:, None], half.a[:, None],
                                                  half.omega2[:, None], t[None, :])[0]
    return out


def initial_coordinates(half: Half, case: Case, v: float) -> tuple[np.ndarray, np.ndarray]:
    """The steady entry's field and velocity projected on the half's modes (rigid first), in
    closed form: the exponential modes by :func:`analytic.modal.projection`, the rigid mode
    c d(xi) by :func:`_rigid_projection`."""
    x0 = 0.0 if half.side == "left" else case.edges[1]
    q0, dq0 = [], []
    for pick in ("amp", "amp_t"):
        total = np.zeros(half.omega2.size)
        for side in entry_sides(case, v):
            lo, hi = max(side.lo, x0) - x0, min(side.hi, x0 + half.length) - x0
            if hi <= lo:
                continue
            amp, ref = getattr(side, pick), case.load_start - x0
            part = modal.projection(half.modes, case.beam.mu, amp, side.rho, ref, lo, hi)
            if half.rigid is not None:
                part = np.concatenate([[_rigid_projection(half, case.beam.mu, amp, side.rho, ref, lo, hi)], part])
            total += part
        (q0 if pick == "amp" else dq0).append(total)
    return q0[0], dq0[0]


def _rigid_projection(half: Half, mu, amp, rho, ref, lo, hi) -> float:
    """mu int_lo^hi c d(xi) Re sum amp exp(rho (xi - ref)) dxi, d the distance from the pin.

    With d = alpha + beta xi: int (alpha + beta xi) e^(s (xi - ref)) = e^(s (xi - ref))
    ((alpha + beta xi) / s - beta / s^2); each exponential has modulus <= 1 on [lo, hi]."""
    alpha, beta = (0.0, 1.0) if half.side == "left" else (half.length, -1.0)
    s = np.asarray(rho, complex)
    total = 0.0
    for xi, sign in ((hi, 1.0), (lo, -1.0)):
        e = np.exp(s * (xi - ref))
        total += sign * (np.asarray(amp) * e * ((alpha + beta * xi) / s - beta / s**2)).sum().real
    return float(mu * half.rigid * total)


def local_load(half: Half, case: Case, v: float, times):
    """Load position on the half (local) and whether it is there (left: x < x_J, right: x >= x_J)."""
    x, on = modal.load_position(case, v, times)
    xj = case.edges[1]
    inside = on & ((x < xj) if half.side == "left" else (x >= xj))
    x0 = 0.0 if half.side == "left" else xj
    return np.clip(x - x0, 0, half.length), inside
