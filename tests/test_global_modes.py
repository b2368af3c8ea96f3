"""Section 3.1, global modes: closed forms, the 50-digit check, and the Section 2 solution."""
import json

import numpy as np
import pytest

import cases
from analytic import global_modes as gm
from analytic import homogeneous, modal, precision, segments
from compare.cli import main
from helpers import make_case

MU, EI = 119.87, 210e9 * 6110e-8


def eq10(j, L, k):
    return np.sqrt((j * np.pi / L) ** 4 * EI / MU + k / MU)


@pytest.mark.parametrize("derivative", [0, 1, 3])
def test_shapes_on_a_uniform_grid_equal_every_exponential_taken(derivative):
    # the grid ascending is factored (analytic.uniform_grid); the same points descending take
    # every exponential: the two agree to the grid's own rounding, over 600 modes of 3 segments
    case = make_case([(60.0, 20e6), (40.0, 80e6), (50.0, 40e6)], supports=("pinned", "clamped"))
    modes = gm.find(case, 600).modes
    x = np.linspace(0.0, case.length, 1501)
    factored = modes.shapes(x, derivative)
    every = modes.shapes(x[::-1], derivative)[:, ::-1]
    assert np.abs(factored - every).max() <= 1e-11 * np.abs(every).max()


def test_homogeneous_limit_2000_modes_eq10():
    case = make_case([(100.0, 427e3), (100.0, 427e3)])
    j = np.arange(1, 2001)
    om = gm.frequencies(case, 2000)
    assert np.max(np.abs(om / eq10(j, 200.0, 427e3) - 1)) <= 1e-12


def test_homogeneous_limit_three_unequal_segments_clamped():
    case = make_case([(13.0, 5e6), (61.0, 5e6), (26.0, 5e6)], supports=("clamped", "clamped"))
    lam, _ = homogeneous.roots(("clamped", "clamped"), 500)
    ref = np.sqrt((lam / 100.0) ** 4 * EI / MU + 5e6 / MU)
    assert np.max(np.abs(gm.frequencies(case, 500) / ref - 1)) <= 1e-12


PAPER_8 = [(100.0, 427e3), (100.0, 8 * 427e3)]
THREE = [(37.0, 2e6), (81.0, 40e6), (23.0, 0.5e6)]
# seven unequal segments: above analytic.assembly.BANDED_SEGMENTS, the banded factorisations
SEVEN_SEGMENTS = [(11.0, 2e6), (7.0, 9e6), (23.0, 0.8e6), (5.0, 40e6), (17.0, 3e6), (9.0, 15e6), (13.0, 1.5e6)]


@pytest.mark.parametrize("segs,supports", [(PAPER_8, ("pinned", "pinned")), (THREE, ("clamped", "clamped"))])
def test_against_50_digit_continuity_determinant(segs, supports):
    case = make_case(segs, supports=supports)
    om = gm.frequencies(case, 2000)
    high = [1000, 1111, 1234, 1357, 1500, 1618, 1777, 1850, 1999, 2000]
    assert precision.max_relative_difference(case, om, range(1, 51)) <= 1e-11
    assert precision.max_relative_difference(case, om, high) <= 1e-11


def test_paper_soft_part_dominates_first_22_modes():
    # Section 3.1: k1 = 427 kN/m^2, k2/k1 = 8, 100 m + 100 m, pinned: 22 modes below sqrt(k2/mu)
    found = gm.find(make_case(PAPER_8), 60, with_shapes=False)
    assert found.n_below_kmax == 22
    assert np.sum(found.omega < np.sqrt(8 * 427e3 / MU)) == 22
    # ... and the soft half holds most of their modal mass, the next modes' mostly not
    ms = gm.shapes(make_case(PAPER_8), found.excess[:30])
    strong = MU * modal.square_integral(ms.segments[1])
    assert np.all(strong[:22] < 0.5)
    assert np.all(strong[22:] > 0.5)


def gauss(a, b, pieces, order=10):
    g, w = np.polynomial.legendre.leggauss(order)
    e = np.linspace(a, b, pieces + 1)
    mid, half = (e[1:] + e[:-1]) / 2, (e[1:] - e[:-1]) / 2
    return (mid[:, None] + half[:, None] * g).ravel(), (half[:, None] * w).ravel()


def subset(ms, sel):
    return modal.ModeSet(ms.omega2[sel], ms.a[sel], [modal.SegmentTerms(s.x0, s.x1, s.c[sel], s.rho[sel],
                                                                        s.anchor[sel]) for s in ms.segments])


@pytest.mark.parametrize("segs,supports", [([(400.0, 427e3), (400.0, 8 * 427e3)], ("pinned", "pinned")),
                                           (THREE, ("clamped", "free")), (SEVEN_SEGMENTS, ("pinned", "clamped"))])
