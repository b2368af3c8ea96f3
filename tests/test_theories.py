"""Beam theories: Rayleigh and Timoshenko beside Euler-Bernoulli, each against closed forms
written out here, their limits, and the FE against the analytic solution of the same theory."""
import math

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

import cases
import scipy.linalg

from analytic import global_modes, homogeneous, pinned, theory_segments, theory_statics
from cases import CaseError, NotApplicable, Run
from cases.dispersion import critical_velocity
from compare.metrics import resample
from fem import assembly, eigen, element_timoshenko, elements, mesh as meshing, static
from fem import solve as fem_solve
from helpers import case_dict

# A deep section, where the theories differ by tens of percent at moderate wavenumbers: a
# 2.8 m x 0.3 m concrete slab (A = 0.84 m^2, r^2 = I / A = 7.5e-3 m^2, kappa = 5/6).
SLAB = {"E": 34e9, "I": 6.3e-3, "mu": 2100.0, "A": 0.84, "G": 14.17e9, "shear_coefficient": 5.0 / 6.0}
THEORIES = ("euler-bernoulli", "rayleigh", "timoshenko")


def slab_case(theory, length=60.0, k=100e6, v=100.0, damping=None, **beam):
    d = case_dict([(length, k)], v=v, P=100e3, damping=damping)
    d["beam"] = dict(SLAB, theory=theory, **beam)
    return cases.from_dict(d)


def pinned_frequencies(b, k, L, j):
    """Both branches at kappa = j pi / L from the 2 x 2 determinant, by numpy.roots:
    (S kappa^2 + k - mu W)(EI kappa^2 + S - J W) - S^2 kappa^2 = 0, J = mu I / A, S = kappa G A."""
    kappa = j * math.pi / L
    J, S, EI, mu = b["mu"] * b["I"] / b["A"], b["shear_coefficient"] * b["G"] * b["A"], b["E"] * b["I"], b["mu"]
    poly = np.polymul([-mu, S * kappa**2 + k], [-J, EI * kappa**2 + S])
    poly[-1] -= S**2 * kappa**2
    return np.sqrt(np.sort(np.roots(poly).real))


def test_pinned_frequencies_of_every_theory_equal_their_closed_forms():
    L, k = 30.0, 50e6
    beam = cases.Beam(**SLAB, theory="timoshenko")
    m = pinned.modes(beam, k, L, 400)
    # the lowest 400 merged: each mode is one of the two roots of its half-wave count
    for omega, j, branch in zip(m.omega, m.order, m.branch):
        lo, hi = pinned_frequencies(SLAB, k, L, j)
        assert omega == pytest.approx(lo if branch == pinned.BENDING else hi, rel=1e-10)
    assert (m.branch == pinned.SHEAR).any() and np.all(np.diff(m.omega) >= 0)
    ray = pinned.modes(beam.with_theory("rayleigh"), k, L, 50)
    j = np.arange(1, 51) * math.pi / L
    closed = np.sqrt((SLAB["E"] * SLAB["I"] * j**4 + k) / (SLAB["mu"] * (1 + SLAB["I"] / SLAB["A"] * j**2)))
    assert np.allclose(ray.omega, closed, rtol=1e-12)


def test_the_theories_reduce_to_euler_bernoulli_as_area_and_shear_modulus_grow():
    L, k = 30.0, 50e6
    euler = pinned.modes(cases.Beam(SLAB["E"], SLAB["I"], SLAB["mu"]), k, L, 40).omega
    for theory in ("rayleigh", "timoshenko"):
        huge = cases.Beam(**dict(SLAB, A=1e12, G=1e12), theory=theory)
        assert np.allclose(pinned.modes(huge, k, L, 40).omega, euler, rtol=1e-9)
        assert critical_velocity(huge, k) == pytest.approx(critical_velocity(huge.with_theory("euler-bernoulli"), k),
                                                           rel=1e-8)
    # and the deep slab itself differs by tens of percent (so the limit is not trivially met)
    deep = pinned.modes(cases.Beam(**SLAB, theory="timoshenko"), k, L, 40).omega
    assert deep[39] / euler[39] < 0.85


