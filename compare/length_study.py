"""How long must a finite model be? The finite beam (global modes) against the infinite
beam with the same stiffness change, near the junction, for a range of speeds.

Each half of the finite beam has the length L; the load is at -1 m and +7 m from the
change (the paper's Figs 1-2). Measured: max |w_finite - w_infinite| within 20 m of the
change, as a fraction of the infinite beam's peak, and the difference of the peak
downward displacement. Two entries: from rest at the left end (the paper's runs), and
from the steady state with the load starting in the middle of the first half. Undamped
cases have no infinite-beam reference at or above v_cr; there the study adds light viscous
damping (5 % of critical at sqrt(k_soft / mu) from rest; 5 % and 2 % from the steady state),
and says so in its table.

A study (:mod:`compare.study`): one work item per speed, entry, damping and half-length,
each a pair of registry runs, so that the report's progress bar counts them and its workers
share them; ``[report] length_study = true`` asks for it.
"""
from __future__ import annotations

import csv
import io
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

from cases import Case, CaseError, Damping, ResolutionWarning, Run, Segment, critical_velocity, steady

from . import figures, methods, study
from .io import write_atomic

FACTORS = (0.5, 0.75, 0.9, 1.1, 1.25, 1.5)
LENGTHS = (25.0, 50.0, 100.0, 200.0, 400.0, 800.0)
TARGET = 0.01
POINTS = 801  # along the whole finite beam: the 20 m next to the change get 40+ samples
MIN_POINTS = 3  # a grid with an interior point
NEAR = 20.0  # m each side of the change where the two beams are compared
POSITIONS = (-1.0, 7.0)  # the load's positions, m from the change (the paper's Figs 1-2)
FINITE, INFINITE = "global-modes", "infinite"  # the registry's methods compared

# Viscous damping added above v_cr (no undamped reference there), as fractions of critical at
# sqrt(k_soft / mu): the rest entry at the first, the steady entry at each (how much length
# each damping level needs).
DAMPING_RATIOS = (0.05, 0.02)
ENTRIES = ("rest", "steady")
FIGURE = "length_study.png"


def damping_for(case: Case, zeta: float | None) -> Damping:
    """The case's damping, or viscous damping of ``zeta`` of critical at sqrt(k_soft / mu)."""
    if zeta is None:
        return case.damping
    soft = min(s.k for s in case.foundation)
    return Damping(kind="viscous", c=2 * case.beam.mu * zeta * np.sqrt(soft / case.beam.mu))


def finite_case(case: Case, v: float, entry: str, zeta: float | None, length: float) -> Case:
    """The case with both halves ``length`` long, the load at v entering from ``entry``."""
    k = [s.k for s in case.foundation]
    start = -0.5 * length if entry == "steady" else None
    return replace(case, foundation=(Segment(length, k[0]), Segment(length, k[1])), runs=(),
                   damping=damping_for(case, zeta), load=replace(case.load, v=v, start=start, entry=entry))


def compute(case: Case, settings: dict, item) -> dict:
    """One half-length of one row: the two registry runs and their difference near the change."""
    factor, entry, zeta, length = item
    finite = finite_case(case, factor * settings["v_cr_soft"], entry, zeta, length)
    run = Run(finite.load.v, POSITIONS)
    try:
        with warnings.catch_warnings():  # a truncated field only shifts the discrepancy, which is the measurement
            warnings.simplefilter("ignore", ResolutionWarning)
            a = methods.run(finite, INFINITE, run, {"points": settings["points"]})
            b = methods.run(finite, FINITE, run, {"points": settings["points"]})
    except CaseError as exc:
        return {"item": list(item), "error": str(exc)}
    near = np.abs(a.x) <= min(length, NEAR)
    peak = np.abs(a.w).max()
    out = {"item": list(item), "discrepancy": float(np.abs(a.w - b.w)[:, near].max() / peak),
           "peak_down_diff": float((b.w.max(axis=1) - a.w.max(axis=1)).max() / peak)}
    if entry == "steady":
        out["entry_residual"] = steady.entry_residual(finite, finite.load.v)
    return out


