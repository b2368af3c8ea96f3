"""Critical velocities by parametric sweep (Section 5, Figs 12-17).

For each velocity of a case's ``[sweep]``: the maximum downward and upward
displacement over the whole passage (load entering at the left end until it leaves
at the right end), separately over the soft and the strong part, leaving out the
``exclude`` metres next to each support; and the steady-state maxima of infinite
homogeneous beams on each part's k at the same velocity and damping.

The maxima come from the global modes sampled every 0.1 m along the beam and every
0.5 m of load travel (and a parabola through the best sample and its neighbours in x).
Velocities run in parallel (local processes, or a Dask cluster with the same executor
interface); each result is appended to ``sweep.jsonl`` as it finishes, so an interrupted
sweep resumes where it stopped.
"""
from __future__ import annotations

import concurrent.futures as cf
import csv
import io
import json
import os
from pathlib import Path

import numpy as np

from analytic import global_modes, half_beams, modal, steady_state
from cases import Case, CaseError, load
from fem import solve as fem_solve
from fem.loads import MovingLoad
from fem.newmark import integrate

from . import figures
from .io import write_atomic, write_json
from .progress import Progress

DX, DX_LOAD = 0.1, 0.5
KEYS = ("soft_down", "soft_up", "strong_down", "strong_up")
_MODES: dict = {}


def velocities(case: Case) -> np.ndarray:
    sw = case.extra.get("sweep")
    if not sw:
        raise CaseError(f"sweep: case {case.name!r} has no [sweep] section")
    return np.linspace(sw["v_min"], sw["v_max"], sw["count"])


def regions(case: Case, x: np.ndarray) -> dict:
    """Masks of the soft and strong parts, without ``exclude`` m next to the supports."""
    ex = case.extra["sweep"]["exclude"]
    ks = np.array([s.k for s in case.foundation])
    seg = np.clip(np.searchsorted(case.edges, x, side="right") - 1, 0, len(ks) - 1)
    inside = (x >= ex) & (x <= case.length - ex)
    soft = ks[seg] == ks.min()
    return {"soft": inside & soft, "strong": inside & ~soft}


def _maxima(case: Case, x: np.ndarray, w: np.ndarray) -> dict:
    """Region maxima of w (T, X) with a parabolic refinement in x."""
    out = {}
    masks = regions(case, x)
    for part, mask in masks.items():
        cols = np.flatnonzero(mask)
        for key, sign in (("down", 1.0), ("up", -1.0)):
            if cols.size == 0:
                out[f"{part}_{key}"] = None
                continue
            sub = sign * w[:, cols]
            t, i = np.unravel_index(np.argmax(sub), sub.shape)
            best = float(sub[t, i])
            if 0 < i < cols.size - 1:
                a, b, c = sub[t, i - 1], sub[t, i], sub[t, i + 1]
                den = a - 2 * b + c
                if den < 0:
                    best = float(b - 0.125 * (a - c) ** 2 / den)
            out[f"{part}_{key}"] = max(best, 0.0)
    return out


def _modes(case_ref: str, case: Case):
    """The case's modes and their shapes on the sampling grid, once per worker process."""
    sw = case.extra["sweep"]
    key = (case_ref, sw["v_max"])
    if key not in _MODES:
        n = global_modes.default_modes(case, sw["v_max"])
        ms = global_modes.find(case, n).modes
        ms.a = modal.modal_damping(case, ms.omega2, "sweep")
        x = np.linspace(0.0, case.length, int(round(case.length / DX)) + 1)
        _MODES[key] = (ms, x, ms.shapes(x))
    return _MODES[key]


def point(case_ref: str, v: float) -> dict:
    """One velocity of a sweep (runs in a worker process or on a Dask worker)."""
    case = load(case_ref)
    ms, x, phi = _modes(case_ref, case)
    dt = DX_LOAD / v
    steps = int(np.ceil(case.length / DX_LOAD))
    q = modal.coordinates_on_grid(ms, case, v, dt, steps)
    w = q.T @ phi
    out = {"v": float(v), **_maxima(case, x, w)}
    d = case.damping
    c = d.c if d.kind == "viscous" else 0.0
    ks = sorted({s.k for s in case.foundation})
    for part, k in (("soft", ks[0]), ("strong", ks[-1])):
        try:
            down, up = steady_state.extremes(case.beam, k, v, c, case.load.P)
        except CaseError:
            down = up = None
        out[f"ss_{part}_down"], out[f"ss_{part}_up"] = down, up
    return out


def _read(path: Path) -> dict:
    done = {}
    if path.exists():
        for line in path.read_text().splitlines():
            try:
                row = json.loads(line)
            except json.JSONDecodeError:
                continue  # a line cut by an interruption: recomputed
            done[round(row["v"], 9)] = row
    return done


