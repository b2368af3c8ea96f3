"""Trains: axle sets through every method, by superposition (the analytic methods) and in one
march (the FE), the HSLM-A geometry from the standard's parameters, and passage envelopes."""
import json
import math

import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st

import cases
from cases import CaseError, NotApplicable, train
from compare import methods
from compare.cli import main
from helpers import bare_span_train, case_dict, to_toml

MU = 119.87
C = 2 * 0.1 * math.sqrt(20e6 * MU)  # 10 % of critical on the soft side
SEGMENTS = [(60.0, 20e6), (60.0, 40e6)]
SHORT = [{"offset": 0.0, "P": 100e3}, {"offset": 3.0, "P": 80e3}, {"offset": 17.5, "P": 120e3}]


def train_case(axles=SHORT, segments=SEGMENTS, damping=None, **load):
    d = case_dict(segments, damping=damping)
    d["load"] = {"v": 120.0, "axles": axles, **load}
    return cases.from_dict(d)


def single(case, P):
    """The same case with one force P."""
    from dataclasses import replace
    return replace(case, load=replace(case.load, P=P, axles=(), train=""))


# -- the standard's geometry ------------------------------------------------------------
# The last axle of HSLM-A1 .. A10 by EN 1991-2 Annex E, as CALDINTAV's trains/a01.def ..
# a10.def and R. Karoumi's HSLMA.m (prEN 1991-2:2002) both list it: 37.525 m + (N + 2) D.
HSLM_LAST_AXLE = {"HSLM-A1": 397.525, "HSLM-A2": 398.525, "HSLM-A3": 397.525, "HSLM-A4": 394.525,
                  "HSLM-A5": 389.525, "HSLM-A6": 382.525, "HSLM-A7": 397.525, "HSLM-A8": 387.525,
                  "HSLM-A9": 375.525, "HSLM-A10": 388.525}


@pytest.mark.parametrize("name", list(train.HSLM_A))
def test_hslm_a_trains_follow_the_standards_geometry(name):
    N, D, d, P = (train.HSLM_A[name].coaches, train.HSLM_A[name].coach_length,
                  train.HSLM_A[name].bogie_spacing, train.HSLM_A[name].P)
    x = np.array([a.offset for a in train.train(name)])
    # the axle gaps from the standard's figure, front to back: the power car (3, 11, 3 m), 3.525 m
    # to the end coach's bogie (d), from its second axle to the first Jacobs bogie, whose centre
    # lies D beyond the coupling point 18.7625 m, then N + 1 Jacobs bogies every D; the rear
    # mirrors the front
    to_jacobs = (18.7625 + D - d / 2) - (20.525 + d)
    front = [3.0, 11.0, 3.0, 3.525, d, to_jacobs]
    gaps = front + [d, D - d] * N + [d] + front[::-1]
    expected = np.concatenate([[0.0], np.cumsum(gaps)])
    assert x.size == 2 * N + 14
    np.testing.assert_allclose(x, expected, rtol=0, atol=1e-9)
    assert x[-1] == pytest.approx(HSLM_LAST_AXLE[name], abs=1e-9)
    assert np.allclose(x[-1] - x[::-1], x)  # the trailing half mirrors the leading half
    assert all(a.P == P for a in train.train(name))


def test_hslm_a1_is_the_axle_list_of_the_outside_codes():
    """Every axle of A1 as CALDINTAV's trains/a01.def lists it (the first nine, the last six)."""
    x = [a.offset for a in train.train("HSLM-A1")]
    assert x[:9] == pytest.approx([0.0, 3.0, 14.0, 17.0, 20.525, 22.525, 35.7625, 37.7625, 53.7625])
    assert x[-6:] == pytest.approx([375.0, 377.0, 380.525, 383.525, 394.525, 397.525])


def test_the_conventional_train_has_separate_four_axle_bogied_vehicles():
    x = np.array([a.offset for a in train.train("loco-hauled-10")])
    assert x.size == 4 * 11
    loco, coach = train.LOCO_HAULED
    assert np.allclose(np.diff(x[:4]), [loco.wheelbase, loco.bogie_centres - loco.wheelbase, loco.wheelbase])
    assert np.allclose(np.diff(x[4:8]), [coach.wheelbase, coach.bogie_centres - coach.wheelbase,
                                         coach.wheelbase])
    # buffer to buffer: the coaches' first axles are one coach length apart
    assert np.allclose(np.diff(x[4::4]), coach.length)


