"""Property tests: symmetry, limiting cases, linearity, energy, agreement between methods
and bad input, over drawn admissible cases (hypothesis; profiles in conftest.py)."""
import math
import warnings

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, example, given, settings
from hypothesis import strategies as st

import cases
from analytic import global_modes, half_beams, homogeneous, modal, statics, steady_state
from cases import CaseError
from fem import assembly, mesh as meshing
from fem import solve as fem_solve
from fem.loads import MovingLoad
from fem.newmark import integrate
from helpers import fryba
from strategies import (BAD_VALUES, END_SUPPORT, POSITIVE_FIELDS, SECTION_FIELDS, build, case_dicts, examples,
                        graded_case_dicts, train_case_dicts,
                        theory_case_dicts)

SLOW = settings(max_examples=examples(6), deadline=None, suppress_health_check=[HealthCheck.too_slow])


def mirror(d):
    """The mirror image: segments and supports reversed, the load entering at the other end."""
    m = {**d, "foundation": list(reversed(d["foundation"])),
         "supports": {"left": d["supports"]["right"], "right": d["supports"]["left"]},
         "load": {**d["load"], "direction": "left"}}
    return m


def modes_of(case, n):
    return global_modes.damped_modes(case, n).modes


def assert_mirror_symmetric(d, modes):
    """The global modes' field of a case equals its mirror image's at mirrored points."""
    case, twin = build(d), build(mirror(d))
    try:
        a, b = modes_of(case, modes), modes_of(twin, modes)
    except CaseError:
        assume(False)  # rigid-body-like modes of free beams are a documented limit
    x = np.linspace(0, case.length, 97)
    t = np.linspace(0.1, 1.3, 4) * case.length / case.load.v
    wa = modal.field(a, case, case.load.v, x, t, static=False)
    wb = modal.field(b, twin, twin.load.v, case.length - x, t, static=False)
    assert np.max(np.abs(wa - wb)) <= 1e-7 * max(np.abs(wa).max(), 1e-300)


@given(case_dicts(segments=st.integers(1, 3), lengths=st.floats(10.0, 60.0)))
@SLOW
def test_global_modes_mirror_symmetry(d):
    assert_mirror_symmetric(d, 120)


@given(case_dicts(segments=st.just(2), lengths=st.floats(20.0, 60.0), supports=END_SUPPORT,
                  speed=(0.2, 1.5)))
@example({"beam": {"E": 210e9, "I": 3.0476190476190475e-05, "mu": 60.0},  # found: a grid point 4e-15
          "foundation": [{"length": 20.475239819521118, "k": 1e5}, {"length": 20.475239819521118, "k": 1e5}],
          "supports": {"left": "pinned", "right": "pinned"}, "load": {"P": 1e4, "v": 163.29931618554522}})
@example({"beam": {"E": 210e9, "I": 3.0476190476190475e-05, "mu": 60.0},  # found: junction asymmetry
          "foundation": [{"length": 20.0, "k": 1e5}, {"length": 20.0, "k": 1e5}],
          "supports": {"left": "pinned", "right": "pinned"}, "load": {"P": 1e4, "v": 163.29931618554522}})
@SLOW
def test_fem_and_half_beams_mirror_symmetry(d):
    case, twin = build(d), build(mirror(d))
    v = case.load.v
    pos = [case.from_left(0.3 * case.length)]
    twin_pos = [twin.from_left(case.length - case.to_left(pos[0]))]
    opts = {"element_size": 1.0, "estimate": False}
    with warnings.catch_warnings():  # coarse on purpose: symmetry holds at any resolution
        warnings.simplefilter("ignore", cases.ResolutionWarning)
        fa = fem_solve.solve(case, cases.Run(v, tuple(pos)), opts)
        fb = fem_solve.solve(twin, cases.Run(v, tuple(twin_pos)), opts)
        ha = half_beams.solve(case, cases.Run(v, tuple(pos)), {"modes": 60, "points": 81, "dt": 4e-4})
        hb = half_beams.solve(twin, cases.Run(v, tuple(twin_pos)), {"modes": 60, "points": 81, "dt": 4e-4})
    # to round-off: mirrored banded factorisations and load positions differ in the last bits,
    # and thousands of Newmark steps amplify that to ~1e-9 (found by the deep profile)
    assert np.allclose(fa.w, fb.w[:, ::-1], rtol=0, atol=1e-7 * np.abs(fa.w).max())
    assert np.allclose(ha.w, hb.w[:, ::-1], rtol=0, atol=1e-7 * np.abs(ha.w).max())


