"""The method interface: one contract over the registry (like scipy's test over its METHODS),
every declared option refused when bad, and no silent wrong numerics."""
import json
import math
import warnings

import numpy as np
import pytest

import cases
from cases import CaseError, Method, NotApplicable, Option, ResolutionWarning
from compare import methods
from compare.cli import main
from compare.metrics import resample
from helpers import make_case

# A damped two-segment beam (2 x 150 m, k 20 / 40 MN/m^2, 10 % of critical at the soft k) on
# which every method applies: long and damped enough that the references without supports
# (steady state far from the change and the supports, infinite beam near the change) solve
# the same problem as the finite beam where they are compared.
MU = 119.87
C = 2 * 0.1 * math.sqrt(20e6 * MU)
JUMP = make_case([(150.0, 20e6), (150.0, 40e6)], v=150.0, damping={"c": C})
EVEN = make_case([(150.0, 20e6), (150.0, 20e6)], v=150.0, damping={"c": C})  # for Section 2
POSITIONS = {"steady-state": (-60.0,), "infinite": (-1.0, 8.0)}
DEFAULT_POSITIONS = (-60.0, -1.0, 8.0)
# How far from the first change each method is compared with the global modes (m).
WINDOW = {"steady-state": 30.0, "infinite": 60.0}
# What agreement with the global modes each method promises at its default numerics here,
# as a fraction of the peak (its own convergence estimate must be in the same range).
AGREEMENT = {"global-modes": 1e-4, "half-beams": 1e-3, "fem": 1e-2, "homogeneous": 1e-3,
             "steady-state": 1e-2, "infinite": 1e-3}


def contract_case(name):
    m = methods.get(name)
    return JUMP if m.applicable(JUMP, 150.0) is None else EVEN


@pytest.fixture(scope="module")
def references():
    from analytic import global_modes
    out = {}
    for case in (JUMP, EVEN):  # converged: three times the default modes
        run = cases.Run(150.0, DEFAULT_POSITIONS)
        modes = 3 * global_modes.default_modes(case, 150.0)
        out[id(case)] = methods.run(case, "global-modes", run, {"modes": modes})
    return out


def test_every_registered_method_has_complete_declarations():
    assert set(AGREEMENT) == set(methods.names())
    for name, m in methods.REGISTRY.items():
        assert isinstance(m, Method) and m.name == name and m.summary and m.style
        assert set(m.damping) <= set(cases.method.DAMPING_KINDS)
        assert len({o.name for o in m.options}) == len(m.options)
        for opt in m.options:
            assert opt.doc, f"{name}.{opt.name} has no doc"
            if opt.default is not None:  # a declared default passes its own validation
                assert opt.validate(opt.default, name) == opt.default


@pytest.mark.parametrize("name", list(AGREEMENT))
def test_contract_same_shapes_positions_units_and_agreement_with_global_modes(name, references):
    case = contract_case(name)
    positions = POSITIONS.get(name, DEFAULT_POSITIONS)
    run = cases.Run(150.0, positions)
    with warnings.catch_warnings():
        warnings.simplefilter("error", ResolutionWarning)  # the defaults must resolve the problem
        r = methods.run(case, name, run)
    assert r.method == name and r.v == 150.0 and r.warnings == ()
    assert np.array_equal(r.positions, positions)
    assert r.x.ndim == 1 and r.w.shape == (len(positions), r.x.size)
    # x in m relative to the first change, spanning the whole beam
    assert r.x[0] == pytest.approx(-150.0, abs=1e-9) and r.x[-1] == pytest.approx(150.0, abs=1e-9)
    # w in m, downward positive: the peak sits under the load and has Hetenyi's size
    beta = (20e6 / (4 * case.beam.EI)) ** 0.25
    for p, row in zip(positions, r.w):
        assert abs(r.x[np.argmax(row)] - p) < 2.0
        assert 0.3 < row.max() / (case.load.P * beta / (2 * 20e6)) < 3.0
    # the numerics are plain data and every declared option they report passes its declaration
    json.dumps(r.to_json())
    m = methods.get(name)
    for opt in m.options:
        if opt.name in r.numerics:
            opt.validate(r.numerics[opt.name], name)
    ref = references[id(case)]
    idx = [list(ref.positions).index(p) for p in positions]
    near = np.abs(ref.x) <= WINDOW.get(name, np.inf)
    diff = np.abs(resample(r, ref.x) - ref.w[idx])[:, near].max() / np.abs(ref.w[idx]).max()
    assert diff <= AGREEMENT[name]
    if r.convergence is not None:  # the own estimate: a small fraction, same scale as the promise
        assert 0 <= r.convergence <= AGREEMENT[name]


