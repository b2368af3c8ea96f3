"""Does the beam theory matter? A case's runs under every theory its section allows.

``[report] theories = true`` adds to the report, for Euler-Bernoulli, Rayleigh and
Timoshenko (as far as the case's ``[beam]`` gives A, G and shear_coefficient): each
segment's critical velocity, and for each run the snapshots by global modes and by the FE
under each theory, their agreement (judged against the case's ``displacement`` tolerance)
and each theory's peaks against Euler-Bernoulli's.

A study (:mod:`compare.study`): one work item per theory, run and method, each a registry
run, so that the report's progress bar counts them and its workers share them.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from cases import Case, CaseError, Run, RunResult
from cases.dispersion import available_theories, critical_velocities

from . import figures, methods, study
from .metrics import resample, verdict

# The two independent methods run under each theory; the first is the reference.
METHODS = ("global-modes", "fem")


def under(case: Case, theory: str) -> Case:
    """The case with its beam under ``theory``."""
    return replace(case, beam=case.beam.with_theory(theory))


def compute(case: Case, settings: dict, item) -> dict:
    """One run of one method under one theory: its snapshots on its own grid (m from the first
    change), its run time and own error estimate."""
    theory, index, name = item
    v, positions = settings["runs"][index]
    return _row(item, methods.run(under(case, theory), name, Run(v, tuple(positions))))


def _row(item, r: RunResult) -> dict:
    """An item's row from its run."""
    slopes = (r.extra or {}).get("slopes")  # the FE's nodal slopes: its own interpolation (resample)
    return {"item": list(item), "x": np.asarray(r.x, float).tolist(), "w": np.asarray(r.w, float).tolist(),
            "slopes": None if slopes is None else np.asarray(slopes, float).tolist(), "runtime_s": r.runtime_s,
            "convergence": r.convergence}


def _result(row: dict, name: str, v: float, positions) -> RunResult:
    """A logged row as the run it was (for resampling onto the reference's grid)."""
    extra = {} if row["slopes"] is None else {"slopes": np.asarray(row["slopes"], float)}
    return RunResult(method=name, v=v, positions=np.asarray(positions, float), x=np.asarray(row["x"], float),
                     w=np.asarray(row["w"], float), runtime_s=row["runtime_s"], extra=extra)


