"""Our FE model against closed forms computed here (never against analytic/)."""
import ast
import functools
import warnings
from pathlib import Path

import numpy as np
import pytest
import scipy.sparse as sp

import cases
from cases import CaseError
from fem import assembly, eigen, elements, mesh as meshing, static
from fem import solve as fem_solve
from fem.loads import MovingLoad
from fem.newmark import integrate
from helpers import fryba, make_case

EI, MU, P = 210e9 * 6110e-8, 119.87, 166.8e3


def test_fem_never_imports_analytic():
    root = Path(fem_solve.__file__).parent
    for path in root.glob("*.py"):
        tree = ast.parse(path.read_text())
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                names = [node.module or ""]
            assert not any(n == "analytic" or n.startswith("analytic.") for n in names), path


def test_static_load_reproduces_hetenyi():
    k = 20e6
    case = make_case([(200.0, k)], P=P)
    x, w = static.solve(case, 100.0, 0.1)
    beta = (k / (4 * EI)) ** 0.25
    r = np.abs(x - 100.0)
    ref = P * beta / (2 * k) * np.exp(-beta * r) * (np.cos(beta * r) + np.sin(beta * r))
    assert np.max(np.abs(w - ref)) <= 1e-6 * ref.max()


def pinned_frequencies(L, k, n):
    j = np.arange(1, n + 1)
    return np.sqrt((j * np.pi / L) ** 4 * EI / MU + k / MU)


def test_frequencies_converge_at_fourth_order():
    case = make_case([(20.0, 1e6)])
    ref = pinned_frequencies(20.0, 1e6, 5)
    errs = []
    hs = np.array([1.0, 0.5, 0.25])
    for h in hs:
        sysm = assembly.system(case, meshing.build(case, h))
        om = eigen.spectrum(sysm).omega[:5]
        errs.append(np.abs(om[4] / ref[4] - 1))
    slopes = np.diff(np.log(errs)) / np.diff(np.log(hs))
    assert np.all(np.abs(slopes - 4.0) < 0.15), slopes


def test_sparse_and_dense_spectra_agree_and_lumped_mass_condenses():
    case = make_case([(60.0, 2e6)], supports=("clamped", "pinned"))
    sysm = assembly.system(case, meshing.build(case, 0.1))
    dense = eigen.spectrum(sysm)
    sparse = eigen.spectrum(sysm, count=10)
    # the dense solve resolves low modes to ~eps * omega_max^2 / omega^2 only
    assert np.allclose(sparse.omega, dense.omega[:10], rtol=1e-8)
    # unit modal mass on the nodal shapes' full vectors: check M-orthonormality via the lumped path
    lumped = eigen.spectrum(assembly.system(case, meshing.build(case, 0.5), mass="lumped"))
    ref = eigen.spectrum(assembly.system(case, meshing.build(case, 0.5))).omega
    assert np.allclose(lumped.omega[:5], ref[:5], rtol=1e-3)


class _Const:
    """A load table for a single DOF: F(t) = F0 for t >= 0."""

    def __init__(self, F0):
        self.F0 = F0

    def table(self, times):
        return np.zeros((times.size, 1), int), np.full((times.size, 1), self.F0)


def sdof(k=4.0, m=1.0):
    mesh = meshing.Mesh(x=np.array([0.0]), h=np.zeros(0), k=np.zeros(0), segment=np.zeros(0, int))
    return assembly.System(mesh, sp.csr_matrix([[k]]), sp.csr_matrix([[m]]), None, np.array([0]), {})


def test_newmark_second_order_on_a_single_dof():
    # u'' + 4 u = 1 from rest: u = (1 - cos 2t) / 4
    errs = []
    dts = np.array([0.02, 0.01, 0.005])
    for dt in dts:
        hist = integrate(sdof(), _Const(1.0), dt, 3.0, [3.0])
        errs.append(abs(hist.u[0, 0] - (1 - np.cos(6.0)) / 4))
    slopes = np.diff(np.log(errs)) / np.diff(np.log(dts))
    assert np.all(np.abs(slopes - 2.0) < 0.05), slopes


