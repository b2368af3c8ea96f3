"""The compare layer: metrics on synthetic inputs with known answers, and a real report."""
import json

import numpy as np
import pytest

import cases
from compare import frequencies, mac, metrics
from compare.cli import main
from helpers import two_segment_toml


def test_identical_curves_give_zero_and_a_shift_gives_the_shift():
    x = np.linspace(-50, 50, 1001)
    w = 1e-3 * np.exp(-0.1 * x**2) * np.cos(x)
    d = metrics.discrepancy(w, w, x)
    assert d["max_abs"] == 0 and d["max_rel"] == 0 and d["l2_rel"] == 0
    d = metrics.discrepancy(w, w + 2e-5, x)
    assert d["max_abs"] == pytest.approx(2e-5, rel=1e-12)
    assert d["max_rel"] == pytest.approx(2e-5 / np.abs(w).max(), rel=1e-12)
    assert d["peak_down_diff"] == pytest.approx(2e-5, rel=1e-9)
    assert d["peak_up_diff"] == pytest.approx(-2e-5, rel=1e-9)


def test_permuted_modes_give_exactly_the_permuted_swaps():
    rng = np.random.default_rng(1)
    x = np.linspace(0, 1, 400)
    shapes = np.array([np.sin(j * np.pi * x) for j in range(1, 31)])
    perm = np.arange(30)
    perm[[2, 7]] = perm[[7, 2]]
    perm[[11, 12, 13]] = perm[[13, 11, 12]]
    other = shapes[perm] * rng.choice([-1, 1], 30)[:, None]  # signs must not matter
    partner, rel, M, sw = frequencies.match(np.arange(1.0, 31.0), shapes, np.arange(1.0, 31.0)[perm],
                                            other, np.ones(x.size))
    assert np.array_equal(partner, np.argsort(perm))
    assert np.allclose(rel, 0)
    moved = sorted(i + 1 for i in range(30) if np.argsort(perm)[i] != i)
    assert sw["count"] == len(moved) == 5 and [p[0] for p in sw["pairs"]] == moved
    assert sw["lowest_swapped"] == 3 and sw["weak"] == []


def test_weak_matches_are_flagged():
    a = np.eye(3)
    b = np.array([[1, 0, 0], [0, 0.6, 0.8], [0, 0.8, -0.6]])
    sw = mac.swaps(mac.assign(mac.mac(a, b)), mac.mac(a, b))
    assert [w[0] for w in sw["weak"]] == [2, 3]


def test_fe_results_are_resampled_with_their_hermite_cubics():
    xn = np.linspace(0, 10, 6)
    f, df = (lambda z: z**3 - 2 * z), (lambda z: 3 * z**2 - 2)
    res = cases.RunResult("fem", 1.0, xn, np.array([0.0]), f(xn)[None, :], extra={"slopes": df(xn)[None, :]})
    x = np.linspace(0, 10, 97)
    assert np.allclose(metrics.resample(res, x)[0], f(x), atol=1e-12)


def small_case(tmp_path):
    text = two_segment_toml("small", (40.0, 40.0), (20e6, 40e6), 150.0, 5e3, """
[[runs]]
v = 150.0
positions = [-5.0, 3.0]
[tolerances]
displacement = 0.01
analytic = 0.001
""")
    p = tmp_path / "small.toml"
    p.write_text(text)
    return p


def test_report_of_a_small_case(tmp_path):
    path = small_case(tmp_path)
    out = tmp_path / "rep"
    assert main(["report", str(path), "--out", str(out)]) == 0
    m = json.loads((out / "small" / "metrics.json").read_text())
    assert m["verdict"] == "pass"
    run = m["runs"][0]
    assert run["positions"] == [-5.0, 3.0]
    pair = run["pairs"]["global-modes vs half-beams"]
    assert pair["verdict"] == "pass" and pair["worst_max_rel"] < 1e-3
    assert run["pairs"]["global-modes vs fem"]["worst_max_rel"] < 1e-2
    assert "homogeneous" in m["skipped"]
    assert m["spectrum"]["swaps"]["count"] == 0
    text = (out / "small" / "report.md").read_text()
    for fig in ("deflections_v150.png", "space_time_v150.png", "frequency_error.png", "mac.png"):
        assert (out / "small" / fig).stat().st_size > 1000 and f"]({fig})" in text
    assert not list((out / "small").glob(".*.tmp"))


def test_failed_tolerance_exits_nonzero(tmp_path):
    path = small_case(tmp_path)
    path.write_text(path.read_text().replace("displacement = 0.01", "displacement = 1e-9"))
    assert main(["report", str(path), "--out", str(tmp_path / "rep")]) == 1
    m = json.loads((tmp_path / "rep" / "small" / "metrics.json").read_text())
    assert m["verdict"] == "fail"
    assert m["runs"][0]["pairs"]["global-modes vs fem"]["verdict"] == "fail"


def test_work_in_processes_returns_in_order_and_counts_every_posted_step():
    from compare.sweep.execute import in_processes
    from helpers import posting_square
    posted = []
    assert in_processes(posting_square, [3, 1, 2], 2, posted.append) == [9, 1, 4]
    assert sorted(posted) == ["1 a", "1 b", "2 a", "2 b", "3 a", "3 b"]


def test_a_worker_s_bad_input_is_raised_in_the_parent_as_itself():
    from compare.sweep.execute import in_processes
    from helpers import refusing_odd
    with pytest.raises(cases.CaseError, match="item: refused 5"):  # the only refused one
        in_processes(refusing_odd, [2, 5, 4], 2)


def test_a_report_in_two_processes_starts_the_heavier_case_first_and_keeps_each_case_s_numbers(tmp_path, capsys):
    # a two-axle train is heavier than a single force (compare.report.heavier_first), so the
    # processes take the cases in the other order; the summary must still give each case its own
    small = small_case(tmp_path)
    train = tmp_path / "pair.toml"
    train.write_text(two_segment_toml("pair", (40.0, 40.0), (20e6, 40e6), 120.0, 5e3, """
[[runs]]
v = 120.0
positions = [-5.0, 3.0]
""").replace("P = 166.8e3\n", "axles = [{offset = 0.0, P = 80e3}, {offset = 3.0, P = 80e3}]\n"))
    from compare import report
    chosen = [cases.load(small), cases.load(train)]
    assert report.heavier_first(chosen) == [1, 0]
    assert main(["report", str(small), str(train), "--out", str(tmp_path / "rep"), "--workers", "2"]) == 0
    rows = [line.split() for line in capsys.readouterr().out.splitlines() if line.startswith(("small ", "pair "))]
    assert {(r[0], float(r[1])) for r in rows} == {("small", 150.0), ("pair", 120.0)}
    for name, v in (("small", 150.0), ("pair", 120.0)):
        assert json.loads((tmp_path / "rep" / name / "metrics.json").read_text())["runs"][0]["v"] == v


def test_report_workers_below_one_are_refused(capsys):
    from compare.cli import main
    assert main(["report", "cantilever", "--workers", "0"]) == 2
    assert "--workers: must be >= 1, got 0" in capsys.readouterr().err
