"""Infinite homogeneous beam, steady state: closed forms and an independent Fourier integral."""
import numpy as np
import pytest
from scipy import integrate

import cases
from analytic import steady_state
from cases import CaseError

BEAM = cases.Beam(E=210e9, I=6110e-8, mu=119.87)
P = 166.8e3


def hetenyi(x, k):
    beta = (k / (4 * BEAM.EI)) ** 0.25
    ax = np.abs(x)
    return P * beta / (2 * k) * np.exp(-beta * ax) * (np.cos(beta * ax) + np.sin(beta * ax))


@pytest.mark.parametrize("k", [427e3, 20e6, 100e6])
def test_static_limit_is_hetenyi(k):
    x = np.linspace(-60, 60, 1201)
    for v in (0.0, 1e-3):
        w = steady_state.deflection(BEAM, k, v, 0.0, P, x)
        assert np.max(np.abs(w - hetenyi(x, k))) <= 1e-7 * hetenyi(0.0, k)


def fourier_shape(k, v, c, xi):
    """w(xi) = (P / 2 pi) int exp(i q xi) / D(q) dq, D = A - i B, A = EI q^4 - mu v^2 q^2 + k,
    B = c v q, by QAWF Fourier quadrature of the even real part."""
    def A(q):
        return BEAM.EI * q**4 - BEAM.mu * v * v * q * q + k

    def even(q):
        return A(q) / (A(q) ** 2 + (c * v * q) ** 2)

    def odd(q):
        return c * v * q / (A(q) ** 2 + (c * v * q) ** 2)

    out = []
    for x in xi:
        if x == 0.0:
            val = integrate.quad(even, 0, np.inf, limit=500, epsabs=0, epsrel=1e-12)[0]
        else:
            opts = dict(wvar=abs(x), limlst=200, epsabs=1e-18)
            val = integrate.quad(even, 0, np.inf, weight="cos", **opts)[0] \
                - np.sign(x) * integrate.quad(odd, 0, np.inf, weight="sin", **opts)[0]
        out.append(P / np.pi * val)
    return np.array(out)


@pytest.mark.parametrize("v,c", [(150.0, 5e3), (300.0, 20e3), (700.0, 60e3)])
def test_matches_fourier_integral_sub_and_supercritical(v, c):
    k = 20e6 if v > 500 else 854e3
    xi = np.array([-30.0, -7.3, -1.0, 0.0, 0.8, 5.0, 25.0])
    got = steady_state.deflection(BEAM, k, v, c, P, xi)
    ref = fourier_shape(k, v, c, xi)
    assert np.max(np.abs(got - ref)) <= 1e-6 * np.max(np.abs(ref))


def test_jump_conditions_and_ode():
    k, v, c = 1e6, 230.0, 3e3
    r, ahead = steady_state.roots(BEAM, k, v, c)
    Q = BEAM.EI * r**4 + BEAM.mu * v * v * r * r - c * v * r + k
    assert np.max(np.abs(Q)) <= 1e-8 * k
    dQ = 4 * BEAM.EI * r**3 + 2 * BEAM.mu * v * v * r - c * v
    # derivatives of order n at 0+ and 0-: P sum r^n / Q' over each side
    jumps = [(P * (r[ahead] ** n / dQ[ahead]).sum() + P * (r[~ahead] ** n / dQ[~ahead]).sum()).real
             for n in range(4)]
    assert np.allclose(jumps[:3], 0.0, atol=1e-12 * P / BEAM.EI)
    assert jumps[3] == pytest.approx(P / BEAM.EI, rel=1e-10)


def test_undamped_supercritical_needs_radiation_limit():
    vcr = cases.critical_velocity(BEAM, 854e3)
    with pytest.raises(CaseError, match="no steady state"):
        steady_state.deflection(BEAM, 854e3, 1.2 * vcr, 0.0, P, [0.0])
    with pytest.raises(CaseError, match="critical velocity"):
        steady_state.deflection(BEAM, 854e3, vcr, 0.0, P, [0.0], radiation=True)
    # the radiation limit equals the c -> 0+ limit of the damped solution
    xi = np.linspace(-40, 40, 81)
    limit = steady_state.deflection(BEAM, 854e3, 1.2 * vcr, 0.0, P, xi, radiation=True)
    small = steady_state.deflection(BEAM, 854e3, 1.2 * vcr, 1e-3, P, xi)
    assert np.max(np.abs(limit - small)) <= 1e-6 * np.max(np.abs(limit))


def test_vanishing_damping_is_continuous_subcritically():
    xi = np.linspace(-50, 50, 201)
    w0 = steady_state.deflection(BEAM, 427e3, 190.0, 0.0, P, xi)
    for c in (1.0, 1e-2):
        wc = steady_state.deflection(BEAM, 427e3, 190.0, c, P, xi)
        assert np.max(np.abs(wc - w0)) <= 2e-3 * c * np.max(np.abs(w0)) + 1e-12


def test_extremes():
    k = 20e6
    down, up = steady_state.extremes(BEAM, k, 0.0, 0.0, P)
    # Hetenyi: peak at 0, most upward at beta x = pi: P beta/(2k) e^-pi
    beta = (k / (4 * BEAM.EI)) ** 0.25
    assert down == pytest.approx(P * beta / (2 * k), rel=1e-12)
    assert up == pytest.approx(P * beta / (2 * k) * np.exp(-np.pi), rel=1e-9)
    # damped, near critical: compare with a dense brute-force scan
    v, c = 200.0, 2e3
    d2, u2 = steady_state.extremes(BEAM, 427e3, v, c, P)
    xi = np.linspace(-200, 200, 400001)
    w = steady_state.deflection(BEAM, 427e3, v, c, P, xi)
    assert d2 == pytest.approx(w.max(), rel=1e-8)
    assert u2 == pytest.approx(-w.min(), rel=1e-8)