@pytest.mark.parametrize("theory", ["rayleigh", "timoshenko"])
def test_critical_velocity_is_the_least_phase_velocity_found_by_a_root_finder(theory):
    beam = cases.Beam(**SLAB, theory=theory)
    J, EI, mu = SLAB["mu"] * SLAB["I"] / SLAB["A"], SLAB["E"] * SLAB["I"], SLAB["mu"]
    for k in (1e7, 1e8, 1e9):
        def speed(log_kappa):
            kappa = math.exp(log_kappa)
            if theory == "rayleigh":
                return math.sqrt((EI * kappa**4 + k) / (mu + J * kappa**2)) / kappa
            lo, _ = pinned_frequencies(SLAB, k, math.pi / kappa, 1)  # L = pi / kappa: j = 1 is kappa
            return lo / kappa
        base = math.log((k / EI) ** 0.25)
        best = minimize_scalar(speed, bracket=(base - 1, base, base + 1), tol=1e-12)
        assert critical_velocity(beam, k) == pytest.approx(best.fun, rel=1e-9)
        assert critical_velocity(beam, k) < (4 * k * EI / mu**2) ** 0.25


def test_interdependent_element_matches_the_textbook_stiffness_and_rigid_shear_hermite():
    EI, S, h = 3.0e7, 2.0e8, np.array([0.4, 1.5])
    K = element_timoshenko.stiffness(EI, S, h)
    for e, H in enumerate(h):
        P = 12 * EI / (S * H * H)
        ref = EI / ((1 + P) * H**3) * np.array(
            [[12, 6 * H, -12, 6 * H], [6 * H, (4 + P) * H * H, -6 * H, (2 - P) * H * H],
             [-12, -6 * H, 12, -6 * H], [6 * H, (2 - P) * H * H, -6 * H, (4 + P) * H * H]])
        assert np.allclose(K[e], ref, rtol=1e-12, atol=1e-9 * np.abs(ref).max())
    rigid = element_timoshenko.translational(np.array([5.0, 5.0]), EI, math.inf, h)
    assert np.allclose(rigid, elements.consistent_mass(5.0, h), rtol=1e-12)


def test_rayleigh_rotary_mass_is_the_integral_of_the_hermite_slopes():
    h, J = 0.7, 12.0
    s, wq = np.polynomial.legendre.leggauss(8)
    s = 0.5 * h * (s + 1)
    dN = elements.shape_functions(s, h, derivative=1)
    by_quadrature = J * 0.5 * h * np.einsum("g,gi,gj->ij", wq, dN, dN)
    assert np.allclose(elements.rotary_mass(J, np.array([h]))[0], by_quadrature, rtol=1e-13)


def test_timoshenko_static_green_function_matches_the_fe_static_solution():
    case = slab_case("timoshenko", length=40.0, k=50e6)
    x_load = 13.0
    x, w = static.solve(case.with_load(P=1.0), x_load, 0.05)
    G = pinned.green(case.beam, 50e6, 40.0, [x_load], x)[0]
    assert np.abs(w - G).max() <= 1e-6 * np.abs(G).max()
    # shear adds to the deflection under the load: the Euler-Bernoulli bowl is shallower
    eb = pinned.green(case.beam.with_theory("euler-bernoulli"), 50e6, 40.0, [x_load], [x_load])[0, 0]
    assert G.max() > 1.005 * eb  # by 0.8 % on this slab


def test_timoshenko_fe_frequencies_converge_at_the_element_rate():
    case = slab_case("timoshenko", length=30.0, k=50e6)
    exact = pinned.modes(case.beam, 50e6, 30.0, 40).omega
    errs = [np.abs(eigen.spectrum(assembly.system(case, meshing.build(case, h))).omega[:40] / exact - 1)[39]
            for h in (0.5, 0.25, 0.125)]
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    # constant shear strain per element: the shear energy converges as h^2
    assert np.all((rates > 1.8) & (rates < 2.5)) and errs[-1] < 5e-3


