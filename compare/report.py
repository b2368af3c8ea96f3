"""Validation reports: every applicable method on each run of a case, side by side.

``beamjump report CASE... | --all [--out DIR]`` writes per case ``DIR/<case>/report.md``,
``metrics.json`` and PNG figures. Every file is written to a temporary name and
renamed. The exit status is 1 when a tolerance the case declares fails.
"""
from __future__ import annotations

import datetime
import os
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

import warnings

import cases
from cases import Case, ResolutionWarning, bundled_names, load, plain
from cases.method import train_length

from . import bridge, envelopes, figures, frequencies, length_study, methods, study, theories, validation, vehicles
from .io import write_atomic, write_json
from .metrics import discrepancy, resample, verdict
from .progress import Progress
from .sweep.execute import in_processes

# Points along the beam and instants over the passage of the space-time figure.
SPACE_TIME_POINTS, SPACE_TIME_TIMES = 801, 301
# The figure's settings beside its points: a picture needs no Richardson extrapolation (a vehicle's
# march at half its steps, a graded staircase at half its count), whose correction is within the
# run's own estimate (for the bundled vehicle 2.4e-3 of the force's range: invisible at a colour
# scale saturating at half the peak) and whose second march or staircase cost a third of the
# figure's work.
SPACE_TIME_OPTIONS = {"points": SPACE_TIME_POINTS, "richardson": False}
# Processes for the cases of one report: one per core (each case's work is serial but for its
# length study's pool).
REPORT_WORKERS = os.cpu_count() or 1
SPACE_TIME_METHOD = "global-modes"  # the space-time figure's: every snapshot at once, vehicles included


def _judged(name: str) -> bool:
    """Converged solvers of the same finite beam are judged by the tolerances; references for a
    different problem (no supports: the infinite beam, the steady state) are measured only."""
    return methods.get(name).judged


def main(names, out, only_with_runs=False, workers: int | None = None) -> int:
    """Every named case's report under ``out``, the cases shared among ``workers`` processes
    (default: one per core; each case is one process's work, its own pools included)."""
    out = Path(out)
    t0 = time.perf_counter()
    chosen = [load(n) for n in names]
    if only_with_runs:
        chosen = [c for c in chosen if c.runs]
    work = sum(len(methods.runs_for(c)) * len(methods.names()) + 1 + _study_items(c) for c in chosen)
    bar = Progress(work)
    workers = min(len(chosen), workers or REPORT_WORKERS)
    if workers > 1:
        order = heavier_first(chosen)
        done = in_processes(_case_in_worker, [(chosen[i], out / chosen[i].name) for i in order], workers, bar.step)
        reports = [None] * len(chosen)
        for i, metrics in zip(order, done):
            reports[i] = metrics
    else:
        reports = [case_report(case, out / case.name, bar) for case in chosen]
    rows, failed = [], False
    for case, metrics in zip(chosen, reports):
        failed |= metrics["verdict"] == "fail"
        for run in metrics["runs"]:
            for pair, d in run["pairs"].items():
                rows.append((case.name, run["v"], pair, d["worst_max_rel"], d["verdict"]))
        for run in metrics.get("vehicle", {}).get("runs", []):
            for pair, d in run["pairs"].items():
                rows.append((case.name, run["v"], f"{pair} (F)", d["worst_force_rel"], d["verdict"]))
    print(f"\n{'case':<22} {'v m/s':>7}  {'pair':<30} {'worst':>9}  verdict")
    for name, v, pair, worst, ok in rows:
        print(f"{name:<22} {v:7.2f}  {pair:<30} {worst:9.2e}  {ok}")
    print("\nwall time of each case's report: " + ", ".join(
        f"{c.name} {m['report_s']:.0f} s" for c, m in sorted(zip(chosen, reports), key=lambda cm: -cm[1]["report_s"])))
    validation.write(out, out / "validation.md")  # every report's metrics, side by side
    print(f"reports written to {out}/ in {time.perf_counter() - t0:.1f} s")
    return 1 if failed else 0


def heavier_first(chosen: list[Case]) -> list[int]:
    """The cases' indices, the heaviest first, so that the last to start are short and the
    workers finish together (longest processing time first). The weight is what dominated the
    measured reports: a vehicle's contact marches, then a train's axles, then the work items
    (runs x methods and the studies'); in the bundled order the vehicle and train cases came
    last (started at 175 and 204 s of a 334 s report) and the report ended on them, the vehicle
    case alone for its last 34 s."""
    def weight(case: Case):
        load = case.load
        vehicle = load is not None and load.vehicle is not None
        train = load is not None and load.is_train
        return (vehicle, train, len(methods.runs_for(case)) * len(methods.names()) + _study_items(case))
    return sorted(range(len(chosen)), key=lambda i: weight(chosen[i]), reverse=True)