# -- vocabulary -----------------------------------------------------------------------------
@pytest.mark.parametrize("load, needle", [
    ({"P": 1e5, "axles": SHORT}, "give exactly one of P (one force), axles or train, got P and axles"),
    ({"P": 1e5, "train": "HSLM-A1"}, "got P and train"),
    ({"axles": [{"offset": 0.0, "P": 1e5}, {"offset": -2.0, "P": 1e5}]}, "load.axles[1].offset"),
    ({"axles": [{"offset": 0.0, "P": math.inf}]}, "load.axles[0].P: must be finite"),
    ({"axles": [{"offset": 1.0, "P": 1e5}]}, "the leading axle must have offset 0"),
    ({"axles": []}, "load.axles: must list at least one axle"),
    # one rule with vehicle.offsets: out of order or repeated offsets are refused, not sorted
    ({"axles": [{"offset": 0.0, "P": 1e5}, {"offset": 17.5, "P": 1e5}, {"offset": 3.0, "P": 1e5}]},
     "load.axles[2].offset: 3.0 m after 17.5 m (offsets must be strictly ascending"),
    ({"axles": [{"offset": 0.0, "P": 1e5}, {"offset": 3.0, "P": 1e5}, {"offset": 3.0, "P": 1e5}]},
     "load.axles[2].offset: two axles at 3.0 m"),
    ({"axles": [{"offset": 0.0}]}, "load.axles[0].P: missing"),
    ({"axles": [{"offset": 0.0, "P": 1e5, "mass": 3}]}, "load.axles[0].mass: unknown key"),
    ({"train": "ICE4"}, "load.train: unknown train 'ICE4' (bundled: HSLM-A1, HSLM-A2"),
    ({"train": 3}, "load.train: must be a string, got 3"),
    ({"axles": [{"offset": math.nan, "P": 1e5}]}, "load.axles[0].offset: must be finite"),
    ({"train": "HSLM-A1", "entry": "steady", "start": -50.0}, "a train enters from rest"),
])
def test_bad_trains_are_refused_by_name(load, needle):
    d = case_dict(SEGMENTS)
    d["load"] = {"v": 120.0, **load}
    with pytest.raises(CaseError) as err:
        cases.from_dict(d)
    assert needle in str(err.value)


def test_info_lists_the_axles_and_the_train_length(tmp_path, capsys):
    path = tmp_path / "t.toml"
    d = case_dict([(100.0, 20e6)])
    d["load"] = {"train": "HSLM-A3", "v": 83.3}
    path.write_text(to_toml(d))
    assert main(["info", str(path), "--json", str(tmp_path / "i.json")]) == 0
    info = json.loads((tmp_path / "i.json").read_text())["load"]
    x = [a.offset for a in train.train("HSLM-A3")]
    assert [a["offset"] for a in info["axles"]] == x and info["train_length"] == x[-1]
    assert info["train"] == "HSLM-A3"
    assert f"train HSLM-A3: {len(x)} axles, {x[-1]:g} m" in capsys.readouterr().out


def test_a_train_at_rest_is_refused():
    with pytest.raises(CaseError, match="a train needs a positive speed"):
        methods.solve(train_case(), "steady-state", v=0.0, positions=[0.0])


# -- superposition ---------------------------------------------------------------------------
ALL = ["global-modes", "half-beams", "fem", "steady-state", "infinite"]
OPTS = {"fem": {"estimate": False}}
POSITIONS = [-10.0, 1.0, 25.0]


def _damped(method):
    """The infinite beam needs damping for a steady state; the others run undamped too."""
    return {"c": C} if method in ("infinite", "steady-state") else None


@pytest.mark.parametrize("method", ALL)
def test_a_train_of_one_axle_is_the_single_load_run(method):
    tc = train_case([{"offset": 0.0, "P": 150e3}], damping=_damped(method))
    a = methods.solve(tc, method, positions=POSITIONS, **OPTS.get(method, {}))
    b = methods.solve(single(tc, 150e3), method, positions=POSITIONS, **OPTS.get(method, {}))
    assert np.abs(a.w - b.w).max() <= 1e-13 * np.abs(b.w).max()


