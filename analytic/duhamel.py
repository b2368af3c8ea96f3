"""Closed-form Duhamel integrals of eq. (8) for exponential forcing.

A mode shape on a stretch of uniform foundation is a sum of exponentials
``c exp(rho (xi - anchor))`` (trigonometric terms as complex exponentials,
hyperbolic terms anchored at the end they grow towards, so every factor has
modulus <= 1). Under a load moving at constant speed the modal force is then a
sum of ``exp(e0 + s tau)``, and the modal coordinate of

    q'' + 2 a q' + omega^2 q = exp(e0 + s tau),   q(0) = q'(0) = 0

is the second divided difference of ``z -> exp(z tau)`` over the forcing
exponent s and the two roots r1, r2 = -a +- sqrt(a^2 - omega^2):

    q = exp(e0) g[s, r1, r2],   q' = s q + exp(e0) g[r1, r2].

Written as ``(g[s, r1] - g[r1, r2]) / (s - r2)`` with r1 the root nearer to s,
and ``g[s, r1]`` through expm1, it stays accurate at and near resonance
(s = r1, the undamped resonance of eq. (8)), for critically damped (r1 = r2)
and over-damped modes, and never forms a large exponential. The same functions
give the free vibration after the load has left (:func:`free`).

>>> import numpy as np
>>> q, dq = forced(1j, 0.0, 0.0, 1.0, np.pi)   # resonance, q'' + q = exp(i t):
>>> t = np.pi                                  # Re q = t sin t / 2, Im q = (sin t - t cos t) / 2
>>> bool(abs(q.real - t * np.sin(t) / 2) < 1e-12 and abs(q.imag - (np.sin(t) - t * np.cos(t)) / 2) < 1e-12)
True
"""
from __future__ import annotations

import numpy as np


def damped_pair(a, omega2, tau):
    """``C = exp(-a tau) cos(b tau)`` and ``S = exp(-a tau) sin(b tau)/b``, b^2 = omega^2 - a^2.

    Valid for under-damped (b real), critically damped (S = tau exp(-a tau)) and
    over-damped modes (b imaginary: hyperbolic, written as decaying exponentials).
    """
    a, omega2, tau = np.broadcast_arrays(*(np.asarray(v, float) for v in (a, omega2, tau)))
    b2 = omega2 - a * a
    under = b2 >= 0.0
    if under.all():  # a track's modes, as a rule: only the under-damped branch is made
        return _under_damped_pair(a, np.sqrt(b2), tau)
    b = np.sqrt(np.where(under, b2, 0.0))
    beta = np.sqrt(np.where(under, 0.0, -b2))
    C_u, S_u = _under_damped_pair(a, b, tau)
    with np.errstate(invalid="ignore", divide="ignore"):
        # over-damped: a - beta = omega^2/(a + beta) avoids cancellation for heavy damping
        slow = np.exp(-tau * omega2 / np.where(a + beta > 0, a + beta, 1.0))
        fast = np.exp(-(a + beta) * tau)
        C_o = 0.5 * (slow + fast)
        S_o = np.where(beta * tau > 0.0, slow * (-np.expm1(-2.0 * beta * tau)) /
                       (2.0 * np.where(beta > 0, beta, 1.0)), tau * np.exp(-a * tau))
    return np.where(under, C_u, C_o), np.where(under, S_u, S_o)


def transitions(a, omega2, tau):
    """The free damped oscillator's transition over tau, (qq, qv, vq, vv): (q, q') ->
    (qq q + qv q', vq q + vv q'), from C and S of :func:`damped_pair` (a, omega2 and tau
    broadcast)."""
    C, S = damped_pair(a, omega2, tau)
    return C + a * S, S, -omega2 * S, C - a * S


def _under_damped_pair(a, b, tau):
    """C and S of :func:`damped_pair` for b = sqrt(omega^2 - a^2) >= 0 (S = tau exp(-a tau)
    where b tau = 0)."""
    decay = np.exp(-a * tau)
    bt = b * tau
    if (bt > 0.0).all():
        return decay * np.cos(bt), decay * np.sin(bt) / b
    with np.errstate(invalid="ignore", divide="ignore"):
        return decay * np.cos(bt), np.where(bt > 0.0, decay * np.sin(bt) / np.where(b > 0, b, 1.0), tau * decay)


def roots(a, omega2):
    """The two characteristic roots r = -a +- sqrt(a^2 - omega^2), complex dtype."""
    a = np.asarray(a, float)
    omega2 = np.asarray(omega2, float)
    b2 = omega2 - a * a
    b = np.sqrt(np.abs(b2))
    under = b2 >= 0
    plus = np.where(under, -a + 1j * b, -omega2 / np.where(a + b > 0, a + b, 1.0) + 0j)
    minus = np.where(under, -a - 1j * b, -(a + b) + 0j)
    return plus, minus