class _Posted:
    """A worker's progress bar: each step posted to the parent's (:func:`in_processes`)."""

    def __init__(self, post):
        self.step = post


def _case_in_worker(item, post) -> dict:
    """One case's report in a worker process: (case, folder) -> its metrics."""
    case, folder = item
    return case_report(case, folder, _Posted(post))


def _solve_all(case: Case, bar: Progress):
    """Every applicable method on every run. A method that cannot represent the case says so
    through ``applicable`` (recorded as skipped); any other CaseError is bad input and stops."""
    results, skipped, warned = {}, {}, {}
    for run in methods.runs_for(case):
        for m in methods.names():
            method = methods.get(m)
            options = methods.options_for(case, m)
            reason = method.applicable(case, run.v, method.check_options(options))
            if reason:
                skipped[m] = reason
            else:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore", ResolutionWarning)  # recorded in the report
                    r = methods.run(case, m, run)
                results.setdefault(run.v, {})[m] = r
                if r.warnings:
                    warned.setdefault(m, []).extend(r.warnings)
            bar.step(f"{case.name} v={run.v:g} {m}")
    return results, skipped, warned


# The studies a report runs on the cases that ask for them (compare.study), after the runs.
STUDIES = (envelopes.STUDY, length_study.STUDY, theories.STUDY, bridge.STUDY)
# Processes for a study's items within one case's report (the cases' processes run beside them:
# a study's items keep both cores busy while the other case's process has finished).
STUDY_WORKERS = os.cpu_count() or 1


def _study_items(case: Case) -> int:
    """The work items of the studies the case asks for (its bad settings refused here, before
    any work): the progress bar counts them."""
    return sum(s.expected(case, s.settings(case)) for s in STUDIES if s.applies(case))


def case_report(case: Case, folder: Path, bar: Progress | None = None) -> dict:
    started = time.perf_counter()
    bar = bar or Progress(len(methods.runs_for(case)) * len(methods.names()) + 1 + _study_items(case))
    results, skipped, warned = _solve_all(case, bar)
    tol = case.tolerances
    metrics = {"case": case.name, "title": case.title, "beamjump_version": cases.__version__,
               "generated": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
               "parameters": _parameters(case), "tolerances": tol, "skipped": skipped,
               "warnings": warned, "methods": {}, "runs": []}
    figs = []
    for v, res in results.items():
        for m, r in res.items():
            info = metrics["methods"].setdefault(m, {"runtime_s": 0.0, "numerics": {}, "convergence": {}})
            info["runtime_s"] += r.runtime_s
            info["numerics"][f"{v:g}"] = plain(r.numerics)
            info["convergence"][f"{v:g}"] = r.convergence
        entry, curves = _run_entry(v, res, tol)
        metrics["runs"].append(entry)
        name = f"deflections_v{v:g}.png"
        figures.deflections(folder / name, v, entry["positions"], curves, case.from_left(np.array(case.interfaces)))
        figs.append((name, f"Deflection -w at each load position, v = {v:g} m/s: the methods' curves "
                           "should lie on top of each other; look at the peaks next to the stiffness change."))
    _space_time(case, folder, figs)
    metrics["spectrum"] = frequencies.compare(case, results, skipped, folder, figs)
    if case.load is not None and case.load.vehicle is not None:
        metrics["vehicle"] = vehicles.study(case, results, tol.get("contact_force"), folder, figs)
    if "steady_entry" in case.extra:
        metrics["steady_entry"] = _steady_entry(case, folder, figs)
    for s in STUDIES:  # each in a folder of its own (its log, CSV, figures, findings and section)
        if s.applies(case):
            settings, _, found = study.run(s, case, folder / s.name, workers=STUDY_WORKERS, progress=bar.step,
                                           resume=False,  # a report's numbers are this code's, never a log's
                                           runs=results)  # what its runs already answer is not run again
            metrics[s.name] = {"settings": settings, "findings": found}
            for name, said in s.unresolved(found).items():  # fails like a run's (metrics["warnings"] is warned)
                warned.setdefault(name, []).extend(said)
            figs += [(f"{s.name}/{name}", caption) for name, caption in s.captions(found)]
    bar.step(f"{case.name} spectrum and figures")
    verdicts = [p["verdict"] for r in metrics["runs"] for p in r["pairs"].values()]
    if warned:  # a run that cannot resolve its problem cannot pass
        verdicts.append("fail")
    verdicts += [v for s in STUDIES if s.name in metrics for v in s.verdicts(metrics[s.name]["findings"])]
    verdicts += vehicles.verdicts(metrics.get("vehicle"))
    if metrics["spectrum"] and metrics["spectrum"].get("verdict"):
        verdicts.append(metrics["spectrum"]["verdict"])
    metrics["verdict"] = "fail" if "fail" in verdicts else ("pass" if "pass" in verdicts else "n/a")
    metrics["report_s"] = time.perf_counter() - started  # the case's whole report, wall clock
    write_json(folder / "metrics.json", metrics)
    write_atomic(folder / "report.md", _markdown(case, metrics, figs))
    return metrics