# Two speeds on one preparation: it must hold nothing that depends on the speed (the default
# modes of global modes differ between them, so the second is a truncation of the first).
PREPARED_SPEEDS = (150.0, 110.0)
# The identity needs no long beam: 2 x 40 m (and its even twin for Section 2)
SHORT = {False: make_case([(40.0, 20e6), (40.0, 40e6)], v=150.0, damping={"c": C}),
         True: make_case([(40.0, 20e6), (40.0, 20e6)], v=150.0, damping={"c": C})}


@pytest.mark.parametrize("name", list(AGREEMENT))
def test_a_prepared_solver_equals_the_one_call_solve_exactly_at_two_speeds_on_one_preparation(name):
    m = methods.get(name)
    case = SHORT[m.applicable(SHORT[False], 150.0) is not None]
    # the identity holds on any mesh: a coarse one (0.5 m took 31 s of the suite)
    options = {"element_size": 1.0, "estimate": False} if name == "fem" else {}
    positions = (-10.0, 3.0)
    ready = m.prepare(case, options)
    for v in PREPARED_SPEEDS:
        prepared = ready.run(v, positions)
        one_call = m.solve(case, cases.Run(v, positions), options)
        assert np.array_equal(prepared.w, one_call.w) and np.array_equal(prepared.x, one_call.x)
        assert prepared.convergence == one_call.convergence and prepared.numerics == one_call.numerics
    if m.envelopes:
        for v in PREPARED_SPEEDS:
            ours, theirs = ready.envelope(v), m.envelope(case, v, options)
            assert np.array_equal(ours.down, theirs.down) and np.array_equal(ours.up, theirs.up)
            assert np.array_equal(ours.when_down, theirs.when_down)


def test_fewer_modes_at_a_slower_speed_are_the_first_modes_of_the_preparation_s_set():
    # case study 1's default modes grow with the speed: 1401 at 300 m/s, 777 at 150 m/s
    case = cases.load("case_study_1")
    gm = methods.get("global-modes")
    ready = gm.prepare(case, {"points": 201})
    for v in (300.0, 150.0):
        prepared, one_call = ready.run(v, [0.0, 5.0]), gm.solve(case, cases.Run(v, (0.0, 5.0)), {"points": 201})
        assert np.array_equal(prepared.w, one_call.w) and prepared.convergence == one_call.convergence
    assert prepared.numerics["modes"] < ready.run(300.0, [0.0]).numerics["modes"]


def test_shapes_over_their_share_of_the_memory_budget_are_not_kept_and_the_runs_are_the_same(monkeypatch):
    """A preparation keeps a run's shapes at its points (global_modes.kept_shapes) only below
    KEPT_SHAPES_SHARE of the memory budget: above it, none is kept, and two speeds on one
    preparation still equal one-call solves, whose shapes are made afresh."""
    from analytic import global_modes
    gm = methods.get("global-modes")
    positions = (-10.0, 3.0)

    def shapes_kept(ready):
        return [key for key in ready._store if key[0] == "shapes"]

    kept = gm.prepare(SHORT[False], {})
    kept.run(PREPARED_SPEEDS[0], positions)
    assert shapes_kept(kept)  # below the share: kept
    monkeypatch.setattr(global_modes, "KEPT_SHAPES_SHARE", 0.0)
    ready = gm.prepare(SHORT[False], {})
    for v in PREPARED_SPEEDS:
        prepared, one_call = ready.run(v, positions), gm.solve(SHORT[False], cases.Run(v, positions), {})
        assert np.array_equal(prepared.w, one_call.w) and prepared.convergence == one_call.convergence
    assert not shapes_kept(ready)