@given(case_dicts(segments=st.integers(2, 4), lengths=st.floats(10.0, 50.0),
                  supports=st.sampled_from(["pinned", "clamped"])))
@example({"beam": {"E": 210e9, "I": 4.430441904761905e-05, "mu": 60.0},  # found: J = -1 at p ~ 0
          "foundation": [{"length": 10.0, "k": 1e5}, {"length": 11.0, "k": 1e5}, {"length": 13.0, "k": 1e5}],
          "supports": {"left": "pinned", "right": "pinned"}, "load": {"P": 1e4, "v": 179.31059755930215}})
@SLOW
def test_equal_stiffness_reduces_to_section_2(d):
    k = d["foundation"][0]["k"]
    d = {**d, "foundation": [{**s, "k": k} for s in d["foundation"]]}
    many = build(d)
    one = build({**d, "foundation": [{"length": many.length, "k": k}]})
    assume((one.supports.left, one.supports.right) in [("pinned", "pinned"), ("clamped", "clamped")])
    a = modes_of(many, 150)
    b = homogeneous.modes(one, 150)
    x = np.linspace(0, one.length, 61)
    t = np.array([0.3, 0.9]) * one.length / one.load.v
    wa = modal.field(a, many, many.load.v, x, t, static=False)
    wb = modal.field(b, one, one.load.v, x, t, static=False)
    assert np.max(np.abs(wa - wb)) <= 1e-7 * np.abs(wb).max()


@given(st.floats(0.5e6, 100e6), st.floats(6.4e6, 3e8))
@settings(max_examples=examples(15), deadline=None)
def test_static_limit_is_hetenyi_on_long_beams(k, ei):
    beta = (k / (4 * ei)) ** 0.25
    L = 60.0 / beta
    case = build({"beam": {"E": 1.0, "I": ei, "mu": 100.0}, "foundation": [{"length": L, "k": k}],
                  "supports": {"left": "pinned", "right": "pinned"}, "load": {"P": 1.0, "v": 1.0}})
    x = np.linspace(0.4 * L, 0.6 * L, 41)
    w = statics.green(case, [0.5 * L], x)[0]
    r = np.abs(x - 0.5 * L)
    ref = beta / (2 * k) * np.exp(-beta * r) * (np.cos(beta * r) + np.sin(beta * r))
    assert np.max(np.abs(w - ref)) <= 1e-9 * ref.max()
    ss = steady_state.deflection(case.beam, k, 1e-3 * (4 * k * ei / 100.0**2) ** 0.25, 0.0, 1.0, x - 0.5 * L)
    assert np.max(np.abs(ss - ref)) <= 1e-5 * ref.max()


@given(case_dicts(segments=st.integers(1, 3), lengths=st.floats(10.0, 60.0), damped=False),
       st.floats(0.1, 10.0))
@SLOW
def test_linearity_in_the_load(d, factor):
    case = build(d)
    twice = build({**d, "load": {**d["load"], "P": d["load"]["P"] * factor}})
    try:
        ms = modes_of(case, 80)
    except CaseError:
        assume(False)
    x = np.linspace(0, case.length, 41)
    t = [0.5 * case.length / case.load.v]
    w1 = modal.field(ms, case, case.load.v, x, t)
    w2 = modal.field(ms, twice, case.load.v, x, t)
    assert np.allclose(w2, factor * w1, rtol=1e-12, atol=1e-12 * np.abs(w2).max())


@given(case_dicts(segments=st.integers(1, 3), lengths=st.floats(10.0, 60.0), supports=END_SUPPORT,
                  damped=False, speed=(0.1, 0.9)))