@pytest.mark.parametrize("theory", ["rayleigh", "timoshenko"])
def test_fe_and_the_closed_form_modal_solution_agree_under_each_theory(theory):
    case = slab_case(theory)
    run = Run(100.0, (-10.0, 0.0, 10.0))
    ref = homogeneous.solve(case, run)
    peak = np.abs(ref.w).max()
    fe = fem_solve.solve(case, run, {"estimate": False})
    assert np.abs(resample(fe, ref.x) - ref.w).max() <= 5e-3 * peak
    # the theory matters here by more than the agreement, so the check can fail
    euler = homogeneous.solve(slab_case("euler-bernoulli"), run)
    if theory == "timoshenko":
        assert np.abs(euler.w - ref.w).max() > 2e-2 * peak


def test_damped_rayleigh_beam_agrees_with_the_fe():
    case = slab_case("rayleigh", damping={"c": 2e5})
    run = Run(100.0, (0.0, 20.0))
    ref = homogeneous.solve(case, run)
    fe = fem_solve.solve(case, run, {"estimate": False, "dt": 2.5e-5})
    assert np.abs(resample(fe, ref.x) - ref.w).max() <= 1e-3 * np.abs(ref.w).max()


@pytest.mark.parametrize("beam, field", [
    ({"theory": "timoshenkoo"}, "beam.theory"),
    ({"theory": "rayleigh", "A": None}, "beam.A"),
    ({"theory": "timoshenko", "G": None}, "beam.G"),
    ({"theory": "timoshenko", "shear_coefficient": None}, "beam.shear_coefficient"),
    ({"A": -1.0}, "beam.A"),
    ({"G": 0.0}, "beam.G"),
])
def test_bad_theory_input_names_the_field(beam, field):
    d = case_dict([(60.0, 1e8)])
    d["beam"] = {key: value for key, value in dict(SLAB, **beam).items() if value is not None}
    with pytest.raises(CaseError, match=field.replace(".", r"\.")):
        cases.from_dict(d)


def test_methods_that_cannot_carry_a_theory_refuse_it_by_name():
    from compare import methods
    two = case_dict([(40.0, 1e8), (40.0, 2e8)])
    two["beam"] = dict(SLAB, theory="timoshenko")
    case = cases.from_dict(two)
    refused = {m.name: m.applicable(case, 100.0) for m in methods.REGISTRY.values()}
    carried = {name for name, m in methods.REGISTRY.items() if "timoshenko" in m.theories}
    assert carried == {"fem", "global-modes", "homogeneous", "steady-state", "infinite"}
    assert all(refused[name] is None for name in carried - {"homogeneous"})
    assert "homogeneous" in refused["homogeneous"]  # two segments
    assert "cannot solve a timoshenko beam" in refused["half-beams"]
    with pytest.raises(NotApplicable, match="viscous dashpots couple"):
        global_modes.solve(slab_case("rayleigh", damping={"c": 1e5}), Run(100.0, (0.0,)))
    with pytest.raises(NotApplicable, match="spline element is Euler-Bernoulli"):
        fem_solve.solve(slab_case("timoshenko"), Run(100.0, (0.0,)), {"element": "spline"})
    with pytest.raises(NotApplicable, match="viscous damping couples"):
        homogeneous.solve(slab_case("timoshenko", damping={"c": 1e5}), Run(100.0, (0.0,)))
    steady = case_dict([(60.0, 1e8)], load={"P": 1e5, "v": 100.0, "start": -10.0, "entry": "steady"})
    steady["beam"] = dict(SLAB, theory="rayleigh")
    with pytest.raises(CaseError, match="load.entry"):
        fem_solve.solve(cases.from_dict(steady), Run(100.0, (0.0,)))


def two_segment(theory, supports=("pinned", "pinned"), v=150.0):
    d = case_dict([(40.0, 30e6), (40.0, 120e6)], supports=supports, v=v, P=100e3)
    d["beam"] = dict(SLAB, theory=theory)
    return cases.from_dict(d)


@pytest.mark.parametrize("scale", [1e-3, 0.3, 1.0, 2.5, 20.0])
def test_the_batched_transfer_matrix_equals_scipy_s_expm_matrix_by_matrix(scale):
    # the sub-members' state matrices have 1-norms near 1 (|r| h <= 1); 20 needs 3 squarings
    rng = np.random.default_rng(7)
    A = scale * rng.standard_normal((64, 4, 4)) / 4.0
    ours = theory_segments.transfer(A)
    theirs = np.stack([scipy.linalg.expm(a) for a in A])
    # the exponential's condition number grows with the norm of a non-normal matrix
    assert np.abs(ours - theirs).max() <= 1e-14 * max(1.0, scale) ** 2 * np.abs(theirs).max()