def test_the_registry_keeps_one_preparation_per_case_and_options():
    first = methods.prepare(JUMP, "global-modes", {"points": 51})
    assert methods.prepare(JUMP, "global-modes", {"points": 51}) is first
    assert methods.prepare(JUMP, "global-modes", {"points": 52}) is not first
    assert methods.prepare(EVEN, "global-modes", {"points": 51}) is not first


def test_a_preparation_serves_only_its_own_case():
    ready = methods.get("global-modes").prepare(JUMP, {})
    with pytest.raises(ValueError, match="its own method, case and options"):
        methods.get("global-modes").solve(EVEN, cases.Run(150.0, (0.0,)), {}, prepared=ready)


def test_a_method_outside_its_declarations_is_not_applicable_before_computing():
    three = make_case([(10.0, 1e6), (10.0, 2e6), (10.0, 3e6)])
    reasons = {name: m.applicable(three, 10.0) for name, m in methods.REGISTRY.items()}
    assert reasons["global-modes"] is None and reasons["fem"] is None
    assert "two segments" in reasons["half-beams"] and "two segments" in reasons["infinite"]
    assert "not homogeneous" in reasons["homogeneous"]
    with pytest.raises(NotApplicable):
        methods.run(three, "half-beams", cases.Run(10.0, (0.0,)))
    no_load = cases.from_dict({"beam": {"E": 1.0, "I": 1.0, "mu": 1.0}, "foundation": [{"length": 1.0, "k": 1.0}],
                               "supports": {"left": "pinned", "right": "pinned"}})
    assert all("no [load]" in m.applicable(no_load) for m in methods.REGISTRY.values())


def bad_values(opt: Option):
    """Values each kind of declared option must refuse (types, ranges, non-finite)."""
    if opt.kind == "bool":
        return ["yes", 1]
    if opt.kind == "choice":
        return ["nosuch", 3]
    out = ["ten", True]
    if opt.kind == "int":
        out += [opt.minimum - 1, opt.minimum + 0.5]
    else:
        out += [0.0, -1.0] if opt.positive else []
        out += [opt.minimum - 1.0] if opt.minimum is not None else []
        out += [opt.maximum + 1.0] if opt.maximum is not None else []
    return out


DECLARED = [(name, opt, bad) for name, m in methods.REGISTRY.items() for opt in m.options
            for bad in bad_values(opt)]


def toml_value(v):
    return json.dumps(v) if not isinstance(v, bool) else str(v).lower()


