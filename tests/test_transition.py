"""Graded transitions: k varying along a segment (k_end), the [transition] table, the
staircase of the global modes against the FE's exact integration, and the design study."""
import json
import math
import warnings
from dataclasses import replace

import numpy as np
import pytest

import cases
from analytic import staircase, steady_state
from cases import CaseError, NotApplicable, Run, Segment
from compare import methods
from compare.cli import main
from compare.design import compute, run_design
from fem import static as fem_static
from helpers import UIC60x2, case_dict, to_toml

MU = 119.87
C = 2 * 0.05 * math.sqrt(20e6 * MU)  # 5 % of critical on the soft side
RUN = Run(100.0, (-5.0, 2.0, 6.0, 12.0))


def graded_dict(length=8.0, shape="linear", k_end=40e6, before=60.0, after=60.0, damping=None, **load):
    """60 m at 20 MN/m^2, a graded zone to k_end, 60 m of k_end (pinned, 166.8 kN)."""
    d = case_dict([(before, 20e6), (after, k_end)], damping=damping)
    if length > 0:
        d["foundation"].insert(1, {"length": length, "k": 20e6, "k_end": k_end, "shape": shape})
    d["load"].update(load)
    return d


def graded(**kw):
    return cases.from_dict(graded_dict(**kw))


def peak_difference(a, b):
    return float(np.abs(a.w - b.w).max() / np.abs(b.w).max())


# -- vocabulary ------------------------------------------------------------------------------
def test_a_segment_grades_k_linearly_or_along_a_half_cosine():
    s = np.linspace(0.0, 8.0, 9)
    lin = Segment(8.0, 20e6, k_end=40e6).k_at(s)
    cos = Segment(8.0, 20e6, k_end=40e6, shape="cosine").k_at(s)
    assert np.allclose(lin, 20e6 + 20e6 * s / 8.0, rtol=1e-15)
    assert np.allclose(cos, 20e6 + 20e6 * (1 - np.cos(np.pi * s / 8.0)) / 2, rtol=1e-15)
    case = graded()
    assert case.k_at(case.to_left(np.array([-1.0, 0.0, 4.0, 8.0, 9.0]))).tolist() == [20e6, 20e6, 30e6, 40e6, 40e6]
    assert case.k_max == 40e6 and case.k_min == 20e6 and case.graded and not case.homogeneous


def test_the_transition_table_writes_uniform_graded_and_stepped_zones():
    base = {"k_from": 20e6, "k_to": 40e6, "before": 60.0, "beam_length": 140.0}
    d = case_dict([(1.0, 1.0)])
    del d["foundation"]
    for table, expect in (({"length": 0.0}, [(60.0, 20e6, None), (80.0, 40e6, None)]),
                          ({"length": 20.0, "shape": "cosine"},
                           [(60.0, 20e6, None), (20.0, 20e6, 40e6), (60.0, 40e6, None)]),
                          ({"length": 15.0, "shape": "steps", "steps": 3},
                           [(60.0, 20e6, None), (5.0, 25e6, None), (5.0, 30e6, None), (5.0, 35e6, None),
                            (65.0, 40e6, None)])):
        case = cases.from_dict({**d, "transition": {**base, **table}})
        assert [(s.length, s.k, s.k_end) for s in case.foundation] == expect
        assert case.origin == 60.0 and case.length == 140.0