def test_the_transfer_matrix_of_a_rotation_generator_is_the_rotation():
    angle = np.array([0.1, 1.0, 7.0, 40.0])  # 40 rad: 3 squarings
    A = np.zeros((angle.size, 2, 2))
    A[:, 0, 1], A[:, 1, 0] = angle, -angle
    R = theory_segments.transfer(A)
    assert np.allclose(R[:, 0, 0], np.cos(angle), rtol=0, atol=1e-13 * angle.max())
    assert np.allclose(R[:, 0, 1], np.sin(angle), rtol=0, atol=1e-13 * angle.max())


@pytest.mark.parametrize("theory", ["rayleigh", "timoshenko"])
def test_global_modes_of_a_pinned_beam_equal_the_closed_forms_with_both_branches(theory):
    case = slab_case(theory, length=30.0, k=50e6)
    found = global_modes.find(case, 300)
    exact = pinned.modes(case.beam, 50e6, 30.0, 300)
    assert np.allclose(found.omega, exact.omega, rtol=1e-10, atol=0)
    assert list(global_modes.branches(case, found.excess)) == list(exact.branch)
    x = np.linspace(0.0, 30.0, 301)
    phi = found.modes.shapes(x)
    sines = exact.deflection[:, None] * np.sin(np.outer(exact.kappa, x))
    sign = np.where(np.sum(phi * sines, axis=1) < 0, -1.0, 1.0)
    assert np.abs(phi * sign[:, None] - sines).max() <= 1e-8 * np.abs(sines).max()


def test_timoshenko_static_solution_is_the_closed_form_and_the_fe_one():
    one = slab_case("timoshenko", length=40.0, k=30e6)
    x = np.linspace(0.0, 40.0, 401)
    loads = [3.0, 13.0, 20.0]
    closed = pinned.green(one.beam, 30e6, 40.0, loads, x)
    assert np.abs(theory_statics.green(one, loads, x) - closed).max() <= 1e-8 * np.abs(closed).max()
    for supports in (("pinned", "pinned"), ("clamped", "free")):
        case = two_segment("timoshenko", supports)
        xs, w = static.solve(case.with_load(P=1.0), 37.0, 0.05)
        G = theory_statics.green(case, [37.0], xs)[0]
        assert np.abs(G - w).max() <= 2e-6 * np.abs(w).max()


@pytest.mark.parametrize("theory, tolerance", [("rayleigh", 2e-4), ("timoshenko", 2e-3)])
def test_global_modes_and_fe_agree_on_a_two_segment_beam(theory, tolerance):
    case = two_segment(theory)
    run = Run(150.0, (-5.0, 0.0, 10.0))
    ref = global_modes.solve(case, run)
    peak = np.abs(ref.w).max()
    fe = fem_solve.solve(case, run, {"estimate": False, "dt": 2e-5})
    assert np.abs(resample(fe, ref.x) - ref.w).max() <= tolerance * peak
    assert ref.convergence <= 1e-3


def test_timoshenko_fe_frequencies_converge_to_the_global_modes_of_a_two_segment_beam():
    case = two_segment("timoshenko")
    exact = global_modes.find(case, 60, with_shapes=False).omega
    errs = [np.abs(eigen.spectrum(assembly.system(case, meshing.build(case, h))).omega[:60] / exact - 1)[59]
            for h in (0.5, 0.25, 0.125)]
    rates = np.log2(np.array(errs[:-1]) / np.array(errs[1:]))
    assert np.all((rates > 1.8) & (rates < 2.5))


def test_the_pinned_timoshenko_beam_has_the_pure_shear_mode_at_the_cut_off():
    # w = 0, psi = const at omega^2 = kappa G A / (rho I) exactly, whatever the foundation
    case = two_segment("timoshenko")
    cut = math.sqrt(case.beam.shear_stiffness / case.beam.rotary_inertia)
    below = int(global_modes.count_below(case, [cut])[0])
    found = global_modes.find(case, below + 3)
    j = np.argmin(np.abs(found.omega / cut - 1))
    assert j == below and found.omega[j] == pytest.approx(cut, rel=1e-12)
    assert found.translational[j] == 0.0 and found.translational[j - 1] > 0.5  # the bending mode below
    assert global_modes.branches(case, found.excess)[j] == "shear"