@pytest.mark.parametrize("method", ALL)
def test_any_train_is_the_sum_of_its_axles_delayed(method):
    """Each axle alone (the others' P = 0 would still be a train: use single runs) at the
    position the leading axle's offset puts it, or not at all before it has entered."""
    tc = train_case(damping=_damped(method))
    a = methods.solve(tc, method, positions=POSITIONS, **OPTS.get(method, {}))
    total = np.zeros_like(a.w)
    start = tc.from_left(tc.load_start)
    for ax in tc.load.axles:
        behind = np.array(POSITIONS) - ax.offset
        rows = np.flatnonzero(behind >= start) if method not in ("infinite", "steady-state") \
            else np.arange(len(POSITIONS))
        if rows.size:
            one = methods.solve(single(tc, ax.P), method, positions=list(behind[rows]),
                                **OPTS.get(method, {}))
            total[rows] += one.w
    # the FE marches all axles at once on its own time grid: equal to its step error only
    tol = 1e-5 if method == "fem" else 1e-11
    assert np.abs(a.w - total).max() <= tol * np.abs(total).max()


@pytest.mark.parametrize("static", [True, False])
def test_a_long_train_of_equal_spacing_sums_its_axles_as_the_unit_snapshots_do(static):
    """Global modes sum a train's axles inside the series (equally spaced ones on the exact
    pass's grid, analytic.envelope.train_snapshots); the base class's superposition of unit
    snapshots, time by time in closed form, is the independent sum."""
    from cases.method import superpose
    axles = [{"offset": 0.05 * i, "P": 1e3 * (1 + (i % 3))} for i in range(600)]  # 600 own times: a grid
    tc = train_case(axles, damping={"c": C})
    gm = methods.get("global-modes")
    opts = gm.check_options({"points": 241, "static_correction": static})
    run = cases.Run(120.0, (-20.0, 10.0, 45.0))
    times = np.array([tc.time_at(p, run.v) for p in run.positions])
    ready = gm.prepare(tc, opts)
    ours, theirs = gm._train(tc, run, opts, times, ready), superpose(gm, tc, run, opts, times, ready)
    assert ours.numerics["unit_times"] == theirs.numerics["unit_times"] >= 600
    assert np.abs(ours.w - theirs.w).max() <= 1e-11 * np.abs(theirs.w).max()
    # its own estimate (the train's series at N, N/2, N/4) bounds the error against four times the modes
    finer = gm.check_options({**opts, "modes": 4 * ours.numerics["modes"]})
    ref = gm._train(tc, run, finer, times, gm.prepare(tc, finer))
    assert np.abs(ours.w - ref.w).max() / np.abs(ref.w).max() <= ours.convergence


@pytest.mark.parametrize("method", ["global-modes", "half-beams", "fem"])
def test_a_train_run_to_the_left_is_the_mirror_image(method):
    right = train_case()
    mirrored = train_case(segments=SEGMENTS[::-1], direction="left")
    a = methods.solve(right, method, positions=POSITIONS, **OPTS.get(method, {}))
    b = methods.solve(mirrored, method, positions=[-p for p in POSITIONS], **OPTS.get(method, {}))
    for wa, wb in zip(a.w, b.w):
        assert np.abs(wa - np.interp(-a.x, b.x, wb)).max() <= 1e-9 * np.abs(a.w).max()


@settings(max_examples=6, deadline=None)
@given(offsets=st.lists(st.floats(0.5, 40.0), min_size=1, max_size=4, unique=True).map(sorted),
       loads=st.lists(st.floats(-50e3, 200e3), min_size=5, max_size=5),
       v=st.floats(40.0, 250.0))
def test_global_modes_half_beams_and_fem_agree_on_a_drawn_train(offsets, loads, v):
    axles = [{"offset": 0.0, "P": 170e3}] + [{"offset": o, "P": p} for o, p in zip(offsets, loads)]
    tc = train_case(axles, v=v)
    runs = {m: methods.solve(tc, m, v=v, positions=POSITIONS, **OPTS.get(m, {}))
            for m in ("global-modes", "half-beams", "fem")}
    ref = runs["global-modes"]
    peak = np.abs(ref.w).max()
    for m, tol in (("half-beams", 1e-3), ("fem", 1e-2)):
        w = np.array([np.interp(runs[m].x, ref.x, row) for row in ref.w])
        assert np.abs(w - runs[m].w).max() <= tol * peak, m


