"""How long must a finite model be? The finite beam (global modes) against the infinite
beam with the same stiffness change, near the junction, for a range of speeds.

Each half of the finite beam has the length L; the load is at -1 m and +7 m from the
change (the paper's Figs 1-2). Measured: max |w_finite - w_infinite| within 20 m of the
change, as a fraction of the infinite beam's peak, and the difference of the peak
downward displacement. Undamped cases have no infinite-beam reference at or above
v_cr; there the study adds light viscous damping (5 % of critical at sqrt(k_soft / mu)),
and says so in its table.
"""
from __future__ import annotations

import numpy as np

from analytic import global_modes, infinite
from cases import Case, CaseError, Run, critical_velocity

from . import figures

FACTORS = (0.5, 0.75, 0.9, 1.1, 1.25, 1.5)
LENGTHS = (25.0, 50.0, 100.0, 200.0, 400.0, 800.0)
TARGET = 0.01
POINTS = 801  # along the whole finite beam: the 20 m next to the change get 40+ samples


def study(case: Case, factors=FACTORS, lengths=LENGTHS, folder=None, figs=None) -> dict | None:
    if len(case.foundation) != 2:
        return None
    from dataclasses import replace

    from cases import Damping, Segment

    k = [s.k for s in case.foundation]
    soft = min(k)
    vcr = critical_velocity(case.beam, soft)
    rows = []
    for f in factors:
        v = f * vcr
        damping = case.damping
        if damping.kind == "none" and v >= min(critical_velocity(case.beam, kk) for kk in k):
            damping = Damping(kind="viscous", c=2 * case.beam.mu * 0.05 * np.sqrt(soft / case.beam.mu))
        row = {"factor": f, "v": v, "c": damping.c, "discrepancy": [], "peak_down_diff": []}
        for L in lengths:
            finite = replace(case, foundation=(Segment(L, k[0]), Segment(L, k[1])), runs=(), damping=damping,
                             load=replace(case.load, v=v, start=None))
            run = Run(v, (-1.0, 7.0))
            try:
                a = infinite.solve(finite, run, {"points": POINTS})
                b = global_modes.solve(finite, run, {"points": POINTS})
            except CaseError as exc:
                row["error"] = str(exc)
                break
            near = np.abs(a.x) <= min(L, 20.0)
            peak = np.abs(a.w).max()
            row["discrepancy"].append(float(np.abs(a.w - b.w)[:, near].max() / peak))
            row["peak_down_diff"].append(float((b.w.max(axis=1) - a.w.max(axis=1)).max() / peak))
        ok = [L for L, d in zip(lengths, row["discrepancy"]) if d <= TARGET]
        row["required_length"] = ok[0] if ok else None
        rows.append(row)
    out = {"lengths": list(lengths), "target": TARGET, "v_cr_soft": vcr, "rows": rows}
    if folder is not None:
        figures.length_study(folder / "length_study.png", out)
        figs.append(("length_study.png", "Finite (global modes) against infinite beam within 20 m of the "
                     "change, by half-length and speed: where a curve drops below the 1 % line the finite "
                     "model is long enough; undamped curves near v_cr never get there."))
    return out