@pytest.mark.parametrize("change, needle", [
    ({"foundation": [{"length": 10.0, "k": 1e6, "k_end": 0.0}]}, "foundation[0].k_end: must be positive"),
    ({"foundation": [{"length": 10.0, "k": 1e6, "k_end": -5.0}]}, "foundation[0].k_end: must be positive"),
    ({"foundation": [{"length": 10.0, "k": 1e6, "k_end": 2e6, "shape": "cubic"}]},
     "foundation[0].shape: must be one of linear, cosine, got 'cubic'"),
    ({"foundation": [{"length": 10.0, "k": 1e6, "shape": "cosine"}]}, "foundation[0].shape: grades k towards k_end"),
    ({"transition": {"k_from": 1e6, "k_to": 2e6, "length": 50.0, "before": 60.0, "beam_length": 100.0}},
     "transition.length: a 50 m zone after 60 m leaves no uniform k_to part on a 100 m beam"),
    ({"transition": {"k_from": 1e6, "k_to": 2e6, "length": 5.0, "before": 60.0, "beam_length": 100.0,
                     "shape": "wedge"}}, "transition.shape: must be one of linear, cosine, steps, got 'wedge'"),
    ({"transition": {"k_from": 1e6, "k_to": 2e6, "length": 5.0, "before": 60.0, "beam_length": 100.0,
                     "shape": "steps"}}, "transition.steps: a stepped zone needs an integer >= 1, got 0"),
    ({"transition": {"k_from": 1e6, "k_to": 2e6, "length": 5.0, "before": 60.0, "beam_length": 100.0,
                     "steps": 2}}, "transition.steps: applies to shape 'steps'"),
    ({"transition": {"k_from": -1e6, "k_to": 2e6, "length": 5.0, "before": 60.0, "beam_length": 100.0}},
     "transition.k_from: must be positive, got -1000000.0"),
    ({"transition": {"k_from": 1e6, "k_to": 2e6, "length": -5.0, "before": 60.0, "beam_length": 100.0}},
     "transition.length: must be >= 0.0, got -5.0"),
    ({"transition": {"k_from": 1e6, "k_to": 2e6, "length": 5.0, "before": 60.0, "beam_length": 100.0,
                     "lenght": 3.0}}, "transition.lenght: unknown key"),
])
def test_bad_gradings_are_refused_by_name(change, needle):
    d = case_dict([(1.0, 1.0)])
    del d["foundation"]
    d.update(change)
    with pytest.raises(CaseError, match=None) as err:
        cases.from_dict(d)
    assert needle in str(err.value)


def test_a_transition_beside_foundation_segments_is_refused():
    d = case_dict([(100.0, 1e6)])
    d["transition"] = {"k_from": 1e6, "k_to": 2e6, "length": 5.0, "before": 60.0, "beam_length": 100.0}
    with pytest.raises(CaseError, match="give either .* got both"):
        cases.from_dict(d)


# -- methods that cannot represent a grading say so -------------------------------------------
@pytest.mark.parametrize("name, needle", [("half-beams", "needs exactly two segments"),
                                          ("infinite", "needs exactly two segments"),
                                          ("homogeneous", "cannot represent a graded segment")])
def test_methods_without_a_graded_representation_refuse(name, needle):
    with pytest.raises(NotApplicable, match=needle):
        methods.run(graded(), name, RUN)
    two = cases.from_dict(case_dict([(60.0, 20e6), (60.0, 40e6)]))
    two = replace(two, foundation=(Segment(60.0, 20e6, k_end=30e6), Segment(60.0, 40e6)))
    if name != "homogeneous":
        with pytest.raises(NotApplicable, match="cannot represent a graded segment"):
            methods.run(two, name, RUN)


def test_a_steady_entry_in_a_graded_segment_is_refused():
    with pytest.raises(CaseError, match="load.start: a steady entry needs a uniform segment"):
        graded(start=3.0, entry="steady", damping={"c": C})


def test_the_steady_state_takes_the_stiffness_under_the_load():
    case = graded(damping={"c": C})
    res = methods.run(case, "steady-state", Run(100.0, (4.0,)), {"points": 201})
    x_load = case.to_left(4.0)
    expect = steady_state.deflection(case.beam, 30e6, 100.0, C, case.load.P, case.to_left(res.x) - x_load)
    assert np.abs(res.w[0] - expect).max() <= 1e-12 * np.abs(expect).max()


# -- exactness and limits ------------------------------------------------------------------
@pytest.mark.parametrize("name", ["global-modes", "fem"])
def test_a_graded_segment_with_k_end_equal_to_k_is_the_uniform_segment_exactly(name):
    d = case_dict([(60.0, 20e6), (8.0, 30e6), (60.0, 40e6)])
    uniform = cases.from_dict(d)
    d["foundation"][1]["k_end"] = 30e6
    same = cases.from_dict(d)
    assert not same.graded
    opts = {"modes": 200} if name == "global-modes" else {"estimate": False}
    a, b = methods.run(uniform, name, RUN, opts), methods.run(same, name, RUN, opts)
    assert np.array_equal(a.w, b.w)


@pytest.mark.parametrize("name, opts", [("global-modes", {"modes": 300}),
                                        ("fem", {"element_size": 0.25, "estimate": False})])