class _RampedForce:
    """P at a fixed point, switched on smoothly: P sin^2(pi t / 2T) for t < T, then P."""

    def __init__(self, mesh, free, x, T):
        e, s = mesh.locate(np.array([x]))
        to_free = np.full(mesh.n_dofs, -1)
        to_free[free] = np.arange(free.size)
        self.idx = to_free[2 * int(e[0]) + np.arange(4)]
        self.N = P * elements.shape_functions(s, mesh.h[e])[0]
        self.T = T

    def table(self, times):
        ramp = np.where(times < self.T, np.sin(0.5 * np.pi * times / self.T) ** 2, 1.0)
        return np.tile(self.idx, (times.size, 1)), ramp[:, None] * self.N[None, :]


def test_newmark_second_order_on_the_beam():
    # a smooth forcing, so the mesh's highest modes stay unexcited and the order is clean
    case = make_case([(30.0, 1e6)], P=P)
    m = meshing.build(case, 1.0)
    sysm = assembly.system(case, m)
    load = _RampedForce(m, sysm.free, 12.3, 0.2)
    dts = 0.4 / np.array([100, 200, 400, 800])
    us = [integrate(sysm, load, dt, 0.4, [0.4]).u[0] for dt in dts]
    diffs = np.array([np.abs(us[i] - us[i + 1]).max() for i in range(3)])
    orders = np.log2(diffs[:-1] / diffs[1:])
    assert np.all(np.abs(orders - 2.0) < 0.1), orders


def test_moving_load_on_bare_beam_matches_fryba():
    L, v = 30.0, 50.0
    case = make_case([(L, 0.0)], P=P, v=v)
    run = cases.Run(v, (-7.5, 0.0, 7.5))
    res = fem_solve.solve(case, run, {"element_size": 0.1})
    t = np.array([case.time_at(p) for p in run.positions])
    ref = fryba(EI, MU, L, P, v, case.to_left(res.x), t, terms=300)
    assert np.max(np.abs(res.w - ref)) <= 5e-3 * np.abs(ref).max()


def test_energy_conserved_after_the_load_leaves():
    case = make_case([(20.0, 1e6)], P=P, v=80.0)
    m = meshing.build(case, 0.5)
    sysm = assembly.system(case, m)
    load = MovingLoad(case, m, sysm.free, 80.0)
    dt = 2e-4
    hist = integrate(sysm, load, dt, 0.6, [], energy=True)
    after = hist.energy[int(np.ceil(0.25 / dt)) + 1:]
    assert np.max(np.abs(after / after[0] - 1)) <= 1e-10


def test_hht_dissipates_and_options_run():
    case = make_case([(20.0, 1e6)], P=P, v=80.0)
    m = meshing.build(case, 0.5)
    sysm = assembly.system(case, m)
    load = MovingLoad(case, m, sysm.free, 80.0)
    e = integrate(sysm, load, 2e-4, 0.6, [], alpha=-0.1, energy=True).energy
    after = e[int(np.ceil(0.25 / 2e-4)) + 1:]
    assert after[-1] < (1 - 1e-4) * after[0]  # average acceleration keeps it to 1e-10
    run = cases.Run(80.0, (0.0,))
    for opts in ({"mass": "lumped"}, {"foundation": "nodal"}, {"load": "nodal", "dt_factor": 1.0}):
        res = fem_solve.solve(case, run, dict(opts, element_size=0.5))
        assert np.all(np.isfinite(res.w)) and res.w.max() > 0


@pytest.mark.parametrize("alpha", [0.0, -0.1])
def test_the_stacked_history_matrix_is_the_newmark_step_s_right_hand_side_term_by_term(alpha):
    """fem.newmark.history_matrix times the stacked state (u, v, a) is the module docstring's
    right-hand side written out term by term: for alpha = 0, M (a0 u + a2 v + a3 a) + C (a1 u +
    a4 v + a5 a); otherwise -K u + M (a2 v + a3 a) + C ((1 + alpha)(a4 v + a5 a) + alpha v)."""
    from fem.newmark import Coefficients, hht_parameters, history_matrix
    case = make_case([(20.0, 1e6), (10.0, 4e6)], P=P, v=80.0, damping={"c": 3e4})
    sysm = assembly.system(case, meshing.build(case, 0.5))
    K, M, C = sysm.K, sysm.M, sysm.C
    assert C is not None
    beta, gamma = hht_parameters(alpha)
    co = Coefficients.of(beta, gamma, 2e-4)
    u, v, a = np.random.default_rng(7).standard_normal((3, K.shape[0]))
    if alpha == 0.0:
        expected = M @ (co.a0 * u + co.a2 * v + co.a3 * a) + C @ (co.a1 * u + co.a4 * v + co.a5 * a)
    else:
        expected = -(K @ u) + M @ (co.a2 * v + co.a3 * a) + C @ ((1 + alpha) * (co.a4 * v + co.a5 * a) + alpha * v)
    got = history_matrix(K, M, C, co, alpha) @ np.concatenate([u, v, a])
    assert np.abs(got - expected).max() <= 1e-12 * np.abs(expected).max()
    undamped = history_matrix(K, M, None, co, alpha) @ np.concatenate([u, v, a])
    assert np.abs(undamped - (expected - (C @ (co.a1 * u + co.a4 * v + co.a5 * a) if alpha == 0.0 else
                                           C @ ((1 + alpha) * (co.a4 * v + co.a5 * a) + alpha * v)))).max() \
        <= 1e-12 * np.abs(expected).max()