def expm1_complex(z):
    """exp(z) - 1 for complex z without cancellation near z = 0."""
    z = np.asarray(z, complex)
    x, y = z.real, z.imag
    with np.errstate(over="ignore", invalid="ignore"):
        real = np.expm1(x) * np.cos(y) - 2.0 * np.sin(0.5 * y) ** 2
        imag = np.exp(x) * np.sin(y)
    return real + 1j * imag


def phi1(z):
    """(exp(z) - 1)/z, equal to 1 at z = 0."""
    z = np.asarray(z, complex)
    small = np.abs(z) < 1e-8
    if not small.any():
        return expm1_complex(z) / z
    out = np.array(1.0 + 0.5 * z, complex)
    large = ~small
    out[large] = expm1_complex(z[large]) / z[large]
    return out


def forced(s, e0, a, omega2, tau):
    """Response (q, q') at tau >= 0 to the force exp(e0 + s tau) from rest at tau = 0.

    All arguments broadcast. ``s`` and ``e0`` may be complex; ``a`` >= 0 and
    ``omega2`` > 0 are real. The caller keeps Re(e0 + s tau) <= 0 over the
    interval where the force acts (the scaled mode-shape terms guarantee it).
    """
    s = np.asarray(s, complex)
    e0 = np.asarray(e0, complex)
    tau = np.asarray(tau, float)
    rp, rm = roots(a, omega2)
    near_plus = np.abs(s - rp) <= np.abs(s - rm)
    r1 = np.where(near_plus, rp, rm)
    r2 = np.where(near_plus, rm, rp)
    _, S = damped_pair(a, omega2, tau)
    z = (s - r1) * tau
    # Each branch below is made only where some element takes it (np.where would pick the same
    # elements): on a track's modes and passes the large-exponent and degenerate branches are
    # rare, and making them everywhere tripled the cost of every pass.
    expanding = z.real < 1.0
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        # g[s, r1] * exp(e0): expm1 form unless exp(z) itself would be large
        if expanding.all():
            g1 = np.exp(e0 + r1 * tau) * tau * phi1(z)
        else:  # each form on its own elements only
            g1 = np.empty(z.shape, complex)
            e0_, tau_, r1_, s_ = (np.broadcast_to(v, z.shape) for v in (e0, tau, r1, s))
            for part, small in ((expanding, True), (~expanding, False)):
                e, t, r = e0_[part], tau_[part], r1_[part]
                g1[part] = (np.exp(e + r * t) * t * phi1(z[part]) if small else
                            (np.exp(e + s_[part] * t) - np.exp(e + r * t)) / (s_[part] - r))
        eS = np.exp(e0) * S
        d2 = s - r2
        degenerate = np.abs(d2 * tau) < 1e-7  # s = r1 = r2: critical damping at resonance
        d2 = np.broadcast_to(d2, g1.shape)
        q = (g1 - eS) / d2 if not degenerate.any() else _degenerate_where(degenerate, g1 - eS, d2, e0, s, tau)
    dq = s * q + eS
    return q, dq


def _degenerate_where(degenerate, numerator, d2, e0, s, tau):
    """numerator / d2, and tau^2 exp(e0 + s tau) / 2 where ``degenerate`` (s = r1 = r2:
    critical damping at resonance, or tau = 0), each on its own elements."""
    q = np.empty(numerator.shape, complex)
    e0_, s_, tau_ = (np.broadcast_to(v, q.shape)[degenerate] for v in (e0, s, tau))
    q[degenerate] = 0.5 * tau_ * tau_ * np.exp(e0_ + s_ * tau_)
    rest = ~degenerate
    q[rest] = numerator[rest] / d2[rest]
    return q


def ramp(alpha, beta, a, omega2, tau):
    """Response (q, q') at tau >= 0 to the force alpha + beta tau from rest at tau = 0.

    For q'' + 2 a q' + omega^2 q = alpha + beta tau the particular solution is
    q_p = (alpha + beta tau) / omega^2 - 2 a beta / omega^4; the homogeneous part must cancel
    q_p(0) and q_p'(0) = beta / omega^2, so by :func:`free` with C, S of :func:`damped_pair`

        q  = alpha (1 - C - a S) / omega^2
             + beta (tau / omega^2 - 2 a (1 - C - a S) / omega^4 - S / omega^2),
        q' = alpha S + beta (1 - C - a S) / omega^2,

    using d/dtau (1 - C - a S) = omega^2 S.
    """
    C, S = damped_pair(a, omega2, tau)
    q1 = (1 - C - a * S) / omega2
    q = alpha * q1 + beta * (tau / omega2 - 2 * a / omega2**2 * (1 - C - a * S) - S / omega2)
    dq = alpha * S + beta * q1
    return q, dq


def free(q0, dq0, a, omega2, tau):
    """Free vibration (q, q') at tau >= 0 from the state (q0, dq0) at tau = 0."""
    C, S = damped_pair(a, omega2, tau)
    q = q0 * (C + a * S) + dq0 * S
    dq = dq0 * (C - a * S) - q0 * omega2 * S
    return q, dq
