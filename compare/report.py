"""Validation reports: every applicable method on each run of a case, side by side.

This is the skeleton of the compare layer: it runs the registered methods,
records which ones cannot represent the case (and why), and measures the
pairwise discrepancy max|w_a - w_b| / max|w_ref| per snapshot. Figures,
frequency errors and MAC tables come with the full compare layer.
"""
from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import analytic
from cases import CaseError, load

from . import methods
from .io import write_atomic, write_json


def main(names, out, only_with_runs=False) -> int:
    out = Path(out)
    t0 = time.perf_counter()
    rows = []
    for name in names:
        case = load(name)
        if only_with_runs and not case.runs:
            continue
        rows += case_report(case, out / case.name)
    print(f"{'case':<22} {'v m/s':>7} {'pair':<34} {'worst':>9}")
    for case_name, v, pair, worst in rows:
        print(f"{case_name:<22} {v:7.2f} {pair:<34} {worst:9.2e}")
    print(f"reports written to {out}/ in {time.perf_counter() - t0:.1f} s")
    return 0


def case_report(case, folder: Path):
    results, skipped = {}, {}
    for run in methods.runs_for(case):
        for m in methods.names():
            try:
                results.setdefault(run.v, {})[m] = methods.solve(case, m, run)
            except CaseError as exc:
                skipped[m] = str(exc)
    metrics = {"case": case.name, "version": analytic.__version__, "runs": [], "skipped": skipped}
    rows = []
    lines = [f"# {case.name}", "", case.title, "", "| v (m/s) | load at (m) | method | max down (mm) "
             "| max up (mm) | runtime (s) | numerics |", "|---|---|---|---|---|---|---|"]
    for v, res in results.items():
        run_entry = {"v": v, "methods": {}, "discrepancy": {}}
        for m, r in res.items():
            run_entry["methods"][m] = {
                "runtime_s": r.runtime_s, "numerics": r.numerics, "convergence": r.convergence,
                "max_down": r.w.max(axis=1).tolist(), "max_up": (-r.w.min(axis=1)).tolist(),
                "positions": r.positions.tolist()}
            for p, row in zip(r.positions, r.w):
                lines.append(f"| {v:g} | {p:g} | {m} | {row.max() * 1e3:.3f} | {-row.min() * 1e3:.3f} "
                             f"| {r.runtime_s:.2f} | {r.numerics} |")
        names = list(res)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                ra, rb = res[a], res[b]
                wb = np.array([np.interp(ra.x, rb.x, row) for row in rb.w])
                peak = np.abs(ra.w).max(axis=1)
                d = (np.abs(ra.w - wb).max(axis=1) / peak).tolist()
                run_entry["discrepancy"][f"{a} vs {b}"] = d
                rows.append((case.name, v, f"{a} vs {b}", max(d)))
        metrics["runs"].append(run_entry)
    if skipped:
        lines += ["", "Methods not applicable to this case:", ""]
        lines += [f"- {m}: {why}" for m, why in skipped.items()]
    write_json(folder / "metrics.json", metrics)
    write_atomic(folder / "report.md", "\n".join(lines) + "\n")
    return rows