def test_shapes_orthonormal_continuous_and_supported(segs, supports):
    case = make_case(segs, supports=supports)
    found = gm.find(case, 2000)
    sel = np.r_[0:30, 1990:2000]
    ms = subset(found.modes, sel)
    x, w = gauss(0.0, case.length, 40000)
    phi = ms.shapes(x)
    gram = (phi * w) @ phi.T * MU
    # normalisation (closed-form eq. 7) to 1e-12; orthogonality limited by close pairs
    # (null vectors of nearly coincident modes mix by ~eps / gap)
    assert np.max(np.abs(np.diag(gram) - 1)) <= 1e-12
    assert np.max(np.abs(gram - np.eye(sel.size))) <= 1e-9
    amp = np.abs(phi).max(axis=1)
    for xi in case.interfaces:
        for d in range(4):
            left, right = ms.shapes([xi - 1e-12], d)[:, 0], ms.shapes([xi], d)[:, 0]
            scale = amp * (np.sqrt(np.sqrt(ms.omega2 * MU / EI))) ** d
            assert np.all(np.abs(left - right) <= 1e-7 * scale), d
    vanish = {"pinned": (0, 2), "clamped": (0, 1), "free": (2, 3)}
    for end, kind in zip((0.0, case.length), supports):
        for d in vanish[kind]:
            scale = amp * (np.sqrt(np.sqrt(ms.omega2 * MU / EI))) ** d
            assert np.all(np.abs(ms.shapes([end], d)[:, 0]) <= 1e-9 * scale), (kind, d)


def test_homogeneous_shapes_are_sines():
    case = make_case([(100.0, 427e3), (100.0, 427e3)])
    ms = gm.find(case, 300).modes
    x = np.linspace(0, 200, 801)
    j = np.arange(1, 301)[:, None]
    ref = np.sqrt(2 / (MU * 200)) * np.sin(j * np.pi * x / 200)
    phi = ms.shapes(x)
    phi *= np.sign(np.sum(phi * ref, axis=1))[:, None]
    assert np.max(np.abs(phi - ref)) <= 1e-9 * ref.max()


@pytest.mark.parametrize("supports,damping", [(("pinned", "pinned"), None),
                                              (("clamped", "clamped"), {"c": 8e3}),
                                              (("clamped", "free"), {"log_decrement": 0.2})])
def test_response_equals_section_2_on_homogeneous_foundation(supports, damping):
    segs = [(30.0, 5e6), (50.0, 5e6)]
    two = make_case(segs, supports=supports, v=150.0, damping=damping)
    one = make_case([(80.0, 5e6)], supports=supports, v=150.0, damping=damping)
    n = 300
    ms_two = gm.damped_modes(two, n).modes
    ms_one = homogeneous.modes(one, n)
    x = np.linspace(0, 80, 321)
    t = np.array([0.1, 0.27, 0.5, 0.7])
    w2 = modal.field(ms_two, two, 150.0, x, t, static=False)
    w1 = modal.field(ms_one, one, 150.0, x, t, static=False)
    assert np.max(np.abs(w2 - w1)) <= 1e-8 * np.abs(w1).max()


@pytest.mark.parametrize("name", ["case_study_1", "case_study_2"])
def test_default_modes_converged_under_doubling(name):
    case = cases.load(name)
    for run in case.runs:
        n = gm.default_modes(case, run.v)
        base = gm.solve(case, run, {"points": 2001})
        fine = gm.solve(case, run, {"points": 2001, "modes": 2 * n})
        peak = np.abs(fine.w).max()
        assert np.max(np.abs(base.w - fine.w)) <= 1e-4 * peak, (run.v, n)
        assert base.numerics["modes"] == n


def test_static_correction_speeds_convergence():
    case = cases.load("case_study_1")
    run = case.runs[0]
    x = np.linspace(0, case.length, 1601)
    times = [case.time_at(p, run.v) for p in run.positions]
    big = gm.find(case, 3000).modes
    ref = modal.field(big, case, run.v, x, times)
    peak = np.abs(ref).max()
    with_c = np.abs(modal.field(big.truncated(350), case, run.v, x, times) - ref).max() / peak
    without = np.abs(modal.field(big.truncated(350), case, run.v, x, times, static=False) - ref).max() / peak
    assert with_c <= 1e-3 and with_c < 0.3 * without


