"""What a track engineer reads off a vehicle run: the contact force's extremes, the dynamic
amplification, the body's acceleration and the loss of contact; and the report's vehicle study,
every method's contact force against every other's.

The ends are reported apart: with pinned (or clamped) ends the rail is held at w = 0, so the
wheel arriving there is forced back onto the undeflected line and F spikes to several times
the weight within the last half metre (a stiff contact: ~10 x). That is the model's support,
not the track, so the extremes are taken more than ``exclude`` m from either end (by default
the sweeps' 20 m, :data:`cases.load.DEFAULT_SWEEP_EXCLUDE`), and the ends' own peak beside them.

>>> import numpy as np
>>> from cases.vehicle import Trace
>>> t = np.linspace(0.0, 1.0, 11)
>>> trace = Trace(t, 100.0 * t, 1e5 + 1e4 * np.sin(6 * t), 0 * t, 0 * t, 0.5 * t)
>>> s = summary(trace, weight=1e5, ends=(0.0, 100.0), exclude=20.0)
>>> round(s["peak_force"]), round(s["dynamic_amplification"], 4), round(s["peak_force_at"], 6)
(109738, 1.0974, 30.0)
"""
from __future__ import annotations

import csv
import io

import numpy as np

from cases.load import DEFAULT_SWEEP_EXCLUDE
from cases.vehicle import lost_intervals

from . import figures
from .io import write_atomic
from .metrics import verdict

# The columns of a run's traces file: the method, the axle (m behind the leading one), then the
# trace's own series (cases.vehicle.Trace: s, m from the first change, N, m, m, m/s^2).
TRACE_COLUMNS = ("method", "axle", "t", "x", *("contact_force", "wheel_displacement", "body_displacement",
                                              "body_acceleration"))


def away_from_ends(trace, ends, exclude: float) -> np.ndarray:
    """The trace's samples more than ``exclude`` m from either end of the beam (x from the first
    change, like ``ends``)."""
    lo, hi = ends
    return (trace.x > lo + exclude) & (trace.x < hi - exclude)


def summary(trace, weight: float, ends, exclude: float = DEFAULT_SWEEP_EXCLUDE) -> dict:
    """Peak and minimum contact force (N) and where (m from the first change), the dynamic
    amplification (peak / weight), the peak |body acceleration| (m/s^2), the intervals without
    contact (s) and their total, over the samples more than ``exclude`` m from the ends; the
    ends' own peak force and whether contact is lost there. A train of vehicles: the extremes
    over every axle, the axle they occur at (``peak_axle``, ``min_axle``: its offset, m) and
    every axle's own summary under ``axles``."""
    if not trace.axles:
        return _axle_summary(trace, weight, ends, exclude)
    axles = [_axle_summary(axle, weight, ends, exclude) for axle in trace.axles]
    top = max(range(len(axles)), key=lambda i: axles[i]["peak_force"])
    low = min(range(len(axles)), key=lambda i: axles[i]["min_force"])
    ends_peak = [a["end_peak_force"] for a in axles if a["end_peak_force"] is not None]
    return {**{key: axles[top][key] for key in ("peak_force", "peak_force_at", "dynamic_amplification")},
            "min_force": axles[low]["min_force"], "min_force_at": axles[low]["min_force_at"],
            "peak_axle": trace.axles[top].offset, "min_axle": trace.axles[low].offset,
            "peak_body_acceleration": max(a["peak_body_acceleration"] for a in axles),
            "end_peak_force": max(ends_peak) if ends_peak else None,
            "end_contact_lost": any(a["end_contact_lost"] for a in axles), "exclude": float(exclude),
            "contact_lost": [interval for a in axles for interval in a["contact_lost"]],
            "time_without_contact": max(a["time_without_contact"] for a in axles),
            "axles": [{"offset": axle.offset, **a} for axle, a in zip(trace.axles, axles)]}


