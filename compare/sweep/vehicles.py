"""Vehicle sweeps: at each speed, the vehicle's contact force over every track.

A case with a ``[vehicle]`` and a ``[sweep]`` is swept vehicle by vehicle run: at each speed
the global modes carry the vehicle over the case's own track (with its irregularities) and
over each of ``[sweep] tracks`` (another case lending its beam, foundation, supports and
damping, without irregularities), and the track engineer's figures of
:func:`compare.vehicles.summary` (peak and minimum contact force more than ``exclude`` m from
the ends, the dynamic amplification, the body's peak acceleration, the time without contact)
are kept per track. Where a lent track is the case's own without its irregularities, the
conclusions give what the irregularities add, speed by speed.
"""
from __future__ import annotations

import csv
import io
from dataclasses import replace
from pathlib import Path

import numpy as np

from cases import Case, Run, load

from .. import figures, methods
from ..io import write_atomic, write_json
from ..vehicles import summary

REFERENCE = "global-modes"
FIELDS = ("peak_force", "peak_force_at", "min_force", "min_force_at", "dynamic_amplification",
          "peak_body_acceleration", "time_without_contact")


def tracks(case: Case) -> dict[str, Case]:
    """The case itself and each lent track carrying the case's vehicle and load, by name."""
    out = {case.name: case}
    for ref in case.extra["sweep"].get("tracks", []):
        other = load(ref)
        out[other.name] = replace(other, load=case.load, runs=(), irregularities=(), numerics=case.numerics,
                                  tolerances={}, extra={})
    return out


def same_track(a: Case, b: Case) -> bool:
    """The same beam, foundation, supports and damping (irregularities aside)."""
    return (a.beam, a.foundation, a.supports, a.damping) == (b.beam, b.foundation, b.supports, b.damping)


def _ends(case: Case) -> tuple[float, float]:
    return case.from_left(0.0), case.from_left(case.length)


def point(case_ref: str, v: float) -> dict:
    """One speed of a vehicle sweep: every track's figures (runs in a worker process)."""
    case = load(case_ref)
    exclude = case.extra["sweep"]["exclude"]
    row = {"v": float(v), "tracks": {}}
    for name, track in tracks(case).items():
        result = methods.run(track, REFERENCE, Run(float(v), (0.0,)))
        s = summary(result.vehicle, track.load.vehicle.weight, _ends(track), exclude)
        row["tracks"][name] = {key: s[key] for key in FIELDS} | {"warnings": list(result.warnings)}
    return row


def findings(case: Case, rows: list[dict]) -> dict:
    """Per track: the largest peak and the lowest minimum force and their speeds, the first
    speed without contact; and, against a lent copy of the case's own track, what the
    irregularities add at each speed."""
    v = np.array([r["v"] for r in rows])
    out = {"weight": case.load.vehicle.weight, "tracks": {}, "irregularities": None}
    for name in rows[0]["tracks"]:
        peak = np.array([r["tracks"][name]["peak_force"] for r in rows])
        low = np.array([r["tracks"][name]["min_force"] for r in rows])
        lost = [r["v"] for r in rows if r["tracks"][name]["time_without_contact"] > 0]
        i, j = int(np.argmax(peak)), int(np.argmin(low))
        out["tracks"][name] = {"peak_force_max": float(peak[i]), "at_v": float(v[i]),
                               "min_force_min": float(low[j]), "min_at_v": float(v[j]),
                               "first_v_without_contact": min(lost) if lost else None}
    plain = [name for name, track in tracks(case).items() if name != case.name and same_track(track, case)]
    if plain and case.irregularities:
        other = plain[0]
        out["irregularities"] = {"without": other, "rows": [
            {"v": r["v"], "peak_with": r["tracks"][case.name]["peak_force"],
             "peak_without": r["tracks"][other]["peak_force"],
             "min_with": r["tracks"][case.name]["min_force"], "min_without": r["tracks"][other]["min_force"],
             "body_with": r["tracks"][case.name]["peak_body_acceleration"],
             "body_without": r["tracks"][other]["peak_body_acceleration"]} for r in rows]}
    return out