def test_segment_stiffness_limits_and_regime_switch():
    K0 = segments.stiffness(np.array([0.0]))[0]
    hermite = np.array([[12, 6, -12, 6], [6, 4, -6, 2], [-12, -6, 12, -6], [6, 2, -6, 4]], float)
    assert np.allclose(K0, hermite, atol=1e-12)
    # exactly at the switch the series and the exponential bases agree
    for p in (16.0, -16.0):
        Ds, Fs = segments.end_matrices(np.array([p]), series=np.array([True]))
        De, Fe = segments.end_matrices(np.array([p]), series=np.array([False]))
        Ks = np.linalg.solve(Ds[0].T, Fs[0].T).T
        Ke = np.linalg.solve(De[0].T, Fe[0].T).T
        assert np.allclose(Ks, Ke, rtol=1e-11, atol=1e-11 * np.abs(Ke).max())
    # beta l = 1e4 and beyond stays finite
    assert np.all(np.isfinite(segments.stiffness(np.array([1e16, -1e16, 1e20]))))


def test_clamped_count_matches_the_clamped_roots():
    lam, _ = homogeneous.roots(("clamped", "clamped"), 60)
    x = np.linspace(0.01, 190.0, 50001)
    assert np.array_equal(segments.clamped_count(x**4), np.searchsorted(lam, x))
    # where sech x - cos x ~ x^4 / 6 underflows (found by the property tests)
    assert np.all(segments.clamped_count(np.array([1e-20, 1e-16, 1e-12, 1e-8])) == 0)


def test_bad_requests_raise_case_error():
    case = cases.load("case_study_1")
    with pytest.raises(cases.CaseError, match="number of modes"):
        gm.frequencies(case, 0)


def test_mass_proportional_rayleigh_damping_is_the_dashpots_of_c_equal_alpha_mu():
    """alpha M on an Euler-Bernoulli beam is the distributed dashpot c = alpha mu: both give
    a_j = alpha / 2 in every mode."""
    alpha = 3.0
    ray = make_case(PAPER_8, damping={"alpha": alpha})
    dash = make_case(PAPER_8, damping={"c": alpha * ray.beam.mu})
    run = cases.Run(100.0, (0.0, 40.0))
    a, b = gm.solve(ray, run, {"points": 201}), gm.solve(dash, run, {"points": 201})
    assert np.abs(a.w - b.w).max() <= 1e-13 * np.abs(b.w).max()


def test_coincident_modes_are_refused_with_their_numbers():
    # a free-free uniform beam: the two rigid modes share omega^2 = k / mu exactly
    case = make_case([(50.0, 1e6), (30.0, 1e6)], supports=("free", "free"))
    with pytest.raises(cases.CaseError, match=r"global-modes: .*modes 1, 2"):
        gm.frequencies(case, 5)


def test_cli_modes_json(tmp_path):
    out = tmp_path / "m.json"
    assert main(["modes", "case_study_1", "--count", "40", "--shapes", "3", "--samples", "21",
                 "--json", str(out)]) == 0
    d = json.loads(out.read_text())
    assert len(d["omega"]) == 40 and d["omega"] == sorted(d["omega"])
    assert len(d["x"]) == 21 and d["x"][0] == 0.0 and d["x"][-1] == 800.0
    shapes = np.array(d["shapes"])
    assert shapes.shape == (3, 21)
    assert np.all(shapes[np.arange(3), np.argmax(np.abs(shapes), axis=1)] > 0)
    # cases with k1 < k2: every counted mode lies below sqrt(k_max / mu)
    assert sum(w < np.sqrt(854e3 / MU) for w in d["omega"]) == min(40, d["n_below_kmax"])


def _staircase_beam(name: str, steps: int):
    from analytic import staircase
    return gm._Beam(staircase.staircase(cases.load(name), steps))


def test_the_banded_continuity_determinant_is_the_dense_one_to_rounding_with_its_sign():
    """Above analytic.assembly.BANDED_SEGMENTS the continuity determinant comes from a banded
    LU; numpy's dense LU of the same matrix is the truth, at 300 excesses over the modes'
    range of a 36-segment staircase (measured 7e-14 relative)."""
    beam = _staircase_beam("design_bridge_approach", 34)
    t = np.linspace(1e3, 3e8, 300)
    series = np.abs(beam.p(t)) <= segments.SERIES_LIMIT
    dense = np.linalg.det(gm.continuity_matrix(beam, t, series))
    banded = gm.continuity_determinant(beam, t, series)
    assert np.array_equal(np.sign(banded), np.sign(dense))
    assert np.abs(banded - dense).max() <= 1e-11 * np.abs(dense).max()
    assert np.all(np.abs(banded - dense) <= 1e-11 * np.abs(dense))


