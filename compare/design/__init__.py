"""The transition design study: how long, and of what shape, must a graded zone be?

For each zone length and shape of a case's ``[transition]`` (:mod:`cases.transition`), at
each speed: the largest downward and upward deflection within ``margin`` m of the zone over
the passage (one force, or the case's train: its envelope), each as an amplification over the
homogeneous steady state of the local stiffness. Then, per shape and speed, the length that
brings the amplification within 1 + target, and every pair of lengths where a longer zone did
worse (:mod:`.findings`).

One concern a module: :mod:`.compute` (one grading at every speed, on a worker),
:mod:`.findings`; the executors and the resumable log are the sweeps'
(:mod:`compare.sweep.execute`, :mod:`compare.sweep.persist`): each finished grading is one
line of ``design.jsonl``, so an interrupted study resumes where it stopped, and a line made
with other speeds or margin is recomputed.
"""
from __future__ import annotations

import csv
import functools
import io
import json
import time
from pathlib import Path

from cases import CaseError, load
from cases.transition import parse_shape

from .. import figures
from ..io import write_atomic, write_json
from ..progress import Progress
from ..sweep import execute, persist
from . import compute
from .findings import QUANTITIES, conclusions, findings

LOG = "design.jsonl"
DEFAULT_LENGTHS = (0.0, 5.0, 10.0, 20.0, 30.0)
DEFAULT_SHAPES = ("linear", "cosine", "steps3")
DEFAULT_TARGET = 0.10
DEFAULT_MARGIN = 10.0  # m either side of the zone: "near the transition", as the train sweep's junction
FIGURE_SPEEDS = 4  # speeds drawn against length (more: the amplification against speed too)


def gradings(lengths, shapes) -> list[tuple[float, str, int]]:
    """(length, shape, steps) to compute: every length x shape, the sudden jump once."""
    out, parsed = [], [parse_shape(s) for s in shapes]
    if not parsed:
        raise CaseError("shapes: give at least one shape (linear, cosine, stepsN), got none")
    if not len(lengths):
        raise CaseError("lengths: give at least one zone length, got none")
    for length in sorted(set(float(x) for x in lengths)):
        if length < 0:
            raise CaseError(f"lengths: a zone length must be >= 0, got {length:g}")
        items = [(length, "linear", 0)] if length == 0 else [(length, shape, steps) for shape, steps in parsed]
        out += items
    return out


def _key(item) -> str:
    return f"{item[0]:g}|{compute.label(*item)}"


def _read(log: Path, speeds, margin) -> dict:
    done = {}
    if log.exists():
        for line in log.read_text().splitlines():
            try:
                res = json.loads(line)
            except json.JSONDecodeError:
                continue  # cut by an interruption: recomputed
            if res.get("speeds") == list(speeds) and res.get("margin") == margin:
                done[f"{res['length']:g}|{res['shape']}"] = res
    return done


def run_design(case_ref: str, lengths, shapes, speeds, margin: float = DEFAULT_MARGIN, out="designs",
               workers: int = 2, scheduler=None, stream=None) -> list[dict]:
    """Every grading at every speed, resuming from ``out/<case>/design.jsonl``."""
    case = load(case_ref)
    items = gradings(lengths, shapes)
    for length, shape, steps in items:  # every zone must fit the beam: refused before any work
        compute.graded_case(case, length, shape, steps)
    speeds = [float(v) for v in speeds]
    if not speeds or any(not (v > 0) for v in speeds):
        raise CaseError(f"v: the design study needs positive speeds, got {speeds!r}")
    if not margin > 0:
        raise CaseError(f"margin: must be positive, got {margin!r}")
    if case.damping.kind not in ("none", "viscous"):  # the reference is the steady state's beam
        raise CaseError(f"damping: the design study's steady-state reference needs damping none or c, got "
                        f"{case.damping.kind}")
    tables = tuple(compute.steady_table(compute.graded_case(case, 0.0, "linear"), v) for v in speeds)
    folder = Path(out) / case.name
    folder.mkdir(parents=True, exist_ok=True)
    log = folder / LOG
    done = _read(log, speeds, margin)
    todo = [item for item in items if _key(item) not in done]
    work = functools.partial(compute.grading, speeds=tuple(speeds), tables=tables, margin=margin)
    bar = Progress(len(todo), stream)
    finished = execute.rows(work, case_ref, todo, workers, scheduler)
    try:
        with open(log, "a") as fh:
            for res in finished:
                res |= {"speeds": speeds, "margin": margin}
                persist.append(fh, res)
                done[f"{res['length']:g}|{res['shape']}"] = res
                bar.step(f"{case.name} {res['shape']} {res['length']:g} m")
    finally:
        finished.close()
    return [done[_key(item)] for item in items]


def write_outputs(case, results, shapes, speeds, target, out) -> dict:
    folder = Path(out) / case.name
    buf = io.StringIO()
    writer = csv.writer(buf)
    writer.writerow(["length (m)", "shape", "v (m/s)"] + [c for q in QUANTITIES for c in (
        f"max {q} (m)", f"{q} at (m)", f"amplification {q}", f"amplification {q} at (m)")])
    for res in results:
        for r in res["rows"]:
            writer.writerow([res["length"], res["shape"], r["v"]] + [r[c] for q in QUANTITIES for c in (
                q, f"{q}_at", f"amplification_{q}", f"amplification_{q}_at")])
    write_atomic(folder / "design.csv", buf.getvalue())
    found = findings(results, shapes, speeds, target)
    drawn = speeds if len(speeds) <= FIGURE_SPEEDS else [speeds[round(i * (len(speeds) - 1) / (FIGURE_SPEEDS - 1))]
                                                         for i in range(FIGURE_SPEEDS)]
    figures.design_lengths(folder / "design.png", case, results, shapes, drawn, target)
    if len(speeds) > FIGURE_SPEEDS:
        figures.design_speeds(folder / "design_speeds.png", case, results, target)
    write_json(folder / "findings.json", found)
    return found


def main(case_ref, lengths=DEFAULT_LENGTHS, shapes=DEFAULT_SHAPES, speeds=None, target=DEFAULT_TARGET,
         margin=DEFAULT_MARGIN, out="designs", workers=2, scheduler=None) -> int:
    t0 = time.perf_counter()
    case = load(case_ref)
    if speeds is None:
        speeds = sorted({run.v for run in case.runs})
        if not speeds:
            raise CaseError(f"v: case {case.name!r} has no [[runs]]; give the speeds (--v or --speeds)")
    if not target > 0:
        raise CaseError(f"target: must be a positive fraction (0.1 = within 10 %), got {target!r}")
    labels = [compute.label(1.0, *parse_shape(s)) for s in shapes]
    results = run_design(case_ref, lengths, shapes, speeds, margin, out, workers, scheduler)
    found = write_outputs(case, results, labels, [float(v) for v in speeds], target, out)
    text = "\n".join(conclusions(case, found, labels, [float(v) for v in speeds], time.perf_counter() - t0)) + "\n"
    write_atomic(Path(out) / case.name / "design_report.md", text)
    print(text)
    print(f"design study written to {out}/{case.name}/ in {time.perf_counter() - t0:.1f} s")
    return 0
