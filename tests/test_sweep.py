"""Sweeps: executors agree, interrupted sweeps resume, maxima agree with the FE envelope."""
import json

import numpy as np
import pytest

import cases
from compare import sweep
from helpers import two_segment_toml

TINY = two_segment_toml("tiny_sweep", (40.0, 40.0), (20e6, 40e6), 200.0, 5e3, """
[sweep]
v_min = 150.0
v_max = 450.0
count = 4
exclude = 10.0
""")


@pytest.fixture
def tiny(tmp_path):
    p = tmp_path / "tiny_sweep.toml"
    p.write_text(TINY)
    return str(p)


def test_resume_computes_only_the_missing_points(tiny, tmp_path, monkeypatch):
    out = tmp_path / "out"
    first = sweep.run_sweep(tiny, out, workers=1, limit=2)  # "interrupted" after two points
    assert len(first) == 2
    log = out / "tiny_sweep" / "sweep.jsonl"
    with open(log, "a") as fh:
        fh.write('{"v": 300.0, "soft_do')  # a line cut by the interruption
    calls = []
    real = sweep.point
    monkeypatch.setattr(sweep, "point", lambda ref, v: calls.append(v) or real(ref, v))
    rows = sweep.run_sweep(tiny, out, workers=1)
    assert len(rows) == 4 and len(calls) == 2
    assert sorted(calls) == sorted(set(np.linspace(150, 450, 4)) - {r["v"] for r in first})
    assert rows[:2] == first


def test_process_pool_gives_the_same_numbers(tiny, tmp_path):
    serial = sweep.run_sweep(tiny, tmp_path / "a", workers=1)
    pooled = sweep.run_sweep(tiny, tmp_path / "b", workers=2)
    assert serial == pooled


def test_dask_local_cluster_gives_the_same_numbers(tiny, tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    serial = sweep.run_sweep(tiny, tmp_path / "a", workers=1)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True) as cluster, \
            distributed.Client(cluster) as client:
        rows = sweep.run_sweep(tiny, tmp_path / "d", scheduler=client)
    assert rows == serial


def test_maxima_agree_with_the_fe_envelope_and_the_steady_state_far_away(tiny):
    row = sweep.point(tiny, 250.0)
    check = sweep.spot_check(tiny, 250.0, row)
    assert check["fem"] < 0.02 and check["half-beams"] < 0.02
    # with damping, far from the change the maxima cannot fall below the local steady state much
    assert row["soft_down"] >= 0.97 * row["ss_soft_down"]


def test_outputs_and_findings(tiny, tmp_path):
    rows = sweep.run_sweep(tiny, tmp_path, workers=1)
    case = cases.load(tiny)
    found = sweep.write_outputs(case, rows, tmp_path)
    csv = (tmp_path / "tiny_sweep" / "sweep.csv").read_text().splitlines()
    assert csv[0].startswith("v (m/s),soft_down (m)") and len(csv) == 5
    assert set(found["max"]) == set(sweep.KEYS)
    assert (tmp_path / "tiny_sweep" / "sweep.png").stat().st_size > 1000
    assert json.loads((tmp_path / "tiny_sweep" / "findings.json").read_text())["max"] == found["max"]


def test_local_maxima():
    v = np.arange(7.0)
    assert sweep.local_maxima(v, [0, 2, 1, 5, 1, 3, 0]) == [3, 5, 1]


def test_sweep_section_validation():
    d = {"beam": {"E": 1.0, "I": 1.0, "mu": 1.0}, "foundation": [{"length": 1.0, "k": 1.0}],
         "supports": {"left": "pinned", "right": "pinned"}, "load": {"P": 1.0, "v": 1.0},
         "sweep": {"v_min": 5.0, "v_max": 2.0, "count": 3}}
    with pytest.raises(cases.CaseError, match="sweep.v_max"):
        cases.from_dict(d)
    d["sweep"] = {"v_min": 1.0, "v_max": 2.0, "count": 1}
    with pytest.raises(cases.CaseError, match="sweep.count"):
        cases.from_dict(d)


def test_a_vehicle_sweep_keeps_each_tracks_contact_force_as_the_fe_carries_it(tmp_path):
    """A vehicle sweep over its own short track (with a dip) and a lent copy without the dip: at
    each speed the sweep's peak and minimum contact force on its own track agree with an FE run
    of the vehicle within 1 % of the force's range, the lent copy is found as the track without
    the irregularities."""
    from compare.sweep import vehicles as vehicle_sweep
    track = tmp_path / "plain.toml"
    track.write_text(SHORT_TRACK)
    case_file = tmp_path / "dipped.toml"
    case_file.write_text(SHORT_TRACK.replace('name = "plain"', 'name = "dipped"') + VEHICLE_SWEEP.format(track=track))
    rows = sweep.run_sweep(str(case_file), tmp_path / "out", workers=1)
    found = vehicle_sweep.write_outputs(cases.load(str(case_file)), rows, tmp_path / "out")
    assert [r["v"] for r in rows] == [80.0, 120.0]
    assert found["irregularities"]["without"] == "plain"
    for row in rows:
        check = vehicle_sweep.spot_check(str(case_file), row)
        assert check["peak"] < 1e-2 and check["min"] < 1e-2
    assert (tmp_path / "out" / "dipped" / "sweep.png").stat().st_size > 10_000


SHORT_TRACK = """
name = "plain"
[beam]
E = 210e9
I = 6110e-8
mu = 119.87
[[foundation]]
length = 30.0
k = 20e6
[[foundation]]
length = 30.0
k = 40e6
[supports]
left = "pinned"
right = "pinned"
"""

VEHICLE_SWEEP = """
[load]
v = 100.0
[vehicle]
kind = "oscillator"
m_wheel = 1800.0
m_body = 15203.0
k_suspension = 6.0e5
c_suspension = 3.0e4
k_contact = 2.0e9
[[irregularity]]
kind = "cosine_dip"
position = 2.0
length = 4.0
depth = 0.002
[sweep]
v_min = 80.0
v_max = 120.0
count = 2
exclude = 20.0
tracks = ["{track}"]
"""
