"""Section 2, the finite homogeneous beam, against closed forms computed here."""
import mpmath
import numpy as np
import pytest
from scipy import integrate

import cases
from analytic import homogeneous, modal, steady_state
from helpers import fryba, make_case

P = 166.8e3


def fryba_undamped(case, x, t, terms=400):
    return fryba(case.beam.EI, case.beam.mu, case.length, P, case.load.v, x, t, terms)


def bare_beam(L, v, damping=None):
    return make_case([(L, 0.0)], P=P, v=v, damping=damping)


@pytest.mark.parametrize("v", [25.0, 61.3])
def test_fryba_undamped(v):
    case = bare_beam(30.0, v)
    ms = homogeneous.modes(case, 400)
    x = np.linspace(0, 30, 13)
    t = np.linspace(0, 30 / v, 9)[1:-1]
    w = modal.field(ms, case, v, x, t, static=False)
    ref = fryba_undamped(case, x, t)
    assert np.max(np.abs(w - ref)) <= 1e-10 * np.max(np.abs(ref))


def test_fryba_resonance_speed():
    L = 30.0
    EI, mu = 210e9 * 6110e-8, 119.87
    v_res = (np.pi / L) * np.sqrt(EI / mu) * L / np.pi  # omega = pi v / L equals omega_1
    case = bare_beam(L, v_res)
    ms = homogeneous.modes(case, 400)
    x = np.linspace(0, L, 13)
    t = np.linspace(0, L / v_res, 7)[1:]
    w = modal.field(ms, case, v_res, x, t, static=False)
    ref = fryba_undamped(case, x, t)
    assert np.all(np.isfinite(w))
    assert np.max(np.abs(w - ref)) <= 1e-10 * np.max(np.abs(ref))


def damped_sine_response(F, Om, a, w, t):
    """q'' + 2 a q' + w^2 q = F sin(Om t) from rest, under-damped: classical closed form."""
    wd = np.sqrt(w * w - a * a)
    den = (w * w - Om * Om) ** 2 + (2 * a * Om) ** 2
    A = F * (w * w - Om * Om) / den  # sin coefficient of the particular solution
    B = -F * 2 * a * Om / den  # cos coefficient
    # homogeneous part e^{-at}(C1 cos wd t + C2 sin wd t) with q(0) = q'(0) = 0
    C1 = -B
    C2 = (a * C1 - A * Om) / wd
    return A * np.sin(Om * t) + B * np.cos(Om * t) + np.exp(-a * t) * (C1 * np.cos(wd * t) + C2 * np.sin(wd * t))


def test_fryba_damped():
    L, v, c = 30.0, 40.0, 2 * 119.87 * 2.0  # a = 2 1/s < omega_1 = 3.6 rad/s
    case = bare_beam(L, v, damping={"c": c})
    ms = homogeneous.modes(case, 300)
    x = np.linspace(0, L, 11)
    t = np.linspace(0, L / v, 8)[1:]
    w = modal.field(ms, case, v, x, t, static=False)
    EI, mu = case.beam.EI, case.beam.mu
    ref = np.zeros_like(w)
    for j in range(1, 301):
        wj = (j * np.pi / L) ** 2 * np.sqrt(EI / mu)
        q = damped_sine_response(2 * P / (mu * L), j * np.pi * v / L, 2.0, wj, t)
        ref += q[:, None] * np.sin(j * np.pi * x / L)[None, :]
    assert np.max(np.abs(w - ref)) <= 1e-10 * np.max(np.abs(ref))


@pytest.mark.parametrize("supports", [("pinned", "pinned"), ("clamped", "clamped"),
                                      ("clamped", "free"), ("free", "clamped")])
@pytest.mark.parametrize("regime", ["under", "critical", "over"])
def test_single_mode_against_solve_ivp(supports, regime):
    L, k, v = 20.0, 1e6, 30.0
    case0 = make_case([(L, k)], supports=supports, P=P, v=v)
    ms0 = homogeneous.modes(case0, 3)
    j = 1
    w_j = np.sqrt(ms0.omega2[j])
    a = {"under": 0.3 * w_j, "critical": w_j, "over": 3.0 * w_j}[regime]
    case = make_case([(L, k)], supports=supports, P=P, v=v, damping={"c": 2 * 119.87 * a})
    ms = homogeneous.modes(case, 3)
    assert ms.a[j] == pytest.approx(a)
    T = L / v
    t = np.linspace(0, 1.6 * T, 41)[1:]
    q = modal.coordinates(ms, case, v, t)[j]

    def rhs(tt, y):
        force = P * ms.shapes([v * tt])[j, 0] if tt <= T else 0.0
        return [y[1], force - 2 * a * y[1] - ms.omega2[j] * y[0]]

    sol = integrate.solve_ivp(rhs, (0, 1.6 * T), [0.0, 0.0], t_eval=t, rtol=1e-12, atol=1e-20,
                              method="DOP853", max_step=T / 400)
    assert np.max(np.abs(q - sol.y[0])) <= 1e-8 * np.max(np.abs(sol.y[0]))


def test_log_decrement_damping():
    case = cases.load("cantilever")
    ms = homogeneous.modes(case, 10)
    # omega_bj = theta f_j (Section 2)
    assert np.allclose(ms.a, 0.1 * np.sqrt(ms.omega2) / (2 * np.pi), rtol=1e-14)


