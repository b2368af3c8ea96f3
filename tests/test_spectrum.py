"""The FE spectrum: the Hermite element's own dispersion relation, spline convergence,
and the spectrum study's outputs."""
import json
import math

import numpy as np
import pytest

from compare import spectrum
from fem import assembly, eigen, mesh as meshing, splines
from helpers import make_case

EI, MU = 210e9 * 6110e-8, 119.87


def bloch_frequencies(h, kappa, k):
    """Acoustic and optical branches of an infinite uniform Hermite mesh (element matrices
    written out here): omega^2 from the 2x2 Bloch problem at wavenumber kappa."""
    Ke = EI / h**3 * np.array([[12, 6 * h, -12, 6 * h], [6 * h, 4 * h * h, -6 * h, 2 * h * h],
                               [-12, -6 * h, 12, -6 * h], [6 * h, 2 * h * h, -6 * h, 4 * h * h]])
    Me = h / 420 * np.array([[156, 22 * h, 54, -13 * h], [22 * h, 4 * h * h, 13 * h, -3 * h * h],
                             [54, 13 * h, 156, -22 * h], [-13 * h, -3 * h * h, -22 * h, 4 * h * h]])
    Ke = Ke + k * Me
    Me = MU * Me
    ph = np.exp(1j * kappa * h)

    def bloch(A):
        return A[:2, :2] + A[2:, 2:] + A[:2, 2:] * ph + A[2:, :2] / ph

    from scipy.linalg import eigh
    return np.sqrt(eigh(bloch(Ke), bloch(Me), eigvals_only=True))


@pytest.mark.parametrize("h,j", [(0.5, 37), (0.5, 180), (0.25, 150), (1.0, 90)])
def test_hermite_error_follows_the_periodic_element(h, j):
    L, k = 100.0, 10e6
    case = make_case([(L, k)])
    om = eigen.spectrum(assembly.system(case, meshing.build(case, h))).omega
    # pinned ends select kappa = j pi / L; the first N modes lie on the acoustic branch
    acoustic = bloch_frequencies(h, j * np.pi / L, k)[0]
    assert om[j - 1] == pytest.approx(acoustic, rel=1e-10)


def test_the_lowest_modes_found_in_overlapping_slices_are_the_dense_solve_s(monkeypatch):
    # two stiffnesses (near-coincident frequencies of the two halves) and slices of 40: ten of
    # them for 300 modes, each placed by the power law and kept only where it overlaps
    case = make_case([(60.0, 20e6), (60.0, 80e6)])
    sysm = assembly.system(case, meshing.build(case, 0.25))
    monkeypatch.setattr(eigen, "SLICE", 40)
    vals, vecs = eigen.lowest(sysm.K.tocsc(), sysm.M.tocsc(), 300)
    from scipy.linalg import eigh
    dense, shapes = eigh(sysm.K.toarray(), sysm.M.toarray(), subset_by_index=[0, 299])
    assert np.allclose(vals, dense, rtol=1e-10, atol=0)
    same = np.abs(np.einsum("ij,ij->j", vecs, sysm.M @ shapes))  # |MAC| of unit-mass shapes
    assert same.min() > 1 - 1e-8


def test_splines_converge_at_fourth_order_and_beat_hermite_per_dof():
    case = make_case([(20.0, 1e6)])
    j = 6
    exact = np.sqrt((j * np.pi / 20) ** 4 * EI / MU + 1e6 / MU)
    hs = np.array([1.0, 0.5, 0.25])
    errs = [eigen.spectrum(splines.system(case, h)).omega[j - 1] / exact - 1 for h in hs]
    slopes = np.diff(np.log(errs)) / np.diff(np.log(hs))
    assert np.all(np.abs(slopes - 4.0) < 0.3), slopes
    # per DOF: the spline space of size N + 3 against Hermite's 2N + 2
    herm = eigen.spectrum(assembly.system(case, meshing.build(case, 0.5))).omega
    spl = eigen.spectrum(splines.system(case, 0.25)).omega
    assert abs(spl[j - 1] / exact - 1) < abs(herm[j - 1] / exact - 1)


def test_spline_transient_matches_hermite():
    from fem import solve as fem_solve
    import cases
    case = make_case([(30.0, 2e6), (30.0, 6e6)], v=120.0, damping={"c": 2e3})
    run = cases.Run(120.0, (-5.0, 10.0))
    a = fem_solve.solve(case, run, {"element": "hermite", "element_size": 0.1})
    b = fem_solve.solve(case, run, {"element": "spline", "element_size": 0.1})
    from compare.metrics import resample
    assert np.max(np.abs(resample(b, a.x) - a.w)) <= 1e-3 * np.abs(a.w).max()