def run_sweep(case_ref: str, out: Path, workers: int = 2, scheduler: str | None = None,
              limit: int | None = None, stream=None) -> list[dict]:
    """All velocities of the case, resuming from ``out/<case>/sweep.jsonl``."""
    case = load(case_ref)
    folder = Path(out) / case.name
    folder.mkdir(parents=True, exist_ok=True)
    log = folder / "sweep.jsonl"
    done = _read(log)
    todo = [float(v) for v in velocities(case) if round(float(v), 9) not in done]
    if limit is not None:
        todo = todo[:limit]
    bar = Progress(len(todo), stream)
    with open(log, "a") as fh:
        for row in _execute(case_ref, todo, workers, scheduler):
            fh.write(json.dumps(row) + "\n")
            fh.flush()
            os.fsync(fh.fileno())
            done[round(row["v"], 9)] = row
            bar.step(f"{case.name} v = {row['v']:.2f} m/s")
    return [done[k] for k in sorted(done)]


def _execute(case_ref, todo, workers, scheduler):
    if not todo:
        return
    if scheduler:
        from dask.distributed import Client, as_completed

        client = scheduler if hasattr(scheduler, "submit") else Client(scheduler)
        futures = [client.submit(point, case_ref, v, pure=False) for v in todo]
        for fut in as_completed(futures):
            yield fut.result()
        return
    if workers <= 1:
        for v in todo:
            yield point(case_ref, v)
        return
    with cf.ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(point, case_ref, v) for v in todo]
        for fut in cf.as_completed(futures):
            yield fut.result()


# -- findings -------------------------------------------------------------------
def local_maxima(v, y):
    """Velocities of the interior local maxima of a curve, largest first."""
    y = np.asarray([np.nan if a is None else a for a in y], float)
    idx = [i for i in range(1, len(y) - 1) if y[i] >= y[i - 1] and y[i] > y[i + 1]]
    return sorted(idx, key=lambda i: -y[i])


def findings(case: Case, rows: list[dict]) -> dict:
    v = np.array([r["v"] for r in rows])
    out = {"peaks": {}}
    for key in KEYS:
        part, direction = key.split("_")
        y = [r[key] for r in rows]
        ss = [r[f"ss_{part}_{direction}"] for r in rows]
        peaks = []
        for i in local_maxima(v, y)[:4]:
            amp = y[i] / ss[i] if ss[i] else None
            peaks.append({"v": float(v[i]), "value": float(y[i]), "steady_state": ss[i], "amplification": amp})
        out["peaks"][key] = peaks
    out["max"] = {key: float(np.nanmax([np.nan if r[key] is None else r[key] for r in rows])) for key in KEYS}
    return out


# -- outputs ---------------------------------------------------------------------
def write_outputs(case: Case, rows: list[dict], out: Path, spot: list | None = None) -> dict:
    folder = Path(out) / case.name
    cols = ["v"] + list(KEYS) + [f"ss_{p}_{d}" for p in ("soft", "strong") for d in ("down", "up")]
    buf = io.StringIO()
    writer = csv.writer(buf)
    writer.writerow([c + (" (m/s)" if c == "v" else " (m)") for c in cols])
    for r in rows:
        writer.writerow([r[c] if r[c] is not None else "" for c in cols])
    write_atomic(folder / "sweep.csv", buf.getvalue())
    found = findings(case, rows)
    found["spot_checks"] = spot or []
    figures.sweep(folder / "sweep.png", case, rows)
    write_json(folder / "findings.json", found)
    return found


# -- spot checks by the other methods ---------------------------------------------
def spot_check(case_ref: str, v: float, reference: dict) -> dict:
    """Half-beams and FE maxima at one velocity, against the global modes' (fraction of the peak)."""
    case = load(case_ref)
    x = np.linspace(0.0, case.length, int(round(case.length / DX)) + 1)
    dt = DX_LOAD / v
    times = dt * np.arange(int(np.ceil(case.length / DX_LOAD)) + 1)
    result = {"v": v}
    peak = max(reference[k] for k in KEYS if reference[k] is not None)
    try:
        n = half_beams.default_modes(case, v)
        halves = [half_beams.build_half(case, s, n) for s in ("left", "right")]
        step = half_beams.default_time_step(case, v, n)
        ws = []
        for h_dt in (2 * step, step):  # Richardson, as half_beams.solve does
            joint = half_beams.integrate(case, halves, v, h_dt, times)
            ws.append(half_beams.field(case, halves, joint, v, x))
        m = _maxima(case, x, 2 * ws[1] - ws[0])
        result["half-beams"] = max(abs(m[k] - reference[k]) for k in KEYS if m[k] is not None) / peak
    except CaseError as exc:
        result["half-beams"] = str(exc)
    opts, h, fdt, mesh, sysm = fem_solve.prepare(case, v, {})
    hist = integrate(sysm, MovingLoad(case, mesh, sysm.free, v), fdt, case.length / v, [])
    masks = regions(case, mesh.x)
    m = {}
    for part, mask in masks.items():
        m[f"{part}_down"] = float(hist.w_max[mask].max()) if mask.any() else None
        m[f"{part}_up"] = float(-hist.w_min[mask].min()) if mask.any() else None
    result["fem"] = max(abs(m[k] - reference[k]) for k in KEYS if m[k] is not None) / peak
    return result