class Theories(study.Study):
    """The runs under every beam theory (module docstring): the checklist of :mod:`compare.study`."""

    name = "theories"
    table = "theories"  # a flag of [report]

    def applies(self, case: Case) -> bool:
        return bool(case.extra.get(self.table))

    def settings(self, case: Case, overrides: dict | None = None) -> dict:
        unknown = sorted(set(overrides or {}) - {"theories"})
        if unknown:
            raise CaseError(f"theories.{unknown[0]}: unknown setting (known: theories)")
        allowed = list(available_theories(case.beam))
        chosen = (overrides or {}).get("theories") or allowed
        if isinstance(chosen, str) or not isinstance(chosen, (list, tuple)):
            raise CaseError(f"theories.theories: must be a list of beam theories, got {chosen!r}")
        for theory in chosen:
            if theory not in allowed:
                raise CaseError(f"theories.theories: {theory!r} needs what the case's [beam] does not give "
                                f"(available: {', '.join(allowed)})")
        return {"theories": list(chosen), "tolerance": case.tolerances.get("displacement"),
                "runs": [[run.v, list(run.positions)] for run in methods.runs_for(case)]}

    def items(self, case: Case, settings: dict) -> list:
        # within a theory the fastest run first: its default modes (the most) the slower runs
        # then take truncated (global_modes.kept_modes) instead of finding more again
        fastest_first = sorted(range(len(settings["runs"])), key=lambda index: -settings["runs"][index][0])
        out = []
        for theory in settings["theories"]:
            beam_case = under(case, theory)
            for index in fastest_first:
                v = settings["runs"][index][0]
                out += [[theory, index, name] for name in METHODS
                        if methods.get(name).applicable(beam_case, v) is None]
        return out

    compute = staticmethod(compute)

    def answered(self, case: Case, settings: dict, runs: dict) -> dict:
        """The case's own theory's items: the report's runs of the same methods at the same
        speeds and positions (``under(case, case.beam.theory)`` is the case)."""
        out = {}
        for item in self.items(case, settings):
            theory, index, name = item
            v, positions = settings["runs"][index]
            r = runs.get(v, {}).get(name)
            if theory == case.beam.theory and r is not None and list(r.positions) == list(positions):
                out[self.key(item)] = _row(item, r)
        return out

    def findings(self, case: Case, settings: dict, rows: list[dict]) -> dict:
        done = {tuple(row["item"]): row for row in rows}
        out = {"theories": settings["theories"],
               "critical_velocity": [critical_velocities(case.beam, s.k) for s in case.foundation], "runs": []}
        tol = settings["tolerance"]
        for index, (v, positions) in enumerate(settings["runs"]):
            entry = {"v": v, "positions": positions, "by_theory": {}}
            for theory in settings["theories"]:
                results = {name: _result(done[(theory, index, name)], name, v, positions)
                           for name in METHODS if (theory, index, name) in done}
                if not results:
                    continue
                ref = next(iter(results.values()))  # the first of METHODS present
                x = ref.x
                w = {name: resample(r, x) for name, r in results.items()}
                own = {name: done[(theory, index, name)] for name in results}
                row = {"peak_down": [float(p) for p in w[ref.method].max(axis=1)],
                       "peak_up": [float(p) for p in (-w[ref.method]).max(axis=1)],
                       "reference": ref.method, "runtime_s": {n: own[n]["runtime_s"] for n in results},
                       "own_error": {n: own[n]["convergence"] for n in results}}
                if len(w) == len(METHODS):
                    peak = np.abs(w[METHODS[0]]).max()
                    worst = float(np.abs(w[METHODS[1]] - w[METHODS[0]]).max() / peak)
                    row["fem_vs_global_modes"] = {"max_rel": worst, "tolerance": tol, "verdict": verdict(worst, tol)}
                entry["by_theory"][theory] = row
            base = entry["by_theory"].get("euler-bernoulli")
            if base:
                for row in entry["by_theory"].values():
                    row["change_of_peak"] = [d / b - 1.0 for d, b in zip(row["peak_down"], base["peak_down"])]
            out["runs"].append(entry)
        return out

    def write(self, folder: Path, case: Case, settings: dict, rows: list[dict], found: dict) -> None:
        done = {tuple(row["item"]): row for row in rows}
        for index, (v, positions) in enumerate(settings["runs"]):
            curves = {}
            for theory, row in found["runs"][index]["by_theory"].items():
                logged = done[(theory, index, row["reference"])]
                curves[theory] = (np.asarray(logged["x"]), np.asarray(logged["w"]))
            figures.deflections(folder / _figure(v), v, list(positions), curves,
                                case.from_left(np.array(case.interfaces)))

    def captions(self, found: dict) -> list[tuple[str, str]]:
        return [(_figure(run["v"]), f"Deflection -w under each beam theory (global modes), v = {run['v']:g} m/s: "
                 "where the curves part, rotary inertia or shear matters at this speed.") for run in found["runs"]]

    def section(self, case: Case, settings: dict, found: dict) -> list[str]:
        th = found["theories"]
        L = ["", "## Beam theories", "", "Critical velocity (m/s) of each segment under each theory:", "",
             "| segment | " + " | ".join(th) + " |", "|---" * (len(th) + 1) + "|"]
        for i, vcr in enumerate(found["critical_velocity"]):
            L.append(f"| {i} | " + " | ".join(f"{vcr[t]:.2f}" for t in th) + " |")
        L += ["", "Peak downward deflection (mm) per snapshot, its change against Euler-Bernoulli, and the FE "
              "against the global modes under the same theory:", "",
              "| v (m/s) | theory | peaks (mm) | change of peak | FE vs global modes | verdict |",
              "|---|---|---|---|---|---|"]
        for run in found["runs"]:
            for theory, row in run["by_theory"].items():
                agree = row.get("fem_vs_global_modes", {})
                L.append(f"| {run['v']:g} | {theory} | {', '.join(f'{1e3 * p:.4f}' for p in row['peak_down'])} | "
                         f"{', '.join(f'{100 * c:+.2f} %' for c in row.get('change_of_peak', []))} | "
                         f"{agree.get('max_rel', float('nan')):.2e} | {agree.get('verdict', '-')} |")
        return L

    def verdicts(self, found: dict) -> list[str]:
        """The FE-vs-global-modes verdicts of every theory and run."""
        return [row["fem_vs_global_modes"]["verdict"] for run in found["runs"]
                for row in run["by_theory"].values() if "fem_vs_global_modes" in row]


def _figure(v: float) -> str:
    return f"theories_v{v:g}.png"


STUDY = Theories()
