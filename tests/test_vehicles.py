"""Vehicles: a moving mass or oscillator coupled to the beam (cases.vehicle), by global modes
and FE, against closed forms computed here, solve_ivp and each other."""
import functools
import math
import re

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import cases
from cases import CaseError, NotApplicable, Run
from compare import methods
from compare.metrics import resample
from compare.vehicles import summary
from helpers import case_dict
from strategies import examples

VEHICLE_METHODS = ("global-modes", "fem")
OSCILLATOR = {"kind": "oscillator", "m_wheel": 1800.0, "m_body": 15203.0, "k_suspension": 6.0e5,
              "c_suspension": 3.0e4, "k_contact": 2.0e9}
SHORT = ((30.0, 20e6), (30.0, 40e6))  # m, N/m^2: case study 2's foundations, shortened
FAST = {"global-modes": {}, "fem": {"estimate": False}}  # where a test needs no own estimate


def vehicle_case(segments=SHORT, vehicle=None, v=100.0, irregularities=(), **extra):
    d = case_dict(segments, v=v, **extra)
    del d["load"]["P"]
    d["vehicle"] = dict(OSCILLATOR if vehicle is None else vehicle)
    if irregularities:
        d["irregularity"] = [dict(i) for i in irregularities]
    return cases.from_dict(d)


def constant_force_case(case):
    """The same track under a constant force equal to the vehicle's weight."""
    from dataclasses import replace
    return replace(case, load=replace(case.load, vehicle=None), irregularities=())


# -- the vocabulary ------------------------------------------------------------------------
def test_a_vehicle_carries_its_weight_as_the_load_and_keeps_v_start_and_direction():
    case = vehicle_case(v=120.0)
    assert case.load.P == pytest.approx((1800.0 + 15203.0) * 9.81)
    assert case.load.v == 120.0 and case.load.direction == 1
    assert case.load.vehicle.body_frequency == pytest.approx(math.sqrt(6.0e5 / 15203.0) / (2 * math.pi))


@pytest.mark.parametrize("field,value", [("m_wheel", -1.0), ("m_body", 0.0), ("k_suspension", -5.0),
                                         ("c_suspension", -1.0), ("k_contact", 0.0), ("g", -9.81),
                                         ("duration", -1.0), ("kind", "bogie"), ("contact", "sticky")])
def test_bad_vehicle_values_name_the_field_and_the_value(field, value):
    d = case_dict(SHORT)
    del d["load"]["P"]
    d["vehicle"] = dict(OSCILLATOR, **{field: value})
    with pytest.raises(CaseError, match=rf"vehicle\.{field}.*{value}"):
        cases.from_dict(d)


def cli_refusal(tmp_path, capsys, case_file, old, new, command):
    """stderr's lines of the CLI ``command`` (its file argument the bundled ``case_file`` with
    ``old`` replaced by ``new``) after asserting it exits with status 2."""
    from importlib import resources
    from compare.cli import main
    text = (resources.files("cases") / case_file).read_text()
    assert old in text
    bad = tmp_path / "bad.toml"
    bad.write_text(text.replace(old, new))
    assert main([command[0], str(bad), *command[1:]]) == 2
    return capsys.readouterr().err.strip().splitlines()


RUN = ("run", "--method", "global-modes", "--v", "100", "--positions", "0")


def test_the_cli_refuses_a_bad_vehicle_in_one_line_with_exit_2(tmp_path, capsys):
    err = cli_refusal(tmp_path, capsys, "vehicle_case_study_2.toml", "m_wheel = 1800.0", "m_wheel = -1800.0", RUN)
    assert len(err) == 1 and "vehicle.m_wheel" in err[0] and "-1800" in err[0]


@pytest.mark.parametrize("tracks,message", [([3], r"sweep.tracks\[0\]: must name a case, got 3"),
                                            (["no_such_track"], r"case: 'no_such_track' is neither a file nor"),
                                            ("case_study_2", r"sweep.tracks: must be a list")])
def test_a_vehicle_sweeps_bad_tracks_are_refused_by_name(tracks, message):
    d = case_dict(SHORT)
    del d["load"]["P"]
    d["vehicle"] = dict(OSCILLATOR)
    d["sweep"] = {"v_min": 50.0, "v_max": 100.0, "count": 2, "tracks": tracks}
    with pytest.raises(CaseError, match=message):
        cases.from_dict(d)


def test_tracks_without_a_vehicle_and_a_negative_contact_force_tolerance_are_refused():
    d = case_dict(SHORT, sweep={"v_min": 50.0, "v_max": 100.0, "count": 2, "tracks": ["case_study_2"]})
    with pytest.raises(CaseError, match="sweep.tracks: a vehicle sweep's tracks need a \\[vehicle\\]"):
        cases.from_dict(d)
    d = case_dict(SHORT, tolerances={"contact_force": -0.01})
    with pytest.raises(CaseError, match=r"tolerances.contact_force.*-0.01"):
        cases.from_dict(d)


def test_an_fe_run_slower_than_its_mesh_was_made_for_warns_of_the_element_passing():
    """The FE's mesh follows the slowest run (v / h >= 3 f_c); a run below it (here a run at 40
    m/s on the mesh of case study 2's 83.3 m/s) is warned and the warning recorded."""
    from cases import resolution
    from cases.vehicle import contact_frequency
    from fem.solve import default_element_size
    case = cases.load("vehicle_case_study_2")
    h = default_element_size(case)
    f_c = contact_frequency(case) / (2 * math.pi)
    assert h == pytest.approx(83.33 / (3 * f_c))
    assert resolution.element_passing(case, 83.33, h, "fem") == ()
    (text,) = resolution.element_passing(case, 40.0, h, "fem")
    assert "crossed at" in text and f"{40.0 / h:.4g} Hz" in text


def test_the_cli_refuses_a_bad_sweep_track_in_one_line_with_exit_2(tmp_path, capsys):
    err = cli_refusal(tmp_path, capsys, "sweep_vehicle_case_study_2.toml", 'tracks = ["case_study_2",',
                      'tracks = ["no_such_track",', ("sweep", "--out", str(tmp_path / "out")))
    assert len(err) == 1 and "no_such_track" in err[0]


def test_a_force_and_a_vehicle_together_are_refused():
    d = case_dict(SHORT)
    d["vehicle"] = dict(OSCILLATOR)
    with pytest.raises(CaseError, match=r"load\.P: a \[vehicle\] replaces the force"):
        cases.from_dict(d)


RIGID_OSCILLATOR = {k: v for k, v in OSCILLATOR.items() if k != "k_contact"}


@pytest.mark.parametrize("vehicle,options,field,words", [
    (RIGID_OSCILLATOR, {"integrator": "gauss-legendre"}, "integrator", "rigid contact"),
    (None, {"integrator": "gauss-legendre", "alpha": -0.1}, "alpha", "-0.1"),
    (OSCILLATOR, {"stages": 4}, "stages", "4"),
    (OSCILLATOR, {"stages": 1}, "stages", "1"),
    (OSCILLATOR, {"integrator": "newmark", "stages": 2}, "stages", "2"),
    (OSCILLATOR, {"alpha": -0.1}, "alpha", "-0.1"),
    (OSCILLATOR, {"beta": 0.3}, "beta", "0.3"),
    (OSCILLATOR, {"integrator": "runge-kutta"}, "integrator", "runge-kutta"),
])
def test_fe_integrator_settings_that_do_not_fit_the_case_are_refused_by_name(vehicle, options, field, words):
    """The Gauss-Legendre march takes moving forces and vehicles on contact springs, its own
    stages (2 or 3) and none of Newmark's settings; Newmark takes no stages."""
    case = vehicle_case(vehicle=vehicle) if vehicle is not None else constant_force_case(vehicle_case())
    with pytest.raises(CaseError, match=rf"numerics\.fem\.{field}:.*{re.escape(words)}"):
        methods.run(case, "fem", Run(100.0, (0.0,)), FAST["fem"] | options)


def test_the_cli_refuses_an_integrator_that_cannot_march_the_case_in_one_line_with_exit_2(tmp_path, capsys):
    err = cli_refusal(tmp_path, capsys, "vehicle_case_study_2.toml", "k_contact = 2.0e9", "",
                      ("run", "--method", "fem", "--v", "100", "--positions", "0", "--integrator", "gauss-legendre"))
    assert len(err) == 1 and "numerics.fem.integrator" in err[0] and "rigid contact" in err[0]


