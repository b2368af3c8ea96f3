"""Train sweeps: at each speed, every train's passage envelope by region, beside one axle's.

A case whose ``[sweep]`` names ``trains`` is swept train by train: the global modes'
envelope (:mod:`analytic.envelope`, the unit axle's modal coordinates delayed and summed)
from the leading axle's entry until the last axle leaves, on a grid of DX m with a parabola
through each region's best point, its maxima over the soft part, the strong part
(``exclude`` m next to the supports left out, as in the single-load sweep) and within
``junction`` m of a stiffness change.

The envelope samples PERIOD_SAMPLES times a free-wave period, without the quasi-static
correction, with the default modes resolved at the sweep's fastest speed, and the unit axle's
coordinates are shared by the trains of one speed (the registry's preparations share one store). Measured
on HSLM-A1 over case study 2 against the report's envelope (24 a period, corrected, 0.1 m):
1.5e-4, 6.3e-4, 4.3e-3 and 5.1e-3 of the largest maximum at 40, 150, 300 and 520 m/s (above
150 m/s mostly the missing correction); sampling every 0.5 m of travel instead, as the
single-load sweep does, leaves 4.0e-2 at 40 and 3.7e-2 at 83 m/s (the free waves every
axle's entry radiates are what a coarse step misses). The single axle's maxima at the same speed are kept per newton, so that
a train's amplification over one of its axles is its maximum over P times them.
"""
from __future__ import annotations

import csv
import io
from dataclasses import replace
from pathlib import Path

import warnings

import numpy as np

from cases import Case, ResolutionWarning, load, train

from .. import figures, methods
from ..io import write_atomic, write_json
from ..metrics import vertex
from .compute import SWEEP_METHOD, SWEEP_SETTINGS, grid, regions

PARTS = ("soft", "strong", "junction")
DX = 0.2  # m between envelope points (the parabola through a region's best point refines it)
PERIOD_SAMPLES = 8
KEYS = tuple(f"{p}_{d}" for p in PARTS for d in ("down", "up"))


def with_train(case: Case, name: str) -> Case:
    return replace(case, load=replace(case.load, P=None, axles=train.train(name), train=name))


def masks(case: Case, x: np.ndarray) -> dict:
    """The single-load sweep's soft and strong parts, and the points near a stiffness change."""
    out = regions(case, x)
    near = case.extra["sweep"]["junction"]
    out["junction"] = np.any([np.abs(x - xi) <= near for xi in case.interfaces], axis=0)
    return out


def region_maxima(case: Case, x: np.ndarray, down: np.ndarray, up: np.ndarray) -> dict:
    """Each region's largest value of each envelope, refined by the parabola through the best
    point and its neighbours where both lie in the region."""
    out = {}
    for part, mask in masks(case, x).items():
        for key, values in (("down", down), ("up", up)):
            out[f"{part}_{key}"] = _refined_max(values, mask)
    return out


def _refined_max(values: np.ndarray, mask: np.ndarray) -> float | None:
    cols = np.flatnonzero(mask)
    if cols.size == 0:
        return None
    i = int(np.argmax(values[cols]))
    best = float(values[cols[i]])
    if 0 < i < cols.size - 1 and cols[i + 1] - cols[i - 1] == 2:
        best = vertex(values[cols[i] - 1], values[cols[i]], values[cols[i] + 1])
    return best


def envelope_maxima(case: Case, v: float, x: np.ndarray) -> dict:
    """One case's (train's or single force's) region maxima at v, at the points x (from the
    left end): the registry's envelope of the sweep's method at its settings (one preparation
    per case, their modes and unit solves shared: :func:`compare.methods.prepare`). Only the
    points some region holds are computed (a point's envelope is its own: the others' values
    are never read), which leaves out the ``exclude`` m next to each support."""
    ready = methods.prepare(case, SWEEP_METHOD, {**SWEEP_SETTINGS, "period_samples": PERIOD_SAMPLES,
                                                 "resolve_at": case.extra["sweep"]["v_max"]})
    used = np.any(list(masks(case, x).values()), axis=0)
    with warnings.catch_warnings():  # the sweep's resolution is its own, measured (module docstring)
        warnings.simplefilter("ignore", ResolutionWarning)
        found = ready.envelope(v, x=case.from_left(x[used]))
    down, up = np.full(x.size, -np.inf), np.full(x.size, -np.inf)
    down[used], up[used] = found.down, found.up
    return region_maxima(case, x, down, up)