def spot_check(case_ref: str, row: dict, method: str = "fem") -> dict:
    """Another method's contact force over the case's own track at one speed, against the
    sweep's: peak and minimum differences as fractions of the sweep's force range there."""
    case = load(case_ref)
    declared = {o.name for o in methods.get(method).options}
    # no self-estimate: the sweep's reference is there to judge it
    result = methods.run(case, method, Run(row["v"], (0.0,)), {"estimate": False} if "estimate" in declared else {})
    s = summary(result.vehicle, case.load.vehicle.weight, _ends(case), case.extra["sweep"]["exclude"])
    ref = row["tracks"][case.name]
    span = ref["peak_force"] - ref["min_force"]
    return {"v": row["v"], "method": method, "peak": abs(s["peak_force"] - ref["peak_force"]) / span,
            "min": abs(s["min_force"] - ref["min_force"]) / span}


def write_outputs(case: Case, rows: list[dict], out: Path) -> dict:
    folder = Path(out) / case.name
    names = list(rows[0]["tracks"])
    buf = io.StringIO()
    writer = csv.writer(buf)
    writer.writerow(["v (m/s)"] + [f"{n} {k}" for n in names for k in FIELDS])
    for r in rows:
        writer.writerow([r["v"]] + [r["tracks"][n][k] for n in names for k in FIELDS])
    write_atomic(folder / "sweep.csv", buf.getvalue())
    found = findings(case, rows)
    figures.vehicle_sweep(folder / "sweep.png", case, rows, names, found["weight"])
    write_json(folder / "findings.json", found)
    return found


def conclusions(case: Case, found: dict, elapsed: float, checks=()) -> list[str]:
    W = found["weight"]
    L = [f"## {case.name}: the vehicle's contact force", "", case.title, "",
         f"Sweep time {elapsed:.1f} s. Weight W = {W / 1e3:.2f} kN; extremes more than "
         f"{case.extra['sweep']['exclude']:g} m from the ends.", "",
         "| track | largest peak (kN) | / W | at v (m/s) | lowest minimum (kN) | at v (m/s) | first v without "
         "contact (m/s) |", "|---|---|---|---|---|---|---|"]
    for name, f in found["tracks"].items():
        first = f"{f['first_v_without_contact']:.1f}" if f["first_v_without_contact"] is not None else "-"
        L.append(f"| {name} | {f['peak_force_max'] / 1e3:.1f} | {f['peak_force_max'] / W:.3f} | {f['at_v']:.1f} | "
                 f"{f['min_force_min'] / 1e3:.1f} | {f['min_at_v']:.1f} | {first} |")
    irr = found.get("irregularities")
    if irr:
        L += ["", f"What the irregularities add (against {irr['without']}, the same track without them):", "",
              "| v (m/s) | peak with (kN) | without (kN) | ratio | min with (kN) | without (kN) | body accel with / "
              "without (m/s^2) |", "|---|---|---|---|---|---|---|"]
        for r in irr["rows"]:
            L.append(f"| {r['v']:.1f} | {r['peak_with'] / 1e3:.1f} | {r['peak_without'] / 1e3:.1f} | "
                     f"{r['peak_with'] / r['peak_without']:.3f} | {r['min_with'] / 1e3:.1f} | "
                     f"{r['min_without'] / 1e3:.1f} | {r['body_with']:.3g} / {r['body_without']:.3g} |")
    for c in checks:
        L.append(f"\nSpot check: {c['method']} at {c['v']:.1f} m/s on {case.name}: peak {c['peak']:.2e} and "
                 f"minimum {c['min']:.2e} of the sweep's force range off.")
    return L


__all__ = ["conclusions", "findings", "point", "spot_check", "tracks", "write_outputs"]