def test_unilateral_contact_needs_a_contact_spring():
    vehicle = {k: v for k, v in OSCILLATOR.items() if k != "k_contact"}
    with pytest.raises(CaseError, match="vehicle.contact: unilateral contact needs k_contact"):
        vehicle_case(vehicle=dict(vehicle, contact="unilateral"))


@pytest.mark.parametrize("item,message", [
    ({"kind": "cosine_dip", "position": -29.0, "length": 4.0, "depth": 0.005}, r"irregularity\[0\]: spans \[-31"),
    ({"kind": "step", "position": 10.0, "height": 0.01, "length": -2.0}, r"irregularity\[0\]\.length.*-2"),
    ({"kind": "table", "x": [0.0, 1.0, 0.5], "r": [0.0, 0.001, 0.0]}, r"irregularity\[0\]\.x: must be strictly"),
    ({"kind": "table", "x": [0.0, 1.0], "r": [0.0]}, r"irregularity\[0\]\.r"),
    ({"kind": "hump", "position": 0.0}, r"irregularity\[0\]\.kind.*hump"),
    ({"kind": "cosine_dip", "position": 0.0, "length": 4.0}, r"irregularity\[0\]\.depth: missing"),
])
def test_bad_irregularities_name_the_field(item, message):
    with pytest.raises(CaseError, match=message):
        vehicle_case(irregularities=[item])


def test_an_irregularity_without_a_vehicle_is_refused():
    d = case_dict(SHORT, irregularity=[{"kind": "cosine_dip", "position": 0.0, "length": 4.0, "depth": 0.005}])
    with pytest.raises(CaseError, match="irregularity: only a \\[vehicle\\] follows the rail profile"):
        cases.from_dict(d)


def test_the_profile_pieces_match_their_formulas_and_derivatives():
    from cases.vehicle import CosineDip, Step, Table
    x = np.linspace(-8.0, 8.0, 160001)
    dip, step = CosineDip(1.0, 6.0, 0.004), Step(-2.0, 0.01, 3.0)
    expected = np.where(np.abs(x - 1.0) <= 3.0, 0.002 * (1 + np.cos(2 * np.pi * (x - 1.0) / 6.0)), 0.0)
    assert np.abs(dip.profile(x) - expected).max() < 1e-15
    assert step.profile(-10.0) == 0.0 and step.profile(10.0) == -0.01 and step.profile(-2.0) == pytest.approx(-0.005)
    table = Table((-5.0, 0.0, 5.0), (0.0, 0.002, 0.0))
    for piece in (dip, step, table):
        for d in (1, 2):  # each derivative is the numerical derivative of the one below, away from kinks
            numeric = np.gradient(piece.profile(x, d - 1), x)
            smooth = np.abs(numeric - piece.profile(x, d)) < 1e-6 + 1e-3 * np.abs(piece.profile(x, d)).max()
            assert smooth.mean() > 0.999


def test_the_march_shapes_and_weight_steps_are_the_exact_ones_along_the_path():
    """The march evaluates the shapes and the weight's steps exactly at every S-th point and by
    quintic Hermite between (analytic.uniform_grid, bound 1.4e-9 of the terms' size), the
    weight's in the modes' diagonal form: against ModeSet.shapes point by point, and the
    weight's exact integration step by step, across the junction and the first steps of the
    passage."""
    from analytic import diagonal, global_modes, vehicle_modes
    case = cases.load("vehicle_case_study_2")
    modes = global_modes.damped_modes(case, 300).modes
    dx = 1.4e-3
    x = case.to_left(-1.0)
    shapes = vehicle_modes.line_shapes(modes, x, dx, 1500)  # 2.1 m over the junction
    exact = modes.shapes(x + dx * np.arange(1500))
    assert np.abs(shapes.T - exact).max() < 1e-8 * np.abs(exact).max()
    v, dt = 83.33, 1.7e-5
    form = diagonal.DiagonalForm.of(modes.a, modes.omega2)
    path = vehicle_modes.passes(modes, form, case, v, dt)
    grid = dt * np.arange(801)
    W = case.load.vehicle.weight
    dq, dv = form.physical(vehicle_modes.weight_steps(modes, form, path, W, grid, 0, 800))
    for k in (0, 1, 399, 799):
        q, qd = vehicle_modes.weight_part(modes, path, W, grid[k], grid[k + 1])
        assert np.abs(dq[k] - q).max() < 1e-8 * np.abs(q).max()
        assert np.abs(dv[k] - qd).max() < 1e-8 * np.abs(qd).max()


@pytest.mark.parametrize("method", ["steady-state", "infinite", "half-beams", "homogeneous"])
def test_methods_that_carry_no_vehicle_say_so(method):
    case = vehicle_case(segments=((60.0, 20e6),)) if method == "homogeneous" else vehicle_case()
    reason = methods.get(method).applicable(case, 100.0)
    assert reason is not None and "carries no vehicle" in reason
    with pytest.raises(NotApplicable, match="carries no vehicle"):
        methods.run(case, method, Run(100.0, (0.0,)))


# -- independent truths --------------------------------------------------------------------
@pytest.mark.parametrize("method", VEHICLE_METHODS)
def test_a_feather_wheel_under_a_soft_suspension_is_the_constant_force(method):
    """Body at 0.05 Hz, wheel 0.1 kg: the vehicle cannot push the rail, so F = W to 0.5 % and the
    beam deflects as under the constant force W (global modes' constant-force run) to 1e-3.

    The FE's mesh is 5 cm, not its default 7.2 mm, which keeps the element-passing frequency
    above three times the 0.1 kg wheel's 4.6 kHz ringing on its contact spring: a wheel without
    inertia cannot turn that excitation into force (measured: F within 9.46e-5 / 9.36e-5 of W
    and the beam within 7.68e-4 / 7.64e-4 at 5 cm / 7.2 mm, 14 s against 69 s). The run warns
    of the mesh."""
    m_body = 17000.0
    soft = {"kind": "oscillator", "m_wheel": 0.1, "m_body": m_body, "c_suspension": 0.0,
            "k_suspension": m_body * (2 * np.pi * 0.05) ** 2}
    case = vehicle_case(vehicle=soft)
    run = Run(100.0, (-20.0, -1.0, 8.0, 25.0))
    mesh = {"element_size": 0.05} if method == "fem" else {}
    r = methods.run(case, method, run, FAST[method] | mesh | {"dt": 2e-5})
    W = case.load.P
    away = np.abs(r.vehicle.x) < 28.0  # the pinned ends force the rail (and the wheel) back to w = 0
    assert np.abs(r.vehicle.contact_force[away] / W - 1.0).max() < 5e-3
    reference = methods.run(constant_force_case(case), "global-modes", run)
    assert np.abs(resample(r, reference.x) - reference.w).max() < 1e-3 * np.abs(reference.w).max()


def point_stiffness_below_cutoff(beam, k, omega):
    """The infinite beam's point dynamic stiffness below the foundation's cut-off, real:
    K = 8 EI lambda^3 with lambda^4 = (k - mu omega^2) / (4 EI) (Hetenyi's 2 k / beta with
    k replaced by k - mu omega^2)."""
    lam = ((k - beam.mu * omega**2) / (4 * beam.EI)) ** 0.25
    return 8 * beam.EI * lam**3


def standing_wheel(wheel, k=20e6):
    """A wheel standing at the middle of 200 m of track on k (N/m^2)."""
    from dataclasses import replace
    case = vehicle_case(segments=((100.0, k), (100.0, k)), vehicle=wheel)
    return replace(case, load=replace(case.load, start=0.0))


def ringing_frequency(t, z):
    """omega (rad/s) from the upward zero crossings of z - its mid value over whole periods."""
    swing = z - 0.5 * (z.max() + z.min())
    up = np.flatnonzero((swing[:-1] < 0) & (swing[1:] >= 0))
    crossings = t[up] - swing[up] * (t[up + 1] - t[up]) / (swing[up + 1] - swing[up])
    assert len(crossings) > 10
    return 2 * np.pi * (len(crossings) - 1) / (crossings[-1] - crossings[0])