@pytest.mark.parametrize("theory, tolerance", [("euler-bernoulli", 1e-7), ("rayleigh", 1e-7), ("timoshenko", 1e-4)])
def test_steady_state_residues_equal_the_fourier_integral_of_the_moving_frame_equations(theory, tolerance):
    from cases.steady import deflection
    beam = cases.Beam(**SLAB, theory=theory)
    v, c, k = 150.0, 2e5, 50e6
    EI, mu, J, S = beam.EI, beam.mu, beam.rotary_inertia, beam.shear_stiffness
    q = np.linspace(-400.0, 400.0, 1_000_001)
    r = 1j * q  # W(kappa) from the equations written out here, for w = W exp(i kappa (x - v t))
    if theory == "timoshenko":
        D2 = (J * v * v - EI) * r**2 + S
        W = D2 / ((mu * v * v * r**2 - c * v * r - S * r**2 + k) * D2 + S * S * r**2)
    else:
        W = 1.0 / ((EI - J * v * v) * r**4 + mu * v * v * r**2 - c * v * r + k)
    xi = np.array([-10.0, -1.0, 0.0, 0.5, 7.0])
    fourier = np.array([np.trapezoid((np.exp(1j * q * x) * W).real, q) / (2 * np.pi) for x in xi])
    assert np.abs(deflection(beam, k, v, c, 1.0, xi) - fourier).max() <= tolerance * np.abs(fourier).max()


@pytest.mark.parametrize("theory", ["rayleigh", "timoshenko"])
def test_undamped_steady_state_ends_at_the_theory_s_own_critical_velocity(theory):
    from analytic.steady_state import steady_state_exists
    beam = cases.Beam(**SLAB, theory=theory)
    vcr = critical_velocity(beam, 1e8)
    assert steady_state_exists(beam, 1e8, 0.999 * vcr, 0.0) is None
    assert "no steady state" in steady_state_exists(beam, 1e8, 1.001 * vcr, 0.0)
    assert vcr < critical_velocity(beam.with_theory("euler-bernoulli"), 1e8)


def test_the_report_runs_a_case_under_every_theory_and_judges_both_methods(tmp_path):
    from compare import report
    d = case_dict([(40.0, 50e6)], v=120.0, P=100e3, runs=[{"v": 120.0, "positions": [-5.0, 5.0]}],
                  tolerances={"displacement": 0.01, "analytic": 0.001}, report={"theories": True})
    d["beam"] = dict(SLAB)
    case = cases.from_dict(d)
    metrics = report.case_report(case, tmp_path)
    study = metrics["theories"]["findings"]
    assert study["theories"] == list(THEORIES)
    run = study["runs"][0]
    for theory, row in run["by_theory"].items():
        # the global modes' peaks against Section 2's closed-form modal solution of that theory
        under = cases.from_dict({**d, "beam": dict(SLAB, theory=theory)})
        closed = homogeneous.solve(under, Run(120.0, (-5.0, 5.0)))
        assert np.allclose(row["peak_down"], closed.w.max(axis=1), rtol=1e-4)
        assert np.allclose(row["peak_up"], (-closed.w).max(axis=1), rtol=1e-3, atol=1e-4 * closed.w.max())
        assert row["fem_vs_global_modes"]["verdict"] == "pass"
    text = (tmp_path / "report.md").read_text()
    assert "## Beam theories" in text and "theories_v120.png" in text
    with pytest.raises(CaseError, match="report.theories"):
        cases.from_dict({**d, "report": {"theories": "yes"}})


