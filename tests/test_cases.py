"""The case vocabulary, the bundled files and input validation."""
import math

import pytest

import cases
from cases import CaseError
from helpers import case_dict


def test_paper_critical_velocities():
    # Section 4/5: 197.6, 235.0, 279.5, 332.4 m/s and 517 m/s; v_cr = (4 k EI / mu^2)^(1/4)
    beam = cases.Beam(E=210e9, I=6110e-8, mu=119.87)
    got = [cases.critical_velocity(beam, k) for k in (427e3, 854e3, 1708e3, 3416e3, 20e6)]
    for value, expected in zip(got, [197.6, 235.0, 279.5, 332.4, 517.0]):
        assert abs(value - expected) < 0.1


def test_bundled_case_studies():
    c1 = cases.load("case_study_1")
    assert c1.length == 800.0 and c1.interfaces == (400.0,)
    assert [r.v for r in c1.runs] == [188.65, 377.3]
    assert c1.runs[0].positions == (-1.0, 7.0, 60.0, 90.0)
    assert [round(v, 1) for v in c1.critical_velocities()] == [197.6, 235.0]
    c2 = cases.load("case_study_2")
    assert [s.k for s in c2.foundation] == [20e6, 40e6]
    assert c2.runs[1].positions == (-60.0, -1.0, 8.0, 30.0, 40.0)
    for name in cases.bundled_names():
        cases.load(name)


def test_positions_are_relative_to_first_change():
    c = cases.load("case_study_1")
    assert c.to_left(-1.0) == 399.0
    assert c.time_at(-1.0) == pytest.approx(399.0 / c.load.v)
    single = cases.from_dict(case_dict([(200.0, 1e6)]))
    assert single.origin == 100.0


def test_load_direction_and_start():
    c = cases.from_dict(case_dict([(100.0, 1e6), (50.0, 2e6)],
                                  load={"P": 1.0, "v": 10.0, "direction": "left"}))
    assert c.load_start == 150.0
    assert c.time_at(0.0) == pytest.approx(5.0)
    with pytest.raises(CaseError, match="behind the load"):
        c.time_at(60.0)


BAD = [
    (("beam", "E"), -1.0, "beam.E"),
    (("beam", "I"), 0.0, "beam.I"),
    (("beam", "mu"), math.nan, "beam.mu"),
    (("beam", "E"), math.inf, "beam.E"),
    (("beam", "E"), "210e9", "beam.E"),
    (("load", "v"), 0.0, "load.v"),
    (("load", "v"), -5.0, "load.v"),
    (("load", "P"), True, "load.P"),
]


@pytest.mark.parametrize("where,value,field", BAD)
def test_bad_numbers_name_the_field(where, value, field):
    d = case_dict([(100.0, 1e6), (100.0, 2e6)])
    d[where[0]][where[1]] = value
    with pytest.raises(CaseError, match=field.replace(".", r"\.")) as info:
        cases.from_dict(d)
    assert repr(value) in str(info.value) or str(value) in str(info.value)


def test_bad_segments():
    d = case_dict([(100.0, 1e6), (-3.0, 2e6)])
    with pytest.raises(CaseError, match=r"foundation\[1\]\.length.*-3"):
        cases.from_dict(d)
    d = case_dict([(100.0, -1e6)])
    with pytest.raises(CaseError, match=r"foundation\[0\]\.k.*-1000000"):
        cases.from_dict(d)
    d = case_dict([(100.0, 1e6)])
    d["foundation"][0]["lenght"] = 3.0
    with pytest.raises(CaseError, match=r"foundation\[0\]\.lenght.*unknown key"):
        cases.from_dict(d)


def test_unknown_keys_missing_sections_and_supports():
    d = case_dict([(100.0, 1e6)])
    d["beem"] = {}
    with pytest.raises(CaseError, match="beem"):
        cases.from_dict(d)
    d = case_dict([(100.0, 1e6)])
    del d["supports"]
    with pytest.raises(CaseError, match="supports: missing"):
        cases.from_dict(d)
    d = case_dict([(100.0, 1e6)], supports=("pinned", "roller"))
    with pytest.raises(CaseError, match=r"supports\.right.*'roller'"):
        cases.from_dict(d)


def test_positions_outside_the_beam():
    d = case_dict([(100.0, 1e6), (100.0, 2e6)], runs=[{"v": 10.0, "positions": [-1.0, 150.0]}])
    with pytest.raises(CaseError, match=r"runs\[0\]\.positions\[1\].*150"):
        cases.from_dict(d)


def test_damping_kinds():
    assert cases.from_dict(case_dict([(10.0, 1.0)], damping={"c": 5.0})).damping.kind == "viscous"
    assert cases.from_dict(case_dict([(10.0, 1.0)], damping={"log_decrement": 0.1})).damping.kind \
        == "log_decrement"
    assert cases.from_dict(case_dict([(10.0, 1.0)], damping={"alpha": 1.0})).damping.kind == "rayleigh"
    with pytest.raises(CaseError, match="one damping kind"):
        cases.from_dict(case_dict([(10.0, 1.0)], damping={"c": 5.0, "log_decrement": 0.1}))
    with pytest.raises(CaseError, match=r"damping\.c.*-5"):
        cases.from_dict(case_dict([(10.0, 1.0)], damping={"c": -5.0}))


def test_bad_toml_file(tmp_path):
    p = tmp_path / "broken.toml"
    p.write_text("[beam\nE = 1")
    with pytest.raises(CaseError, match="not valid TOML"):
        cases.load(p)
    with pytest.raises(CaseError, match="neither a file nor a bundled case"):
        cases.load("no_such_case")


def test_a_case_hashes_by_its_content_and_its_cached_hash_stays_in_its_process():
    """The hash is computed once per case (a million-step staircase hashes for seconds), equal
    for equal content, and not pickled: a string's hash differs between processes, so a case
    sent to a worker hashes afresh there (here: under another PYTHONHASHSEED)."""
    import os
    import pickle
    import subprocess
    import sys
    from dataclasses import replace
    case = cases.load("case_study_2")
    again = cases.load("case_study_2")
    assert case is not again and case == again and hash(case) == hash(again)
    assert hash(replace(case, name="other")) != hash(case)
    blob = pickle.dumps(case)
    assert "_content_hash" not in pickle.loads(blob).__dict__
    code = ("import pickle, sys, cases; c = pickle.loads(sys.stdin.buffer.read()); "
            "print(hash(c) == hash(cases.load('case_study_2')))")
    env = {**os.environ, "PYTHONHASHSEED": "12345"}
    out = subprocess.run([sys.executable, "-c", code], input=blob, capture_output=True, env=env, check=True)
    assert out.stdout.strip() == b"True"