def point(case_ref: str, v: float) -> dict:
    """One speed of a train sweep: every train and the unit single axle."""
    case = load(case_ref)
    x = grid(case, DX)
    unit = replace(case, load=replace(case.load, P=1.0, axles=(), train=""))
    row = {"v": float(v), "single_per_N": envelope_maxima(unit, v, x), "trains": {}, "axle_load": {}}
    for name in case.extra["sweep"]["trains"]:
        tc = with_train(case, name)
        row["trains"][name] = envelope_maxima(tc, v, x)
        row["axle_load"][name] = max(a.P for a in tc.load.axles)
    return row


def amplification(row: dict, name: str, key: str) -> float | None:
    """A train's maximum over one of its (heaviest) axles' at the same speed."""
    single = row["single_per_N"][key]
    value = row["trains"][name][key]
    if not single or value is None:
        return None
    return value / (row["axle_load"][name] * single)


def findings(case: Case, rows: list[dict]) -> dict:
    """Per train: the speed of its largest junction maximum and of its largest amplification."""
    v = np.array([r["v"] for r in rows])
    out = {"trains": {}}
    single = np.array([r["single_per_N"]["junction_down"] or np.nan for r in rows])
    out["single_junction_down_peak_v"] = float(v[np.nanargmax(single)])
    for name in case.extra["sweep"]["trains"]:
        down = np.array([r["trains"][name]["junction_down"] or np.nan for r in rows])
        amp = np.array([amplification(r, name, "junction_down") or np.nan for r in rows])
        amp_up = np.array([amplification(r, name, "junction_up") or np.nan for r in rows])
        i, j = int(np.nanargmax(down)), int(np.nanargmax(amp))
        out["trains"][name] = {"junction_down_max": float(down[i]), "at_v": float(v[i]),
                               "amplification_max": float(amp[j]), "amplification_at_v": float(v[j]),
                               "amplification_up_max": float(np.nanmax(amp_up))}
    return out


def write_outputs(case: Case, rows: list[dict], out: Path) -> dict:
    folder = Path(out) / case.name
    names = case.extra["sweep"]["trains"]
    header = ["v (m/s)"] + [f"single {k} (m/N)" for k in KEYS] + \
        [f"{n} {k} (m)" for n in names for k in KEYS]
    buf = io.StringIO()
    writer = csv.writer(buf)
    writer.writerow(header)
    for r in rows:
        cells = [r["v"]] + [r["single_per_N"][k] for k in KEYS] + [r["trains"][n][k] for n in names for k in KEYS]
        writer.writerow(["" if c is None else c for c in cells])
    write_atomic(folder / "sweep.csv", buf.getvalue())
    found = findings(case, rows)
    figures.train_sweep(folder / "sweep.png", folder / "amplification.png", case, rows, names, KEYS, amplification)
    write_json(folder / "findings.json", found)
    return found


def conclusions(case: Case, found: dict, elapsed: float) -> list[str]:
    L = [f"## {case.name}: trains", "", case.title, "", f"Sweep time {elapsed:.1f} s. The single axle's largest "
         f"junction maximum is at {found['single_junction_down_peak_v']:.1f} m/s.", "",
         "| train | largest junction max down (mm) | at v (m/s) | largest amplification over one axle | "
         "at v (m/s) | largest upward amplification |", "|---|---|---|---|---|---|"]
    for name, f in found["trains"].items():
        L.append(f"| {name} | {1e3 * f['junction_down_max']:.3f} | {f['at_v']:.1f} | {f['amplification_max']:.3f} "
                 f"| {f['amplification_at_v']:.1f} | {f['amplification_up_max']:.3f} |")
    return L
