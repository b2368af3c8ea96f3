"""Infinite beam with a stiffness change: limits, convergence, and the damped finite beam."""
import numpy as np
import pytest

import cases
from analytic import global_modes as gm
from analytic import infinite, steady_state
from cases import CaseError
from helpers import make_case

EI, MU, P = 210e9 * 6110e-8, 119.87, 166.8e3
BEAM = cases.Beam(E=210e9, I=6110e-8, mu=119.87)


def test_equal_stiffness_is_the_steady_state():
    x = np.linspace(-100, 100, 801)
    t = np.array([-0.2, 0.0, 0.13])
    w = infinite.response(BEAM, 854e3, 854e3, 2e3, 150.0, P, x, t)
    ref = np.array([steady_state.deflection(BEAM, 854e3, 150.0, 2e3, P, x - 150.0 * ti) for ti in t])
    assert np.max(np.abs(w - ref)) <= 1e-6 * np.abs(ref).max()


@pytest.mark.parametrize("k,v,c", [(854e3, 150.0, 0.0), (854e3, 300.0, 5e3), (20e6, 200.0, 0.0)])
def test_the_frequency_grid_resolves_the_moving_load_itself(k, v, c):
    """The method's time window (T, eta), applied to the moving force's own spectrum
    P / (v D(Omega)), D = EI (Omega/v)^4 - mu Omega^2 + k + i c Omega, gives back the closed-form
    steady state: aliasing is controlled. (That spectrum decays only as omega^-4, so it is
    summed 4x further out than the method needs for the radiation, which decays as omega^-8.)"""
    x = np.linspace(-60, 60, 241)
    t = np.array([-0.1, 0.0, 0.2])
    omega, _, _ = infinite.frequency_grid(BEAM, k, k, c, v, t)
    omega, eta, d_omega = infinite.frequency_grid(BEAM, k, k, c, v, t, omega_max=4 * omega[-1])
    Om = omega - 1j * eta
    A = P / (v * (EI * (Om / v) ** 4 - MU * Om**2 + k + 1j * c * Om))
    for ti in t:
        w = (d_omega / np.pi) * (A[:, None] * np.exp(1j * Om[:, None] * (ti - x[None, :] / v))).sum(axis=0).real
        ref = steady_state.deflection(BEAM, k, v, c, P, x - v * ti)
        assert np.max(np.abs(w - ref)) <= 1e-5 * np.abs(ref).max()


def test_far_from_the_junction_is_the_local_steady_state():
    v, c = 300.0, 2e4
    t = np.array([-0.5, 0.5])  # load 150 m before / after the junction
    x = np.array([-160.0, -150.0, -140.0, 140.0, 150.0, 160.0])
    w = infinite.response(BEAM, 20e6, 40e6, c, v, P, x, t)
    for i, ti in enumerate(t):
        side = x < 0 if ti < 0 else x > 0
        k = 20e6 if ti < 0 else 40e6
        ref = steady_state.deflection(BEAM, k, v, c, P, x[side] - v * ti)
        assert np.max(np.abs(w[i, side] - ref)) <= 1e-6 * np.abs(ref).max()


def test_frequency_grid_converged():
    x = np.linspace(-150, 150, 601)
    t = np.array([-1.0, 7.0, 60.0]) / 188.65
    base = infinite.response(BEAM, 427e3, 854e3, 0.0, 188.65, P, x, t)
    beta = (427e3 / (4 * EI)) ** 0.25
    T = 3.0 * (t.max() - (t.min() - 40 / (beta * 188.65)))
    finer = infinite.response(BEAM, 427e3, 854e3, 0.0, 188.65, P, x, t, T=2 * T)
    assert np.max(np.abs(finer - base)) <= 1e-4 * np.abs(base).max()
    omega, _, _ = infinite.frequency_grid(BEAM, 427e3, 854e3, 0.0, 188.65, t)
    wider = infinite.response(BEAM, 427e3, 854e3, 0.0, 188.65, P, x, t, omega_max=2 * omega[-1])
    assert np.max(np.abs(wider - base)) <= 1e-6 * np.abs(base).max()