# -- envelopes --------------------------------------------------------------------------------
def test_the_envelope_is_the_extreme_of_dense_snapshots():
    """Two independent paths of the global modes: the envelope's delayed grid series against
    snapshots by superposition, every 2 cm of the leading axle's travel."""
    tc = train_case()
    env = methods.envelope(tc, "global-modes", overrides={"points": 481}, window=(-40.0, 20.0))
    travel = list(np.arange(-40.0, 20.0 + 1e-9, 0.02))
    snaps = methods.solve(tc, "global-modes", positions=travel, points=481)
    assert np.allclose(env.x, snaps.x)
    peak = snaps.w.max()
    assert np.abs(env.down - snaps.w.max(axis=0)).max() <= 1e-3 * peak
    assert np.abs(env.up - (-snaps.w).max(axis=0)).max() <= 1e-3 * peak
    i = np.argmax(env.down)
    assert abs(env.when_down[i] - travel[np.argmax(snaps.w[:, i])]) <= 0.1


# A 20 m simply supported bare span (k = 0), n0 = 5.0 Hz, as EN 1991-2 checks it
SPAN, SPAN_E, SPAN_I, SPAN_MU = 20.0, 35e9, 0.7, 15000.0


def bare_span_case(train_name="HSLM-A5", v=100.0):
    return cases.from_dict({"beam": {"E": SPAN_E, "I": SPAN_I, "mu": SPAN_MU},
                            "foundation": [{"length": SPAN, "k": 0.0}],
                            "supports": {"left": "pinned", "right": "pinned"},
                            "load": {"train": train_name, "v": v}})


def bare_span_envelope_truth(case, v, x, first, last):
    """Fryba's closed form superposed over the axles (40 modes: the 41st would add 4e-7 of the
    first), sampled every 1 cm of travel."""
    axles = [(a.offset, a.P) for a in case.load.axle_set]
    t = (np.arange(first, last + 1e-9, 0.01) - first) / v
    w = bare_span_train(SPAN_E * SPAN_I, SPAN_MU, SPAN, v, axles, x + SPAN / 2, t, terms=40)
    return w.max(axis=0), (-w).max(axis=0)


def test_hslm_a5_over_a_20_m_bare_span_has_fryba_s_envelope():
    """The passage needs 4096 samples of 0.1 m: its last block of 512 held only the samples
    past the window's end, and the envelope raised (argmax of an empty sequence)."""
    case = bare_span_case()
    env = methods.envelope(case, "global-modes", 100.0, {"points": 41})
    assert env.window == (-10.0, pytest.approx(10.0 + 389.525))
    down, up = bare_span_envelope_truth(case, 100.0, env.x, *env.window)
    assert np.abs(env.down - down).max() <= 1e-4 * down.max()
    assert np.abs(env.up - up).max() <= 1e-4 * down.max()


def _comb_by_axles(rows: int, values: np.ndarray, shifts, weights) -> np.ndarray:
    """sum_j w_j values[k + n_j], k < rows, axle by axle (rows outside values are zero)."""
    out = np.zeros((rows,) + values.shape[1:])
    for n, w in zip(shifts, weights):
        for k in range(rows):
            if 0 <= k + n < values.shape[0]:
                out[k] += w * values[k + n]
    return out


@settings(max_examples=40, deadline=None)
@given(first=st.integers(-60, 60), stride=st.integers(1, 25), count=st.integers(1, 14),
       second=st.integers(-60, 60), extra=st.lists(st.integers(-80, 80), max_size=6),
       more_rows=st.integers(-40, 80), length=st.integers(1, 150), seed=st.integers(0, 2**31))
@example(first=0, stride=5, count=10, second=2, extra=[], more_rows=50, length=150, seed=0)
@example(first=-30, stride=7, count=9, second=40, extra=[3, 3], more_rows=0, length=60, seed=1)
def test_a_comb_of_delayed_rows_is_the_sum_of_its_axles_whatever_its_runs(first, stride, count, second, extra,
                                                                          more_rows, length, seed):
    # two interleaved runs of one load at one stride (a train's bogies), a lighter axle on the
    # first's lattice, stray axles (some doubled), shifts past either end of the values; the
    # rows around twice the stride, where the running sum starts to recur
    from analytic.envelope import add_comb
    shifts = [first + i * stride for i in range(count)] + [second + i * stride for i in range(count)] + \
        [first + count * stride] + extra + extra[:1]
    weights = [2.0] * (2 * count) + [0.5] + [1.0] * (len(extra) + len(extra[:1]))
    values = np.random.default_rng(seed).standard_normal((length, 3))
    rows = max(1, 2 * stride + more_rows)
    out = np.ones((rows, 3))
    add_comb(out, values, shifts, weights)
    want = 1.0 + _comb_by_axles(rows, values, shifts, weights)
    assert np.abs(out - want).max() <= 1e-13 * (1.0 + np.abs(values).max() * sum(map(abs, weights)))


