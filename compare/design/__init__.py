"""The transition design study: how long, and of what shape, must a graded zone be?

For each zone length and shape of a case's ``[transition]`` (:mod:`cases.transition`), at
each speed: the largest downward and upward deflection within ``margin`` m of the zone over
the passage (one force, or the case's train: its envelope), each as an amplification over the
homogeneous steady state of the local stiffness. Then, per shape and speed, the length that
brings the amplification within 1 + target, and every pair of lengths where a longer zone did
worse (:mod:`.findings`).

One concern a module: :mod:`.compute` (one grading at every speed, on a worker),
:mod:`.findings`; the study is :class:`Design` on the Study protocol, whose executor and
resumable log are every study's (:func:`compare.study.run`): each finished grading is one line
of ``design.jsonl``, so an interrupted study resumes where it stopped, and a line made with
other speeds or margin, or from an edited case, is recomputed.
"""
from __future__ import annotations

import csv
import io
import math
import time
from pathlib import Path

from cases import CaseError, budget, load
from cases.transition import parse_shape

from .. import figures, study
from ..io import check_folder, write_atomic
from . import compute
from .findings import QUANTITIES, conclusions, findings
DEFAULT_LENGTHS = (0.0, 5.0, 10.0, 20.0, 30.0)
DEFAULT_SHAPES = ("linear", "cosine", "steps3")
DEFAULT_TARGET = 0.10
DEFAULT_MARGIN = 10.0  # m either side of the zone: "near the transition", as the train sweep's junction
FIGURE_SPEEDS = 4  # speeds drawn against length (more: the amplification against speed too)
# bytes a speed holds in a study: its steady-state table (STEADY_NODES stiffnesses, two
# extremes) and one row per grading, as Python floats in lists and dicts (an estimate for the
# memory budget, about 17 x 3 + 9 floats at ~30 bytes each, doubled for the containers)
BYTES_PER_SPEED = 4096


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


