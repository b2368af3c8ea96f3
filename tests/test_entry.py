"""Entry from the steady state: the track already moving when the load reaches the model."""
from dataclasses import replace

import numpy as np
import pytest

import cases
from analytic import global_modes, half_beams, homogeneous, modal, steady_state
from cases import CaseError, steady
from compare import methods
from compare.metrics import resample
from helpers import case_dict

P, V, C = 166.8e3, 200.0, 3e3


def even_case(start=-60.0, damping=C):
    """2 x 100 m of one stiffness: the steady state should simply travel on."""
    d = case_dict([(100.0, 20e6), (100.0, 20e6)], P=P, damping={"c": damping} if damping else None)
    d["load"] = {"P": P, "v": V, "start": start, "entry": "steady"}
    return cases.from_dict(d)


def test_the_closed_form_projection_equals_quadrature():
    d = case_dict([(40.0, 20e6), (30.0, 60e6), (50.0, 30e6)], P=P, damping={"c": C})
    d["load"] = {"P": P, "v": V, "start": -20.0, "entry": "steady"}
    case = cases.from_dict(d)
    ms = global_modes.damped_modes(case, 60).modes
    q0, dq0 = modal.initial_state(ms, case, V)
    # Gauss-Legendre on pieces that end at every segment edge and at the load
    cuts = np.unique(np.concatenate([case.edges, [case.load_start]]))
    xg, wg = np.polynomial.legendre.leggauss(40)
    ref_q, ref_dq = np.zeros(60), np.zeros(60)
    for a, b in zip(cuts[:-1], cuts[1:]):
        for lo, hi in zip(np.linspace(a, b, 21)[:-1], np.linspace(a, b, 21)[1:]):
            x = 0.5 * (lo + hi) + 0.5 * (hi - lo) * xg
            w, wt = steady.entry_field(case, V, x)
            phi = ms.shapes(x)
            ref_q += case.beam.mu * 0.5 * (hi - lo) * phi @ (wg * w)
            ref_dq += case.beam.mu * 0.5 * (hi - lo) * phi @ (wg * wt)
    assert np.abs(q0 - ref_q).max() <= 1e-10 * np.abs(ref_q).max()
    assert np.abs(dq0 - ref_dq).max() <= 1e-10 * np.abs(ref_dq).max()


def test_the_projected_state_reconstructs_the_field_at_t0():
    case = even_case()
    x = np.linspace(0.0, case.length, 1601)
    w0, _ = steady.entry_field(case, V, x)
    ms = global_modes.damped_modes(case, 4 * global_modes.default_modes(case, V)).modes
    w = modal.field(ms, case, V, x, [0.0])[0]  # with the static correction, as the method does
    assert np.abs(w - w0).max() <= 1e-8 * np.abs(w0).max()


def stays_steady(result, case, damping=C):
    """Largest |w - steady state translated with the load| over the snapshots / peak."""
    peak = np.abs(result.w).max()
    k = case.foundation[0].k
    return max(np.abs(row - steady_state.deflection(case.beam, k, V, damping, P, result.x - p)).max()
               for p, row in zip(result.positions, result.w)) / peak


@pytest.mark.parametrize("method,factor", [("global-modes", 3), ("homogeneous", 3), ("half-beams", 2)])
def test_on_a_homogeneous_beam_the_steady_state_travels_on_modal_methods(method, factor):
    """Before the supports' influence arrives (none does here: the field has decayed there),
    to 1e-6 of the peak with converged modes; half-beams before the junction (its step error
    is elsewhere, with the junction forces)."""
    case = even_case()
    module = {"global-modes": global_modes, "homogeneous": homogeneous, "half-beams": half_beams}[method]
    opts = {"modes": factor * module.default_modes(case, V)}
    if method == "half-beams":  # the default step of the default modes: nothing rings before the junction
        opts["dt"] = half_beams.default_time_step(case, V, module.default_modes(case, V))
    r = methods.run(case, method, cases.Run(V, (-60.0, -59.0, -30.0, -10.0)), opts)
    assert stays_steady(r, case) <= 1e-6


def test_on_a_homogeneous_beam_the_steady_state_travels_on_fe_within_its_own_error():
    case = even_case()
    r = methods.run(case, "fem", cases.Run(V, (-60.0, -30.0, 0.0, 40.0)))
    error = stays_steady(r, case)
    assert error <= r.convergence and error < 1e-3
    start = methods.run(case, "fem", cases.Run(V, (-60.0,)), {"estimate": False})
    assert stays_steady(start, case) <= 1e-12  # at t = 0 the FE carries its interpolant