@pytest.mark.parametrize("stride", [256, 300])
def test_the_static_rows_made_a_stretch_at_a_time_are_each_block_s_sum_of_its_axles(stride):
    """The envelope's static correction (envelope.StaticRows) is made over stretches four strides
    long, longer than a time block, and served to the blocks' overlapping ranges (two rows of
    the quartic's each side): every block is the axle-by-axle sum of the delayed rows of G, two
    phases with a run of eight bogies ``stride`` rows apart and stray axles. At 256 the second
    block ends two rows past the first stretch."""
    from analytic.envelope import TIME_BLOCK, StaticRows, TrainSeries
    rng = np.random.default_rng(7)
    samples, points = 3700, 5
    run = [40 + stride * i for i in range(8)]
    phases = [([rng.standard_normal((2600, points))], 15, np.array([1.5] * 8 + [0.7, 2.0]), run + [95, 1210]),
              ([rng.standard_normal((2400, points))], -20, np.array([1.5] * 8 + [0.3]), [n + 150 for n in run] + [-30])]
    static = StaticRows(TrainSeries(q=[], static=phases), points, samples)
    assert static.stretch == 4 * stride > TIME_BLOCK
    for k0 in range(0, samples, TIME_BLOCK):
        a, b = max(0, k0 - 2), min(samples, k0 + TIME_BLOCK + 2)
        want = sum(_comb_by_axles(b - a, rows[0], [a + n - m_first for n in shifts], P)
                   for rows, m_first, P, shifts in phases)
        assert np.abs(static.block(a, b) - want).max() <= 1e-13 * np.abs(want).max(), (a, b)
    assert static.rows.shape[0] > TIME_BLOCK  # the blocks were served from stretches


def test_hslm_a_bogies_are_two_runs_of_n_plus_1_at_the_coach_length():
    from analytic.envelope import comb_runs
    # EN 1991-2 Table E.1: A1 has N = 18 coaches of D = 18 m, A10 N = 11 of 27 m
    for name, coaches, coach_length in (("HSLM-A1", 18, 18.0), ("HSLM-A10", 11, 27.0)):
        axles = train.train(name)
        tick = 0.0125  # m: every HSLM-A offset is a whole number of these (35.7625 m = 2861 ticks)
        shifts = [a.offset / tick for a in axles]
        assert all(abs(n - round(n)) < 1e-9 for n in shifts)
        runs, rest = comb_runs([round(n) for n in shifts], [a.P for a in axles])
        assert [(r[1], r[2]) for r in runs] == [(round(coach_length / tick), coaches + 1)] * 2
        assert len(rest) == len(axles) - 2 * (coaches + 1)


@pytest.mark.parametrize("owned", [1023, 1024, 1025, 1026, 1027])
def test_envelopes_whose_sample_count_straddles_the_block_size_are_the_closed_form_s(owned):
    from analytic.envelope import TIME_BLOCK
    assert TIME_BLOCK == 512  # the counts straddle two blocks and the quartic's two extra samples
    case = bare_span_case(v=80.0)
    step = 0.1  # the travel step on this span (the cap): owned samples from -10 m
    last = -10.0 + step * (owned - 1)
    env = methods.envelope(case, "global-modes", 80.0, {"points": 41}, window=(-10.0, last))
    assert env.numerics["travel_step"] == pytest.approx(step)
    down, up = bare_span_envelope_truth(case, 80.0, env.x, -10.0, last)
    assert np.abs(env.down - down).max() <= 1e-4 * down.max()
    assert np.abs(env.up - up).max() <= 1e-4 * down.max()
    assert env.when_down.min() >= -10.0 and env.when_down.max() <= last + 1e-9