@settings(max_examples=examples(10), deadline=None)
def test_vanishing_damping_is_continuous_subcritically(d):
    case = build(d)
    ms0 = modes_of(case, 100)
    x = np.linspace(0, case.length, 41)
    t = [0.6 * case.length / case.load.v]
    w0 = modal.field(ms0, case, case.load.v, x, t)
    gaps = []
    c0 = 0.2 * case.beam.mu / t[0]  # a t = 0.1: inside the linear regime for any drawn beam
    for c in (c0, 0.1 * c0, 0.01 * c0):
        damped = build({**d, "damping": {"c": c}})
        ms = modes_of(damped, 100)
        gaps.append(np.abs(modal.field(ms, damped, case.load.v, x, t) - w0).max())
    # the damped response tends to the undamped one linearly in c: a continuous limit
    # (absolute thresholds and fixed c were arbitrary: the deep profile found cases sitting on
    # them, or with a t > 1 where the gap saturates)
    ratios = np.array(gaps[:-1]) / np.maximum(gaps[1:], 1e-300)
    assert np.all(ratios > 5.0) or gaps[2] <= 1e-9 * np.abs(w0).max()


@given(case_dicts(segments=st.integers(1, 3), lengths=st.floats(10.0, 40.0), supports=END_SUPPORT,
                  damped=False))
@settings(max_examples=examples(8), deadline=None)
def test_energy_constant_after_the_load_leaves(d):
    case = build(d)
    ms = modes_of(case, 60)
    T = case.load_exit_time
    t = T + np.array([0.1, 0.7, 2.3]) * T
    q = modal.coordinates(ms, case, case.load.v, t)
    h = 1e-7 * T
    dq = (modal.coordinates(ms, case, case.load.v, t + h) - modal.coordinates(ms, case, case.load.v, t - h)) / (2 * h)
    e = 0.5 * (dq**2 + ms.omega2[:, None] * q**2).sum(axis=0)
    assert np.allclose(e, e[0], rtol=1e-5)
    m = meshing.build(case, case.length / 40)
    sysm = assembly.system(case, m)
    dt = T / 400
    hist = integrate(sysm, MovingLoad(case, m, sysm.free, case.load.v), dt, 2 * T, [], energy=True)
    after = hist.energy[int(np.ceil(T / dt)) + 1:]
    assert np.max(np.abs(after / after[0] - 1)) <= 1e-10


@given(case_dicts(segments=st.just(2), lengths=st.floats(20.0, 50.0), supports=END_SUPPORT,
                  speed=(0.2, 1.5), max_zeta=0.3))
@example({"beam": {"E": 210e9, "I": 3.0476190476190475e-05, "mu": 60.0},  # found: dt at 1.4 v_cr, stiff
          "foundation": [{"length": 41.0, "k": 111343228.0}, {"length": 20.25, "k": 108605694.0}],
          "supports": {"left": "pinned", "right": "pinned"}, "load": {"P": 1e4, "v": 1292.653882680368}})
@example({"beam": {"E": 210e9, "I": 3.0476190476190475e-05, "mu": 60.0},  # found: coarse default dt
          "foundation": [{"length": 20.0, "k": 1e5}, {"length": 20.0, "k": 1e5}],
          "supports": {"left": "pinned", "right": "pinned"}, "load": {"P": 1e4, "v": 40.824829046386306}})
@example({"beam": {"E": 210e9, "I": 6110e-8, "mu": 119.87},
          "foundation": [{"length": 30.0, "k": 20e6}, {"length": 40.0, "k": 60e6}],
          "supports": {"left": "pinned", "right": "clamped"}, "load": {"P": 1e5, "v": 400.0}})