@pytest.mark.parametrize("k1,k2,v,c", [(427e3, 854e3, 188.65, 3e4), (427e3, 854e3, 300.0, 3e4),
                                       (20e6, 40e6, 568.7, 4.9e3), (20e6, 40e6, 775.5, 4.9e3)])
def test_equals_a_long_damped_finite_beam_near_the_junction(k1, k2, v, c):
    # the last two are supercritical with light damping: slowly decaying steady-state waves
    # reach the junction long before the load does (the window must start early enough)
    case = make_case([(400.0, k1), (400.0, k2)], P=P, v=v, damping={"c": c})
    run = cases.Run(v, (-1.0, 7.0, 60.0))
    a = infinite.solve(case, run, {"points": 2001})
    b = gm.solve(case, run, {"points": 2001})
    near = np.abs(a.x) <= 150
    assert np.max(np.abs(a.w - b.w)[:, near]) <= 1e-4 * np.abs(b.w).max()


def test_undamped_limit_is_continuous():
    x = np.linspace(-100, 100, 401)
    t = np.array([0.02])
    w0 = infinite.response(BEAM, 427e3, 854e3, 0.0, 150.0, P, x, t)
    gaps = np.array([np.abs(infinite.response(BEAM, 427e3, 854e3, c, 150.0, P, x, t) - w0).max()
                     for c in (1e3, 1e2, 10.0, 1.0)])
    assert np.all(gaps[:-1] / gaps[1:] > 8.0)  # linear in c: the c -> 0+ limit is the c = 0 result
    assert gaps[-1] <= 1e-3 * np.abs(w0).max()


def test_leftward_load_is_the_mirror_image():
    right = make_case([(100.0, 20e6), (100.0, 40e6)], P=P, v=250.0, damping={"c": 1e4})
    left = make_case([(100.0, 40e6), (100.0, 20e6)], P=P, damping={"c": 1e4},
                     load={"P": P, "v": 250.0, "direction": "left"})
    a = infinite.solve(right, cases.Run(250.0, (-5.0, 12.0)), {"points": 401})
    b = infinite.solve(left, cases.Run(250.0, (5.0, -12.0)), {"points": 401})
    assert np.allclose(a.w, b.w[:, ::-1], rtol=0, atol=1e-12 * np.abs(a.w).max())


def test_refusals():
    with pytest.raises(CaseError, match="infinite.*no steady state"):
        infinite.solve(cases.load("case_study_1"), cases.Run(377.3, (0.0,)))
    with pytest.raises(CaseError, match="infinite.*two segments"):
        infinite.solve(make_case([(10.0, 1e6)] * 3), cases.Run(10.0, (0.0,)))


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_the_factored_wave_sum_on_a_uniform_grid_equals_every_exponential_taken(side):
    # waves decaying away from the junction on the points' side, as radiation_spectrum keeps
    rng = np.random.default_rng(3)
    rates = -side * (rng.uniform(0.01, 3.0, 40) + 1j * rng.uniform(-5.0, 5.0, 40))
    coef = rng.standard_normal((3, 40)) + 1j * rng.standard_normal((3, 40))
    x = side * np.linspace(0.0, 37.0, 203)
    direct = (coef @ np.exp(rates[:, None] * x[None, :])).real
    assert np.abs(infinite._wave_sum(coef, rates, x) - direct).max() <= 1e-13 * np.abs(direct).max()
    scattered = side * np.sort(rng.uniform(0.0, 37.0, 50))  # no common spacing: every exponential
    direct = (coef @ np.exp(rates[:, None] * scattered[None, :])).real
    assert np.abs(infinite._wave_sum(coef, rates, scattered) - direct).max() <= 1e-13 * np.abs(direct).max()
    shuffled = rng.permutation(x.size)  # any order of the same points: the same sums
    assert np.array_equal(infinite._wave_sum(coef, rates, x[shuffled]), infinite._wave_sum(coef, rates, x)[:, shuffled])