def test_a_trains_snapshots_with_its_leading_axle_past_the_span_are_fryba_s():
    """A 390 m train over a 20 m span spends most of its passage with the leading axle beyond
    the far end: snapshots there, by global modes (superposed, the unit axle in free vibration
    after it left) and by the FE (every axle in one march), against Fryba's closed form."""
    case = bare_span_case(v=100.0)
    positions = [5.0, 150.0, 300.0, 399.0]
    gm = methods.solve(case, "global-modes", positions=positions, points=41)
    fe = methods.solve(case, "fem", positions=positions, element_size=0.25, dt=1e-4, estimate=False)
    axles = [(a.offset, a.P) for a in case.load.axle_set]
    t = (np.array(positions) + 10.0) / 100.0
    truth = bare_span_train(SPAN_E * SPAN_I, SPAN_MU, SPAN, 100.0, axles, gm.x + SPAN / 2, t, terms=60)
    peak = np.abs(truth).max()
    assert np.abs(gm.w - truth).max() <= 1e-4 * peak
    fe_on = np.array([np.interp(gm.x, fe.x, row) for row in fe.w])
    assert np.abs(fe_on - truth).max() <= 3e-3 * peak


def test_half_beams_and_global_modes_agree_with_the_leading_axle_past_the_exit():
    tc = train_case(damping={"c": C})
    positions = [55.0, 64.0, 77.0]  # the beam ends at 60 m; the last axle, 17.5 m behind, at 59.5 m
    gm = methods.solve(tc, "global-modes", positions=positions, points=481)
    hb = methods.solve(tc, "half-beams", positions=positions, points=481)
    assert np.abs(gm.w[1:]).max() > 0.3 * np.abs(gm.w).max()  # the trailing axles still load it
    assert np.abs(gm.w - hb.w).max() <= 1e-3 * np.abs(gm.w).max()


def bare_half_case():
    """30 m of bare rail (k = 0) before 30 m on 40 MN/m^2: a span onto its approach."""
    return cases.from_dict(case_dict([(30.0, 0.0), (30.0, 40e6)], v=50.0, P=1e5))


def test_global_modes_and_the_fe_agree_on_a_bare_span_beside_a_foundation():
    case = bare_half_case()
    gm = methods.solve(case, "global-modes", positions=[-5.0, 5.0], points=601)
    fe = methods.solve(case, "fem", positions=[-5.0, 5.0], estimate=False)
    on = np.array([np.interp(fe.x, gm.x, row) for row in gm.w])
    assert np.abs(on - fe.w).max() <= 1e-3 * np.abs(on).max()


@pytest.mark.parametrize("method, needle", [
    ("half-beams", "half-beams: the left half has k = 0"),
    ("infinite", "infinite: both stiffnesses must be positive, got 0"),
    ("steady-state", "steady-state: k must be positive for a steady state, got 0.0"),
])
def test_methods_without_a_k_0_solution_refuse_it_by_name(method, needle):
    with pytest.raises((CaseError, NotApplicable)) as err:
        methods.solve(bare_half_case(), method, positions=[-5.0], points=61)
    assert needle in str(err.value)


@pytest.mark.parametrize("load, position, needle", [
    ({"train": "HSLM-A5"}, 400.0, "400.0 m lies outside the beam or, for the train's leading axle, past its exit"),
    ({"P": 1e5}, 10.5, "10.5 m lies outside the beam [-10.0, 10.0] m"),
])
def test_a_position_past_the_train_s_reach_is_refused_by_name(load, position, needle):
    case = cases.from_dict({"beam": {"E": SPAN_E, "I": SPAN_I, "mu": SPAN_MU}, "foundation": [{"length": SPAN, "k": 0.0}],
                            "supports": {"left": "pinned", "right": "pinned"}, "load": {"v": 100.0, **load}})
    with pytest.raises(CaseError) as err:
        methods.solve(case, "global-modes", positions=[position], points=41)
    assert needle in str(err.value)


def test_fem_and_global_modes_give_the_same_passage_envelope():
    tc = train_case(damping={"c": C})
    g = methods.envelope(tc, "global-modes", overrides={"points": 1201})
    f = methods.envelope(tc, "fem", overrides={"element_size": 0.1})
    assert g.window == f.window  # from the entry until the last axle has left
    assert g.window[1] == pytest.approx(60.0 + 17.5)
    peak = g.down.max()
    for which in ("down", "up"):
        assert np.abs(np.interp(f.x, g.x, getattr(g, which)) - getattr(f, which)).max() <= 5e-3 * peak
        assert f.peak(which)["x"] == pytest.approx(g.peak(which)["x"], abs=0.2)