@settings(max_examples=examples(5), deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_methods_agree_on_two_segment_cases(d):
    """Each converged by its own defaults: global modes, half-beams within 1e-3 of the peak,
    the FE within 2 % (its Newmark period error, see the FE defaults)."""
    case = build(d)
    run = cases.Run(case.load.v, (case.from_left(0.45 * case.length), case.from_left(0.7 * case.length)))
    g = global_modes.solve(case, run, {"points": 401})
    h = half_beams.solve(case, run, {"points": 401})
    f = fem_solve.solve(case, run, {})
    peak = np.abs(g.w).max()
    assert np.max(np.abs(g.w - h.w)) <= 1e-3 * peak
    from compare.metrics import resample
    assert np.max(np.abs(resample(f, g.x) - g.w)) <= 2e-2 * peak


@given(st.sampled_from(POSITIVE_FIELDS), BAD_VALUES)
@settings(max_examples=examples(60), deadline=None)
def test_bad_values_raise_case_error_naming_the_field(where, value):
    d = {"beam": {"E": 210e9, "I": 6110e-8, "mu": 119.87}, "foundation": [{"length": 10.0, "k": 1e6}],
         "supports": {"left": "pinned", "right": "pinned"}, "load": {"P": 1e5, "v": 100.0}}
    d[where[0]][where[1]] = value
    with pytest.raises(CaseError) as info:
        cases.from_dict(d)
    assert f"{where[0]}.{where[1]}" in str(info.value)


@given(st.text(min_size=1, max_size=8).filter(lambda s: s not in {"E", "I", "mu"}))
@settings(max_examples=examples(30), deadline=None)
def test_unknown_keys_are_named(key):
    d = {"beam": {"E": 210e9, "I": 6110e-8, "mu": 119.87, key: 1.0},
         "foundation": [{"length": 10.0, "k": 1e6}],
         "supports": {"left": "pinned", "right": "pinned"}, "load": {"P": 1e5, "v": 100.0}}
    with pytest.raises(CaseError) as info:
        cases.from_dict(d)
    assert repr(key) in str(info.value)


@given(st.sampled_from(["length", "k"]),
       st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=4), st.none(),
                 st.lists(st.floats(), max_size=2)))
@example("k", -1.0)  # a planted loader that accepted k < 0 survived the length-only version
@settings(max_examples=examples(60), deadline=None)
def test_bad_segments_never_leak_other_exceptions(key, value):
    d = {"beam": {"E": 210e9, "I": 6110e-8, "mu": 119.87}, "foundation": [{"length": 10.0, "k": 1e6}],
         "supports": {"left": "pinned", "right": "pinned"}, "load": {"P": 1e5, "v": 100.0}}
    d["foundation"][0][key] = value
    try:
        case = cases.from_dict(d)
    except CaseError as exc:
        assert f"foundation[0].{key}" in str(exc)
    else:  # accepted: a physical value (a length > 0, a modulus >= 0)
        got = case.foundation[0].length if key == "length" else case.foundation[0].k
        assert math.isfinite(got) and (got > 0 if key == "length" else got >= 0)


@given(st.floats(6.4e6, 3e8), st.floats(60.0, 3500.0), st.floats(10.0, 60.0), st.floats(0.1, 0.9),
       st.floats(0.2, 0.8))
@settings(max_examples=examples(8), deadline=None)
def test_vanishing_foundation_gives_the_bare_beam(ei, mu, L, split, speed):
    """k -> 0 on every segment: the multi-segment global modes tend to Fryba's bare beam."""
    om1 = (np.pi / L) ** 2 * np.sqrt(ei / mu)
    v = speed * om1 * L / np.pi * 0.97  # below the first resonance speed, off the exact resonance
    d = {"beam": {"E": 1.0, "I": ei, "mu": mu},
         "foundation": [{"length": split * L, "k": 1e-6}, {"length": (1 - split) * L, "k": 2e-6}],
         "supports": {"left": "pinned", "right": "pinned"}, "load": {"P": 1e4, "v": v}}
    case = build(d)
    ms = modes_of(case, 200)
    x = np.linspace(0, L, 41)
    t = np.array([0.3, 0.8]) * L / v
    w = modal.field(ms, case, v, x, t, static=False)
    ref = fryba(ei, mu, L, 1e4, v, x, t)
    assert np.max(np.abs(w - ref)) <= 1e-6 * np.abs(ref).max()