def test_a_graded_zone_shrinking_to_nothing_converges_to_the_sudden_jump(name, opts):
    sudden = methods.run(graded(length=0.0), name, RUN, opts)
    diffs = []
    for length in (2.0, 1.0, 0.5):
        # the zone is centred on the jump's position, so that only its length changes
        zone = graded(length=length, before=60.0 - length / 2, after=60.0 - length / 2)
        res = methods.run(zone, name, Run(RUN.v, tuple(p + length / 2 for p in RUN.positions)), opts)
        diffs.append(peak_difference(res, sudden))
    assert diffs[0] < 2e-2 and diffs[2] < 2e-3
    assert diffs[0] > diffs[1] > diffs[2]  # the zone's own effect, O(length^2): shrinks faster than length
    assert diffs[1] / diffs[2] > 2.5


def test_the_staircase_converges_to_the_fems_linearly_varying_k_at_second_order_or_faster():
    """The same FE mesh (h = 0.25 divides every sub-segment) on the staircase and on the
    exactly integrated grading: only the foundation differs, so the difference is the
    staircase's own error. At least second order in the count (the midpoint's first moment
    vanishes; end-point values would give first order). Measured: 1.4e-2, 1.4e-3, 3.0e-5,
    9.8e-7 of the peak at 4, 8, 16, 32 steps (rates 3.4, 5.5, 5.0: steps longer than the
    static decay length 1.06 m are still pre-asymptotic)."""
    case = graded(length=16.0, before=60.0, after=64.0)
    x_load = case.to_left(8.0)  # mid-zone, where the grading is steepest under the load
    _, exact = fem_static.solve(case, x_load, 0.25)
    errors = []
    for steps in (4, 8, 16, 32):
        x, w = fem_static.solve(staircase.staircase(case, steps), x_load, 0.25)
        assert x.size == exact.size
        errors.append(np.abs(w - exact).max() / np.abs(exact).max())
    rates = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all(rates > 1.8) and errors[-1] < 1e-5, (errors, rates)


@pytest.mark.parametrize("v", [138.889])
def test_global_modes_and_fem_agree_on_a_linear_wedge(v):
    case = graded(length=20.0, damping={"c": C})
    run = Run(v, (-3.0, 5.0, 10.0, 19.0, 30.0))
    gm = methods.run(case, "global-modes", run)
    fe = methods.run(case, "fem", run, {"dt": 1.2e-5, "estimate": False})
    assert gm.numerics["staircase"] >= staircase.MIN_STEPS and gm.numerics["richardson"]
    fw = np.array([np.interp(gm.x, fe.x, w) for w in fe.w])
    assert np.abs(fw - gm.w).max() <= 1e-2 * np.abs(gm.w).max()


def test_the_global_modes_estimate_covers_the_staircase_against_a_finer_one():
    case = graded(length=8.0, damping={"c": C})
    opts = {"modes": 400}
    default = methods.run(case, "global-modes", RUN, opts)
    finest = methods.run(case, "global-modes", RUN, {**opts, "staircase": 4 * default.numerics["staircase"]})
    true = peak_difference(default, finest)
    assert true <= default.convergence


def test_a_graded_transition_crossed_the_other_way_is_the_mirror_image():
    d = graded_dict(length=10.0, shape="cosine", damping={"c": C})
    right = cases.from_dict(d)
    m = case_dict([(60.0, 40e6), (60.0, 20e6)], damping={"c": C})
    m["foundation"].insert(1, {"length": 10.0, "k": 40e6, "k_end": 20e6, "shape": "cosine"})
    m["load"]["direction"] = "left"
    mirror = cases.from_dict(m)
    # the cosine ramp read backwards is the cosine ramp from k_end to k: the same k(x) mirrored
    x = np.linspace(0.0, right.length, 301)
    assert np.allclose(right.k_at(x)[1:-1], mirror.k_at(right.length - x)[1:-1], rtol=1e-12)
    # the mirror holds for any discretisation that is itself mirrored: a coarse mesh, and a
    # staircase of 8 without Richardson's second (the defaults took 23 s of the suite)
    options = {"fem": {"estimate": False, "element_size": 0.5},
               "global-modes": {"staircase": 8, "richardson": False}}
    for name in ("global-modes", "fem"):
        a = methods.run(right, name, Run(100.0, (2.0, 7.0)), options[name])
        # positions mirror about the zone's centre: p -> 10 - p measured from the first change
        b = methods.run(mirror, name, Run(100.0, (8.0, 3.0)), options[name])
        wa = np.array([np.interp(x, right.to_left(a.x), w) for w in a.w])
        wb = np.array([np.interp(right.length - x, mirror.to_left(b.x), w) for w in b.w])
        assert np.abs(wa - wb).max() <= 1e-9 * np.abs(wa).max(), name