def _run_entry(v: float, res: dict, tol: dict):
    """One velocity's peaks, pairwise discrepancies and verdicts, on the reference's grid."""
    base = next((m for m in res if _judged(m)), next(iter(res)))
    x = res[base].x
    curves = {m: (x, resample(r, x)) for m, r in res.items()}
    entry = {"v": v, "positions": res[base].positions.tolist(), "reference": base, "snapshots": [], "pairs": {}}
    for i, p in enumerate(entry["positions"]):
        snap = {"position": p, "peaks": {m: {"down": float(w[i].max()), "up": float(-w[i].min())}
                                         for m, (_, w) in curves.items()}, "pairs": {}}
        for a, b in _pairs(list(res)):
            snap["pairs"][f"{a} vs {b}"] = discrepancy(curves[a][1][i], curves[b][1][i], x)
        entry["snapshots"].append(snap)
    for a, b in _pairs(list(res)):
        key = f"{a} vs {b}"
        worst = max(s["pairs"][key]["max_rel"] for s in entry["snapshots"])
        judged = _judged(a) and _judged(b)
        both_analytic = methods.get(a).analytic and methods.get(b).analytic
        limit = (tol.get("analytic") if both_analytic else tol.get("displacement")) if judged else None
        entry["pairs"][key] = {"worst_max_rel": worst, "tolerance": limit, "verdict": verdict(worst, limit)}
    return entry, curves


# The steady-entry comparison: near the change, as the paper's Figs 1-4 look.
STEADY_WINDOW = 100.0


def _steady_entry(case: Case, folder: Path, figs: list) -> dict:
    """The first run again with the track already moving (``[report] steady_entry`` is the
    start): global modes from rest and from the steady state against the infinite beam."""
    run = methods.runs_for(case)[0]
    moving = replace(case, load=replace(case.load, start=case.extra["steady_entry"], entry="steady"))
    reference = methods.get("infinite")
    if reference.applicable(moving, run.v):
        return {"skipped": reference.applicable(moving, run.v)}
    inf = methods.run(moving, "infinite", run)
    curves = {"infinite": (inf.x, inf.w)}
    out = {"start": case.extra["steady_entry"], "v": run.v, "window": STEADY_WINDOW, "max_rel": {}}
    near = np.abs(inf.x) <= STEADY_WINDOW
    peak = np.abs(inf.w).max()
    for label, c in (("global-modes, steady entry", moving), ("global-modes, from rest", case)):
        r = methods.run(c, "global-modes", run)
        w = resample(r, inf.x)
        curves[label] = (inf.x, w)
        out["max_rel"][label] = float(np.abs(w - inf.w)[:, near].max() / peak)
    name = f"steady_entry_v{run.v:g}.png"
    figures.deflections(folder / name, run.v, list(run.positions), curves, case.from_left(np.array(case.interfaces)))
    figs.append((name, f"The finite beam entered from the steady state (start {out['start']:g} m) and from rest, "
                       f"against the infinite beam, v = {run.v:g} m/s: from the steady state the finite beam "
                       "lies on the infinite one; from rest the start-up transient travels with the load."))
    return out


def _pairs(names):
    order = [m for m in names if _judged(m)] + [m for m in names if not _judged(m)]
    return [(a, b) for i, a in enumerate(order) for b in order[i + 1:]]