@pytest.mark.parametrize("method", VEHICLE_METHODS)
def test_a_wheel_standing_on_a_long_beam_rings_at_the_root_of_m_omega2_equals_K(method):
    """v = 0, a 1.8 t wheel in rigid contact at the middle of 200 m of track: released from the
    undeflected rail it rings at m omega^2 = K(omega) (below the cut-off sqrt(k / mu): a mode that
    does not radiate)."""
    k = 20e6
    case = standing_wheel({"kind": "mass", "m_wheel": 1800.0, "duration": 0.6}, k)
    root = brentq(lambda w: 1800.0 * w * w - point_stiffness_below_cutoff(case.beam, k, w), 1.0,
                  0.999 * math.sqrt(k / case.beam.mu))
    r = methods.run(case, method, Run(0.0, (0.0,)), FAST[method] | {"dt": 5e-5, "sample": 5e-5})
    assert ringing_frequency(r.vehicle.t, r.vehicle.wheel_displacement) == pytest.approx(root, rel=2e-3)


@pytest.mark.parametrize("method", VEHICLE_METHODS)
def test_a_wheel_standing_on_a_contact_spring_rings_at_the_root_of_the_spring_in_series_with_K(method):
    """v = 0, the same wheel on a 5e7 N/m contact spring, each method at its default step (the FE's
    Gauss-Legendre march): it rings at m omega^2 = 1 / (1 / k_c + 1 / K(omega)), the spring in
    series with the rail's point stiffness, below the cut-off."""
    k, k_c = 20e6, 5e7
    case = standing_wheel({"kind": "mass", "m_wheel": 1800.0, "k_contact": k_c, "duration": 0.6}, k)
    root = brentq(lambda w: 1800.0 * w * w - 1.0 / (1.0 / k_c + 1.0 / point_stiffness_below_cutoff(case.beam, k, w)),
                  1.0, 0.999 * math.sqrt(k / case.beam.mu))
    r = methods.run(case, method, Run(0.0, (0.0,)), FAST[method] | {"sample": 5e-5})
    if method == "fem":
        assert r.numerics["integrator"] == "gauss-legendre"
    assert ringing_frequency(r.vehicle.t, r.vehicle.wheel_displacement) == pytest.approx(root, rel=2e-3)


@pytest.mark.parametrize("stages", (2, 3))
def test_the_gauss_legendre_march_keeps_a_standing_vehicles_energy_to_rounding(stages):
    """Gauss-Legendre collocation conserves every quadratic invariant of a linear system exactly
    (Cooper 1987), so an oscillator standing on a contact spring over an undamped FE beam keeps

        E = 1/2 u'^T M u' + 1/2 u^T K u - W N^T u + 1/2 sum m z'^2 + 1/2 k_s (z_b - z_w)^2
            + 1/2 k_c (z_w - N^T u)^2 = E(0) = 0

    (the weight's work -W N^T u; dE/dt = 0 term by term) at every step end, released from rest
    with the weight on the undeflected rail, at a step ten times the contact's default."""
    from fem import solve as fem_solve, vehicle_collocation
    oscillator = {k: v for k, v in OSCILLATOR.items() if k != "c_suspension"} | {"duration": 0.05}
    case = standing_wheel(oscillator)
    setup = fem_solve.setup(case, 0.0, {"element_size": 0.5})
    sysm = setup.system

    class States:
        def __init__(self):
            self.u, self.v = [], []

        def step(self, t1, dt, u, v, u_new, v_new):
            self.u.append(u_new)
            self.v.append(v_new)
    seen = States()
    dt = 10 * setup.dt
    history = vehicle_collocation.march(sysm, sysm.element, setup.mesh, case, 0.0, dt, 0.05, [seen], stages)
    u, v = np.array(seen.u), np.array(seen.v)
    e, local = setup.mesh.locate(np.array([case.load_start]))
    N = np.zeros(sysm.free.size)
    to_free = {int(d): i for i, d in enumerate(sysm.free)}
    for j, value in enumerate(sysm.element.shape_functions(local, setup.mesh.h[e])[0]):
        if 2 * int(e[0]) + j in to_free:
            N[to_free[2 * int(e[0]) + j]] = value
    W, k_c, k_s = case.load.P, case.load.vehicle.k_contact, case.load.vehicle.k_suspension
    z_w, z_b = history.wheel[1:, 0], history.body[1:, 0]
    wheel_rate, body_rate = history.rates[1][1:, 0], history.rates[2][1:, 0]
    beam = 0.5 * np.einsum("ti,ti->t", v, (sysm.M @ v.T).T) + 0.5 * np.einsum("ti,ti->t", u, (sysm.K @ u.T).T)
    own = 0.5 * (OSCILLATOR["m_wheel"] * wheel_rate**2 + OSCILLATOR["m_body"] * body_rate**2 + k_s * (z_b - z_w) ** 2)
    energy = beam - W * (u @ N) + own + 0.5 * k_c * (z_w - u @ N) ** 2
    assert beam.max() > 0 and np.abs(energy).max() < 1e-9 * beam.max()



def test_a_standing_vehicle_started_in_static_equilibrium_stays_there_on_the_static_deflection():
    """fem.vehicle_collocation.standing_equilibrium: the beam deflected under the weight (K u = N W)
    with the vehicle at rest on it is a fixed point of the Gauss-Legendre march, so the contact
    force stays the weight to rounding over 0.05 s, while released on the undeflected rail it
    swings by tens of percent; and the rail's static deflection there is the analytic Green's
    function's W G(x, x) within 1e-6 (3.9e-8 on the default mesh of 0.070 m)."""
    from analytic import statics
    from fem import solve as fem_solve, vehicle_collocation
    case = standing_wheel(OSCILLATOR | {"duration": 0.05})
    setup = fem_solve.setup(case, 0.0, {"estimate": False})
    sysm, W = setup.system, case.load.vehicle.weight
    initial = vehicle_collocation.standing_equilibrium(sysm, setup.mesh, case)

    def force(start):
        return vehicle_collocation.march(sysm, sysm.element, setup.mesh, case, 0.0, setup.dt, 0.05, [], 3,
                                         start).force[:, 0]
    assert np.abs(force(initial) - W).max() < 1e-9 * W
    assert np.abs(force(None) - W).max() > 0.1 * W
    x, wheel = case.load_start, len(case.load.vehicle.dofs) - 1  # the state: coordinates, then rates
    assert initial[2][0, wheel] == pytest.approx(W * statics.green(case, [x], [x])[0, 0], rel=1e-6)

def smooth_dip(depth=0.002, length=3.0, points=301):
    """A table irregularity r = depth sin^4(pi (x + length / 2) / length): its r'' vanishes at both
    ends, so a rigid wheel's force has no jump (a cosine dip's r'' jumps by 2 pi^2 depth / length^2
    at its ends, and the jump rings the wheel on the stiff rail at sqrt(2 k / beta / m_w), a mode
    below the foundation's cut-off that never decays)."""
    x = np.linspace(-0.5 * length, 0.5 * length, points)
    return {"kind": "table", "x": x.tolist(), "r": (depth * np.sin(np.pi * (x / length + 0.5)) ** 4).tolist()}


# The truth's largest step, s: 8 mm of travel at 40 m/s, 375 steps over the 3 m dip; its tolerance
# (rtol 1e-10) sets the accuracy (2e-5 s took 25 000 steps and 46 s of profile evaluations).
TRUTH_STEP = 2e-4