def test_the_steady_train_extremes_superpose_hetenyis_static_bowls():
    beam = cases.Beam(**UIC60x2)
    k, offsets, P = 20e6, (0.0, 2.5), (100e3, 60e3)
    beta = (k / (4 * beam.EI)) ** 0.25
    xi = np.linspace(-30, 30, 600001)

    def bowl(r):
        return beta / (2 * k) * np.exp(-beta * np.abs(r)) * (np.cos(beta * np.abs(r)) + np.sin(beta * np.abs(r)))
    w = sum(p * bowl(xi + o) for o, p in zip(offsets, P))
    down, up = steady_state.train_extremes(beam, k, 0.0, 0.0, [cases.Axle(o, p) for o, p in zip(offsets, P)])
    assert down == pytest.approx(w.max(), rel=1e-7) and up == pytest.approx(-w.min(), rel=1e-5)


# -- the design study ------------------------------------------------------------------------
def design_file(tmp_path, length=10.0):
    d = graded_dict(damping={"c": C})
    del d["foundation"]
    d["transition"] = {"k_from": 20e6, "k_to": 40e6, "length": length, "before": 60.0, "beam_length": 150.0}
    d["name"] = "tiny_design"
    path = tmp_path / "tiny_design.toml"
    path.write_text(to_toml(d))
    return path


def test_the_design_amplification_is_the_envelope_over_the_local_steady_state(tmp_path):
    """Against an independent path: the global-modes method's own envelope (its default
    staircase of 8 a wavelength, the quasi-static correction, 24 samples a period) and the
    steady state's closed-form extremes at each point's k."""
    path = design_file(tmp_path)
    v = 100.0
    [sudden, zone] = run_design(str(path), [0.0, 10.0], ["linear"], [v], out=tmp_path / "out", workers=1)
    case = compute.graded_case(cases.load(str(path)), 10.0, "linear")
    env = methods.envelope(case, "global-modes", v, {"points": 1501})
    near = (env.x >= -10.0) & (env.x <= 20.0)
    k = case.k_at(case.to_left(env.x[near]))
    ss = np.array([steady_state.extremes(case.beam, float(kk), v, C, case.load.P)[0] for kk in k])
    row = zone["rows"][0]
    assert row["down"] == pytest.approx(env.down[near].max(), rel=2e-3)
    assert row["amplification_down"] == pytest.approx((env.down[near] / ss).max(), rel=3e-3)
    assert sudden["shape"] == "sudden" and zone["segments"][0] > len(case.foundation)


def test_the_design_study_resumes_and_recomputes_what_other_speeds_made(tmp_path):
    path = design_file(tmp_path)
    out = tmp_path / "out"
    first = run_design(str(path), [0.0, 5.0], ["steps2"], [90.0], out=out, workers=1)
    log = out / "tiny_design" / "design.jsonl"
    lines = log.read_text().splitlines()
    again = run_design(str(path), [0.0, 5.0], ["steps2"], [90.0], out=out, workers=1)
    assert again == first and log.read_text().splitlines() == lines  # nothing recomputed
    other = run_design(str(path), [0.0, 5.0], ["steps2"], [95.0], out=out, workers=1)
    assert [r["rows"][0]["v"] for r in other] == [95.0, 95.0]
    assert len(log.read_text().splitlines()) == 4