def main(names, out, workers=2, scheduler=None, spots=3) -> int:
    import time
    t0 = time.perf_counter()
    summary = []
    for ref in names:
        case = load(ref)
        t1 = time.perf_counter()
        rows = run_sweep(ref, out, workers, scheduler)
        elapsed = time.perf_counter() - t1
        found = findings(case, rows)
        chosen = sorted({p["v"] for key in ("strong_down", "soft_down") for p in found["peaks"][key][:1]}
                        | {rows[len(rows) // 2]["v"]})[:spots]
        by_v = {r["v"]: r for r in rows}
        checks = [spot_check(ref, v, by_v[v]) for v in chosen]
        write_outputs(case, rows, out, checks)
        summary.append((case, found, checks, elapsed))
    text = conclusions(summary)
    write_atomic(Path(out) / "sweep_report.md", text)
    print(text)
    print(f"sweeps written to {out}/ in {time.perf_counter() - t0:.1f} s")
    return 0


def conclusions(summary) -> str:
    """The paper's three conclusions, tested on our results."""
    L = ["# Critical velocities by parametric sweep (Section 5)", "",
         "| case | sweep time (s) | curve | local maxima: v (m/s), max (mm), x steady state |",
         "|---|---|---|---|"]
    for case, found, checks, elapsed in summary:
        for key in KEYS:
            peaks = "; ".join(f"{p['v']:.1f}: {1e3 * p['value']:.1f}"
                              + (f" (x{p['amplification']:.2f})" if p["amplification"] else "")
                              for p in found["peaks"][key][:3])
            L.append(f"| {case.name} | {elapsed:.1f} | {key} | {peaks} |")
    L += ["", "## Spot checks (half-beams and FE maxima against global modes, fraction of the peak)", "",
          "| case | v (m/s) | half-beams | fem |", "|---|---|---|---|"]
    for case, _, checks, _ in summary:
        for c in checks:
            hb = c["half-beams"] if isinstance(c["half-beams"], str) else f"{c['half-beams']:.2e}"
            L.append(f"| {case.name} | {c['v']:.1f} | {hb} | {c['fem']:.2e} |")
    L += ["", "## The paper's conclusions", ""]
    L += _test_conclusions(summary)
    return "\n".join(L) + "\n"


def _test_conclusions(summary) -> list[str]:
    from cases import critical_velocity
    out = []
    by_name = {case.name: (case, found) for case, found, _, _ in summary}
    for r in (2, 4, 8):
        s2s = by_name.get(f"sweep_soft_to_strong_{r}")
        t2s = by_name.get(f"sweep_strong_to_soft_{r}")
        if s2s:
            case, found = s2s
            ks = sorted({s.k for s in case.foundation})
            vcr = [critical_velocity(case.beam, k) for k in ks]
            near = []
            for vc in vcr:
                hit = [p["v"] for key in ("strong_down", "strong_up") for p in found["peaks"][key]
                       if abs(p["v"] - vc) <= 0.05 * vc]
                near.append(bool(hit))
            holds = all(near)
            out.append(f"- Ratio {r}, soft to strong: the strong part shows both critical velocities "
                       f"({vcr[0]:.1f} and {vcr[1]:.1f} m/s, a local maximum within 5 %): "
                       f"**{'holds' if holds else 'does not hold'}** (found {near}).")
            amps = [p["amplification"] for key in KEYS for p in found["peaks"][key][:1] if p["amplification"]]
            if amps:
                out.append(f"- Ratio {r}, soft to strong: maxima amplified over the homogeneous steady state "
                           f"(largest ratio at a peak {max(amps):.2f}): "
                           f"**{'holds' if max(amps) > 1.1 else 'does not hold'}**.")
        if s2s and t2s:
            worst_s2s = max(s2s[1]["max"].values())
            worst_t2s = max(t2s[1]["max"].values())
            out.append(f"- Ratio {r}: strong to soft is less harmful (largest maximum {1e3 * worst_t2s:.1f} mm "
                       f"against {1e3 * worst_s2s:.1f} mm soft to strong): "
                       f"**{'holds' if worst_t2s < worst_s2s else 'does not hold'}**.")
    return out
