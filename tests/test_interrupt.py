"""SIGTERM (a batch scheduler's time limit) on a real sweep: the workers go with it, nothing
is left half-written, the exit status says so, and the next run resumes to the same numbers."""
import json
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from test_sweep import TINY

# Speeds in the sweep: enough that two workers cannot finish them in the moment between the
# second finished line and the signal (a point takes some 0.3 s), and few, since the test runs
# the whole sweep twice more (was 40: 38 s a signal on 2 busy cores)
SPEEDS = 16

SWEEP = TINY.replace('"tiny_sweep"', '"signal_sweep"').replace("count = 4", f"count = {SPEEDS}")


def children(pid: int) -> list[int]:
    out = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            out.append(int(stat.parent.name))
    return out


def alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def sweep_command(case, out):
    return [sys.executable, "-m", "compare.cli", "sweep", str(case), "--out", str(out), "--workers", "2",
            "--spots", "0"]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    """The sweep run whole, once for both signals (they share an xdist group): the truth a
    resumed sweep must equal."""
    folder = tmp_path_factory.mktemp("uninterrupted")
    case = folder / "signal_sweep.toml"
    case.write_text(SWEEP)
    subprocess.run(sweep_command(case, folder / "whole"), check=True, capture_output=True,
                   cwd=Path(__file__).resolve().parents[1])
    return (folder / "whole" / "signal_sweep" / "sweep.csv").read_text()


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc to find the workers")
@pytest.mark.xdist_group("signal-sweep")
@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_stops_the_workers_keeps_the_finished_points_and_the_resume_is_exact(signum, tmp_path,
                                                                                       uninterrupted):
    case = tmp_path / "signal_sweep.toml"
    case.write_text(SWEEP)
    out = tmp_path / "out"
    log = out / "signal_sweep" / "sweep.jsonl"
    proc = subprocess.Popen(sweep_command(case, out), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True, cwd=Path(__file__).resolve().parents[1])
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and not (log.exists() and log.read_text().count("\n") >= 2):
        time.sleep(0.1)
    workers = children(proc.pid)
    assert workers, "the sweep started no worker processes"
    proc.send_signal(signum)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 128 + signum
    assert "Traceback" not in err and "interrupted by" in err
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and any(alive(p) for p in workers):
        time.sleep(0.1)
    assert not [p for p in workers if alive(p)], "orphan workers"
    assert not list(out.rglob("*.tmp"))
    finished = [json.loads(line) for line in log.read_text().splitlines()]  # every line complete
    assert 2 <= len(finished) < SPEEDS
    subprocess.run(sweep_command(case, out), check=True, capture_output=True, cwd=Path(__file__).resolve().parents[1])
    assert (out / "signal_sweep" / "sweep.csv").read_text() == uninterrupted