def test_lumped_mass_on_a_stiff_foundation_swaps_low_modes():
    # the mechanism behind Section 4's swapped modes: nearly equal low frequencies on a stiff
    # foundation, reordered by the element's own error
    case = make_case([(100.0, 100e6)])
    consistent = spectrum.one(case, 1.0, ("hermite", "consistent", "consistent"))
    lumped = spectrum.one(case, 1.0, ("hermite", "lumped", "consistent"))
    assert consistent["swaps"] == 0
    assert lumped["swaps"] > 0 and lumped["lowest_swapped"] == 1


def test_study_outputs(tmp_path):
    case = tmp_path / "tiny_spectrum.toml"
    case.write_text("""
name = "tiny_spectrum"
[beam]
E = 210e9
I = 6110e-8
mu = 119.87
[[foundation]]
length = 100.0
k = 10e6
[supports]
left = "pinned"
right = "pinned"
[load]
P = 1.0
v = 1.0
[spectrum]
k = [10e6]
element_sizes = [1.0, 0.5]
""".replace("mu = 119.87", "mu = 119.87\nA = 153.4e-4\nG = 80.77e9\nshear_coefficient = 0.4"))
    # of the bundled case studies' checks (90 % of the study's cost here) the consistent
    # Hermite spectrum of case study 1's two regions: matched by shape, no mode swapped
    m = spectrum.study([str(case)], tmp_path, regions=spectrum.FORMULATIONS[:1], transients=False)
    data = json.loads((tmp_path / "spectrum" / "metrics.json").read_text())
    (region,) = data["two_region"]
    assert region["swaps"] == 0 and region["lowest_swapped"] is None and data["transient"] == []
    e = data["entries"][0]
    for key in ("n_elements", "k", "EI", "mu", "length", "supports", "mass", "foundation", "relative_error"):
        assert key in e
    # the Euler-Bernoulli formulations, and the Rayleigh and Timoshenko elements the section allows
    fitted = [e for e in data["entries"] if "fitted_r2" in e]
    assert len(fitted) == 1 and fitted[0]["theory"] == "rayleigh"
    data["entries"] = [e for e in data["entries"] if "fitted_r2" not in e]
    assert len(data["entries"]) == 2 * (len(spectrum.FORMULATIONS) + 2)
    theories = [e["theory"] for e in data["entries"]]
    assert theories.count("rayleigh") == theories.count("timoshenko") == 2
    for e in data["entries"]:
        if e["theory"] == "euler-bernoulli":  # eq. (10) is that theory's own closed form
            assert e["own_error"] == pytest.approx(e["relative_error"], rel=1e-12, abs=1e-15)
        else:  # the other theories' frequencies lie below eq. (10)
            assert np.all(np.array(e["own_error"][:50]) > np.array(e["relative_error"][:50]))
    report = (tmp_path / "spectrum" / "report.md").read_text()
    assert report.count("![") == 2 and "difference of beam theory" in report
    fit = m["paper"]["tiny_spectrum"]["rotary_fit"]
    assert 1 - 1 / math.sqrt(1 + fit["r2"] * math.pi**2) == pytest.approx(spectrum.PAPER["UIC60"][0], rel=1e-12)


def test_rotary_inertia_reverses_the_lowest_modes_as_the_paper_saw_on_a_stiff_foundation():
    # Section 4: "for a foundation stiffness of 100 MN/m^2, only the first five mode shapes were
    # interchanged" (two UIC60 rails). The FE with rotary inertia swaps them by shape (MAC);
    # the closed form says why: below kappa^2 = k r^2 / EI the frequencies fall with kappa.
    from dataclasses import replace
    import cases as cases_
    base = cases_.load("spectrum_uic60")
    case = replace(base, beam=base.beam.with_theory("rayleigh"), foundation=(cases_.Segment(100.0, 100e6),))
    fe = spectrum.one(case, 1.0, spectrum.THEORY_FORMULATION)
    highest, place = spectrum.rayleigh_order(case.beam.EI, case.beam.mu, case.beam.I / case.beam.A, 100e6)
    assert (highest, place) == (5, 5)
    assert fe["swaps"] == 5 and fe["lowest_swapped"] == 1
    euler = spectrum.one(replace(case, beam=base.beam), 1.0, spectrum.THEORY_FORMULATION)
    assert euler["swaps"] == 0