def test_shape_functions_interpolate_cubics_exactly():
    h = 0.7
    s = np.linspace(0, h, 9)
    f = lambda z: 2 - z + 3 * z**2 - 0.5 * z**3  # noqa: E731
    df = lambda z: -1 + 6 * z - 1.5 * z**2  # noqa: E731
    N = elements.shape_functions(s, h)
    assert np.allclose(N @ np.array([f(0), df(0), f(h), df(h)]), f(s), atol=1e-14)


def test_refusals():
    with pytest.raises(CaseError, match="fem.*log_decrement"):
        fem_solve.solve(make_case([(10.0, 1e6)], damping={"log_decrement": 0.1}), cases.Run(10.0, (0.0,)))
    with pytest.raises(CaseError, match=r"numerics\.fem\.mass"):
        fem_solve.solve(make_case([(10.0, 1e6)]), cases.Run(10.0, (0.0,)), {"mass": "heavy"})
    with pytest.raises(CaseError, match=r"numerics\.fem\.element_size"):
        fem_solve.solve(make_case([(10.0, 1e6)]), cases.Run(10.0, (0.0,)), {"element_size": -1.0})


@pytest.mark.parametrize("stages", (2, 3))
def test_the_stage_matrices_windowed_columns_are_the_whole_beams_solve_to_rounding(stages):
    """The Gauss-Legendre march solves each element's four columns of (M + mu C + mu^2 K)^-1 on a
    window of the DOFs around it (fem.collocation.StageMatrices.columns): against the same
    columns solved on the whole beam, at the pinned end (a constrained DOF: a zero column),
    inside a segment and on either side of its change, for every eigenvalue of the collocation
    matrix, real and complex. Inside a segment an element's window is its neighbour's matrix,
    its columns the same numbers two DOFs on: solved once."""
    from fem.collocation import GaussLegendre, StageMatrices
    case = make_case(((30.0, 20e6), (30.0, 40e6)), damping={"c": 5e3})
    sysm = fem_solve.setup(case, 100.0, {"element_size": 0.1}).system
    n = sysm.K.shape[0]
    matrices = StageMatrices(GaussLegendre.of(stages), sysm.M, sysm.C, sysm.K, 1e-4, 3)
    for k in range(matrices.mu.size):
        elements = (0, 100, 101, 299, 300)  # element e's DOFs are 2 e - 1 .. 2 e + 2 (DOF 0 pinned)
        for element, dofs in zip(elements, (np.array([-1, 0, 1, 2]), *(np.arange(2 * e - 1, 2 * e + 3)
                                                                        for e in elements[1:]))):
            window = matrices.columns(k, element, dofs)
            free = dofs >= 0
            rhs = np.zeros((n, 4), complex)
            rhs[dofs[free], np.flatnonzero(free)] = 1.0
            whole = matrices.solve(k, rhs if matrices.factors[k][0] == "complex" else rhs.real)
            whole[:, ~free] = 0.0
            assert window.values.shape[0] < n / 2  # a window, not the beam
            assert np.abs(window.at(np.arange(n)) - whole).max() < 1e-13 * np.abs(whole).max()
        assert matrices.columns(k, 101, np.arange(201, 205)).values is matrices.columns(k, 100, np.arange(199, 203)).values


# -- moving forces by the Gauss-Legendre collocation (integrator = "gauss-legendre") ---------

def _collocated(case, run, **options):
    return fem_solve.solve(case, run, {"estimate": False, "integrator": "gauss-legendre", **options})


Run = cases.Run