def test_the_banded_null_vectors_are_the_least_singular_vectors_but_for_their_sign():
    """At the roots of a 42-segment staircase the shapes' coefficients come from inverse
    iteration on M^T M with M's banded LU; the SVD's right singular vector of the least
    singular value is the truth (measured 3.7e-14)."""
    beam = _staircase_beam("design_soft_soil", 40)
    from analytic import staircase
    t = gm.excesses(staircase.staircase(cases.load("design_soft_soil"), 40), 120)
    series = np.abs(beam.p(t)) <= segments.SERIES_LIMIT
    svd = np.linalg.svd(gm.continuity_matrix(beam, t, series))[2][:, -1, :]
    banded = gm.continuity_null_vectors(beam, t, series)
    assert np.allclose(np.linalg.norm(banded, axis=1), 1.0, rtol=1e-14, atol=0.0)
    off = np.minimum(np.abs(banded - svd).max(axis=1), np.abs(banded + svd).max(axis=1))
    assert off.max() < 1e-11


@pytest.mark.parametrize("name,steps", [("design_bridge_approach", 34), ("design_soft_soil", 40)])
def test_the_stiffness_inertia_counts_a_staircase_s_modes_right_a_hair_from_each_root(name, steps):
    """The Wittrick-Williams count by banded LDL^T (analytic.assembly.negative_pivots) at 1e-13
    relative above and below each of 300 roots, which the continuity determinant found to 1e-14:
    mode n is counted exactly where it lies. (The dense eigenvalues of the same stiffness
    miscounted 21 of these 600 probes on design_soft_soil.)"""
    from analytic import staircase
    case = staircase.staircase(cases.load(name), steps)
    t = gm.excesses(case, 300)
    beam = gm._Beam(case)
    assert len(beam.ks) >= gm.assembly.BANDED_SEGMENTS
    assert np.array_equal(beam.count(t * (1.0 + 1e-13)), np.arange(1, t.size + 1))
    assert np.array_equal(beam.count(t * (1.0 - 1e-13)), np.arange(t.size))


def test_the_banded_inertia_is_the_dense_eigenvalues_sign_count_on_random_banded_matrices():
    """negative_pivots against numpy's eigenvalues on 200 random symmetric matrices of
    half-bandwidth 3 (upper_band's storage), and the assembled band against the dense assembly."""
    rng = np.random.default_rng(7)
    from analytic import assembly
    K = rng.standard_normal((200, 23, 23))
    K = np.triu(np.tril(K + np.swapaxes(K, 1, 2), 3), -3)
    assert np.array_equal(assembly.negative_pivots(assembly.upper_band(K, 3)), (np.linalg.eigvalsh(K) < 0).sum(axis=1))
    beam = _staircase_beam("design_bridge_approach", 6)
    t = np.linspace(-1e6, 3e8, 50)
    dense, _, _ = assembly.assemble(beam.EI, beam.ks, beam.ls, t, beam.supports, beam.lref)
    blocks, _, _ = assembly.segment_blocks(beam.EI, beam.ks, beam.ls, t, beam.lref)
    assert np.array_equal(assembly.assemble_band(blocks, beam.supports), assembly.upper_band(dense, 3))



def test_seven_segments_by_the_banded_factorisations_meet_the_50_digit_determinant():
    """Seven unequal segments, above analytic.assembly.BANDED_SEGMENTS (the banded count and
    determinant): frequencies against the 50-digit continuity determinant, as the dense path's
    above (its shapes, by the banded null vectors, in test_shapes_orthonormal_continuous_and_supported)."""
    case = make_case(SEVEN_SEGMENTS, supports=("pinned", "clamped"))
    assert len(SEVEN_SEGMENTS) >= gm.assembly.BANDED_SEGMENTS
    om = gm.frequencies(case, 1200)
    assert precision.max_relative_difference(case, om, [1, 61, 1200]) <= 1e-11


@pytest.mark.parametrize("theory", ["rayleigh", "timoshenko"])
def test_a_theory_staircase_s_banded_count_is_the_dense_eigenvalues_sign_count(theory):
    """The Rayleigh and Timoshenko paths count by the same banded LDL^T from BANDED_SEGMENTS
    segments: against the sign count of numpy's eigenvalues of the same stiffness at 300
    excesses over the first 60 modes of a 10-segment staircase."""
    from dataclasses import replace

    from analytic import staircase, theory_modes
    base = cases.load("design_bridge_approach")
    beam = replace(base.beam, A=7.67e-3, G=80.77e9, shear_coefficient=0.4).with_theory(theory)
    case = staircase.staircase(replace(base, beam=beam), 8)
    counting = theory_modes.Beam(case)
    assert len(counting.ks) >= gm.assembly.BANDED_SEGMENTS
    probes = np.linspace(-0.9 * counting.kmin, theory_modes.excesses(case, 60)[-1], 300)
    K, J0 = counting.stiffness(probes)
    assert np.array_equal(counting.count(probes), J0 + (np.linalg.eigvalsh(K) < 0).sum(axis=1))