def test_from_rest_the_same_beam_is_far_from_the_steady_state():
    """The control: what the steady entry removes (the start-up transient)."""
    rest = cases.from_dict({**case_dict([(100.0, 20e6), (100.0, 20e6)], P=P, damping={"c": C}),
                            "load": {"P": P, "v": V, "start": -60.0}})
    r = methods.run(rest, "global-modes", cases.Run(V, (-59.0, -30.0)))
    assert stays_steady(r, rest) > 0.05


@pytest.mark.parametrize("factor", [0.5, 0.75, 0.9])
def test_steady_entry_on_case_study_1_reproduces_the_infinite_beam(factor):
    """400 m halves, start 200 m before the change: global modes within 1 % and the FE within
    2 % of the infinite beam for |x| <= 100 m (from rest: 7 % and 25 % at 0.5 and 0.9 v_cr)."""
    base = cases.load("case_study_1")
    v = factor * base.critical_velocities()[0]
    case = replace(base, load=cases.Load(P=base.load.P, v=v, start=-200.0, entry="steady"), runs=())
    run = cases.Run(v, (-1.0, 7.0, 60.0))
    inf = methods.run(case, "infinite", run, {"points": 2001})
    near = np.abs(inf.x) <= 100
    peak = np.abs(inf.w).max()
    g = methods.run(case, "global-modes", run, {"points": 2001})
    f = methods.run(case, "fem", run, {"estimate": False})
    assert np.abs(g.w - inf.w)[:, near].max() <= 0.01 * peak
    assert np.abs(resample(f, inf.x) - inf.w)[:, near].max() <= 0.02 * peak


@pytest.mark.parametrize("load,needle", [
    ({"entry": "steady"}, "load.start: a steady entry needs a start"),
    ({"entry": "steady", "start": 0.0}, "on a stiffness change or an end"),
    ({"entry": "steady", "start": -100.0}, "on a stiffness change or an end"),
    ({"entry": "moving"}, "load.entry: must be one of rest, steady"),
    ({"entry": "steady", "start": -50.0, "v": 250.0}, "load.entry: no steady state"),
])
def test_bad_steady_entries_are_refused(load, needle):
    d = case_dict([(100.0, 427e3), (100.0, 854e3)], P=P)  # v_cr 197.6 and 235.0 m/s
    d["load"] = {"P": P, "v": 150.0, **load}
    with pytest.raises(CaseError, match=needle):
        cases.from_dict(d)


def test_a_run_at_a_speed_without_steady_state_is_refused_and_a_field_cut_short_warns():
    d = case_dict([(100.0, 427e3), (100.0, 854e3)], P=P)
    d["load"] = {"P": P, "v": 150.0, "start": -50.0, "entry": "steady"}
    case = cases.from_dict(d)
    with pytest.raises(CaseError, match="no steady state to enter from at v = 250"):
        methods.run(case, "global-modes", cases.Run(250.0, (-40.0,)))
    with pytest.warns(cases.ResolutionWarning, match="steady entry's field is still"):
        r = methods.run(case, "global-modes", cases.Run(190.0, (-40.0,)), {"points": 201})
    assert f"{steady.entry_residual(case, 190.0):.2g} of its value" in r.warnings[0]
    assert methods.get("fem").applicable(case, 150.0, {"element": "spline"})


def test_the_report_shows_the_steady_entry_beside_the_infinite_beam(tmp_path):
    import json

    from compare.cli import main
    from helpers import two_segment_toml
    text = two_segment_toml("moving", (150.0, 150.0), (20e6, 40e6), 200.0, 0.0, """
[[runs]]
v = 200.0
positions = [-1.0, 8.0]
[report]
steady_entry = -75.0
[numerics.fem]
estimate = false
""")  # the FE's own estimate (a second run's worth) is not what this report is read for
    path = tmp_path / "moving.toml"
    path.write_text(text)
    assert main(["report", str(path), "--out", str(tmp_path / "rep")]) == 0
    m = json.loads((tmp_path / "rep" / "moving" / "metrics.json").read_text())["steady_entry"]
    # infinite beam: the reference; from rest the start-up transient is still there
    assert m["max_rel"]["global-modes, steady entry"] < 1e-4 < 0.01 < m["max_rel"]["global-modes, from rest"]
    assert (tmp_path / "rep" / "moving" / "steady_entry_v200.png").stat().st_size > 1000
    path.write_text(text.replace("steady_entry = -75.0", "steady_entry = 0.0"))
    assert main(["info", str(path)]) == 2