def test_the_report_s_theory_study_takes_its_own_theory_from_its_runs_and_equals_a_fresh_study(tmp_path):
    from compare import report, study, theories
    d = case_dict([(40.0, 50e6)], v=120.0, P=100e3, runs=[{"v": 120.0, "positions": [-5.0, 5.0]}],
                  tolerances={"displacement": 0.01}, report={"theories": True})
    d["beam"] = dict(SLAB)
    case = cases.from_dict(d)
    metrics = report.case_report(case, tmp_path / "report")
    found = metrics["theories"]["findings"]["runs"][0]["by_theory"]
    # the Euler-Bernoulli rows are the report's runs themselves (one run: its whole run time)
    for name in theories.METHODS:
        assert found["euler-bernoulli"]["runtime_s"][name] == metrics["methods"][name]["runtime_s"]
    _, _, fresh = study.run(theories.STUDY, case, tmp_path / "fresh", resume=False)
    for theory, row in fresh["runs"][0]["by_theory"].items():
        for key in ("peak_down", "peak_up", "own_error"):
            assert row[key] == pytest.approx(found[theory][key], rel=1e-12), (theory, key)


def test_general_junction_reduces_to_the_euler_bernoulli_one_without_rotary_inertia():
    from analytic.infinite import radiation_spectrum, theory_radiation_spectrum
    beam = cases.Beam(210e9, 6110e-8, 119.87, theory="rayleigh", A=1e9)  # J = mu I / A -> 0
    Omega = np.linspace(10.0, 3000.0, 40) - 0.5j
    B_eb, r_eb = radiation_spectrum(beam.EI, beam.mu, 20e6, 40e6, 1e3, 150.0, Omega)
    B, r = theory_radiation_spectrum(beam, 20e6, 40e6, 1e3, 150.0, Omega)
    for i in range(Omega.size):
        match = [np.argmin(np.abs(r[i] - root)) for root in r_eb[i]]
        assert np.allclose(r[i, match], r_eb[i], rtol=1e-9)
        assert np.abs(B[i, match] - B_eb[i]).max() <= 1e-8 * np.abs(B_eb[i]).max()


@pytest.mark.parametrize("theory", ["rayleigh", "timoshenko"])
def test_infinite_beam_with_a_jump_matches_a_long_damped_fe_beam_under_each_theory(theory):
    from analytic import infinite
    d = case_dict([(150.0, 30e6), (150.0, 120e6)], v=150.0, P=1e5, damping={"c": 2e5})
    d["beam"] = dict(SLAB, theory=theory)
    d["load"]["start"] = -40.0  # from rest: the FE's start-up has decayed by the junction (zeta 0.4)
    case = cases.from_dict(d)
    run = Run(150.0, (-5.0, 0.0, 10.0))
    ref = infinite.solve(case, run, {"points": 601})
    fe = fem_solve.solve(case, run, {"estimate": False, "dt": 2e-5})
    near = np.abs(ref.x) < 40.0
    assert np.abs(resample(fe, ref.x)[:, near] - ref.w[:, near]).max() <= 2e-3 * np.abs(ref.w).max()


def test_modes_command_lists_both_branches_merged_with_their_labels(tmp_path, capsys):
    import json
    from compare.cli import main
    path = tmp_path / "timoshenko_rail.toml"
    path.write_text('name = "timoshenko_rail"\n[beam]\nE = 210e9\nI = 6110e-8\nmu = 119.87\ntheory = "timoshenko"\n'
                    'A = 153.4e-4\nG = 80.77e9\nshear_coefficient = 0.4\n[[foundation]]\nlength = 100.0\nk = 10e6\n'
                    '[supports]\nleft = "pinned"\nright = "pinned"\n')
    out = tmp_path / "modes.json"
    assert main(["modes", str(path), "--count", "600", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    exact = pinned.modes(cases.load(str(path)).beam, 10e6, 100.0, 600)
    assert np.allclose(data["omega"], exact.omega, rtol=1e-10, atol=0)
    assert data["branch"] == list(exact.branch) and data["branch"].count("shear") > 0
    assert data["theory"] == "timoshenko" and "on the shear branch" in capsys.readouterr().out
    path.write_text(path.read_text().replace('theory = "timoshenko"', 'theory = "rayleigh"').replace("A = 153.4e-4\n", ""))
    assert main(["modes", str(path), "--count", "5"]) == 2  # Rayleigh without A: one line, exit 2
    assert "beam.A" in capsys.readouterr().err