def _finite_positive(value, field: str, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
        raise CaseError(f"{field}: must be {what}, got {value!r}")
    return float(value)


def check_speeds(speeds) -> list[float]:
    """The study's speeds: at least one, each a finite positive number (m/s)."""
    speeds = list(speeds)
    if not speeds:
        raise CaseError("v: the design study needs at least one speed, got none")
    for i, v in enumerate(speeds):
        _finite_positive(v, f"v[{i}]" if len(speeds) > 1 else "v", "a finite positive speed (m/s)")
    return [float(v) for v in speeds]


def check_margin(margin) -> float:
    return _finite_positive(margin, "margin", "a finite positive distance (m either side of the zone)")


def check_target(target) -> float:
    return _finite_positive(target, "target", "a finite positive fraction (0.1 = within 10 %)")


class Design(study.Study):
    """The design study on the Study protocol (:mod:`compare.study`): one item per grading
    (length, shape, steps), each a row of every speed; :func:`compare.study.run` owns the log,
    the workers and the outputs. CLI-only (``beamjump design``): no bundled case has a
    ``[design]`` table, so ``beamjump report`` does not run it."""

    name, table = "design", "design"

    def settings(self, case, overrides=None) -> dict:
        given = {k: v for k, v in (overrides or {}).items() if v is not None}
        speeds = given.get("speeds")
        if speeds is None:
            speeds = sorted({run.v for run in case.runs})
            if not speeds:
                raise CaseError(f"v: case {case.name!r} has no [[runs]]; give the speeds (--v or --speeds)")
        speeds = check_speeds(speeds)
        margin = check_margin(given.get("margin", DEFAULT_MARGIN))
        target = check_target(given.get("target", DEFAULT_TARGET))
        shapes = list(given.get("shapes", DEFAULT_SHAPES))
        items = gradings(given.get("lengths", DEFAULT_LENGTHS), shapes)
        for length, shape, steps in items:  # every zone must fit the beam: refused before any work
            compute.graded_case(case, length, shape, steps)
        if case.damping.kind not in ("none", "viscous"):  # the reference is the steady state's beam
            raise CaseError(f"damping: the design study's steady-state reference needs damping none or c, got "
                            f"{case.damping.kind}")
        budget.require_bytes(len(speeds) * BYTES_PER_SPEED, "v", f"{len(speeds)} speeds' tables and rows")
        compute.size(case, items, speeds, margin)
        return {"lengths": sorted({length for length, _, _ in items}), "shapes": shapes, "speeds": speeds,
                "margin": margin, "target": target}

    def rows_depend_on(self, settings: dict) -> dict:
        """A grading's row depends on the speeds and the margin only: a log made for other
        lengths, shapes or target keeps its gradings."""
        return {"speeds": settings["speeds"], "margin": settings["margin"]}

    def items(self, case, settings) -> list:
        return [list(item) for item in gradings(settings["lengths"], settings["shapes"])]

    @staticmethod
    def key(item) -> str:
        return f"{item[0]:g}|{compute.label(*item)}"

    compute = staticmethod(compute.grading_item)

    def findings(self, case, settings, rows) -> dict:
        return findings(ordered(self, case, settings, rows), labels(settings["shapes"]), settings["speeds"],
                        settings["target"])

    def write(self, folder, case, settings, rows, found) -> None:
        write_outputs(case, ordered(self, case, settings, rows), labels(settings["shapes"]), settings["speeds"],
                      settings["target"], folder)

    def section(self, case, settings, found) -> list[str]:
        return conclusions(case, found, labels(settings["shapes"]), settings["speeds"])

    def captions(self, found) -> list[tuple[str, str]]:
        return [("design.png", "The amplification over the local steady state against the zone's length, per "
                               "shape and speed.")]


STUDY = Design()


def labels(shapes) -> list[str]:
    """The shapes as the findings name them (``steps3``, ``linear``, ...)."""
    return [compute.label(1.0, *parse_shape(s)) for s in shapes]


def ordered(design: Design, case, settings: dict, rows: list[dict]) -> list[dict]:
    """The gradings' rows in the order of the items (the log's may differ; a row names its
    length and shape label as the item's key does)."""
    by_key = {f"{r['length']:g}|{r['shape']}": r for r in rows}
    return [by_key[design.key(item)] for item in design.items(case, settings)]


def run_design(case_ref: str, lengths, shapes, speeds, margin: float = DEFAULT_MARGIN, out="designs",
               workers: int = 2, scheduler=None, stream=None, target: float = DEFAULT_TARGET) -> list[dict]:
    """Every grading at every speed, resuming from ``out/<case>/design.jsonl``, with the outputs
    (:func:`compare.study.run`): the gradings' rows in the order of the items."""
    case = load(case_ref)
    overrides = {"lengths": lengths, "shapes": shapes, "speeds": speeds, "margin": margin, "target": target}
    settings, rows, _ = study.run(STUDY, case, Path(out) / case.name, overrides, workers, scheduler, stream)
    return ordered(STUDY, case, settings, rows)


def write_outputs(case, results, shapes, speeds, target, folder) -> None:
    """design.csv and the figures into ``folder`` (the study's staged folder: findings.json and
    the report come with them, all together or not at all)."""
    folder = Path(folder)
    buf = io.StringIO()
    writer = csv.writer(buf)
    writer.writerow(["length (m)", "shape", "v (m/s)"] + [c for q in QUANTITIES for c in (
        f"max {q} (m)", f"{q} at (m)", f"amplification {q}", f"amplification {q} at (m)")])
    for res in results:
        for r in res["rows"]:
            writer.writerow([res["length"], res["shape"], r["v"]] + [r[c] for q in QUANTITIES for c in (
                q, f"{q}_at", f"amplification_{q}", f"amplification_{q}_at")])
    write_atomic(folder / "design.csv", buf.getvalue())
    drawn = speeds if len(speeds) <= FIGURE_SPEEDS else [speeds[round(i * (len(speeds) - 1) / (FIGURE_SPEEDS - 1))]
                                                         for i in range(FIGURE_SPEEDS)]
    figures.design_lengths(folder / "design.png", case, results, shapes, drawn, target)
    if len(speeds) > FIGURE_SPEEDS:
        figures.design_speeds(folder / "design_speeds.png", case, results, target)


def main(case_ref, lengths=DEFAULT_LENGTHS, shapes=DEFAULT_SHAPES, speeds=None, target=DEFAULT_TARGET,
         margin=DEFAULT_MARGIN, out="designs", workers=2, scheduler=None) -> int:
    t0 = time.perf_counter()
    case = load(case_ref)
    check_folder(out, "out")
    overrides = {"lengths": lengths, "shapes": shapes, "speeds": speeds, "margin": margin, "target": target}
    settings, _, found = study.run(STUDY, case, Path(out) / case.name, overrides, workers, scheduler)
    print("\n".join(STUDY.section(case, settings, found)))
    print(f"design study written to {out}/{case.name}/ in {time.perf_counter() - t0:.1f} s")
    return 0