def _axle_summary(trace, weight: float, ends, exclude: float) -> dict:
    keep = away_from_ends(trace, ends, exclude)
    if not keep.any():
        keep = np.ones(trace.t.size, bool)
    F, x = trace.contact_force[keep], trace.x[keep]
    i, j = int(np.argmax(F)), int(np.argmin(F))
    # the window is one run of samples (the contact moves monotonically), so its intervals are
    # the trace's own, cut at the window's edges
    lost = lost_intervals(trace.t[keep], F)
    ends_only = ~keep
    return {"peak_force": float(F[i]), "peak_force_at": float(x[i]), "min_force": float(F[j]),
            "min_force_at": float(x[j]), "dynamic_amplification": float(F[i] / weight),
            "peak_body_acceleration": float(np.abs(trace.body_acceleration[keep]).max()),
            "end_peak_force": float(trace.contact_force[ends_only].max()) if ends_only.any() else None,
            "end_contact_lost": bool((trace.contact_force[ends_only] <= 0.0).any()),
            "exclude": float(exclude), "contact_lost": lost,
            "time_without_contact": float(sum(b - a for a, b in lost))}


def describe(s: dict) -> str:
    """One line for the CLI."""
    axle = f" under the axle {s['peak_axle']:g} m behind the leading one" if "axles" in s else ""
    text = (f"contact force {s['min_force'] / 1e3:.1f} .. {s['peak_force'] / 1e3:.1f} kN (peak at "
            f"{s['peak_force_at']:g} m{axle}, amplification {s['dynamic_amplification']:.3f}), body "
            f"{s['peak_body_acceleration']:.3g} m/s^2, more than {s['exclude']:g} m from the ends")
    if s["end_peak_force"] is not None:
        text += f"; at the ends up to {s['end_peak_force'] / 1e3:.1f} kN" + \
            (", contact lost there" if s["end_contact_lost"] else "")
    if s["contact_lost"]:
        text += (f"; contact lost {len(s['contact_lost'])} times, {s['time_without_contact'] * 1e3:.2f} ms "
                 "in all" + (" at the worst axle" if "axles" in s else ""))
    return text


def force_difference(a, b, ends, exclude: float = DEFAULT_SWEEP_EXCLUDE) -> float:
    """max |F_b - F_a| over a's samples more than ``exclude`` m from the ends, as a fraction of
    F_a's range there (b interpolated to a's instants: both methods sample at ``sample``); a train
    of vehicles: the worst axle's."""
    worst = 0.0
    for axle_a, axle_b in zip(a.every_axle(), b.every_axle()):
        keep = away_from_ends(axle_a, ends, exclude)
        F_b = np.interp(axle_a.t, axle_b.t, axle_b.contact_force)
        worst = max(worst, float(np.abs(F_b - axle_a.contact_force)[keep].max() / np.ptp(axle_a.contact_force[keep])))
    return worst


def study(case, results: dict, tolerance: float | None, folder, figs: list) -> dict:
    """Every run's vehicle summaries and the pairwise contact-force differences, judged against
    ``tolerance`` (a fraction of the force's range more than the sweeps' 20 m from the ends),
    with one figure per run: the contact force and the body's acceleration against position."""
    ends = (case.from_left(0.0), case.from_left(case.length))
    weight = case.load.vehicle.weight
    out = {"weight": weight, "exclude": DEFAULT_SWEEP_EXCLUDE, "runs": []}
    for v, res in results.items():
        traces = {name: r.vehicle for name, r in res.items() if r.vehicle is not None}
        entry = {"v": v, "methods": {name: summary(t, weight, ends) for name, t in traces.items()}, "pairs": {}}
        names = list(traces)
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                worst = force_difference(traces[a], traces[b], ends)
                entry["pairs"][f"{a} vs {b}"] = {"worst_force_rel": worst, "tolerance": tolerance,
                                                 "verdict": verdict(worst, tolerance)}
        out["runs"].append(entry)
        write_atomic(folder / f"contact_force_v{v:g}.csv", traces_csv(traces))
        name = f"contact_force_v{v:g}.png"
        figures.contact_forces(folder / name, v, traces, weight, case.from_left(np.array(case.interfaces)),
                               [piece.extent for piece in case.irregularities], ends, DEFAULT_SWEEP_EXCLUDE)
        figs.append((name, f"Contact force and body acceleration against the contact's position, v = {v:g} m/s: "
                           "the transition (grey line) and the irregularities (shaded) marked, the weight dashed; "
                           "the scale is set more than 20 m from the ends (hatched), where the pinned supports "
                           "force the wheel back to w = 0."))
    return out