def mp_root(f, guess):
    mpmath.mp.dps = 50
    return float(mpmath.findroot(f, mpmath.mpf(guess)))


@pytest.mark.parametrize("j", [1, 2, 3, 10, 300, 4000])
def test_clamped_and_cantilever_roots_against_mpmath(j):
    lam_cc, _ = homogeneous.roots(("clamped", "clamped"), j)
    lam_cf, _ = homogeneous.roots(("clamped", "free"), j)
    ref_cc = mp_root(lambda l: mpmath.cos(l) - mpmath.sech(l), (j + 0.5) * np.pi)
    ref_cf = mp_root(lambda l: mpmath.cos(l) + mpmath.sech(l), (j - 0.5) * np.pi)
    assert lam_cc[-1] == pytest.approx(ref_cc, rel=1e-15)
    assert lam_cf[-1] == pytest.approx(ref_cf, rel=1e-15)


def gauss(L, pieces, order=12):
    g, wts = np.polynomial.legendre.leggauss(order)
    edges = np.linspace(0, L, pieces + 1)
    mid, half = (edges[1:] + edges[:-1]) / 2, (edges[1:] - edges[:-1]) / 2
    return (mid[:, None] + half[:, None] * g).ravel(), (half[:, None] * wts).ravel()


@pytest.mark.parametrize("supports", [("pinned", "pinned"), ("clamped", "clamped"),
                                      ("clamped", "free"), ("free", "clamped")])
def test_shapes_orthonormal_and_boundary_conditions_to_5000_modes(supports):
    L = 50.0
    case = make_case([(L, 2e6)], supports=supports)
    ms = homogeneous.modes(case, 5000)
    sel = np.r_[0:20, 4980:5000]
    sub = modal.ModeSet(ms.omega2[sel], ms.a[sel],
                        [modal.SegmentTerms(0, L, *(arr[sel] for arr in (s.c, s.rho, s.anchor)))
                         for s in ms.segments])
    x, wq = gauss(L, 6000)
    phi = sub.shapes(x)
    assert np.all(np.isfinite(phi))
    gram = (phi * wq) @ phi.T * case.beam.mu
    assert np.max(np.abs(gram - np.eye(sel.size))) <= 1e-10
    ends = np.array([0.0, L])
    derivs = np.stack([sub.shapes(ends, d) for d in range(4)])  # (4, modes, 2)
    lam = np.sqrt(np.sqrt((sub.omega2 - 2e6 / case.beam.mu) * case.beam.mu / case.beam.EI))
    vanish = {"pinned": (0, 2), "clamped": (0, 1), "free": (2, 3)}
    amp = np.abs(phi).max()
    for end, kind in enumerate(supports):
        for d in vanish[kind]:
            val = derivs[d, :, end] / lam**d
            assert np.max(np.abs(val)) <= 1e-9 * amp, (kind, d)


def test_quasi_static_limit_is_hetenyi():
    k = 20e6
    case = make_case([(200.0, k)], P=P, v=0.5, damping={"c": 2e4})
    res = homogeneous.solve(case, cases.Run(0.5, (0.0,)), {})
    beta = (k / (4 * case.beam.EI)) ** 0.25
    x = res.x
    ref = P * beta / (2 * k) * np.exp(-beta * np.abs(x)) * (np.cos(beta * x) + np.sin(beta * np.abs(x)))
    assert np.max(np.abs(res.w[0] - ref)) <= 1e-3 * ref.max()


@pytest.mark.parametrize("v,c", [(200.0, 10e3), (600.0, 40e3)])
def test_long_damped_beam_approaches_steady_state(v, c):
    case = make_case([(200.0, 20e6)], P=P, v=v, damping={"c": c})
    res = homogeneous.solve(case, cases.Run(v, (0.0,)), {})
    ref = steady_state.deflection(case.beam, 20e6, v, c, P, res.x)
    near = np.abs(res.x) <= 30.0
    assert np.max(np.abs(res.w[0] - ref)[near]) <= 1e-3 * np.abs(ref).max()
    assert res.convergence < 1e-3


def test_load_leaves_and_beam_vibrates_freely():
    case = make_case([(20.0, 1e6)], P=P, v=40.0)
    ms = homogeneous.modes(case, 200)
    T = 0.5
    t = np.array([T * (1 - 1e-9), T * (1 + 1e-9)])
    w = modal.field(ms, case, 40.0, np.linspace(0, 20, 41), t, static=False)
    assert np.max(np.abs(w[0] - w[1])) <= 1e-6 * np.abs(w).max()
    # undamped free vibration conserves each mode's energy after the load has left
    t2 = T + np.array([0.1, 0.37, 2.0])
    q = modal.coordinates(ms, case, 40.0, t2)
    h = 1e-6
    dq = (modal.coordinates(ms, case, 40.0, t2 + h) - modal.coordinates(ms, case, 40.0, t2 - h)) / (2 * h)
    energy = 0.5 * (dq**2 + ms.omega2[:, None] * q**2)
    assert np.allclose(energy[:20], energy[:20, :1], rtol=1e-5)
