"""Section 3.2, the joined half-beams: the Section 2 limit, global modes, convergence."""
import mpmath
import numpy as np
import pytest

import cases
from analytic import global_modes as gm
from analytic import half_beams as hb
from analytic import homogeneous
from cases import CaseError
from helpers import make_case

P = 166.8e3


@pytest.mark.parametrize("j", [1, 2, 3, 6, 40, 3000])
def test_eq17_roots_against_mpmath(j):
    lam = hb.pinned_free_roots(j)[-1]
    with mpmath.workdps(40):
        ref = mpmath.findroot(lambda l: mpmath.sin(l) - mpmath.cos(l) * mpmath.tanh(l), (j + 0.25) * mpmath.pi)
    assert lam == pytest.approx(float(ref), rel=1e-15)


def test_asymptotic_roots_exact_from_j5():
    j = np.arange(1, 40)
    lam = hb.pinned_free_roots(39)
    gap = np.abs(lam - (j + 0.25) * np.pi) / lam
    assert np.all(gap[4:] <= 4.5e-16) and gap[3] > 1e-13


@pytest.mark.parametrize("supports", [("pinned", "pinned"), ("clamped", "clamped")])
def test_equal_stiffness_is_section_2(supports):
    k, v = 5e6, 150.0
    two = make_case([(30.0, k), (50.0, k)], supports=supports, P=P, v=v, damping={"c": 3e3})
    one = make_case([(80.0, k)], supports=supports, P=P, v=v, damping={"c": 3e3})
    run2 = cases.Run(v, (-20.0, -1.0, 0.0, 12.0, 40.0))
    run1 = cases.Run(v, tuple(p - 10.0 for p in run2.positions))  # one's origin is its midpoint
    w2 = hb.solve(two, run2, {"points": 801}).w
    w1 = homogeneous.solve(one, run1, {"points": 801, "modes": 3000}).w
    assert np.max(np.abs(w2 - w1)) <= 1e-3 * np.abs(w1).max()


@pytest.mark.parametrize("run_index", [0, 1])
def test_matches_global_modes_on_case_study_2(run_index):
    case = cases.load("case_study_2")
    run = case.runs[run_index]
    a = hb.solve(case, run, {"points": 2001})
    b = gm.solve(case, run, {"points": 2001})
    peak = np.abs(b.w).max()
    assert np.all(np.abs(a.w - b.w).max(axis=1) <= 5e-3 * peak)


def test_unequal_halves_and_strong_to_soft_match_global_modes():
    case = make_case([(60.0, 40e6), (140.0, 20e6)], supports=("clamped", "pinned"), P=P, v=300.0,
                     damping={"log_decrement": 0.05})
    run = cases.Run(300.0, (-20.0, 0.0, 25.0))
    a = hb.solve(case, run, {"points": 1601})
    b = gm.solve(case, run, {"points": 1601})
    assert np.max(np.abs(a.w - b.w)) <= 5e-3 * np.abs(b.w).max()


def test_constant_forces_converge_at_first_order_and_extrapolation_helps():
    case = cases.load("case_study_2")
    run = cases.Run(500.0, (8.0,))
    ref = gm.solve(case, run, {"points": 1001}).w
    errs = np.array([np.abs(hb.solve(case, run, {"points": 1001, "dt": dt, "modes": 300,
                                                 "extrapolate": False}).w - ref).max()
                     for dt in (2e-4, 1e-4, 5e-5)])
    orders = np.log2(errs[:-1] / errs[1:])
    assert np.all((orders > 0.8) & (orders < 2.2)), orders
    extrapolated = np.abs(hb.solve(case, run, {"points": 1001, "dt": 1e-4, "modes": 300}).w - ref).max()
    assert extrapolated < 0.5 * errs[-1]  # Richardson from (2e-4, 1e-4) beats plain 5e-5


def test_static_correction_speeds_convergence_on_case_study_1():
    case = cases.load("case_study_1")
    run = cases.Run(188.65, (-1.0, 7.0))
    ref = gm.solve(case, run, {"points": 1601}).w
    peak = np.abs(ref).max()
    on = np.abs(hb.solve(case, run, {"points": 1601, "modes": 200}).w - ref).max() / peak
    off = np.abs(hb.solve(case, run, {"points": 1601, "modes": 200, "static_correction": False}).w - ref).max() / peak
    assert on < 0.01 and on < 0.5 * off


def test_refusals_point_to_the_right_method():
    three = make_case([(10.0, 1e6), (10.0, 2e6), (10.0, 3e6)])
    with pytest.raises(CaseError, match="half-beams.*global-modes"):
        hb.solve(three, cases.Run(10.0, (0.0,)))
    with pytest.raises(CaseError, match="half-beams.*pinned or clamped"):
        hb.solve(make_case([(10.0, 1e6), (10.0, 2e6)], supports=("free", "pinned")), cases.Run(10.0, (0.0,)))
    with pytest.raises(CaseError, match="half-beams.*rayleigh"):
        hb.solve(make_case([(10.0, 1e6), (10.0, 2e6)], damping={"alpha": 1.0}), cases.Run(10.0, (0.0,)))