@pytest.mark.parametrize("method", VEHICLE_METHODS)
@pytest.mark.parametrize("contact", ["rigid", "spring"])
def test_on_a_rigid_track_a_dip_excites_the_vehicle_as_a_base_motion(method, contact):
    """k = 1e14 N/m^2: the rail's point stiffness, 2 k / beta = 5e12 N/m, is 2700 times the contact
    spring's, so the wheel (through the spring, or rigidly) follows r(v t): solve_ivp on the
    vehicle alone gives F and the body's motion. (At 1e12 the rail's own compliance, 1 % of the
    spring's, already shifted F by 4 % of its range.) The FE with a rigid contact reads the
    wheel's acceleration off the beam's, so its element modes must not ring: HHT alpha = -0.1."""
    spring = contact == "spring"
    vehicle = dict(OSCILLATOR) if spring else {k: v for k, v in OSCILLATOR.items() if k != "k_contact"}
    dip = {"kind": "cosine_dip", "position": 0.0, "length": 3.0, "depth": 0.002} if spring else smooth_dip()
    v = 40.0
    case = vehicle_case(segments=((10.0, 1e14), (10.0, 1e14)), vehicle=vehicle, v=v, irregularities=[dip])
    # every mode far above the vehicle's frequencies: few modes, a coarse mesh (the rail barely
    # moves). The FE's Gauss-Legendre march on the spring takes 4e-5 s: its force was off by
    # 4.176e-3 of the range there and 4.175e-3 at 1e-5 s (the rail's residual compliance, not the
    # step; 11 s against 33 s). Its default step, 6.3e-7 s from the 1e14 foundation's element
    # modes, would take 800 000 steps. Newmark under the rigid wheel stays at 1e-5 s (7.4e-3 at
    # 2e-5 s, against 5.2e-3).
    settings = {"global-modes": {"modes": 50, "dt": 1e-5},
                "fem": {"element_size": 0.05, "alpha": 0.0 if spring else -0.1, "dt": 4e-5 if spring else 1e-5}}
    r = methods.run(case, method, Run(v, (0.0,)), FAST[method] | settings[method])
    profile = cases.vehicle.Profile(case.irregularities)
    m_w, m_b, k_s, c_s = (vehicle[key] for key in ("m_wheel", "m_body", "k_suspension", "c_suspension"))
    x0 = -10.0

    def rail(t, derivative=0):
        """The rail under the wheel at t, r(x0 + v t), or its ``derivative``-th time derivative."""
        return v**derivative * profile(x0 + v * t, derivative)

    if contact == "spring":
        k_c = vehicle["k_contact"]

        def rhs(t, y):
            zb, zw, vb, vw = y
            suspension = k_s * (zb - zw) + c_s * (vb - vw)
            force = k_c * (zw - rail(t))
            return [vb, vw, -suspension / m_b, (suspension - force) / m_w]
        sol = solve_ivp(rhs, (0.0, r.vehicle.t[-1]), [0.0, 0.0, 0.0, 0.0], t_eval=r.vehicle.t, rtol=1e-10,
                        atol=1e-13, max_step=TRUTH_STEP)
        zb, zw = sol.y[0], sol.y[1]
        force = case.load.P + k_c * (zw - rail(sol.t))
    else:
        def rhs(t, y):
            zb, vb = y
            return [vb, -(k_s * (zb - rail(t)) + c_s * (vb - rail(t, 1))) / m_b]
        sol = solve_ivp(rhs, (0.0, r.vehicle.t[-1]), [0.0, 0.0], t_eval=r.vehicle.t, rtol=1e-10, atol=1e-13,
                        max_step=TRUTH_STEP)
        zb = sol.y[0]
        r0, r1, r2 = (rail(sol.t, d) for d in range(3))
        force = case.load.P - m_w * r2 + k_s * (zb - r0) + c_s * (sol.y[1] - r1)
    # away from the supports: at the pinned ends the rail is held (its slope is not), and a rigid
    # wheel entering there rings on the stiff rail at kHz for the first few decimetres
    away = np.abs(r.vehicle.x) < 9.0
    span = np.ptp(force)
    assert np.abs(r.vehicle.contact_force - force)[away].max() < 1e-2 * span
    assert np.abs(r.vehicle.body_displacement - zb)[away].max() < 1e-2 * np.ptp(zb)


# -- unilateral contact ---------------------------------------------------------------------
UNILATERAL_TRACK = ((10.0, 20e6), (10.0, 40e6))


def wheel_over_a_dip(depth, length, v, m_wheel, k_contact, contact):
    dip = {"kind": "cosine_dip", "position": 0.0, "length": length, "depth": depth}
    wheel = {"kind": "mass", "m_wheel": m_wheel, "k_contact": k_contact, "contact": contact}
    return vehicle_case(segments=UNILATERAL_TRACK, vehicle=wheel, v=v, irregularities=[dip])


# a method and its settings: the global modes and the FE's Newmark at 2e-5 s, the FE's
# Gauss-Legendre march at its default step. What the test asserts holds at any step and on any
# mesh: the same run bit for bit where nothing pulls, and a free flight that both marches
# integrate exactly (the wheel's own modes stepped exactly; Newmark's average acceleration is
# exact for a constant one), whatever the rail does meanwhile. 2e-5 s keeps 180 steps over the
# shortest dip at the highest speed (1e-5 s took 31 s and 122 s). The FE's mesh is 5 cm, not the
# contact ringing's default (down to 1.3 cm for 200 kg on 2e9 N/m at 20 m/s: 4 times the DOFs);
# the runs warn of it.
UNILATERAL_STEP = 2e-5
UNILATERAL_MESH = {"element_size": 0.05}
UNILATERAL_RUNS = {"global-modes": ("global-modes", {"dt": UNILATERAL_STEP}),
                   "fem": ("fem", FAST["fem"] | UNILATERAL_MESH),
                   "fem-newmark": ("fem", FAST["fem"] | UNILATERAL_MESH | {"integrator": "newmark",
                                                                            "dt": UNILATERAL_STEP})}


