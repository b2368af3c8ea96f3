"""Reliability (issue 32): requests too large for the memory budget are refused before they
allocate, under a real address-space cap; bad paths and values are refused in one line with
exit 2 and no traceback; a study writes its outputs all together or not at all."""
import json
import os
import subprocess
import sys
import textwrap
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

import cases
from cases import CaseError, budget
from compare import methods
from compare.cli import main
from compare.io import staged, write_atomic
from helpers import case_dict, to_toml

ROOT = Path(__file__).resolve().parents[1]
# the address-space cap the refusals run under: an allocation that slips past the budget
# fails the test (MemoryError, exit 1) instead of taking the machine's memory
CAP = 3 * 1024**3
BUDGET = "1G"


def bundled(name: str) -> str:
    return (resources.files("cases") / f"{name}.toml").read_text()


def capped(argv, tmp_path):
    """The CLI in a fresh process under RLIMIT_AS = CAP with the budget BUDGET: (status, stderr)."""
    code = textwrap.dedent(f"""
        import resource, sys
        resource.setrlimit(resource.RLIMIT_AS, ({CAP}, {CAP}))
        from compare.cli import main
        sys.exit(main({list(argv)!r}))
    """)
    env = {**os.environ, budget.BUDGET_ENV: BUDGET, "PYTHONPATH": str(ROOT), "OPENBLAS_NUM_THREADS": "1"}
    done = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True,
                          timeout=300)
    return done.returncode, done.stderr.strip().splitlines()


def long_vehicle_train(tmp_path) -> str:
    text = bundled("vehicle_case_study_2").replace(
        "k_contact = 2.0e9", "k_contact = 2.0e9\noffsets = [" + ", ".join(f"{2.5 * i:g}" for i in range(10_000)) + "]")
    path = tmp_path / "long_vehicle_train.toml"
    path.write_text(text)
    return str(path)


def many_steps(tmp_path) -> str:
    d = case_dict([(1.0, 1.0)])
    del d["foundation"]
    d["transition"] = {"k_from": 20e6, "k_to": 40e6, "length": 20.0, "shape": "steps", "steps": 1_000_000,
                       "before": 100.0, "beam_length": 230.0}
    path = tmp_path / "many_steps.toml"
    path.write_text(to_toml(d))
    return str(path)


GM = ["--method", "global-modes"]
# each request as the issue measured it (allocated before: 7.45 GiB to 4.35 PiB), the setting named
OVERSIZED = [
    (lambda p: ["modes", "case_study_1", "--count", "1000000000"], "modes: 1000000000 global modes"),
    (lambda p: ["run", "design_bridge_approach", *GM, "--staircase", "1000000000", "--v", "80"], "staircase: "),
    (lambda p: ["design", "design_bridge_approach", "--speeds", "50,100,1e9", "--out", "d"], "speeds: "),
    # 1.3 million modes at 1e6 m/s: their work (global_modes.WORK_PER_MODE_SEGMENT) is sized first
    (lambda p: ["design", "design_bridge_approach", "--v", "1e6", "--out", "d"], "modes: "),
    (lambda p: ["run", "train_case_study_2", *GM, "--envelope", "--envelope-window", "5,1e9"], "envelope: "),
    (lambda p: ["run", "train_case_study_2", *GM, "--envelope", "--period-samples", "1000000000"], "envelope: "),
    (lambda p: ["run", many_steps(p), *GM, "--v", "50", "--positions", "0"], "modes: "),
    (lambda p: ["run", long_vehicle_train(p), *GM, "--v", "83.33", "--positions", "0"], "vehicle.offsets: "),
    (lambda p: ["run", long_vehicle_train(p), "--method", "fem", "--v", "83.33", "--positions", "0"],
     "vehicle.offsets: "),
    (lambda p: ["run", "case_study_2", *GM, "--points", "100000000"], "points: "),
    (lambda p: ["run", "case_study_2", "--method", "fem", "--element-size", "1e-7"], "element_size: "),
    (lambda p: ["run", "train_case_study_2", "--method", "fem", "--dt", "1e-9"], "dt: "),
    (lambda p: ["modes", "case_study_2", "--shapes", "10", "--samples", "1000000000"], "--samples: "),
]


@pytest.mark.parametrize("argv, needle", OVERSIZED, ids=[
    "modes-count", "staircase", "design-speed-count", "design-speed-1e6", "envelope-window", "period-samples",
    "transition-steps", "vehicle-train-global-modes", "vehicle-train-fem", "points", "element-size", "fe-train-steps",
    "samples"])
