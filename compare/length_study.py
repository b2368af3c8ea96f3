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
"""
from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np

from analytic import global_modes, infinite
from cases import Case, CaseError, Damping, ResolutionWarning, Run, Segment, critical_velocity, steady

from . import figures
from .sweep.execute import pooled

FACTORS = (0.5, 0.75, 0.9, 1.1, 1.25, 1.5)
LENGTHS = (25.0, 50.0, 100.0, 200.0, 400.0, 800.0)
TARGET = 0.01
POINTS = 801  # along the whole finite beam: the 20 m next to the change get 40+ samples
WORKERS = 2  # processes for the rows (this machine's cores)


# Viscous damping added above v_cr (no undamped reference there), as fractions of critical at
# sqrt(k_soft / mu): the rest entry at the first, the steady entry at each (how much length
# each damping level needs).
DAMPING_RATIOS = (0.05, 0.02)
ENTRIES = ("rest", "steady")


def study(case: Case, factors=FACTORS, lengths=LENGTHS, folder=None, figs=None, workers: int = WORKERS) -> dict | None:
    """Finite against infinite beam near the change, by half-length, speed and entry.

    The steady entry starts the load in the middle of the first half (its field centred
    there); the rest entry at the left end, as the paper's runs do.
    """
    if len(case.foundation) != 2:
        return None
    k = [s.k for s in case.foundation]
    soft = min(k)
    vcr = critical_velocity(case.beam, soft)
    todo = []
    for f in factors:
        v = f * vcr
        supercritical = case.damping.kind == "none" and v >= min(critical_velocity(case.beam, kk) for kk in k)
        for entry in ENTRIES:
            ratios = (DAMPING_RATIOS if entry == "steady" else DAMPING_RATIOS[:1]) if supercritical else (None,)
            for zeta in ratios:
                damping = case.damping if zeta is None else \
                    Damping(kind="viscous", c=2 * case.beam.mu * zeta * np.sqrt(soft / case.beam.mu))
                todo.append((case, f, v, entry, damping, tuple(lengths)))
    # rows are independent: on a local pool (terminated with the report on SIGTERM/SIGINT)
    rows = list(pooled(_row_of, todo, workers)) if workers > 1 else [_row_of(t) for t in todo]
    out = {"lengths": list(lengths), "target": TARGET, "v_cr_soft": vcr, "rows": rows}
    if folder is not None:
        figures.length_study(folder / "length_study.png", out)
        figs.append(("length_study.png", "Finite (global modes) against infinite beam within 20 m of the "
                     "change, by half-length and speed, from rest (thin) and from the steady state (thick): "
                     "where a curve drops below the 1 % line the finite model is long enough; from rest the "
                     "undamped curves near v_cr never get there."))
    return out


def _row_of(args) -> dict:
    return _row(*args)


def _row(case: Case, factor, v, entry, damping, lengths) -> dict:
    k = [s.k for s in case.foundation]
    row = {"factor": factor, "v": v, "c": damping.c, "entry": entry, "discrepancy": [], "peak_down_diff": [],
           "entry_residual": []}
    for L in lengths:
        start = -0.5 * L if entry == "steady" else None
        finite = replace(case, foundation=(Segment(L, k[0]), Segment(L, k[1])), runs=(), damping=damping,
                         load=replace(case.load, v=v, start=start, entry=entry))
        run = Run(v, (-1.0, 7.0))
        try:
            with warnings.catch_warnings():  # a field cut short is recorded below, not printed
                warnings.simplefilter("ignore", ResolutionWarning)
                a = infinite.solve(finite, run, {"points": POINTS})
                b = global_modes.solve(finite, run, {"points": POINTS})
        except CaseError as exc:
            row["error"] = str(exc)
            break
        near = np.abs(a.x) <= min(L, 20.0)
        peak = np.abs(a.w).max()
        row["discrepancy"].append(float(np.abs(a.w - b.w)[:, near].max() / peak))
        row["peak_down_diff"].append(float((b.w.max(axis=1) - a.w.max(axis=1)).max() / peak))
        if entry == "steady":
            row["entry_residual"].append(steady.entry_residual(finite, v))
    ok = [L for L, d in zip(lengths, row["discrepancy"]) if d <= TARGET]
    row["required_length"] = ok[0] if ok else None
    return row