def test_a_design_with_more_lengths_or_another_target_keeps_its_gradings_and_equals_a_fresh_one(tmp_path):
    # a row depends on the speeds and the margin only (Design.rows_depend_on): a longer list of
    # lengths computes just the new one, another target none, and the results are a fresh run's
    path = design_file(tmp_path)
    out, fresh = tmp_path / "out", tmp_path / "fresh"
    run_design(str(path), [0.0, 5.0], ["linear"], [90.0], out=out, workers=1)
    log = out / "tiny_design" / "design.jsonl"
    more = run_design(str(path), [0.0, 5.0, 10.0], ["linear"], [90.0], out=out, workers=1, target=0.05)
    assert len(log.read_text().splitlines()) == 3
    assert more == run_design(str(path), [0.0, 5.0, 10.0], ["linear"], [90.0], out=fresh, workers=1, target=0.05)
    found = json.loads((out / "tiny_design" / "findings.json").read_text())
    assert found["target"] == 0.05 and [c[0] for c in found["amplification"]["linear@90:down"]] == [0.0, 5.0, 10.0]
    fewer = run_design(str(path), [0.0, 10.0], ["linear"], [90.0], out=out, workers=1)
    assert [r["length"] for r in fewer] == [0.0, 10.0] and len(log.read_text().splitlines()) == 3


def test_the_design_command_writes_lengths_csv_and_figures(tmp_path, capsys):
    path = design_file(tmp_path)
    out = tmp_path / "out"
    assert main(["design", str(path), "--lengths", "0,5,10", "--shapes", "linear,steps2", "--v", "90",
                 "--workers", "1", "--out", str(out)]) == 0
    folder = out / "tiny_design"
    found = json.loads((folder / "findings.json").read_text())
    for name in ("design.csv", "design.png", "design_report.md"):
        assert (folder / name).is_file()
    curve = found["amplification"]["linear@90:down"]
    assert [c[0] for c in curve] == [0.0, 5.0, 10.0]
    need = found["needed_length"]["linear@90:down"]
    # the definition, against the CSV's own rows: every studied length from the needed one on
    # meets the target, and the studied length just below it does not
    table = {(float(r[0]), r[1]): float(r[5]) for r in
             (line.split(",") for line in (folder / "design.csv").read_text().splitlines()[1:])}
    amp = {length: table[(length, "sudden" if length == 0 else "linear")] for length in (0.0, 5.0, 10.0)}
    assert need is not None and all(a <= 1.1 for length, a in amp.items() if length >= need)
    assert all(a > 1.1 for length, a in amp.items() if length < need) and min(amp) < need <= max(amp)
    rows = (folder / "design.csv").read_text().splitlines()
    assert len(rows) == 1 + 5  # header, the sudden jump once, two lengths x two shapes
    assert "| linear | 90.0 | 324 |" in capsys.readouterr().out


@pytest.mark.parametrize("argv, needle", [
    (["--shapes", "wedge"], "shapes: unknown shape 'wedge'"),
    (["--shapes", ","], "shapes: give at least one shape"),
    (["--lengths", ","], "lengths: give at least one zone length"),
    (["--lengths", "nan"], "transition.length: must be >= 0, got nan"),
    (["--lengths", "0,-5"], "lengths: a zone length must be >= 0, got -5"),
    (["--lengths", "0,100"], "transition.length: a 100 m zone after 60 m leaves no uniform k_to part"),
    (["--v", "-90"], "v: must be a finite positive speed (m/s), got -90.0"),
    (["--v", "90,inf"], "v[1]: must be a finite positive speed (m/s), got inf"),
    (["--speeds", "100,50,3"], "speeds: must be MIN,MAX,COUNT"),
    (["--speeds", "50,inf,3"], "speeds: must be MIN,MAX,COUNT, finite, with 0 < MIN < MAX and an integer COUNT >= 2, "
                               "got 50,inf,3"),
    (["--target", "-0.1"], "target: must be a finite positive fraction"),
    (["--target", "inf"], "target: must be a finite positive fraction (0.1 = within 10 %), got inf"),
    (["--margin", "0"], "margin: must be a finite positive distance"),
    (["--margin", "inf"], "margin: must be a finite positive distance (m either side of the zone), got inf"),
    (["--workers", "0"], "workers: must be >= 1"),
    # sized before anything is computed: 1e6 m/s needs 1.3 million modes
    (["--v", "1e6"], "envelope: "),
    (["--speeds", "50,100,1e9"], "speeds: 1e+09 speeds need about"),
])
def test_bad_design_options_exit_2_with_one_line(tmp_path, capsys, argv, needle):
    path = design_file(tmp_path)
    argv = ["design", str(path), "--v", "90"] + argv if "--v" not in argv and "--speeds" not in argv \
        else ["design", str(path)] + argv
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no numpy warning before the refusal
        assert main(argv + ["--out", str(tmp_path / "out"), "--workers", "1"] * ("--workers" not in argv)) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]
    assert not (tmp_path / "out").exists()  # refused before any work: nothing written, not even the log