def test_an_envelope_of_a_method_without_them_is_refused_with_the_alternatives():
    with pytest.raises(NotApplicable, match="global-modes, fem"):
        methods.envelope(train_case(), "half-beams")


TRAIN_TOML = to_toml({**case_dict(SEGMENTS), "load": {"v": 120.0, "axles": SHORT}})


def test_the_run_json_carries_the_envelope_on_the_snapshots_grid(tmp_path):
    path = tmp_path / "t.toml"
    path.write_text(TRAIN_TOML)
    out = tmp_path / "r.json"
    assert main(["run", str(path), "--method", "global-modes", "--positions", "-1,7", "--points", "241",
                 "--envelope", "--envelope-window", "-60,40", "--json", str(out)]) == 0
    data = json.loads(out.read_text())
    env = data["envelope"]
    assert len(env["down"]) == len(data["x"]) == 241 and "x" not in env
    assert env["window"] == [-60.0, 40.0]
    # the snapshots lie inside the window: the envelope bounds them
    for snap in data["snapshots"]:
        assert np.all(np.array(snap["w"]) <= np.array(env["down"]) + 1e-12)
        assert np.all(-np.array(snap["w"]) <= np.array(env["up"]) + 1e-12)


@pytest.mark.parametrize("argv, needle", [
    (["--envelope-window", "-60,40"], "--envelope-window: applies to the envelope"),
    (["--envelope", "--envelope-window", "-60"], "--envelope-window: must be two positions"),
    (["--envelope", "--envelope-window", "40,-60"], "window: must be two finite leading-axle positions"),
    (["--envelope", "--envelope-window", "-80,40"], "window: -80.0 m lies behind the load's start"),
])
def test_bad_envelope_windows_exit_2_with_one_line(tmp_path, capsys, argv, needle):
    path = tmp_path / "t.toml"
    path.write_text(TRAIN_TOML)
    assert main(["run", str(path), "--method", "global-modes", "--positions", "0", "--points", "41"] + argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]


# -- train sweeps -----------------------------------------------------------------------------
SWEEP_TOML = to_toml({**case_dict([(40.0, 20e6), (40.0, 40e6)]), "name": "tiny_train_sweep",
                      "title": "two trains over a short transition", "load": {"train": "HSLM-A1", "v": 80.0},
                      "sweep": {"v_min": 60.0, "v_max": 120.0, "count": 3, "exclude": 5.0, "junction": 5.0,
                                "trains": ["HSLM-A1", "loco-hauled-10"]}})


def test_a_train_sweep_records_each_train_beside_one_axle_and_resumes(tmp_path):
    from compare import sweep
    from compare.sweep import trains as train_sweep
    path = tmp_path / "tiny_train_sweep.toml"
    path.write_text(SWEEP_TOML)
    out = tmp_path / "out"
    assert sweep.main([str(path)], out, workers=1, spots=1) == 0
    folder = out / "tiny_train_sweep"
    for name in ("sweep.csv", "sweep.png", "amplification.png", "findings.json", "sweep.jsonl"):
        assert (folder / name).exists(), name
    found = json.loads((folder / "findings.json").read_text())
    rows = [json.loads(line) for line in (folder / "sweep.jsonl").read_text().splitlines()]
    case = cases.load(str(path))
    for row in rows:
        for name in ("HSLM-A1", "loco-hauled-10"):
            # the sweep's junction maximum (8 samples a period, 0.2 m grid) is the envelope's
            # at the method's defaults (24 a period, 0.1 m, corrected) within their sampling
            env = methods.envelope(train_sweep.with_train(case, name), "global-modes", row["v"], {"points": 801})
            near = np.abs(env.x) <= 5.0
            assert row["trains"][name]["junction_down"] == pytest.approx(env.down[near].max(), rel=3e-3)
    # the FE marches every axle of HSLM-A1 at once: the sweep's maxima within 2 %
    assert found["spot_checks"] and found["spot_checks"][0]["fem"] <= 2e-2
    before = (folder / "sweep.jsonl").read_text()
    sweep.run_sweep(str(path), out, workers=1)
    assert (folder / "sweep.jsonl").read_text() == before  # nothing recomputed