@pytest.mark.parametrize("name,opt,bad", DECLARED, ids=[f"{n}.{o.name}={b!r}" for n, o, b in DECLARED])
def test_a_bad_value_of_every_declared_option_is_one_line_and_exit_2(name, opt, bad, tmp_path, capsys):
    case = contract_case(name)
    path = tmp_path / "bad.toml"
    path.write_text(_toml(case) + f"\n[numerics.{name}]\n{opt.name} = {toml_value(bad)}\n")
    assert main(["run", str(path), "--method", name, "--positions", "0"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"numerics.{name}.{opt.name}" in err[0], err


def _toml(case):
    segs = "\n".join(f"[[foundation]]\nlength = {s.length}\nk = {s.k}" for s in case.foundation)
    return (f'[beam]\nE = {case.beam.E}\nI = {case.beam.I}\nmu = {case.beam.mu}\n{segs}\n'
            f'[supports]\nleft = "{case.supports.left}"\nright = "{case.supports.right}"\n'
            f'[load]\nP = {case.load.P}\nv = {case.load.v}\n[damping]\nc = {case.damping.c}\n')


@pytest.mark.parametrize("argv,needle", [
    (["--method", "fem", "--alpha", "0.5"], "numerics.fem.alpha"),
    (["--method", "fem", "--alpha", "-0.5"], "numerics.fem.alpha"),
    (["--method", "fem", "--beta", "-1.0"], "numerics.fem.beta"),
    (["--method", "fem", "--beta", "0.2"], "numerics.fem.beta: Newmark needs 2 beta >= gamma"),
    (["--method", "fem", "--gamma", "0.4"], "numerics.fem.gamma"),
    (["--method", "fem", "--element", "spline", "--load", "nodal"], "numerics.fem.load"),
    (["--method", "global-modes", "--static-correction", "yes"], "numerics.global-modes.static_correction"),
    (["--method", "half-beams", "--modes", "0"], "numerics.half-beams.modes"),
    (["--method", "half-beams", "--dt", "abc"], "numerics.half-beams.dt"),
    (["--method", "steady-state", "--modes", "3"], "numerics.steady-state.modes: unknown setting"),
])
def test_bad_cli_settings_exit_2_naming_the_field(argv, needle, capsys):
    assert main(["run", "case_study_2", "--positions", "0"] + argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err


def test_unknown_method_under_numerics_is_refused_with_the_nearest_name(tmp_path, capsys):
    path = tmp_path / "typo.toml"
    path.write_text(_toml(JUMP) + "\n[numerics.global_modes]\nmodes = 300\n")
    for command in (["info", str(path)], ["run", str(path), "--method", "fem"]):
        assert main(command) == 2
        err = capsys.readouterr().err
        assert "numerics.global_modes: unknown method" in err and "did you mean 'global-modes'" in err
    with pytest.raises(CaseError, match="did you mean 'fem'"):
        methods.get("fen")


def test_a_string_for_a_boolean_in_a_case_file_is_refused(tmp_path, capsys):
    path = tmp_path / "yes.toml"
    path.write_text(_toml(JUMP) + '\n[numerics.global-modes]\nstatic_correction = "yes"\n')
    assert main(["info", str(path)]) == 2
    assert "numerics.global-modes.static_correction: must be true or false, got 'yes'" in capsys.readouterr().err


NO_LOAD = """[beam]
E = 210e9
I = 6110e-8
mu = 119.87
[[foundation]]
length = 50.0
k = 20e6
[[foundation]]
length = 50.0
k = 40e6
[supports]
left = "pinned"
right = "pinned"
"""


def test_a_case_without_a_load_serves_modes_info_and_spectra(tmp_path, capsys):
    from compare import spectrum
    path = tmp_path / "noload.toml"
    path.write_text(NO_LOAD)
    assert main(["info", str(path)]) == 0
    assert "load      none" in capsys.readouterr().out
    out = tmp_path / "m.json"
    assert main(["modes", str(path), "--count", "5", "--json", str(out)]) == 0
    omega = json.loads(out.read_text())["omega"]
    assert len(omega) == 5 and omega == sorted(omega)
    one = cases.from_dict({"beam": {"E": 210e9, "I": 6110e-8, "mu": 119.87},
                           "foundation": [{"length": 100.0, "k": 20e6}],
                           "supports": {"left": "pinned", "right": "pinned"}})
    e = spectrum.one(one, 2.0, ("hermite", "consistent", "consistent"))
    assert abs(e["relative_error"][0]) < 1e-6  # the lowest mode against eq. (10)
    assert main(["run", str(path), "--method", "fem"]) == 2
    assert "load: missing section" in capsys.readouterr().err


@pytest.mark.parametrize("argv", [
    ["--method", "fem", "--dt", "1"],
    ["--method", "fem", "--element-size", "50"],
    ["--method", "global-modes", "--modes", "2", "--points", "201"],
    ["--method", "half-beams", "--dt", "0.05", "--points", "201", "--modes", "60"],
])
def test_settings_that_cannot_resolve_the_problem_warn_on_stderr_and_in_the_json(argv, tmp_path, capsys):
    out = tmp_path / "run.json"
    assert main(["run", "case_study_2", "--v", "200", "--positions", "-1,8", "--json", str(out)] + argv) == 0
    err = capsys.readouterr().err
    data = json.loads(out.read_text())
    assert data["warnings"] and all(f"beamjump: warning: {w}" in err for w in data["warnings"])


def test_the_defaults_resolve_every_bundled_run_without_a_warning():
    """No false alarms: the shared checks pass the default numerics of every method."""
    from analytic import global_modes, half_beams
    from cases import resolution
    from fem import solve as fem_solve
    for name in cases.bundled_names():
        case = cases.load(name)
        if case.load is None:
            continue
        for run in methods.runs_for(case):
            longest = max(s.length for s in case.foundation)
            n = half_beams.default_modes(case, run.v)
            h = fem_solve.default_element_size(case)
            assert resolution.modes(case, run.v, global_modes.default_modes(case, run.v), case.length, "g") == ()
            assert resolution.modes(case, run.v, n, longest, "h") == ()
            assert resolution.time_step(case, run.v, half_beams.default_time_step(case, run.v, n), "h") == ()
            assert resolution.element_size(case, run.v, h, "f") == ()
            assert resolution.time_step(case, run.v, fem_solve.default_time_step(case, run.v, h), "f") == ()


def test_a_warning_fails_the_report_verdict(tmp_path):
    from helpers import two_segment_toml
    text = two_segment_toml("coarse", (40.0, 40.0), (20e6, 40e6), 150.0, 5e3, """
[[runs]]
v = 150.0
positions = [-5.0]
[numerics.fem]
element_size = 5.0
[numerics.half-beams]
modes = 80
""")
    path = tmp_path / "coarse.toml"
    path.write_text(text)
    assert main(["report", str(path), "--out", str(tmp_path / "rep")]) == 1
    m = json.loads((tmp_path / "rep" / "coarse" / "metrics.json").read_text())
    assert m["verdict"] == "fail" and "fem" in m["warnings"] and "elements of 5 m" in m["warnings"]["fem"][0]
    assert "cannot resolve the problem" in (tmp_path / "rep" / "coarse" / "report.md").read_text()


def test_notebook_call_equals_the_registry_run():
    case = cases.load("case_study_2")
    a = methods.solve(case, "global-modes", v=200.0, positions=[-1.0, 8.0], modes=300, points=401)
    b = methods.run(case, "global-modes", cases.Run(200.0, (-1.0, 8.0)), {"modes": 300, "points": 401})
    assert np.array_equal(a.w, b.w) and a.numerics == b.numerics


def test_the_guide_s_numerics_table_is_the_declarations():
    from pathlib import Path
    text = (Path(__file__).resolve().parents[1] / "docs" / "guide" / "numerics.md").read_text()
    table = text.split("<!-- methods:begin -->\n", 1)[1].split("\n<!-- methods:end -->", 1)[0]
    assert table == methods.markdown_table()


# -- what a study asks a preparation beyond runs: traces, envelopes at its points, defaults
# resolved at its fastest speed, one store for cases that differ only in their load ---------

def _train_of(case, offsets, P=100e3):
    from dataclasses import replace
    from cases.train import Axle
    return replace(case, load=replace(case.load, P=None, axles=tuple(Axle(o, P) for o in offsets)))


def test_a_trace_on_a_uniform_grid_equals_the_closed_form_snapshots_at_the_same_instants():
    # the trace's exact moving-force pass (no static correction) against the run's closed form
    # of eq. (8) at the positions the load has at those instants
    case, v = SHORT[False], 150.0
    gm = methods.get("global-modes")
    options = {"static_correction": False, "points": 41, "modes": 120}
    times = 0.004 * np.arange(101)
    positions = case.from_left(case.load_start + v * times)
    keep = (positions >= case.leading_axle_range()[0]) & (positions <= case.leading_axle_range()[1])
    ready = gm.prepare(case, options)
    run = ready.run(v, positions[keep])
    w = ready.trace(v, run.x, times)
    assert w.shape == (times.size, run.x.size)
    assert np.abs(w[keep] - run.w).max() <= 1e-10 * np.abs(run.w).max()
    # at scattered instants (the closed form itself) the same numbers
    pick = np.array([3, 17, 40, 41, 99])
    assert np.abs(ready.trace(v, run.x, times[pick]) - w[pick]).max() <= 1e-10 * np.abs(w).max()


def test_a_trace_with_the_static_correction_is_the_run_s_snapshot_to_rounding():
    # the same closed form; the points only pass through the change of origin and back
    case, v = SHORT[False], 150.0
    ready = methods.get("global-modes").prepare(case, {"points": 31})
    run = ready.run(v, (-10.0, 3.0))
    times = np.array([case.time_at(p, v) for p in (-10.0, 3.0)])
    assert np.abs(ready.trace(v, run.x, times) - run.w).max() <= 1e-13 * np.abs(run.w).max()


@pytest.mark.parametrize("times, needle", [([0.1, 0.05], "ascending"), ([-0.1, 0.2], "negative"),
                                           ([np.nan], "finite"), ([], "0 values")])
def test_a_trace_refuses_bad_times_naming_them(times, needle):
    ready = methods.get("global-modes").prepare(SHORT[False], {})
    with pytest.raises(CaseError, match=f"times: .*{needle}|times: must be finite.*{needle}"):
        ready.trace(150.0, [0.0], times)


def test_a_trace_refuses_points_off_the_beam_a_train_and_a_method_without_traces():
    ready = methods.get("global-modes").prepare(SHORT[False], {})
    with pytest.raises(CaseError, match="x: 500.0 m lies outside the beam"):
        ready.trace(150.0, [0.0, 500.0], [0.1])
    train = _train_of(SHORT[False], (0.0, 5.0))
    with pytest.raises(NotApplicable, match="one constant force"):
        methods.get("global-modes").prepare(train, {}).trace(150.0, [0.0], [0.1])
    with pytest.raises(NotApplicable, match="computes no traces"):
        methods.get("fem").prepare(SHORT[False], {}).trace(150.0, [0.0], [0.1])


def test_a_trace_too_large_for_the_memory_budget_is_refused_before_any_mode_is_found(monkeypatch):
    from cases import budget
    ready = methods.get("global-modes").prepare(SHORT[False], {"modes": 5000})
    monkeypatch.setenv(budget.BUDGET_ENV, "100M")
    with pytest.raises(CaseError, match="^times: 5000 modal coordinates at 10000 times"):
        ready.trace(150.0, [0.0], np.linspace(0.0, 0.5, 10000))
    assert ready._store == {}


def test_an_envelope_at_given_points_equals_the_envelope_on_the_grid_they_come_from():
    case, v = _train_of(SHORT[False], (0.0, 2.5, 17.5)), 150.0
    ready = methods.get("global-modes").prepare(case, {"points": 81, "modes": 150})
    whole = ready.envelope(v)
    pick = np.array([0, 7, 40, 41, 80])
    some = ready.envelope(v, x=whole.x[pick])
    # the grid's shapes are factored (analytic.uniform_grid), the five points' taken one by one:
    # equal to rounding of the peak; at the pinned ends w is that rounding, and so is its time
    peak = np.abs(whole.down).max()
    for field in ("down", "up"):
        assert np.allclose(getattr(some, field), getattr(whole, field)[pick], rtol=1e-12, atol=1e-12 * peak), field
    inside = np.abs(whole.down[pick]) > 1e-9 * peak
    for field in ("when_down", "when_up"):
        assert np.allclose(getattr(some, field)[inside], getattr(whole, field)[pick][inside], rtol=1e-12), field
    with pytest.raises(NotApplicable, match="own nodes only"):
        methods.get("fem").envelope(case, v, {"element_size": 0.5}, x=[0.0])


def test_defaults_resolved_at_a_faster_speed_are_that_speed_s_modes_and_the_same_numbers():
    case = cases.load("case_study_1")
    gm = methods.get("global-modes")
    fast = gm.solve(case, cases.Run(300.0, (0.0,)), {"points": 51})
    slow = gm.solve(case, cases.Run(150.0, (0.0,)), {"points": 51, "resolve_at": 300.0})
    given = gm.solve(case, cases.Run(150.0, (0.0,)), {"points": 51, "modes": fast.numerics["modes"]})
    assert slow.numerics["modes"] == fast.numerics["modes"] > gm.solve(
        case, cases.Run(150.0, (0.0,)), {"points": 51}).numerics["modes"]
    assert np.array_equal(slow.w, given.w)


def test_defaults_resolved_at_a_slower_speed_than_the_run_s_warn_and_record_it():
    # resolve_at runs at any speed, but below the run's it may keep too few modes: the run's
    # own resolution check (at its own speed) says so, on stderr and in the result
    case = cases.load("case_study_1")
    with pytest.warns(ResolutionWarning, match="modes are needed to resolve the deflection"):
        r = methods.get("global-modes").solve(case, cases.Run(500.0, (0.0,)), {"points": 51, "resolve_at": 40.0})
    assert any("modes are needed" in w for w in r.warnings)
    assert not methods.get("global-modes").solve(case, cases.Run(500.0, (0.0,)), {"points": 51}).warnings


def test_trains_that_differ_only_in_their_axles_share_one_store_and_its_numbers_are_a_fresh_call_s():
    # the registry's store is the case's structure's: the second train finds no modes and
    # reuses the first's unit solves at this speed, and its envelope is the one-call envelope's
    base, v = SHORT[False], 150.0
    options = {"points": 61, "static_correction": False, "period_samples": 8}
    first, second = _train_of(base, (0.0, 5.0, 12.5)), _train_of(base, (0.0, 5.0, 25.0), P=80e3)
    a = methods.prepare(first, "global-modes", options)
    b = methods.prepare(second, "global-modes", options)
    assert a is not b and a._store is b._store
    a.envelope(v)
    shared = b.envelope(v)
    fresh = methods.get("global-modes").envelope(second, v, options)
    assert np.allclose(shared.down, fresh.down, rtol=1e-12, atol=1e-12 * np.abs(fresh.down).max())
    assert np.allclose(shared.up, fresh.up, rtol=1e-12, atol=1e-12 * np.abs(fresh.down).max())


def test_an_envelope_too_large_is_refused_by_its_sizing_before_any_mode_is_found(monkeypatch):
    from cases import budget
    case = cases.load("design_bridge_approach")
    ready = methods.get("global-modes").prepare(case, {})
    monkeypatch.setenv(budget.BUDGET_ENV, "100K")
    with pytest.raises(CaseError, match="^modes: |^envelope: "):
        ready.size_envelope(100.0)
    assert ready._store == {}  # nothing was found or kept


def test_no_compare_module_but_the_registry_imports_analytic_or_fem():
    # studies, reports and the CLI ask the registry (issue 30): a method is reached through
    # its declarations, never by importing its module
    import ast
    from pathlib import Path
    root = Path(methods.__file__).parent
    for path in root.rglob("*.py"):
        if path == Path(methods.__file__):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            names = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) and node.level == 0 else []
            assert not any(n.split(".")[0] in ("analytic", "fem") for n in names), (path, names)


def test_the_fe_s_whole_spectrum_is_every_dof_and_its_lowest_are_the_shift_invert_s():
    # the dense generalised solve (count None) against the sparse shift-invert of the same
    # system: two eigen-solvers, one answer
    case = cases.load("spectrum_uic60")  # 100 m: 250 elements, 500 free dofs (over 400: sparse)
    ready = methods.get("fem").prepare(case, {"element_size": 0.4})
    whole, lowest = ready.modes(None), ready.modes(40)
    assert whole.omega.size == whole.dofs == 500 and np.all(np.diff(whole.omega) >= 0)
    assert np.allclose(lowest.omega, whole.omega[:40], rtol=1e-9, atol=0.0)
    assert whole.element_sizes.size == 250 and whole.element_sizes.max() <= 0.4 + 1e-12


@pytest.mark.parametrize("count, needle", [(0, "positive integer"), (2.5, "positive integer"),
                                           (None, "infinitely many")])
def test_a_bad_count_of_modes_is_refused_naming_it(count, needle):
    with pytest.raises(CaseError, match=f"count: .*{needle}"):
        methods.prepare(SHORT[False], "global-modes").modes(count)