@given(st.floats(1e6, 50e6), st.floats(0.3, 1.6), st.floats(0.3, 1.0))
@settings(max_examples=examples(3), deadline=None)
def test_long_damped_beam_approaches_the_steady_state(k, speed, zeta):
    """Away from the ends of a long damped two-segment beam of equal k, the steady state."""
    beam = cases.Beam(E=210e9, I=6110e-8, mu=119.87)
    vcr = cases.critical_velocity(beam, k)
    beta = (k / (4 * beam.EI)) ** 0.25
    L = 60.0 / beta
    c = 2 * zeta * np.sqrt(k * beam.mu)
    d = {"beam": {"E": 210e9, "I": 6110e-8, "mu": 119.87},
         "foundation": [{"length": 0.4 * L, "k": k}, {"length": 0.6 * L, "k": k}],
         "supports": {"left": "pinned", "right": "clamped"}, "load": {"P": 1e5, "v": speed * vcr},
         "damping": {"c": c}}
    case = build(d)
    run = cases.Run(speed * vcr, (0.1 * L,))
    res = global_modes.solve(case, run, {"points": 1201})
    xl = case.to_left(0.1 * L)
    near = np.abs(case.to_left(res.x) - xl) <= 10.0 / beta
    ref = steady_state.deflection(beam, k, speed * vcr, c, 1e5, case.to_left(res.x[near]) - xl)
    assert np.max(np.abs(res.w[0, near] - ref)) <= 2e-3 * np.abs(ref).max()


@given(case_dicts(segments=st.integers(1, 3), lengths=st.floats(15.0, 40.0), supports=END_SUPPORT,
                  speed=(0.2, 1.2), max_zeta=0.5), st.floats(0.1, 0.6))
@example({"beam": {"E": 210e9, "I": 3.0476190476190475e-05, "mu": 60.0},  # found: dt too coarse
          "foundation": [{"length": 38.0, "k": 59456486.0}], "supports": {"left": "pinned", "right": "clamped"},
          "load": {"P": 1e4, "v": 176.3933617947431}}, 0.5)
@settings(max_examples=examples(4), deadline=None)
def test_two_loads_superpose(d, offset):
    """Two loads on the FE (one run) equal the sum of single-load global-mode solutions."""
    from dataclasses import replace

    from fem.loads import LoadSet
    case = build(d)
    v, L = case.load.v, case.length
    second = replace(case, load=replace(case.load, start=case.from_left(offset * L)))
    m = meshing.build(case, 0.25)
    sysm = assembly.system(case, m)
    both = LoadSet([MovingLoad(case, m, sysm.free, v), MovingLoad(second, m, sysm.free, v)])
    t = 0.5 * (1 - offset) * L / v
    dt = min(L / v / 4000, fem_solve.default_time_step(case, v, 0.25))  # the FE's own step rule
    hist = integrate(sysm, both, dt, t, [t])
    w_fe = np.zeros(m.n_dofs)
    w_fe[sysm.free] = hist.u[0]
    w_fe = w_fe[0::2]
    try:
        ms = modes_of(case, 400)
    except CaseError:
        assume(False)
    w_modal = (modal.field(ms, case, v, m.x, [t]) + modal.field(ms, second, v, m.x, [t]))[0]
    assert np.max(np.abs(w_fe - w_modal)) <= 2e-2 * np.abs(w_modal).max()


# -- properties with their own truths (each catches an error the others let through) ---------
@given(case_dicts(segments=st.integers(1, 3), lengths=st.floats(10.0, 60.0), damped=False),
       st.floats(0.05, 0.95))
@example({"beam": {"E": 210e9, "I": 3.0476190476190475e-05, "mu": 60.0},  # found (deep): a quadrature
          "foundation": [{"length": 57.0, "k": 5802743.0}],  # piece across the load's kink left 1e-6
          "supports": {"left": "free", "right": "free"}, "load": {"P": 1e4, "v": 450.7}}, 0.0625)