def test_a_request_over_the_memory_budget_is_refused_before_it_allocates(tmp_path, argv, needle):
    status, err = capped(argv(tmp_path), tmp_path)
    assert status == 2, err[-3:]
    assert len(err) == 1 and needle in err[0] and "over the memory budget of 1.0 GiB" in err[0], err
    assert not (tmp_path / "d").exists()  # a refused study leaves nothing behind, not even its log


def test_the_budget_is_the_memory_flag_or_the_environment_or_half_the_machine(monkeypatch, capsys):
    monkeypatch.delenv(budget.BUDGET_ENV, raising=False)
    pages = os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    assert budget.budget_bytes() == int(pages / 2)
    monkeypatch.setenv(budget.BUDGET_ENV, "512M")
    assert budget.budget_bytes() == 512 * 1024**2
    assert main(["modes", "case_study_1", "--count", "2000000", "--memory", "100M"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "over the memory budget of 100.0 MiB" in err[0]


@pytest.mark.parametrize("argv, needle", [
    (["--memory", "-3"], "--memory: must be a positive size"),
    (["--memory", "lots"], "--memory: must be a positive size in bytes, optionally with K, M, G or T"),
    (["--memory", "inf"], "--memory: must be a positive size"),
])
def test_a_bad_memory_budget_is_refused_in_one_line(capsys, argv, needle):
    assert main(["info", "case_study_1", *argv]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0]


def test_a_long_train_with_few_axles_on_the_beam_stays_within_one_block_of_memory(tmp_path):
    """A 20 000-axle train 1 m apart (20 km) over a 60 m track, its leading axle 50 m in: the
    snapshot is the sum of the 51 axles that have entered, each a one-force run at its own
    position (the superposition's definition, computed here), and the unit solve is asked for
    those 51 own times alone, whatever the train's length."""
    d = case_dict([(30.0, 20e6), (30.0, 40e6)], damping={"c": 2 * 0.1 * np.sqrt(20e6 * 119.87)})
    d["load"] = {"v": 100.0, "axles": [{"offset": float(i), "P": 1e4} for i in range(20_000)]}
    case = cases.from_dict(d)
    res = methods.solve(case, "global-modes", positions=[20.0], points=121)
    one = cases.from_dict({**d, "load": {"v": 100.0, "P": 1e4}})
    # the leading axle at 20 m: axle j (1 m behind each) at 20 - j m, entered if >= -30 m
    behind = [20.0 - j for j in range(51)]
    runs = methods.solve(one, "global-modes", positions=behind, points=121)
    assert res.numerics["unit_times"] == 51
    np.testing.assert_allclose(res.w[0], runs.w.sum(axis=0), rtol=0, atol=1e-12 * np.abs(runs.w).max())


def test_a_train_s_delayed_times_are_sized_before_they_are_made(monkeypatch):
    """Snapshots x axles of delayed times: 20 positions of a 2000-axle train need about 1.8 MiB
    of work arrays, over a 1 MiB budget (the snapshots at 41 points and the modes' work fit)."""
    monkeypatch.setenv(budget.BUDGET_ENV, "1M")
    d = case_dict([(30.0, 20e6), (30.0, 40e6)])
    d["load"] = {"v": 100.0, "axles": [{"offset": 0.01 * i, "P": 1e3} for i in range(2000)]}
    with pytest.raises(CaseError, match=r"positions: 20 snapshots of 2000 axles' delayed times need about"):
        methods.solve(cases.from_dict(d), "global-modes", positions=list(np.linspace(-29.0, 29.0, 20)), points=41)


# -- paths ------------------------------------------------------------------------------------
@pytest.mark.parametrize("suffix", [".toml", ""])
@pytest.mark.parametrize("command", [["info"], ["run", "--method", "global-modes"]])
def test_a_binary_case_file_is_refused_in_one_line(tmp_path, capsys, suffix, command):
    path = tmp_path / f"binary{suffix}"
    path.write_bytes(bytes(range(128, 256)) + b"\x00\x01")
    assert main([command[0], str(path), *command[1:]]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and str(path) in err[0] and "not a TOML text file" in err[0]


@pytest.mark.parametrize("where, needle", [
    (lambda p: p / "file" / "out.json", "is a file, not a folder"),
    (lambda p: p / "file" / "deeper" / "out.json", "is a file, not a folder"),
    (lambda p: p, "is a folder; give a file name"),
])
@pytest.mark.parametrize("command", [["info", "case_study_1"], ["methods"],
                                     ["run", "case_study_1", "--method", "steady-state", "--points", "11"],
                                     ["modes", "case_study_1", "--count", "5"]])
def test_a_json_path_that_cannot_be_written_is_refused_in_one_line(tmp_path, capsys, where, needle, command):
    (tmp_path / "file").write_text("already here")
    target = where(tmp_path)
    assert main([*command, "--json", str(target)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("beamjump: error: --json: ") and needle in err[0]
    assert (tmp_path / "file").read_text() == "already here"


@pytest.mark.parametrize("command", [["design", "design_bridge_approach", "--v", "90"],
                                     ["sweep", "sweep_soft_to_strong_2"], ["report", "homogeneous_pinned"],
                                     ["spectrum", "spectrum_uic60"]])
def test_an_output_folder_that_is_a_file_is_refused_before_any_work(tmp_path, capsys, command):
    out = tmp_path / "taken"
    out.write_text("a file")
    assert main([*command, "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--out: " in err[0] and "exists and is not a folder" in err[0]


def test_a_write_that_fails_names_its_path_and_leaves_no_temporary(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(CaseError, match="cannot be written"):
        write_atomic(tmp_path / "file" / "a.csv", "1")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["file"]


def test_staged_outputs_appear_all_together_or_not_at_all(tmp_path):
    with staged(tmp_path / "study") as stage:
        write_atomic(stage / "a.csv", "1")
        write_atomic(stage / "b.json", "{}")
    assert sorted(p.name for p in (tmp_path / "study").iterdir()) == ["a.csv", "b.json"]
    with pytest.raises(ValueError):
        with staged(tmp_path / "study") as stage:
            write_atomic(stage / "a.csv", "2")
            raise ValueError("inf is not JSON")
    assert (tmp_path / "study" / "a.csv").read_text() == "1"  # the old outputs stand, untouched
    assert sorted(p.name for p in (tmp_path / "study").iterdir()) == ["a.csv", "b.json"]


@pytest.mark.parametrize("line", ["[1, 2]", "3", '"text"', '{"length": 5.0}', "null"])
def test_a_design_log_line_that_is_json_but_not_a_result_is_refused_by_its_number(tmp_path, capsys, line):
    folder = tmp_path / "out" / "design_bridge_approach"
    folder.mkdir(parents=True)
    (folder / "design.jsonl").write_text('{"cut by an interrupt\n' + line + "\n")
    assert main(["design", "design_bridge_approach", "--v", "90", "--lengths", "0", "--out",
                 str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "design.jsonl: line 2 is not a study's row" in err[0]


# -- values -----------------------------------------------------------------------------------
@pytest.mark.parametrize("start", [100.0, -31.0, 30.0])
def test_a_steady_entry_off_the_beam_is_refused_by_name(start):
    d = case_dict([(30.0, 20e6), (30.0, 40e6)], report={"steady_entry": start})
    with pytest.raises(CaseError, match=r"report.steady_entry: load.start: a steady entry needs a start"):
        cases.from_dict(d)


def test_the_loader_refuses_an_unreadable_case_by_its_path(tmp_path, capsys):
    folder = tmp_path / "a.toml"
    folder.mkdir()
    assert main(["info", str(folder)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no such file" in err[0]


def test_the_design_findings_json_is_made_before_anything_is_written(tmp_path, monkeypatch):
    """A findings table JSON cannot hold (here: made so on purpose) leaves no design.csv or
    figure beside a missing findings.json."""
    from compare import design

    real = design.findings

    def poisoned(*args):
        found = real(*args)
        found["poison"] = float("inf")
        return found

    monkeypatch.setattr(design, "findings", poisoned)
    out = tmp_path / "out"
    with pytest.raises(ValueError):
        design.main("design_bridge_approach", lengths=[0.0], shapes=["linear"], speeds=[90.0], out=str(out),
                    workers=1)
    folder = out / "design_bridge_approach"
    assert sorted(p.name for p in folder.iterdir()) == ["design.jsonl"]  # the resumable log alone
    assert json.loads((folder / "design.jsonl").read_text().splitlines()[0])["row"]["length"] == 0.0