def _space_time(case: Case, folder: Path, figs: list) -> None:
    for run in methods.runs_for(case):
        if methods.get(SPACE_TIME_METHOD).applicable(case, run.v):
            return
        # the whole passage, until the last axle has left: the leading axle's positions at t
        exit_time = case.load_exit_time * case.load.v / run.v + train_length(case.load) / run.v
        t = np.linspace(0.0, exit_time, SPACE_TIME_TIMES)
        lead = case.from_left(case.load_start + case.load.direction * run.v * t)
        ready = methods.prepare(case, SPACE_TIME_METHOD, SPACE_TIME_OPTIONS)
        with warnings.catch_warnings():  # the report's runs have said what these settings resolve
            warnings.simplefilter("ignore", ResolutionWarning)
            result = ready.run(run.v, lead)
        name = f"space_time_v{run.v:g}.png"
        figures.space_time(folder / name, result.x, t, result.w, run.v,
                           case.from_left(np.array(case.interfaces)))
        figs.append((name, f"-w(x, t) over the whole passage at v = {run.v:g} m/s (colours saturate at half "
                           "the peak; drawn without Richardson's extrapolation, within the run's own estimate): "
                           "the load runs along the diagonal; the waves leaving the stiffness "
                           "change as the load crosses it are the transition radiation, and the "
                           "reflections from the supports show how far they reach."))


def _parameters(case: Case) -> dict:
    return {"length": case.length, "E": case.beam.E, "I": case.beam.I, "mu": case.beam.mu,
            "theory": case.beam.theory, "A": case.beam.A, "G": case.beam.G,
            "shear_coefficient": case.beam.shear_coefficient,
            "segments": [{"length": s.length, "k": s.k, "critical_velocity": v}
                         for s, v in zip(case.foundation, case.critical_velocities())],
            "supports": [case.supports.left, case.supports.right], "P": case.load.P,
            "train": case.load.train or None, "axles": len(case.load.axle_set),
            "train_length": train_length(case.load), "damping": dict(case.damping.__dict__),
            "vehicle": case.load.vehicle.describe() if case.load.vehicle is not None else None}


def _markdown(case: Case, m: dict, figs) -> str:
    """report.md: one section function a concept."""
    L = [f"# {case.name}", "", case.title, "",
         f"beamjump {m['beamjump_version']}, generated {m['generated']}. Verdict: **{m['verdict'].upper()}**"
         + (f" (tolerances: {', '.join(f'{k} {v:g}' for k, v in m['tolerances'].items())} of the peak)"
            if m["tolerances"] else " (the case declares no tolerances)")]
    L += _case_section(case, m) + _methods_section(m)
    for run in m["runs"]:
        L += _run_section(run, m)
    L += _spectrum_section(m.get("spectrum"))
    L += _steady_section(m.get("steady_entry"))
    L += vehicles.section(m.get("vehicle"))
    for st in STUDIES:
        if st.name in m:
            L += st.section(case, m[st.name]["settings"], m[st.name]["findings"])
    L += ["", "## Figures", ""]
    for name, caption in figs:
        L += [f"![{name}]({name})", "", f"*{caption}*", ""]
    return "\n".join(L) + "\n"


def _case_section(case: Case, m: dict) -> list[str]:
    L = ["", "## Case", "", "| segment | from (m) | length (m) | k (kN/m^2) | v_cr (m/s) |", "|---|---|---|---|---|"]
    x0 = case.from_left(0.0)
    for i, s in enumerate(m["parameters"]["segments"]):
        L.append(f"| {i} | {x0:g} | {s['length']:g} | {s['k'] / 1e3:g} | {s['critical_velocity']:.1f} |")
        x0 += s["length"]
    p = m["parameters"]
    load = (f"P = {p['P'] / 1e3:g} kN" if p["P"] is not None else
            f"train {p['train'] or '(axles)'}: {p['axles']} axles over {p['train_length']:g} m (positions are the "
            "leading axle's)")
    if p.get("vehicle"):
        load = _vehicle_text(p["vehicle"])
    return L + ["", f"EI = {p['E'] * p['I']:.4g} N m^2, mu = {p['mu']:g} kg/m, {p['theory']} beam, {load}, "
                f"supports {p['supports'][0]}-{p['supports'][1]}, damping {p['damping']['kind']}."]