@settings(max_examples=examples(15), deadline=None)
def test_static_foundation_reaction_equals_the_load_on_a_free_free_beam(d, where):
    """Vertical equilibrium: with both ends free the foundation alone carries P, so
    int k w dx = P for the exact static solution, whatever the segments. (Gauss-Legendre
    on pieces that end at the load, where the third derivative jumps.)"""
    d["supports"] = {"left": "free", "right": "free"}
    case = build(d)
    xp = where * case.length
    total = 0.0
    xg, wg = np.polynomial.legendre.leggauss(64)
    for (a, b), s in zip(zip(case.edges[:-1], case.edges[1:]), case.foundation):
        cuts = np.unique(np.concatenate([np.linspace(a, b, 9), [xp] if a < xp < b else []]))
        for lo, hi in zip(cuts[:-1], cuts[1:]):
            x = 0.5 * (lo + hi) + 0.5 * (hi - lo) * xg
            total += s.k * 0.5 * (hi - lo) * wg @ statics.green(case, [xp], x)[0]
    assert total == pytest.approx(1.0, rel=1e-6)


@given(case_dicts(segments=st.just(2), lengths=st.floats(20.0, 50.0), supports=END_SUPPORT, speed=(0.2, 1.2)),
       st.sampled_from([("free", "free"), ("clamped", "free"), ("free", "clamped"), ("pinned", "free")]))
@settings(max_examples=examples(4), deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_free_ends_global_modes_agree_with_the_fe(d, supports):
    """Free ends are the ones the mirror and linearity properties cannot check (a zero slope
    in place of the zero moment stays mirror-symmetric and linear): against the FE, which
    imposes nothing at a free end."""
    d["supports"] = {"left": supports[0], "right": supports[1]}
    case = build(d)
    run = cases.Run(case.load.v, (case.from_left(0.3 * case.length), case.from_left(0.8 * case.length)))
    try:
        g = global_modes.solve(case, run, {"points": 401})
    except CaseError:
        assume(False)  # rigid-body-like modes of free beams are a documented limit
    f = fem_solve.solve(case, run, {"estimate": False})
    from compare.metrics import resample
    assert np.max(np.abs(resample(f, g.x) - g.w)) <= 2e-2 * np.abs(g.w).max()


@given(st.floats(0.01, 0.3), st.sampled_from([("pinned", "pinned"), ("clamped", "clamped")]),
       st.integers(1, 8))
@settings(max_examples=examples(10), deadline=None)
def test_log_decrement_decay_matches_its_definition(theta, supports, j):
    """omega_bj = theta f_j (Section 2): in free vibration each modal coordinate shrinks by
    exp(-omega_bj T_d) over one damped period T_d = 2 pi / sqrt(omega_j^2 - omega_bj^2)."""
    case = build({"beam": {"E": 210e9, "I": 6110e-8, "mu": 119.87},
                  "foundation": [{"length": 30.0, "k": 10e6}, {"length": 30.0, "k": 10e6}],
                  "supports": {"left": supports[0], "right": supports[1]},
                  "load": {"P": 1e5, "v": 150.0}, "damping": {"log_decrement": theta}})
    for ms in (modes_of(case, 10), homogeneous.modes(case, 10)):
        omega = math.sqrt(ms.omega2[j - 1])
        a = theta * omega / (2 * math.pi)
        T_d = 2 * math.pi / math.sqrt(omega**2 - a * a)
        t = case.load_exit_time + np.array([0.013, 0.013 + T_d])
        q = modal.coordinates(ms, case, case.load.v, t)[j - 1]
        assert q[1] / q[0] == pytest.approx(math.exp(-a * T_d), rel=1e-7, abs=1e-12)


@given(case_dicts(segments=st.integers(2, 3), lengths=st.floats(20.0, 60.0), supports=END_SUPPORT,
                  speed=(0.2, 0.8)))
@example({"beam": {"E": 210e9, "I": 4.888563333333333e-05, "mu": 60.0},  # found (deep): the floor of
          "foundation": [{"length": 20.0, "k": 1e5}, {"length": 20.0, "k": 1e5}],  # 8 modes is enough
          "supports": {"left": "pinned", "right": "pinned"}, "load": {"P": 1e4, "v": 91.88815090474718}})
@settings(max_examples=examples(5), deadline=None)
def test_the_static_correction_shows_at_a_low_mode_count(d):
    """With few modes (the load band barely resolved) the quasi-static correction must remove
    most of the truncation error at the load: a dropped correction (2e-5 at the default count)
    shows here as a factor."""
    case = build(d)
    kappa = cases.load_wavenumber(case, case.load.v)
    few = max(8, int(1.5 * kappa * case.length / math.pi))
    run = cases.Run(case.load.v, (case.from_left(0.35 * case.length), case.from_left(0.6 * case.length)))
    try:
        ref = global_modes.solve(case, run, {"modes": 6 * few, "points": 301})
    except CaseError:
        assume(False)  # rigid-body-like modes are a documented limit
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cases.ResolutionWarning)  # checked below, by the rule
        on = global_modes.solve(case, run, {"modes": few, "points": 301})
        off = global_modes.solve(case, run, {"modes": few, "points": 301, "static_correction": False})
    # so few modes must say so, unless the floor of 8 already reaches twice the load wavenumber
    assert bool(on.warnings) == (few < math.ceil(2 * kappa * case.length / math.pi))
    assert np.abs(on.w - ref.w).max() < 0.5 * np.abs(off.w - ref.w).max()


