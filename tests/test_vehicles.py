"""Vehicles: a moving mass or oscillator coupled to the beam (cases.vehicle), by global modes
and FE, against closed forms computed here, solve_ivp and each other."""
import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

import cases
from cases import CaseError, NotApplicable, Run
from compare import methods
from compare.metrics import resample
from helpers import case_dict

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
                                         ("kind", "bogie"), ("contact", "sticky")])
def test_bad_vehicle_values_name_the_field_and_the_value(field, value):
    d = case_dict(SHORT)
    del d["load"]["P"]
    d["vehicle"] = dict(OSCILLATOR, **{field: value})
    with pytest.raises(CaseError, match=rf"vehicle\.{field}.*{value}"):
        cases.from_dict(d)


def test_a_force_and_a_vehicle_together_are_refused():
    d = case_dict(SHORT)
    d["vehicle"] = dict(OSCILLATOR)
    with pytest.raises(CaseError, match=r"load\.P: a \[vehicle\] replaces the force"):
        cases.from_dict(d)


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
    beam deflects as under the constant force W (global modes' constant-force run) to 1e-3."""
    m_body = 17000.0
    soft = {"kind": "oscillator", "m_wheel": 0.1, "m_body": m_body, "c_suspension": 0.0,
            "k_suspension": m_body * (2 * np.pi * 0.05) ** 2}
    case = vehicle_case(vehicle=soft)
    run = Run(100.0, (-20.0, -1.0, 8.0, 25.0))
    r = methods.run(case, method, run, FAST[method] | {"dt": 2e-5})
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


@pytest.mark.parametrize("method", VEHICLE_METHODS)
def test_a_wheel_standing_on_a_long_beam_rings_at_the_root_of_m_omega2_equals_K(method):
    """v = 0, a 1.8 t wheel in rigid contact at the middle of 200 m of track: released from the
    undeflected rail it rings at m omega^2 = K(omega) (below the cut-off sqrt(k / mu): a mode that
    does not radiate)."""
    k = 20e6
    case = vehicle_case(segments=((100.0, k), (100.0, k)), vehicle={"kind": "mass", "m_wheel": 1800.0,
                                                                      "duration": 0.6})
    from dataclasses import replace
    case = replace(case, load=replace(case.load, start=0.0))
    beam = case.beam
    root = brentq(lambda w: 1800.0 * w * w - point_stiffness_below_cutoff(beam, k, w), 1.0,
                  0.999 * math.sqrt(k / beam.mu))
    r = methods.run(case, method, Run(0.0, (0.0,)), FAST[method] | {"dt": 5e-5, "sample": 5e-5})
    z = r.vehicle.wheel_displacement
    t = r.vehicle.t
    # the frequency from the zero crossings of z - mean(z) over whole periods
    swing = z - 0.5 * (z.max() + z.min())
    up = np.flatnonzero((swing[:-1] < 0) & (swing[1:] >= 0))
    crossings = t[up] - swing[up] * (t[up + 1] - t[up]) / (swing[up + 1] - swing[up])
    measured = 2 * np.pi * (len(crossings) - 1) / (crossings[-1] - crossings[0])
    assert len(crossings) > 10
    assert measured == pytest.approx(root, rel=2e-3)


def smooth_dip(depth=0.002, length=3.0, points=301):
    """A table irregularity r = depth sin^4(pi (x + length / 2) / length): its r'' vanishes at both
    ends, so a rigid wheel's force has no jump (a cosine dip's r'' jumps by 2 pi^2 depth / length^2
    at its ends, and the jump rings the wheel on the stiff rail at sqrt(2 k / beta / m_w), a mode
    below the foundation's cut-off that never decays)."""
    x = np.linspace(-0.5 * length, 0.5 * length, points)
    return {"kind": "table", "x": x.tolist(), "r": (depth * np.sin(np.pi * (x / length + 0.5)) ** 4).tolist()}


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
    # every mode far above the vehicle's frequencies: few modes, a coarse mesh (the rail barely moves)
    settings = {"global-modes": {"modes": 50}, "fem": {"element_size": 0.05, "alpha": 0.0 if spring else -0.1}}
    r = methods.run(case, method, Run(v, (0.0,)), FAST[method] | settings[method] | {"dt": 1e-5})
    profile = cases.vehicle.Profile(case.irregularities)
    m_w, m_b, k_s, c_s = (vehicle[key] for key in ("m_wheel", "m_body", "k_suspension", "c_suspension"))
    x0 = -10.0

    def rail(t):
        x = x0 + v * t
        return profile(x), v * profile(x, 1), v * v * profile(x, 2)

    if contact == "spring":
        k_c = vehicle["k_contact"]

        def rhs(t, y):
            zb, zw, vb, vw = y
            suspension = k_s * (zb - zw) + c_s * (vb - vw)
            force = k_c * (zw - rail(t)[0])
            return [vb, vw, -suspension / m_b, (suspension - force) / m_w]
        sol = solve_ivp(rhs, (0.0, r.vehicle.t[-1]), [0.0, 0.0, 0.0, 0.0], t_eval=r.vehicle.t, rtol=1e-10,
                        atol=1e-13, max_step=2e-5)
        zb, zw = sol.y[0], sol.y[1]
        force = case.load.P + k_c * (zw - rail(sol.t)[0])
    else:
        def rhs(t, y):
            zb, vb = y
            r0, r1, _ = rail(t)
            return [vb, -(k_s * (zb - r0) + c_s * (vb - r1)) / m_b]
        sol = solve_ivp(rhs, (0.0, r.vehicle.t[-1]), [0.0, 0.0], t_eval=r.vehicle.t, rtol=1e-10, atol=1e-13,
                        max_step=2e-5)
        zb = sol.y[0]
        r0, r1, r2 = rail(sol.t)
        force = case.load.P - m_w * r2 + k_s * (zb - r0) + c_s * (sol.y[1] - r1)
    # away from the supports: at the pinned ends the rail is held (its slope is not), and a rigid
    # wheel entering there rings on the stiff rail at kHz for the first few decimetres
    away = np.abs(r.vehicle.x) < 9.0
    span = np.ptp(force)
    assert np.abs(r.vehicle.contact_force - force)[away].max() < 1e-2 * span
    assert np.abs(r.vehicle.body_displacement - zb)[away].max() < 1e-2 * np.ptp(zb)
