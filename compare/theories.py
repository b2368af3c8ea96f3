"""Does the beam theory matter? A case's runs under every theory its section allows.

``[report] theories = true`` adds to the report, for Euler-Bernoulli, Rayleigh and
Timoshenko (as far as the case's ``[beam]`` gives A, G and shear_coefficient): each
segment's critical velocity, and for each run the snapshots by global modes and by the FE
under each theory, their agreement (judged against the case's ``displacement`` tolerance)
and each theory's peaks against Euler-Bernoulli's.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from cases import Case
from cases.dispersion import available_theories, critical_velocities

from . import figures, methods
from .metrics import resample, verdict

# The two independent methods run under each theory.
METHODS = ("global-modes", "fem")


def study(case: Case, folder: Path, figs: list) -> dict:
    """Critical velocities and runs under every available theory (metrics: ``theories``)."""
    theories = available_theories(case.beam)
    out = {"theories": list(theories),
           "critical_velocity": [critical_velocities(case.beam, s.k) for s in case.foundation], "runs": []}
    tol = case.tolerances.get("displacement")
    for run in methods.runs_for(case):
        entry = {"v": run.v, "positions": list(run.positions), "by_theory": {}}
        curves = {}
        for theory in theories:
            under = replace(case, beam=case.beam.with_theory(theory))
            results = {}
            for name in METHODS:
                if methods.get(name).applicable(under, run.v) is None:  # the report's own preparation if it has it
                    results[name] = methods.run(under, name, run)
            if not results:
                continue
            ref = results.get("global-modes", next(iter(results.values())))
            x = ref.x
            w = {name: resample(r, x) for name, r in results.items()}
            row = {"peak_down": [float(v) for v in w[ref.method].max(axis=1)],
                   "peak_up": [float(v) for v in (-w[ref.method]).max(axis=1)],
                   "reference": ref.method, "runtime_s": {n: r.runtime_s for n, r in results.items()},
                   "own_error": {n: r.convergence for n, r in results.items()}}
            if len(w) == 2:
                peak = np.abs(w["global-modes"]).max()
                worst = float(np.abs(w["fem"] - w["global-modes"]).max() / peak)
                row["fem_vs_global_modes"] = {"max_rel": worst, "tolerance": tol, "verdict": verdict(worst, tol)}
            entry["by_theory"][theory] = row
            curves[theory] = (x, w[ref.method])
        base = entry["by_theory"].get("euler-bernoulli")
        if base:
            for row in entry["by_theory"].values():
                row["change_of_peak"] = [d / b - 1.0 for d, b in zip(row["peak_down"], base["peak_down"])]
        name = f"theories_v{run.v:g}.png"
        figures.deflections(folder / name, run.v, list(run.positions), curves,
                            case.from_left(np.array(case.interfaces)))
        figs.append((name, f"Deflection -w under each beam theory (global modes), v = {run.v:g} m/s: where the "
                           "curves part, rotary inertia or shear matters at this speed."))
        out["runs"].append(entry)
    return out


def verdicts(study_metrics: dict | None) -> list[str]:
    """The FE-vs-global-modes verdicts of every theory and run."""
    if not study_metrics:
        return []
    return [row["fem_vs_global_modes"]["verdict"] for run in study_metrics["runs"]
            for row in run["by_theory"].values() if "fem_vs_global_modes" in row]


def section(study_metrics: dict | None) -> list[str]:
    """The report's markdown."""
    if not study_metrics:
        return []
    th = study_metrics["theories"]
    L = ["", "## Beam theories", "", "Critical velocity (m/s) of each segment under each theory:", "",
         "| segment | " + " | ".join(th) + " |", "|---" * (len(th) + 1) + "|"]
    for i, vcr in enumerate(study_metrics["critical_velocity"]):
        L.append(f"| {i} | " + " | ".join(f"{vcr[t]:.2f}" for t in th) + " |")
    L += ["", "Peak downward deflection (mm) per snapshot, its change against Euler-Bernoulli, and the FE "
          "against the global modes under the same theory:", "",
          "| v (m/s) | theory | peaks (mm) | change of peak | FE vs global modes | verdict |",
          "|---|---|---|---|---|---|"]
    for run in study_metrics["runs"]:
        for theory, row in run["by_theory"].items():
            agree = row.get("fem_vs_global_modes", {})
            L.append(f"| {run['v']:g} | {theory} | {', '.join(f'{1e3 * p:.4f}' for p in row['peak_down'])} | "
                     f"{', '.join(f'{100 * c:+.2f} %' for c in row.get('change_of_peak', []))} | "
                     f"{agree.get('max_rel', float('nan')):.2e} | {agree.get('verdict', '-')} |")
    return L