def traces_csv(traces: dict) -> str:
    """Every method's every axle's trace as CSV rows (TRACE_COLUMNS), each number as Python
    writes it (its shortest round-trip form: reading it back gives the same float)."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(TRACE_COLUMNS)
    for name, trace in traces.items():
        for axle in trace.every_axle():
            series = [axle.t, axle.x, *(getattr(axle, field) for field in TRACE_COLUMNS[4:])]
            writer.writerows([name, repr(axle.offset), *map(repr, row)] for row in zip(*(s.tolist() for s in series)))
    return buf.getvalue()


def verdicts(vehicle_study: dict | None) -> list[str]:
    if not vehicle_study:
        return []
    return [p["verdict"] for run in vehicle_study["runs"] for p in run["pairs"].values()]


def section(vehicle_study: dict | None) -> list[str]:
    """The report's vehicle section: per run a table of the engineer's figures and the pairs."""
    if not vehicle_study:
        return []
    W = vehicle_study["weight"]
    L = ["", "## The vehicle: contact force and body acceleration", "",
         f"Weight W = {W / 1e3:.2f} kN. Extremes more than {vehicle_study['exclude']:g} m from the ends; "
         "the ends' own peak beside them (the pinned supports force the wheel back to w = 0). For a bilateral "
         "contact, 'contact lost' lists where it pulls, where a real wheel would leave the rail. A train of "
         "vehicles: the extremes over its axles, the axle named by its offset behind the leading one (m). "
         "Every method's traces are in contact_force_v<v>.csv beside each figure.", "",
         "| v (m/s) | method | peak F (kN) | at (m) | min F (kN) | at (m) | peak / W | body accel (m/s^2) | "
         "ends' peak (kN) | contact lost (ms) |", "|---|---|---|---|---|---|---|---|---|---|"]
    for run in vehicle_study["runs"]:
        for name, s in run["methods"].items():
            end = f"{s['end_peak_force'] / 1e3:.1f}" if s["end_peak_force"] is not None else "-"
            lost = f"{1e3 * s['time_without_contact']:.2f} ({len(s['contact_lost'])})" if s["contact_lost"] else "-"
            peak_at, min_at = f"{s['peak_force_at']:.2f}", f"{s['min_force_at']:.2f}"
            if "axles" in s:  # a train: which axle, by its offset
                peak_at, min_at = f"{peak_at} (axle {s['peak_axle']:g})", f"{min_at} (axle {s['min_axle']:g})"
            L.append(f"| {run['v']:g} | {name} | {s['peak_force'] / 1e3:.2f} | {peak_at} | "
                     f"{s['min_force'] / 1e3:.2f} | {min_at} | {s['dynamic_amplification']:.4f} | "
                     f"{s['peak_body_acceleration']:.3g} | {end} | {lost} |")
    L += ["", "Contact force, max |F_a - F_b| / range of F_a (more than "
          f"{vehicle_study['exclude']:g} m from the ends):", "",
          "| v (m/s) | pair | worst | tolerance | verdict |", "|---|---|---|---|---|"]
    for run in vehicle_study["runs"]:
        for pair, d in run["pairs"].items():
            tol = f"{d['tolerance']:g}" if d["tolerance"] is not None else "-"
            L.append(f"| {run['v']:g} | {pair} | {d['worst_force_rel']:.2e} | {tol} | {d['verdict']} |")
    return L