def test_a_design_with_damping_the_steady_state_cannot_carry_is_refused(tmp_path, capsys):
    d = graded_dict(damping={"log_decrement": 0.1})
    del d["foundation"]
    d["transition"] = {"k_from": 20e6, "k_to": 40e6, "length": 10.0, "before": 60.0, "beam_length": 150.0}
    path = tmp_path / "modal_damping.toml"
    path.write_text(to_toml(d))
    assert main(["design", str(path), "--v", "90", "--out", str(tmp_path / "out")]) == 2
    assert "damping: the design study's steady-state reference needs damping none or c" in capsys.readouterr().err


def test_a_design_on_a_case_without_a_transition_is_refused(capsys):
    assert main(["design", "case_study_2", "--v", "90"]) == 2
    assert "has no [transition] table" in capsys.readouterr().err


def test_modes_of_a_graded_beam_lie_between_those_of_its_softest_and_stiffest_uniform_twins(tmp_path):
    """k enters the Rayleigh quotient monotonically: k_from <= k(x) <= k_to everywhere bounds
    every natural frequency by the uniform beams' on k_from and k_to (closed form, pinned)."""
    path = design_file(tmp_path)
    out = tmp_path / "modes.json"
    assert main(["modes", str(path), "--count", "40", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    omega = np.array(data["omega"])
    EI, L, n = 210e9 * 6110e-8, 150.0, np.arange(1, 41)
    bending = EI * (n * np.pi / L) ** 4
    low, high = np.sqrt((bending + 20e6) / MU), np.sqrt((bending + 40e6) / MU)
    assert data["staircase"] >= staircase.MIN_STEPS
    assert np.all(omega >= low * (1 - 1e-12)) and np.all(omega <= high * (1 + 1e-12))


def test_a_staircase_coarser_than_a_quarter_wavelength_warns_and_is_recorded():
    case = graded(length=20.0, damping={"c": C})
    with pytest.warns(cases.ResolutionWarning, match="staircase of 2 sub-segments over the 20 m graded segment"):
        res = methods.run(case, "global-modes", Run(100.0, (5.0,)), {"staircase": 2, "modes": 200})
    assert any("staircase of 2" in w for w in res.warnings)
    assert np.isfinite(res.convergence) and np.all(np.isfinite(res.w))  # no quarter level at 2 steps
    fine = methods.run(case, "global-modes", Run(100.0, (5.0,)), {"modes": 200})
    assert not fine.warnings


def test_a_trains_design_amplification_is_its_envelope_over_its_steady_state(tmp_path):
    """A two-axle train: the study's maximum against the method's envelope, and its steady
    state against the two single-axle steady fields superposed in the test."""
    d = graded_dict(damping={"c": C})
    del d["foundation"]
    d["transition"] = {"k_from": 20e6, "k_to": 40e6, "length": 10.0, "before": 60.0, "beam_length": 150.0}
    d["load"] = {"v": 100.0, "axles": [{"offset": 0.0, "P": 100e3}, {"offset": 2.5, "P": 100e3}]}
    d["name"] = "tiny_train_design"
    path = tmp_path / "tiny_train_design.toml"
    path.write_text(to_toml(d))
    [zone] = run_design(str(path), [10.0], ["linear"], [100.0], out=tmp_path / "out", workers=1)
    case = compute.graded_case(cases.load(str(path)), 10.0, "linear")
    env = methods.envelope(case, "global-modes", 100.0, {"points": 1501})
    near = (env.x >= -10.0) & (env.x <= 20.0)
    xi = np.linspace(-40.0, 40.0, 160001)
    k = case.k_at(case.to_left(env.x[near]))
    ss = []
    for kk in k[::25]:
        w = sum(steady_state.deflection(case.beam, float(kk), 100.0, C, 100e3, xi + off) for off in (0.0, 2.5))
        ss.append(w.max())
    assert zone["rows"][0]["down"] == pytest.approx(env.down[near].max(), rel=2e-3)
    assert zone["rows"][0]["amplification_down"] >= (env.down[near][::25] / np.array(ss)).max() * (1 - 3e-3)