@given(theory_case_dicts(segments=st.integers(1, 3), lengths=st.floats(10.0, 60.0), speed=(0.2, 0.9)))
@settings(max_examples=examples(4), deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_global_modes_mirror_symmetry_under_every_theory(d):
    assert_mirror_symmetric(d, 80)


@given(theory_case_dicts(segments=st.just(2), lengths=st.floats(20.0, 50.0), supports=END_SUPPORT,
                         speed=(0.2, 0.9)))
@example({"beam": {"E": 210e9, "I": 3.0476190476190475e-05, "mu": 60.0, "theory": "timoshenko",
                   "A": 0.0004876190476190476, "G": 84e9, "shear_coefficient": 0.5},
          # found: a section soft in shear (EI / kGA = 0.31 m^2). Against 4 times the modes the
          # default global modes leave 0.34 % (their own estimate: 0.97 %), the FE 2.09 %
          "foundation": [{"length": 20.0, "k": 82645584.12450105}, {"length": 20.0, "k": 3180620.0}],
          "supports": {"left": "pinned", "right": "pinned"}, "load": {"P": 1e4, "v": 193.9020125992422}})
@settings(max_examples=examples(3), deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_global_modes_and_fe_agree_under_every_theory(d):
    """Each by its own defaults: the FE within 2 % of the peak, as for Euler-Bernoulli, beyond
    the global modes' own error estimate."""
    case = build(d)
    run = cases.Run(case.load.v, (case.from_left(0.45 * case.length), case.from_left(0.7 * case.length)))
    g = global_modes.solve(case, run, {"points": 401})
    f = fem_solve.solve(case, run, {"estimate": False})
    from compare.metrics import resample
    assert np.max(np.abs(resample(f, g.x) - g.w)) <= (2e-2 + g.convergence) * np.abs(g.w).max()


@given(st.sampled_from(SECTION_FIELDS), BAD_VALUES)
@settings(max_examples=examples(30), deadline=None)
def test_bad_section_values_raise_case_error_naming_the_field(where, value):
    d = {"beam": {"E": 210e9, "I": 6110e-8, "mu": 119.87, "theory": "timoshenko", "A": 0.015, "G": 8e10,
                  "shear_coefficient": 0.4},
         "foundation": [{"length": 10.0, "k": 1e6}], "supports": {"left": "pinned", "right": "pinned"},
         "load": {"P": 1e5, "v": 100.0}}
    d[where[0]][where[1]] = value
    with pytest.raises(CaseError) as info:
        cases.from_dict(d)
    assert f"{where[0]}.{where[1]}" in str(info.value)


# -- drawn trains and graded segments (issue 32: the strategy drew neither) -------------------
QUIET = {"points": 201}


def leading_positions(case):
    """Two leading-axle positions in the beam's second half, from the first change."""
    return [case.from_left(0.55 * case.length), case.from_left(0.8 * case.length)]


def global_modes_off_the_fe(case, positions) -> float:
    """The largest difference of the FE's snapshots (0.2 m elements) from the global modes', a
    fraction of the peak."""
    run = cases.Run(case.load.v, tuple(positions))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cases.ResolutionWarning)
        gm = global_modes.solve(case, run, {"points": 401})
        fe = fem_solve.solve(case, run, {"element_size": 0.2, "estimate": False})
    ref = np.array([np.interp(fe.x, gm.x, row) for row in gm.w])
    return float(np.abs(ref - fe.w).max() / np.abs(ref).max())


@given(train_case_dicts())
@SLOW
def test_a_drawn_train_is_the_sum_of_its_axles_delayed_single_runs(d):
    """The superposition's definition, from one-force runs at each axle's own position: axle j
    stands offset_j behind the leading one, and adds nothing before it has entered."""
    case = build(d)
    positions = leading_positions(case)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cases.ResolutionWarning)
        train = global_modes.solve(case, cases.Run(case.load.v, tuple(positions)), QUIET)
        start = case.from_left(case.load_start)
        expected = np.zeros_like(train.w)
        for a in case.load.axles:
            one = cases.from_dict({**d, "load": {"v": d["load"]["v"], "P": a.P}})
            own = [p - a.offset for p in positions]
            entered = [i for i, p in enumerate(own) if p >= start]
            if entered:
                runs = global_modes.solve(one, cases.Run(case.load.v, tuple(own[i] for i in entered)), QUIET)
                expected[entered] += runs.w
    assert np.abs(train.w - expected).max() <= 1e-9 * np.abs(expected).max()