def _vehicle_text(d: dict) -> str:
    contact = f"Hertz spring {d['k_contact']:.3g} N/m" if d["k_contact"] else "rigid contact"
    body = (f", body {d['m_body']:g} kg on {d['k_suspension']:.3g} N/m and {d['c_suspension']:.3g} N s/m"
            if d["kind"] == "oscillator" else "")
    offsets = d.get("offsets") or [0.0]
    train = (f"; a train of {len(offsets)}, one per axle at {', '.join(f'{o:g}' for o in offsets)} m behind the "
             "leading axle" if len(offsets) > 1 else "")
    return (f"a {d['kind']}: wheel {d['m_wheel']:g} kg{body}, {contact}, {d['contact']}, weight "
            f"{d['weight'] / 1e3:.2f} kN (g = {d['g']:g} m/s^2){train}")


def _methods_section(m: dict) -> list[str]:
    L = ["", "## Methods", "", "| method | run time (s) | numerics per velocity | own error estimate |",
         "|---|---|---|---|"]
    for name, info in m["methods"].items():
        nums = "; ".join(f"{v}: " + ", ".join(f"{k}={_fmt(x)}" for k, x in d.items())
                         for v, d in info["numerics"].items())
        conv = ", ".join(f"{v}: {_fmt(c)}" for v, c in info["convergence"].items())
        L.append(f"| {name} | {info['runtime_s']:.2f} | {nums} | {conv} |")
    for name, why in m["skipped"].items():
        L.append(f"| {name} | - | not applicable: {why} | |")
    if m["warnings"]:
        L += ["", "**Warnings: settings that ran but cannot resolve the problem (the verdict fails):**", ""]
        L += [f"- {text}" for texts in m["warnings"].values() for text in dict.fromkeys(texts)]
    return L


def _run_section(run: dict, m: dict) -> list[str]:
    peaks = run["snapshots"][0]["peaks"]
    L = ["", f"## v = {run['v']:g} m/s", "", "Peaks per snapshot (mm, down / up):", "",
         "| load at (m) | " + " | ".join(peaks) + " |", "|---|" + "---|" * len(peaks)]
    for s in run["snapshots"]:
        L.append(f"| {s['position']:g} | " + " | ".join(f"{1e3 * q['down']:.3f} / {1e3 * q['up']:.3f}"
                                                        for q in s["peaks"].values()) + " |")
    L += ["", "Discrepancies, max |w_a - w_b| / max |w_a| (worst snapshot):", "",
          "| pair | worst | tolerance | verdict |", "|---|---|---|---|"]
    for pair, d in run["pairs"].items():
        L.append(f"| {pair} | {d['worst_max_rel']:.2e} | {_fmt(d['tolerance'])} | {d['verdict']} |")
    for pair in (pair for pair, d in run["pairs"].items() if d["verdict"] == "fail"):
        L.append(f"\n*{pair} fails its tolerance.* " + _explain(pair, m))
    return L


def _spectrum_section(sp: dict | None) -> list[str]:
    if not sp:
        return []
    L = ["", "## Natural frequencies and mode order", "",
         f"FE ({sp['fe']}) against {sp['count']} analytic global modes, matched by MAC:", "",
         "| mode | omega analytic (rad/s) | omega FE (rad/s) | relative error | MAC |", "|---|---|---|---|---|"]
    for row in sp["table"]:
        L.append(f"| {row['mode']} | {row['omega']:.6g} | {row['omega_fe']:.6g} | {row['relative_error']:.2e} "
                 f"| {row['mac']:.4f} |")
    sw = sp["swaps"]
    return L + ["", f"Mode-order swaps: {sw['count']} (lowest swapped analytic mode: {sw['lowest_swapped']}); "
                f"weakly matched pairs (MAC < 0.9): {len(sw.get('weak', []))}."]


def _steady_section(se: dict | None) -> list[str]:
    if not se or "max_rel" not in se:
        return []
    L = ["", "## A track already moving: entry from the steady state", "",
         f"The first run (v = {se['v']:g} m/s) with the load starting at {se['start']:g} m in the steady state, "
         f"against the infinite beam, max |w - w_inf| / peak within {se['window']:g} m of the change:", "",
         "| finite beam | max difference |", "|---|---|"]
    return L + [f"| {label} | {d:.2e} |" for label, d in se["max_rel"].items()]


def _explain(pair: str, m: dict) -> str:
    notes = []
    for method in pair.split(" vs "):
        info = m["methods"].get(method, {})
        conv = [c for c in info.get("convergence", {}).values() if c is not None]
        if conv:
            notes.append(f"{method} estimates its own error at up to {max(conv):.1e} of the peak.")
    return " ".join(notes)


def _fmt(x):
    if x is None:
        return "-"
    if isinstance(x, float):
        return f"{x:.3g}"
    return str(x)


__all__ = ["main", "case_report", "bundled_names"]