class LengthStudy(study.Study):
    """Finite against infinite beam near the change (module docstring): the checklist of
    :mod:`compare.study`."""

    name = "length_study"
    table = "length_study"  # a flag of [report]

    def applies(self, case: Case) -> bool:
        return bool(case.extra.get(self.table)) and len(case.foundation) == 2

    def settings(self, case: Case, overrides: dict | None = None) -> dict:
        given = {"factors": FACTORS, "lengths": LENGTHS, "target": TARGET, "points": POINTS}
        given |= {k: v for k, v in (overrides or {}).items() if v is not None}
        unknown = sorted(set(given) - {"factors", "lengths", "target", "points"})
        if unknown:
            raise CaseError(f"length_study.{unknown[0]}: unknown setting (known: factors, lengths, target, points)")
        for name in ("factors", "lengths"):
            values = given[name]
            if isinstance(values, str) or not hasattr(values, "__len__") or not values or any(
                    isinstance(x, bool) or not isinstance(x, (int, float)) or not np.isfinite(x) or x <= 0
                    for x in values):
                raise CaseError(f"length_study.{name}: must be a non-empty list of finite positive numbers, "
                                f"got {values!r}")
        target, points = given["target"], given["points"]
        if isinstance(target, bool) or not isinstance(target, (int, float)) or not 0 < target < 1:
            raise CaseError(f"length_study.target: must be a fraction of the peak in (0, 1), got {target!r}")
        if isinstance(points, bool) or not isinstance(points, int) or points < MIN_POINTS:
            raise CaseError(f"length_study.points: must be a whole number of at least {MIN_POINTS}, got {points!r}")
        if len(case.foundation) != 2:
            raise CaseError(f"length_study: needs two segments (one stiffness change), case {case.name!r} has "
                            f"{len(case.foundation)}")
        case.require_load("the length study")
        k = [s.k for s in case.foundation]
        return {"factors": [float(f) for f in given["factors"]], "lengths": sorted(float(x) for x in given["lengths"]),
                "target": float(target), "points": points,
                "v_cr_soft": critical_velocity(case.beam, min(k)),
                "v_cr_strong": critical_velocity(case.beam, max(k))}

    def rows(self, case: Case, settings: dict) -> list[tuple]:
        """(factor, entry, damping ratio or None) of every row of the table."""
        out = []
        for f in settings["factors"]:
            supercritical = case.damping.kind == "none" and f * settings["v_cr_soft"] >= \
                min(settings["v_cr_soft"], settings["v_cr_strong"])
            for entry in ENTRIES:
                ratios = (DAMPING_RATIOS if entry == "steady" else DAMPING_RATIOS[:1]) if supercritical else (None,)
                out += [(f, entry, zeta) for zeta in ratios]
        return out

    def items(self, case: Case, settings: dict) -> list:
        # the longest first: the slowest items start while the others fill the workers; within a
        # length the fastest first, whose default modes (the most) the slower rows of its
        # damping then take truncated (global_modes.kept_modes) instead of finding more again
        rows = sorted(self.rows(case, settings), key=lambda row: -row[0])
        return [[f, entry, zeta, length] for length in reversed(settings["lengths"]) for f, entry, zeta in rows]

    compute = staticmethod(compute)

    def findings(self, case: Case, settings: dict, rows: list[dict]) -> dict:
        """The table of the report: each row's discrepancies by half-length, up to the first
        half-length a method refused, and the shortest within the target."""
        done = {self.key(row["item"]): row for row in rows}
        table = []
        for f, entry, zeta in self.rows(case, settings):
            row = {"factor": f, "v": f * settings["v_cr_soft"], "c": damping_for(case, zeta).c, "entry": entry,
                   "discrepancy": [], "peak_down_diff": [], "entry_residual": []}
            for length in settings["lengths"]:
                got = done[self.key([f, entry, zeta, length])]
                if "error" in got:
                    row["error"] = got["error"]
                    break
                row["discrepancy"].append(got["discrepancy"])
                row["peak_down_diff"].append(got["peak_down_diff"])
                if entry == "steady":
                    row["entry_residual"].append(got["entry_residual"])
            ok = [L for L, d in zip(settings["lengths"], row["discrepancy"]) if d <= settings["target"]]
            row["required_length"] = ok[0] if ok else None
            table.append(row)
        return {"lengths": settings["lengths"], "target": settings["target"], "v_cr_soft": settings["v_cr_soft"],
                "rows": table}

    def write(self, folder: Path, case: Case, settings: dict, rows: list[dict], found: dict) -> None:
        buf = io.StringIO()
        writer = csv.writer(buf)
        writer.writerow(["v / v_cr", "v (m/s)", "entry", "damping c (N s/m^2)", "half-length (m)",
                         "max |w_finite - w_infinite| / peak", "peak downward difference / peak"])
        for row in found["rows"]:
            for length, d, p in zip(found["lengths"], row["discrepancy"], row["peak_down_diff"]):
                writer.writerow([row["factor"], row["v"], row["entry"], row["c"], length, d, p])
        write_atomic(folder / "length_study.csv", buf.getvalue())
        figures.length_study(folder / FIGURE, found)

    def captions(self, found: dict) -> list[tuple[str, str]]:
        return [(FIGURE, "Finite (global modes) against infinite beam within 20 m of the change, by half-length "
                 "and speed, from rest (thin) and from the steady state (thick): where a curve drops below the "
                 "1 % line the finite model is long enough; from rest the undamped curves near v_cr never get "
                 "there.")]

    def section(self, case: Case, settings: dict, found: dict) -> list[str]:
        lengths = found["lengths"]
        L = ["", "## How long must the finite model be?", "",
             f"Global modes on a finite beam with both halves of length L against the infinite beam, "
             f"within {NEAR:g} m of the change, load at {POSITIONS[0]:g} and +{POSITIONS[1]:g} m "
             f"({100 * found['target']:g} % target; v_cr of the soft part {found['v_cr_soft']:.1f} m/s). Entry "
             "from rest at the left end, or from the steady state with the load starting in the middle of the "
             "first half:", "",
             "| v / v_cr | v (m/s) | entry | damping c | " + " | ".join(f"L = {x:g}" for x in lengths)
             + " | L needed |", "|---|---|---|---|" + "---|" * (len(lengths) + 1)]
        for row in found["rows"]:
            cells = [f"{d:.2g}" for d in row["discrepancy"]] + ["-"] * (len(lengths) - len(row["discrepancy"]))
            need = f"{row['required_length']:g} m" if row["required_length"] else f"> {lengths[-1]:g} m"
            L.append(f"| {row['factor']:g} | {row['v']:.1f} | {row['entry']} | {row['c']:.3g} | "
                     + " | ".join(cells) + f" | {need} |")
        return L


STUDY = LengthStudy()