@given(train_case_dicts(axles=st.integers(2, 3)))
@settings(max_examples=examples(3), deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_a_drawn_train_by_global_modes_is_the_fe_s_one_march(d):
    """The FE marches every axle at once: superposition checked, not assumed."""
    case = build(d)
    assert global_modes_off_the_fe(case, leading_positions(case)) <= 1e-2


@given(graded_case_dicts())
@example({"beam": {"E": 210e9, "I": 3.0476190476190475e-05, "mu": 60.0},  # found: an exact zero pivot
          "foundation": [{"length": 30.0, "k": 5e6},  # in the banded null vector of mode 13 (32 steps)
                         {"length": 5.0, "k": 5e6, "k_end": 10e6, "shape": "linear"}, {"length": 30.0, "k": 10e6}],
          "supports": {"left": "pinned", "right": "clamped"}, "load": {"P": 1e5, "v": 217.11852081087687}})
@settings(max_examples=examples(4), deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_a_drawn_graded_segment_s_staircase_converges_at_second_order(d):
    """Midpoint k on each sub-segment: the error falls at least as count^-2, so halving the
    sub-segments' length divides the change by about 4 or more (measured 4.0 to 5.5, and 12 to
    85 where the count^-2 term nearly cancels); a left-end k gives 1.3 to 1.8 (first order)."""
    case = build(d)
    run = cases.Run(case.load.v, (case.from_left(0.5 * case.length),))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", cases.ResolutionWarning)
        w = [global_modes.solve(case, run, {"points": 401, "modes": 200, "staircase": n, "richardson": False}).w
             for n in (8, 16, 32)]
    coarse, fine = np.abs(w[0] - w[1]).max(), np.abs(w[1] - w[2]).max()
    assume(fine > 1e-9 * np.abs(w[2]).max())  # above round-off
    assert coarse / fine >= 2.8


@given(graded_case_dicts())
@settings(max_examples=examples(3), deadline=None, suppress_health_check=[HealthCheck.too_slow])
def test_a_drawn_graded_segment_by_global_modes_is_the_fe_s(d):
    """The FE integrates the varying k exactly in each element; global modes take the
    extrapolated staircase."""
    case = build(d)
    # the FE at 0.2 m elements: measured 1.6e-3 to 8.9e-3 of the peak off the global modes on draws
    assert global_modes_off_the_fe(case, [case.from_left(f * case.length) for f in (0.5, 0.7)]) <= 2e-2