def test_a_train_sweep_computes_only_the_points_its_regions_read_and_finds_the_whole_grid_s_maxima(tmp_path):
    # the region maxima from the points some region holds, against those of the envelope on the
    # whole grid (the points next to the supports included): a point's envelope is its own
    from compare.sweep import trains as train_sweep
    path = tmp_path / "tiny_train_sweep.toml"
    path.write_text(SWEEP_TOML)
    case = train_sweep.with_train(cases.load(str(path)), "HSLM-A1")
    x = train_sweep.grid(case, train_sweep.DX)
    used = np.any(list(train_sweep.masks(case, x).values()), axis=0)
    assert not used.all()  # the excluded metres next to the supports are left out
    ready = methods.prepare(case, train_sweep.SWEEP_METHOD, {**train_sweep.SWEEP_SETTINGS, "resolve_at":
                            case.extra["sweep"]["v_max"], "period_samples": train_sweep.PERIOD_SAMPLES})
    v = case.extra["sweep"]["v_max"]
    whole = ready.envelope(v, x=case.from_left(x))
    want = train_sweep.region_maxima(case, x, whole.down, whole.up)
    got = train_sweep.envelope_maxima(case, v, x)
    assert set(got) == set(want)
    for key, value in want.items():
        assert got[key] == pytest.approx(value, rel=1e-12), key


def test_bad_train_sweeps_are_refused_by_name():
    d = case_dict(SEGMENTS)
    d["sweep"] = {"v_min": 10.0, "v_max": 20.0, "count": 2, "trains": ["HSLM-A11"]}
    with pytest.raises(CaseError, match=r"sweep.trains\[0\]: unknown train 'HSLM-A11'"):
        cases.from_dict(d)
    d["sweep"] = {"v_min": 10.0, "v_max": 20.0, "count": 2, "junction": 5.0}
    with pytest.raises(CaseError, match="sweep.junction: applies to a train sweep"):
        cases.from_dict(d)
    d["sweep"] = {"v_min": 10.0, "v_max": 20.0, "count": 2, "trains": ["HSLM-A1"], "junction": -1.0}
    with pytest.raises(CaseError, match="sweep.junction: must be positive, got -1.0"):
        cases.from_dict(d)


def test_an_envelope_sampled_too_coarsely_warns_and_records_it():
    from cases import ResolutionWarning
    with pytest.warns(ResolutionWarning, match="4 envelope samples per free-wave period, below 8"):
        env = methods.envelope(train_case(), "global-modes", overrides={"points": 121, "period_samples": 4})
    assert any("below 8" in w for w in env.warnings)
    quiet = methods.envelope(train_case(), "global-modes", overrides={"points": 121, "period_samples": 8})
    assert quiet.warnings == ()


def test_a_bad_report_envelope_flag_is_refused():
    d = case_dict(SEGMENTS)
    d["report"] = {"envelope": "yes"}
    with pytest.raises(CaseError, match="report.envelope: must be true or false, got 'yes'"):
        cases.from_dict(d)


def test_the_report_judges_the_envelopes_and_fails_one_that_cannot_resolve(tmp_path):
    from compare import report
    d = {**case_dict(SEGMENTS, damping={"c": C}), "name": "tiny_train_report",
         "load": {"v": 120.0, "axles": SHORT}, "runs": [{"v": 120.0, "positions": [-1.0, 8.0]}],
         "tolerances": {"displacement": 0.01, "analytic": 0.001}, "report": {"envelope": True}}
    good = cases.from_dict(d)
    metrics = report.case_report(good, tmp_path / "good")
    env = metrics["envelopes"]["findings"]["envelopes"][0]
    assert set(env["methods"]) == {"global-modes", "fem"}
    assert env["pairs"]["global-modes vs fem"]["verdict"] == "pass"
    assert (tmp_path / "good" / "envelopes" / "envelope_v120.png").exists()
    assert "## Passage envelopes" in (tmp_path / "good" / "report.md").read_text()
    coarse = cases.from_dict({**d, "numerics": {"global-modes": {"period_samples": 4}}})
    metrics = report.case_report(coarse, tmp_path / "coarse")
    assert metrics["verdict"] == "fail"
    assert any("below 8" in w for w in metrics["warnings"]["global-modes"])