@pytest.mark.parametrize("runner", UNILATERAL_RUNS)
@settings(max_examples=examples(3), deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(depth=st.floats(0.5e-3, 3e-3), length=st.floats(0.3, 2.0), v=st.floats(20.0, 80.0),
       m_wheel=st.floats(200.0, 2000.0), k_contact=st.floats(5e8, 2e9))
def test_a_unilateral_wheel_flies_freely_where_it_loses_contact_and_else_is_the_bilateral_one(
        runner, depth, length, v, m_wheel, k_contact):
    """Where the bilateral contact never pulls, the unilateral run is the same run, bit for bit.
    Where it loses contact, each reported interval has F = 0 and the wheel in free flight: its
    increment from static equilibrium accelerates at g (second differences of the trace). The FE
    by both its integrators."""
    method, options = UNILATERAL_RUNS[runner]
    run = Run(v, (0.0,))
    both = {contact: methods.run(wheel_over_a_dip(depth, length, v, m_wheel, k_contact, contact), method, run,
                                 options) for contact in ("bilateral", "unilateral")}
    bilateral, unilateral = both["bilateral"].vehicle, both["unilateral"].vehicle
    away = np.abs(bilateral.x) < 9.0  # the pinned ends pull a bilateral wheel back onto w = 0
    if bilateral.contact_force[away].min() > 0 and bilateral.contact_force.min() > 0:
        assert unilateral.contact_lost == []
        assert np.array_equal(unilateral.contact_force, bilateral.contact_force)
        assert np.array_equal(both["unilateral"].w, both["bilateral"].w)
        return
    intervals = unilateral.contact_lost
    assert intervals, "the bilateral contact pulled, the unilateral one never let go"
    g = 9.81
    for start, end in intervals:
        inside = (unilateral.t > start) & (unilateral.t < end)
        assert np.all(unilateral.contact_force[inside] == 0.0)
        z = unilateral.wheel_displacement[inside][2:-2]
        if z.size < 5:
            continue
        dt = unilateral.t[1] - unilateral.t[0]
        acceleration = np.diff(z, 2) / dt**2
        assert np.abs(acceleration - g).max() < 0.02 * g


def test_a_deep_short_dip_at_speed_throws_the_wheel_off_the_rail():
    """A 2 mm dip 0.5 m long at 40 m/s asks the wheel for depth (2 pi / length)^2 v^2 / 2 = 250 m/s^2
    downward, 25 g: a unilateral contact must let go (and the bilateral one pulls)."""
    case = wheel_over_a_dip(2e-3, 0.5, 40.0, 1000.0, 1e9, "unilateral")
    r = methods.run(case, "global-modes", Run(40.0, (0.0,)), {"dt": 1e-5})
    assert r.vehicle.contact_lost
    first = r.vehicle.contact_lost[0]
    assert -0.3 < -10.0 + 40.0 * first[0] < 0.0  # it lets go in the dip's first half (x from the first change)


def test_a_step_that_richardson_changes_by_percents_warns_and_its_force_is_off_by_percents():
    """Global modes: the contact force's change between dt and 2 dt away from the supports is
    Richardson's estimate of the step's error; above cases.resolution.RICHARDSON_FORCE_CHANGE
    the run warns and records it. Judged against a run with a quarter of the default step: the
    default step stays under the bound and within it of that run; four times the step warns, and
    its force is then really off by more than half the bound."""
    from cases.resolution import RICHARDSON_FORCE_CHANGE
    from compare.vehicles import force_difference
    case = vehicle_case()
    ends, exclude = (case.from_left(0.0), case.from_left(case.length)), 15.0  # a quarter of the beam
    default = methods.solve(case, "global-modes", v=100.0, positions=(0.0,))
    dt = default.numerics["dt"]
    reference = methods.solve(case, "global-modes", v=100.0, positions=(0.0,), dt=dt / 4)
    assert default.numerics["force_change"] < RICHARDSON_FORCE_CHANGE
    assert not any("Richardson's correction" in w for w in default.warnings)
    assert force_difference(reference.vehicle, default.vehicle, ends, exclude) < RICHARDSON_FORCE_CHANGE
    with pytest.warns(UserWarning, match="Richardson's correction"):
        coarse = methods.solve(case, "global-modes", v=100.0, positions=(0.0,), dt=4 * dt)
    assert coarse.numerics["force_change"] > RICHARDSON_FORCE_CHANGE
    assert any("Richardson's correction" in w for w in coarse.warnings)
    assert force_difference(reference.vehicle, coarse.vehicle, ends, exclude) > 0.5 * RICHARDSON_FORCE_CHANGE


# -- a train of vehicles: one per axle -------------------------------------------------------
BOGIE = 2.5  # m, a bogie's axle spacing
SHORT_TRAIN_TRACK = ((15.0, 20e6), (15.0, 40e6))
# The same mesh and step for every run of a test whose truth holds for the discrete system at
# any resolution (causality, linearity): a coarse one (4e-6 s and 0.05 m took 125 s and 187 s; 2e-5 s
# and 0.2 m 26 s and 41 s on a slower machine)
FE_FIXED = {"estimate": False, "dt": 8e-5, "element_size": 0.5}


def train_case(offsets, segments=SHORT_TRAIN_TRACK, v=100.0, irregularities=(), **vehicle):
    return vehicle_case(segments=segments, vehicle=dict(OSCILLATOR, offsets=list(offsets), **vehicle), v=v,
                        irregularities=irregularities)


def test_the_march_with_its_geometry_made_ahead_in_a_thread_is_the_march_made_block_after_block():
    """vehicle_modes.prefetched makes the next block's geometry in a worker thread: a race on
    the marcher's state would show as a difference from the same blocks made and marched one
    after the other (a train over a dip, several blocks, both Richardson levels)."""
    from analytic import global_modes, vehicle_modes
    case = train_case((0.0, BOGIE), irregularities=[{"kind": "cosine_dip", "position": 0.0, "length": 2.0,
                                                     "depth": 0.002}])
    modes = global_modes.damped_modes(case, 60).modes
    steps = 4 * vehicle_modes.STEP_BLOCK + 38  # several blocks and a short last one
    times = [0.05, 0.2]

    def pair(ahead):
        fine, coarse = (vehicle_modes.Marcher(modes, case, 100.0, n, times) for n in (steps, steps // 2))
        for lo, hi, geometry in vehicle_modes.prefetched(fine, ahead=ahead):
            fine.advance(geometry, lo, hi)
            coarse.advance(geometry.coarsened(fine.propagator), lo // 2, hi // 2)
        return fine.result(), coarse.result()

    for threaded, sequential in zip(pair(True), pair(False)):
        assert np.array_equal(threaded.force, sequential.force)
        assert np.array_equal(threaded.body_acceleration, sequential.body_acceleration)
        assert np.array_equal(threaded.snapshot_q, sequential.snapshot_q)
    assert np.array_equal(vehicle_modes.march(modes, case, 100.0, steps, times).force,
                          vehicle_modes.marches(modes, case, 100.0, steps, times)[0].force)


def test_every_block_geometry_made_in_a_reused_space_is_the_one_made_in_fresh_arrays():
    """A march alternates two geometry spaces (vehicle_modes.GeometrySpace) instead of fresh
    arrays per block: whatever a block does not write keeps the block before last's numbers.
    A bogie on 30 m: the trailing axle enters within the first block and the leading one leaves
    within the fourth (shapes off the beam: 0), and in the short fifth only the trailing one is
    left (the leading axle's slot: 0), each over a space that held both axles on the beam."""
    from analytic import global_modes, vehicle_modes
    case = train_case((0.0, BOGIE))
    modes = global_modes.damped_modes(case, 60).modes
    steps = 4 * vehicle_modes.STEP_BLOCK + 38
    reused, fresh = (vehicle_modes.Marcher(modes, case, 100.0, steps, []) for _ in range(2))
    last = reused.blocks()[-1]
    assert reused.active[last[0] + 1:last[1] + 1, 0].sum() == 0 < reused.active[last[0] + 1:, 1].sum()
    for lo, hi in reused.blocks():
        fresh.geometry_spaces = [None, None]
        a, b = reused.geometry(lo, hi), fresh.geometry(lo, hi)
        for field in ("phi_mid", "phi_end", "weight", "residual"):
            assert np.array_equal(getattr(a, field), getattr(b, field)), (lo, field)
    # and a grid from before the beam to beyond it, written over NaN: 0 off the beam at both ends
    dirty = np.full((400, modes.count), np.nan)
    over = vehicle_modes.line_shapes(modes, -1.0, case.length / 350, 400, dirty)
    assert np.array_equal(over, vehicle_modes.line_shapes(modes, -1.0, case.length / 350, 400))


@pytest.mark.parametrize("change, message", [
    ({"offsets": []}, "vehicle.offsets: must list at least one axle"),
    ({"offsets": [1.0, 3.5]}, "vehicle.offsets: the leading axle must have offset 0"),
    ({"offsets": [0.0, 19.0, 2.5]}, r"vehicle.offsets\[2\]: 2.5 m after 19.0 m \(offsets must be strictly ascending"),
    ({"offsets": [0.0, 2.5, 2.5]}, r"vehicle.offsets\[2\]: two axles at 2.5 m"),
    ({"offsets": [0.0, "2.5"]}, r"vehicle.offsets\[1\]: must be a number"),
    ({"offsets": 2.5}, "vehicle.offsets: must be a list"),
    ({"offsets": [0.0, 2.5], "k_contact": None}, "vehicle.k_contact: a train of vehicles"),
    ({"offsets": [0.0, 2.5], "duration": 1.0}, "vehicle.duration: a train of vehicles"),
])
def test_a_train_of_vehicles_that_cannot_be_solved_is_refused_by_name(change, message):
    vehicle = {key: value for key, value in (OSCILLATOR | change).items() if value is not None}
    d = case_dict(SHORT_TRAIN_TRACK, v=100.0)
    del d["load"]["P"]
    d["vehicle"] = vehicle
    with pytest.raises(CaseError, match=message):
        cases.from_dict(d)


@pytest.mark.parametrize("offsets", [(0.0, float("nan")), (0.0, float("inf")), (0.0, True)])
def test_a_vehicle_built_in_python_with_offsets_that_are_not_finite_numbers_is_refused(offsets):
    from cases.vehicle import Vehicle
    with pytest.raises(CaseError, match=r"vehicle.offsets\[1\]: must be a finite number"):
        Vehicle(kind="mass", m_wheel=1000.0, k_contact=1e9, offsets=offsets)


def test_a_train_of_vehicles_standing_still_is_refused_by_name():
    with pytest.raises(CaseError, match="vehicle.offsets: a train of vehicles passes"):
        methods.run(train_case((0.0, BOGIE)), "global-modes", Run(0.0, (0.0,)))


def test_the_cli_refuses_a_train_of_vehicles_out_of_order_in_one_line_with_exit_2(tmp_path, capsys):
    err = cli_refusal(tmp_path, capsys, "vehicle_case_study_2.toml", "k_contact = 2.0e9",
                      "k_contact = 2.0e9\noffsets = [0.0, 19.0, 2.5]", RUN)
    assert len(err) == 1 and "vehicle.offsets[2]: 2.5 m after 19.0 m" in err[0]


def test_global_modes_under_a_vehicle_with_fewer_than_its_default_modes_warn_and_record_it():
    case = train_case((0.0,))
    result = methods.run(case, "global-modes", Run(100.0, (0.0,)))
    default = result.numerics["modes"]
    assert not [w for w in result.warnings if "under a vehicle" in w]
    with pytest.warns(cases.ResolutionWarning, match="modes under a vehicle"):
        fewer = methods.run(case, "global-modes", Run(100.0, (0.0,)), {"modes": default // 2})
    assert any(f"fewer than its default {default}" in w for w in fewer.warnings)


@pytest.mark.parametrize("method", VEHICLE_METHODS)
def test_until_the_second_axle_enters_the_leading_axle_is_the_single_vehicle(method):
    """Causality: before the trailing axle reaches the beam, nothing of it can act on the leading
    one, so the leading axle's trace is the single vehicle's (the same modes or mesh and step)."""
    offset = 12.0
    options = {"modes": 120, "dt": 2e-5} if method == "global-modes" else FE_FIXED
    train = methods.run(train_case((0.0, offset)), method, Run(100.0, (0.0,)), options).vehicle
    single = methods.run(train_case((0.0,)), method, Run(100.0, (0.0,)), options).vehicle
    before = train.t < offset / 100.0
    assert before.sum() > 100 and np.array_equal(train.t[before], single.t[before])
    for name in ("contact_force", "wheel_displacement", "body_acceleration"):
        a, b = getattr(train, name)[before], getattr(single, name)[before]
        assert np.abs(a - b).max() < 1e-9 * np.ptp(b), name
    trailing = train.axles[1]
    assert trailing.offset == offset and trailing.t[0] == pytest.approx(offset / 100.0)
    assert trailing.x[0] == pytest.approx(-15.0) and trailing.x[-1] == pytest.approx(15.0)


@pytest.mark.parametrize("method", VEHICLE_METHODS)
def test_every_axles_contact_force_is_linear_in_the_rail_profile(method):
    """With bilateral contacts the coupled track and train are linear: the forces' change under a
    dip of twice the depth is twice the change under the dip, axle by axle."""
    def dip(depth):
        return ({"kind": "cosine_dip", "position": 1.0, "length": 3.0, "depth": depth},)
    options = {} if method == "global-modes" else FE_FIXED
    runs = [methods.run(train_case((0.0, BOGIE), irregularities=dip(depth) if depth else ()), method,
                        Run(100.0, (0.0,)), options).vehicle for depth in (0.0, 1e-3, 2e-3)]
    flat, once, twice = (r.every_axle() for r in runs)
    for a, b, c in zip(flat, once, twice):
        change = b.contact_force - a.contact_force
        assert np.ptp(change) > 1e3  # the dip is felt
        assert np.abs((c.contact_force - a.contact_force) - 2.0 * change).max() < 1e-7 * np.ptp(change)


@pytest.mark.xdist_group("vehicle-train")
def test_global_modes_and_fem_carry_a_bogie_alike():
    """A bogie (two axles 2.5 m apart, each with case study 2's vehicle) over 30 m + 30 m with a
    2 mm dip at 100 m/s, both methods at their defaults: every axle's contact force within 1 %
    of its range more than 10 m from the ends (measured 5.8e-3 / 7.8e-3 without the dip; each
    within 1.3e-3 of the global modes at four times the modes and a quarter of the step). The
    summary's extremes are the worst axle's."""
    dip = ({"kind": "cosine_dip", "position": 0.0, "length": 4.0, "depth": 0.002},)
    case = train_case((0.0, BOGIE), segments=SHORT, irregularities=dip)
    run = Run(100.0, (0.0,))
    modes = methods.run(case, "global-modes", run)
    fe = methods.run(case, "fem", run, FAST["fem"])
    for a, b in zip(modes.vehicle.axles, fe.vehicle.axles):
        assert force_agreement(a, b, (-30.0, 30.0), 10.0) < 1e-2
    s = summary(modes.vehicle, case.load.P, (-30.0, 30.0), exclude=10.0)
    peaks = [summary(a, case.load.P, (-30.0, 30.0), exclude=10.0)["peak_force"] for a in modes.vehicle.axles]
    assert s["peak_force"] == max(peaks) and s["peak_axle"] == modes.vehicle.axles[int(np.argmax(peaks))].offset
    record = modes.to_json()["vehicle"]
    assert [a["offset"] for a in record["axles"]] == [0.0, BOGIE]
    assert record["axles"][1]["contact_force"] == modes.vehicle.axles[1].contact_force.tolist()


def test_a_light_leading_wheels_landing_throws_the_one_behind_it_off_the_rail():
    """Two 300 kg wheels 1 m apart over a 2 mm dip 0.5 m long at 40 m/s (25 g asked of each), by
    both methods: the leading wheel lets go in the dip's first half; its landing on the
    undamped rail throws the trailing wheel off before that one reaches the dip (measured: 0.1
    ms after the landing, 0.8 m short of the dip's centre); F = 0 throughout every interval, where
    a bilateral contact would pull (the unilateral wheel's test sets that law against the
    bilateral run); and the first two intervals of each axle agree between the methods within
    half a millisecond. (Later the light wheels bounce on, and the bounces drift apart between
    the methods, as repeated impacts do.)"""
    dip = ({"kind": "cosine_dip", "position": 0.0, "length": 0.5, "depth": 2e-3},)
    wheel = {"kind": "mass", "m_wheel": 300.0, "k_contact": 1e9, "offsets": [0.0, 1.0], "contact": "unilateral"}
    intervals = {}
    for method in VEHICLE_METHODS:
        case = vehicle_case(segments=UNILATERAL_TRACK, vehicle=wheel, v=40.0, irregularities=dip)
        # the FE's Gauss-Legendre march at its default 1.6e-4 s put the leading wheel's landing a
        # sample (1e-4 s) early: 1.1 ms before the trailing one lets go; at 2e-5 s every interval
        # is the global modes' and Newmark's at 1e-5 s to the sample
        step = {"dt": 1e-5} if method == "global-modes" else {"dt": 2e-5}
        leading, trailing = methods.run(case, method, Run(40.0, (0.0,)), FAST[method] | step).vehicle.axles
        for axle in (leading, trailing):
            assert axle.contact_lost  # each wheel leaves the rail
            for start, end in axle.contact_lost:
                inside = (axle.t >= start) & (axle.t <= end)
                assert inside.any() and np.all(axle.contact_force[inside] == 0.0)
        (lead_start, lead_end), (trail_start, _) = leading.contact_lost[0], trailing.contact_lost[0]
        assert -0.25 < leading.x[np.searchsorted(leading.t, lead_start)] < 0.0
        assert lead_end < trail_start < lead_end + 1e-3
        assert trailing.x[np.searchsorted(trailing.t, trail_start)] < 0.0
        intervals[method] = [np.array(axle.contact_lost[:2]) for axle in (leading, trailing)]
    for ours, theirs in zip(*intervals.values()):
        assert ours.shape == theirs.shape == (2, 2)
        assert np.abs(ours - theirs).max() < 5e-4


# -- instability on an infinite damped beam ------------------------------------------------------
def test_the_moving_point_stiffness_is_the_fourier_integral():
    """chi(Omega, v) by residues against the quadrature of (1 / 2 pi) int d kappa / D(kappa)."""
    from scipy.integrate import quad
    from cases.receptance import stiffness
    beam = cases.Beam(210e9, 6110e-8, 119.87)
    k, c = 20e6, 2e4
    for v, omega in ((0.0, 300.0), (300.0, 500.0), (700.0, 200.0), (700.0, 150.0 - 20.0j)):
        def D(x):
            return beam.EI * x**4 - beam.mu * (omega - x * v) ** 2 + 1j * c * (omega - x * v) + k
        edge = 300.0
        parts = [quad(lambda x, f=f: f(1.0 / D(x)), -edge, edge, limit=10000, points=[0.0], epsabs=0.0,
                      epsrel=1e-12)[0] for f in (np.real, np.imag)]
        tail = 2 * (1.0 / (3 * beam.EI * edge**3))  # int_edge^inf d kappa / (EI kappa^4), both sides
        W0 = (parts[0] + tail + 1j * parts[1]) / (2 * np.pi)
        assert stiffness(beam, k, c, v, omega)[0] == pytest.approx(1.0 / W0, rel=1e-5)


def test_below_the_critical_velocity_no_wheel_mass_is_unstable():
    """Metrikine & Dieterman (1997): the mass's vibration can grow only above the least phase
    velocity of the beam's waves; below it no root reaches the real axis for any wheel mass."""
    from analytic import vehicle_stability
    beam = cases.Beam(210e9, 6110e-8, 119.87)
    k = 20e6
    v_cr = cases.critical_velocity(beam, k)
    wheel = cases.vehicle.Vehicle(kind="mass", m_wheel=1.0)
    for fraction in (0.3, 0.7, 0.95, 0.999):
        for c in (1e3, 5e4):
            assert vehicle_stability.crossings(beam, k, c, fraction * v_cr, wheel) == []
    assert vehicle_stability.critical_mass(beam, k, 5e4, 1.6 * v_cr, wheel) is not None


def test_instability_survives_an_overcritical_foundation_viscosity():
    """Metrikine & Dieterman (1997): the instability occurs even for overcritical viscosities of
    the foundation (c > 2 sqrt(k mu), where no resonance amplifies the steady state)."""
    from analytic import vehicle_stability
    beam = cases.Beam(210e9, 6110e-8, 119.87)
    k = 20e6
    c = 2.0 * 2.0 * math.sqrt(k * beam.mu)
    v = 3.0 * cases.critical_velocity(beam, k)
    boundary = vehicle_stability.critical_mass(beam, k, c, v, cases.vehicle.Vehicle(kind="mass", m_wheel=1.0))
    assert boundary is not None and boundary.m_wheel < 1000.0


def test_inside_the_unstable_zone_the_fe_run_grows_at_the_characteristic_roots_rate():
    """A 2 t wheel at 1.6 v_cr on 300 m of damped track (c = 5e4 N s/m^2, where the boundary is
    818 kg): the wheel's vibration in the FE run, fitted z0 + A exp(sigma t) cos(Omega t + phase),
    grows at -Im Omega* and rings at Re Omega*, Omega* the root of the characteristic equation,
    within 5 %."""
    from scipy.optimize import curve_fit
    from analytic import vehicle_stability
    k, c, m_w, length = 20e6, 5e4, 2000.0, 300.0
    case = vehicle_case(segments=((length / 2, k), (length / 2, k)), vehicle={"kind": "mass", "m_wheel": m_w},
                        damping={"c": c})
    v = 1.6 * cases.critical_velocity(case.beam, k)
    root = vehicle_stability.growth(case.beam, k, c, v, case.load.vehicle)
    assert root is not None and root.imag < 0
    r = methods.run(case, "fem", Run(v, (0.0,)), FAST["fem"])
    t, z, x = r.vehicle.t, r.vehicle.wheel_displacement, r.vehicle.x
    window = (x > -0.2 * length) & (x < 0.4 * length)  # past the entry's transient, before the far end
    tt, zz = t[window], z[window]

    def model(t, z0, amplitude, sigma, omega, phase):
        return z0 + amplitude * np.exp(sigma * (t - tt[0])) * np.cos(omega * t + phase)
    fits = []
    for phase in np.linspace(0.0, 2 * np.pi, 8, endpoint=False):
        try:
            p, _ = curve_fit(model, tt, zz, p0=[zz.mean(), 0.5 * np.ptp(zz[:50]), -root.imag, root.real, phase],
                             maxfev=20000)
        except RuntimeError:
            continue
        fits.append((np.abs(model(tt, *p) - zz).max(), p))
    residual, p = min(fits, key=lambda f: f[0])
    assert residual < 1e-2 * np.ptp(zz)
    assert p[2] == pytest.approx(-root.imag, rel=0.05)
    assert p[3] == pytest.approx(root.real, rel=0.05)


# -- the two methods against each other -------------------------------------------------------------
def force_agreement(a, b, ends, margin):
    """max |F_a - F_b| over the contact more than ``margin`` m from the ends, as a fraction of
    F_a's range there."""
    keep = (a.x > ends[0] + margin) & (a.x < ends[1] - margin)
    return np.abs(a.contact_force - b.contact_force)[keep].max() / np.ptp(a.contact_force[keep])


@settings(max_examples=examples(3), deadline=None, suppress_health_check=[HealthCheck.too_slow])
# drawn in CI: a light oscillator (force range a third of the weight) that the constant force's 50
# modes left 1.63e-2 apart (the global modes 1.13e-2 off their own reference); at the vehicle's
# default of twice the modes 8.0e-3 (the global modes 9.8e-4 off)
@example(k0=2e7, ratio=0.785, v=60.0, m_wheel=1000.0, m_body=2000.0, body_hz=3.0, zeta=0.10575961346835513,
         k_contact=2423367263.0)
# drawn on 2026-12-15: a stiff far side (2.2e8 N/m^2) that this test's former fixed mesh of h =
# 0.0625 m left 1.75e-2 apart (Newmark at dt = 2.5e-6 s too: 1.85e-2, so the mesh); at the FE's
# default mesh (0.036 m, from the element-passing frequency) 5.1e-3, the global modes 9.0e-4 off
# a run with four times their modes and a quarter of their step
@example(k0=70993091.15031293, ratio=3.125621495814896, v=60.0, m_wheel=1000.0, m_body=2000.0, body_hz=0.5,
         zeta=0.16468603508363755, k_contact=2492924562.4741406)
@given(k0=st.floats(20e6, 80e6), ratio=st.floats(0.25, 4.0), v=st.floats(60.0, 150.0),
       m_wheel=st.floats(1000.0, 2000.0), m_body=st.floats(2000.0, 20000.0), body_hz=st.floats(0.5, 3.0),
       zeta=st.floats(0.05, 0.3), k_contact=st.floats(1e9, 3e9))
def test_global_modes_and_fem_carry_a_drawn_oscillator_alike(k0, ratio, v, m_wheel, m_body, body_hz, zeta,
                                                             k_contact):
    """Contact force histories within 1 % of their range, the contact more than 1 m from the ends,
    both methods at their defaults (the FE's mesh following the element-passing frequency, its
    step the Gauss-Legendre march's), over axle-sized wheels (1 to 2 t) on Hertz springs
    of 1e9 to 3e9 N/m and foundations of 2e7 N/m^2 and up.

    Outside that domain: a 500 kg wheel on 2.5e9 N/m over 1e7 / 3.1e7 N/m^2 at 60 m/s had the
    global modes at the constant force's 50 modes 1.24 % off a converged run (200 modes: 0.24 %;
    vehicle runs now take twice the constant force's modes) and the FE at h = 0.0625 m 1.37 %
    (h = 0.03125 m: 0.84 %). At 40 m/s on
    5e8 N/m the FE's h = 0.125 m left 4.1 % (0.0625 m: 0.16 %): its mesh now follows the
    element-passing frequency (cases.resolution.PASSING_RATIO), 0.07 m there."""
    k_s = m_body * (2 * np.pi * body_hz) ** 2
    vehicle = {"kind": "oscillator", "m_wheel": m_wheel, "m_body": m_body, "k_suspension": k_s,
               "c_suspension": 2 * zeta * math.sqrt(k_s * m_body), "k_contact": k_contact}
    case = vehicle_case(segments=((10.0, k0), (10.0, k0 * ratio)), vehicle=vehicle, v=v)
    run = Run(v, (0.0,))
    modes = methods.run(case, "global-modes", run)
    fe = methods.run(case, "fem", run, FAST["fem"])
    assert force_agreement(modes.vehicle, fe.vehicle, (-10.0, 10.0), 1.0) < 1e-2


@pytest.mark.parametrize("integrator", ["gauss-legendre", "newmark"])
def test_both_fe_integrators_carry_a_vehicle_on_a_contact_spring_as_the_global_modes_do(integrator):
    """Case study 2's vehicle over 10 m + 10 m at 100 m/s, each at its defaults: the FE's contact
    force within 1 % of the global modes' range more than 1 m from the ends, by the Gauss-Legendre
    march (its default there; measured 9.6e-4 off the global modes at four times their modes and a
    quarter of their step, in 1990 steps) and by Newmark (1.6e-3, 59 695 steps)."""
    case = vehicle_case(segments=((10.0, 20e6), (10.0, 40e6)), v=100.0)
    run = Run(100.0, (0.0,))
    modes = methods.run(case, "global-modes", run)
    fe = methods.run(case, "fem", run, FAST["fem"] | {"integrator": integrator})
    assert fe.numerics["integrator"] == integrator
    assert force_agreement(modes.vehicle, fe.vehicle, (-10.0, 10.0), 1.0) < 1e-2


@pytest.mark.parametrize("stages,fraction", [(3, 0.9), (2, 0.3)])
def test_a_gauss_legendre_step_too_long_for_the_contact_warns_and_its_force_is_off_by_percents(stages, fraction):
    """The FE's collocation at three times its default step (fraction / omega_c, omega_c the
    contact's estimate) on 10 m + 10 m at 100 m/s: the run warns, the warning is in the result,
    and its contact force really is more than 1 % of its range off the global modes' (measured:
    three stages 4.4e-2 at 0.9, 2.4e-3 at the warning's 0.45, 9.8e-4 at the default 0.3; two
    stages 1.6e-2 at 0.3, 1.8e-3 at the warning's 0.15, 9.5e-4 at the default 0.1)."""
    case = vehicle_case(segments=((10.0, 20e6), (10.0, 40e6)), v=100.0)
    run = Run(100.0, (0.0,))
    long_step = fraction / cases.vehicle.contact_frequency(case)
    with pytest.warns(cases.ResolutionWarning, match="Gauss-Legendre march"):
        fe = methods.run(case, "fem", run, FAST["fem"] | {"dt": long_step, "stages": stages})
    assert any("Gauss-Legendre march" in w for w in fe.warnings)
    modes = methods.run(case, "global-modes", run)
    assert force_agreement(modes.vehicle, fe.vehicle, (-10.0, 10.0), 1.0) > 1e-2


@pytest.mark.xdist_group("vehicle-case-study-2")  # half a minute of FE each: one worker, beside the rest
@pytest.mark.parametrize("v", (200.0, 500.0))
def test_on_case_study_2_global_modes_and_fem_carry_the_vehicle_alike(v):
    """Case study 2 with its vehicle, both methods at their defaults: the contact force within 1 %
    of its range more than 20 m from the supports (the report's and the sweeps' margin; the
    pinned ends' spike, several times the weight in the last half metre, is not the track). The
    FE's defaults are what make it so: at h = 0.125 m and dt = 3.35e-6 s (Newmark) it was 9.2e-3
    / 1.3e-3 off at 200 / 500 m/s, but 2.7e-2 at 300 km/h (the element-passing frequency 1.4
    times the contact's ringing, and the ringing drifting in phase over the 2.4 s passage). Its
    Gauss-Legendre march at its default step (7.3e-5 / 2.9e-5 s, 13 682 steps) measured 1.4e-3 /
    6.9e-4, where Newmark's drift-bounded step (2.1e-6 / 3.4e-6 s) had 6.5e-3 / 2.3e-3."""
    case = cases.load("vehicle_case_study_2")
    run = Run(v, (0.0,))
    modes = methods.run(case, "global-modes", run)
    fe = methods.run(case, "fem", run, FAST["fem"])
    assert force_agreement(modes.vehicle, fe.vehicle, (-100.0, 100.0), 20.0) < 1e-2


REPORT_DIP = {"kind": "cosine_dip", "position": 2.0, "length": 4.0, "depth": 0.002}


def written_traces(path) -> dict:
    """The report's traces file (compare.vehicles.TRACE_COLUMNS) read back: {method: Trace} of
    the leading axle, its series as floats."""
    import csv
    from types import SimpleNamespace
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    out = {}
    for name in dict.fromkeys(r["method"] for r in rows):
        mine = [r for r in rows if r["method"] == name and float(r["axle"]) == 0.0]
        out[name] = SimpleNamespace(**{c: np.array([float(r[c]) for r in mine]) for c in ("t", "x", "contact_force")})
    return out


def test_the_report_of_a_vehicle_case_tabulates_the_contact_force_and_judges_the_methods_by_it(tmp_path):
    """``beamjump report`` on a vehicle case: its table holds each method's extremes of the
    contact force more than 20 m from the ends (recomputed here from the traces it writes, whose
    global modes' trace is a fresh run's to the bit), the pair's difference is the methods' own
    (recomputed here), within the case's 1 % of the range, and the figure and the section are
    written."""
    from compare import report
    run = Run(100.0, (-5.0, 5.0))
    case = vehicle_case(irregularities=[REPORT_DIP], runs=[{"v": run.v, "positions": list(run.positions)}],
                        tolerances={"contact_force": 0.01}, numerics={"fem": {"estimate": False}})
    metrics = report.case_report(case, tmp_path)
    entry = metrics["vehicle"]["runs"][0]
    traces = written_traces(tmp_path / "contact_force_v100.csv")
    assert list(traces) == list(VEHICLE_METHODS)
    fresh = methods.run(case, "global-modes", run).vehicle
    for field in ("t", "x", "contact_force"):
        assert np.array_equal(getattr(traces["global-modes"], field), getattr(fresh, field))
    for name, trace in traces.items():
        keep = np.abs(trace.x) < 30.0 - 20.0
        assert entry["methods"][name]["peak_force"] == pytest.approx(trace.contact_force[keep].max(), rel=1e-12)
        assert entry["methods"][name]["min_force"] == pytest.approx(trace.contact_force[keep].min(), rel=1e-12)
    pair = entry["pairs"]["global-modes vs fem"]
    assert pair["worst_force_rel"] == pytest.approx(
        force_agreement(traces["global-modes"], traces["fem"], (-30.0, 30.0), 20.0), rel=1e-9)
    assert pair["worst_force_rel"] < 1e-2 and pair["verdict"] == "pass"
    text = (tmp_path / "report.md").read_text()
    assert "## The vehicle: contact force and body acceleration" in text
    assert (tmp_path / "contact_force_v100.png").stat().st_size > 10_000


ESTIMATE_TRACK = ((15.0, 20e6), (15.0, 40e6))
ESTIMATE_RUN = Run(100.0, (-10.0, -1.0, 8.0, 10.0))


@functools.lru_cache(maxsize=None)
def estimate_truth():
    """Global modes with a quarter of their step and three times their modes."""
    case = vehicle_case(segments=ESTIMATE_TRACK, v=ESTIMATE_RUN.v)
    modes = methods.run(case, "global-modes", ESTIMATE_RUN)
    return methods.run(case, "global-modes", ESTIMATE_RUN,
                       {"dt": modes.numerics["dt"] / 4, "modes": 3 * modes.numerics["modes"]})


@pytest.mark.xdist_group("vehicle-estimates")  # one worker computes the shared truth once
@pytest.mark.parametrize("method", VEHICLE_METHODS)
def test_the_own_estimate_of_a_vehicle_run_bounds_its_true_error(method):
    """The snapshots' own estimate against the converged global modes. It bounds the error, but
    loosely (measured at 100 m/s on 30 m + 30 m: global modes 2.0e-5 against an estimate of 8.7e-4,
    its cut modal series pessimistic for the coupled modes; FE 1.5e-4 against 1.9e-3): the test
    asks for the bound only."""
    case = vehicle_case(segments=ESTIMATE_TRACK, v=ESTIMATE_RUN.v)
    r = methods.run(case, method, ESTIMATE_RUN)
    truth = estimate_truth()
    error = np.abs(resample(r, truth.x) - truth.w).max() / np.abs(truth.w).max()
    assert error <= r.convergence


def test_the_space_time_figure_of_a_vehicle_lies_within_the_runs_own_estimate_of_the_run():
    """The report draws a vehicle's space-time figure from one march without Richardson's second
    (compare.report.SPACE_TIME_OPTIONS): at the run's own snapshots that march lies within the
    extrapolated run's own error estimate of it."""
    from compare import report
    case = vehicle_case()
    run = Run(v=100.0, positions=(-20.0, 5.0, 20.0))
    judged = methods.prepare(case, "global-modes").run(run.v, run.positions)
    options = {**report.SPACE_TIME_OPTIONS, "points": judged.x.size}
    drawn = methods.prepare(case, "global-modes", options).run(run.v, run.positions)
    assert not drawn.numerics["richardson"] and judged.numerics["richardson"]
    peak = np.abs(judged.w).max()
    difference = np.abs(drawn.w - judged.w).max() / peak
    assert 0.0 < difference <= judged.convergence