@functools.lru_cache(maxsize=None)
def _one_mesh_limit():
    """(case, run, h, dt, reference, Newmark at dt) of the convergence test below, computed once
    per worker (both stage counts share an xdist group): the 128-fold Newmark march is most of
    its cost. (Starting the load on the beam instead of at its end would shorten it, but the
    force's sudden arrival then limits every integrator's order, and the test would not see the
    collocation's.)"""
    case = make_case([(30.0, 40e6), (30.0, 80e6)], v=120.0, damping={"c": 2e4})
    run = Run(120.0, (-5.0, 2.0, 10.0))
    h, coarse = 0.25, 2e-4
    reference = fem_solve.solve(case, run, {"estimate": False, "element_size": h, "dt": coarse / 128}).w
    newmark = fem_solve.solve(case, run, {"estimate": False, "element_size": h, "dt": coarse}).w
    return case, run, h, coarse, reference, newmark


@pytest.mark.xdist_group("collocation-limit")
@pytest.mark.parametrize("stages", [2, 3])
def test_collocation_of_a_moving_force_converges_to_the_mesh_s_limit_and_beats_newmark_at_its_step(stages):
    """One mesh, one semi-discrete system: Newmark at a step 128 times shorter is its converged
    solution (second order: 1e-7 of the peak from the run at half that step). The collocation's
    error falls at least fourfold a halving; not by
    2^(2 s), since the load's vector switches elements as it crosses the nodes, a forcing the
    stage polynomials do not resolve (measured: 5.2, 5.0 for two stages, 11, 6.2 for three;
    fem/vehicle_collocation.py saw the same)."""
    case, run, h, coarse, reference, newmark = _one_mesh_limit()
    errors = [np.abs(_collocated(case, run, stages=stages, element_size=h, dt=coarse / 2**i).w - reference).max()
              for i in range(3)]
    assert errors[0] <= 0.5 * np.abs(newmark - reference).max()
    assert errors[0] >= 4.0 * errors[1] >= 16.0 * errors[2]


def test_collocation_of_a_train_meets_the_global_modes_within_the_mesh_s_error():
    from analytic import global_modes
    from compare import methods
    from compare.metrics import resample
    case = make_case([(40.0, 40e6), (40.0, 120e6)], v=100.0,
                     load={"v": 100.0, "axles": [{"offset": 0.0, "P": 1e5}, {"offset": 3.0, "P": 1e5},
                                                 {"offset": 17.5, "P": 1e5}]})
    run = Run(100.0, (-3.0, 5.0, 30.0))
    fe = _collocated(case, run, stages=2)
    gm = methods.run(case, "global-modes", run, {"modes": 3 * global_modes.default_modes(case, 100.0)})
    peak = np.abs(gm.w).max()
    assert np.abs(resample(fe, gm.x) - gm.w).max() <= 3e-3 * peak
    env = methods.get("fem").envelope(case, 100.0, {"integrator": "gauss-legendre", "stages": 2})
    ref = methods.get("global-modes").envelope(case, 100.0)
    assert abs(env.down.max() - ref.down.max()) <= 3e-3 * ref.down.max()


def test_collocation_envelope_refuses_rates_by_name():
    from compare import methods
    case = make_case([(30.0, 40e6), (30.0, 80e6)], v=120.0)
    with pytest.raises(CaseError, match=r"numerics\.fem\.rates: .*newmark"):
        methods.get("fem").envelope(case, 120.0, {"integrator": "gauss-legendre", "rates": True})


def test_collocation_envelope_sampled_too_coarsely_warns_with_the_step_that_resolves_it():
    from compare import methods
    case = make_case([(30.0, 40e6), (30.0, 80e6)], v=120.0)
    with pytest.warns(cases.ResolutionWarning, match="taken at the step ends"):
        coarse = methods.get("fem").envelope(case, 120.0, {"integrator": "gauss-legendre", "dt": 1e-3})
    assert any("step ends" in text for text in coarse.warnings)
    with warnings.catch_warnings():
        warnings.simplefilter("error", cases.ResolutionWarning)  # its default step samples finely enough
        methods.get("fem").envelope(case, 120.0, {"integrator": "gauss-legendre"})


def test_the_cli_refuses_a_collocation_envelope_s_rates_in_one_line_with_exit_2(capsys):
    from compare.cli import main
    argv = ["run", "homogeneous_pinned", "--method", "fem", "--envelope", "--integrator", "gauss-legendre",
            "--rates", "true"]
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "numerics.fem.rates" in err[0] and "newmark" in err[0], err
