"""The dynamic check of a railway bridge (EN 1991-2 §6.4.6, EN 1990 Annex A2): every HSLM-A
train over the span at every speed, the deck's peak acceleration against its limit.

EN 1991-2 §6.4.6.2 runs the universal trains HSLM-A1 to A10 (Annex E) over the bridge at a
series of speeds from 40 m/s up to the maximum design speed, 1.2 times the maximum line
speed, with smaller steps near the resonances. EN 1990 A2.4.4.2.1(4) limits the deck's peak
acceleration to 3.5 m/s^2 under ballasted track and 5 m/s^2 under direct fastening,
considering the frequencies up to the greatest of 30 Hz, 1.5 n0 and n3 (n0, n3 the first and
third natural frequencies). The dynamic factor is the peak dynamic deflection over the peak
static deflection of the same train.

The deck is the case's segments without foundation (k = 0), a span on its supports; the
passage runs from the leading axle's entry until the last axle leaves. At each train and speed
(a work item of :mod:`compare.study`) the global modes up to the cutoff give the deflection and
acceleration envelopes (:meth:`analytic.global_modes.GlobalModes.envelope` with ``rates``),
24 samples a period of the cutoff frequency, the quartic through each point's best sample
refining its extremes; without the quasi-static correction, as the standard's modal analysis
keeps only the modes up to the cutoff. After the coarse speeds, each train's speeds within one
step of its largest acceleration are computed at a REFINE times finer step, until the peak lies
inside its refined neighbourhood. The static envelope is the exact Green's function's
(:func:`compare.methods.static_envelope`). The own error of each train's governing peak
acceleration is estimated by recomputing it at twice the samples a period.

A case's ``[bridge]`` table::

    line_speed = 83.333      # m/s, the maximum line speed (required)
    track = "ballasted"      # or "direct": the acceleration limit
    trains = ["HSLM-A1"]     # default: HSLM-A1 .. HSLM-A10
    speed_step = 2.778       # m/s between the coarse speeds (default 10 km/h)
    min_speed = 40.0         # m/s (default 40, the standard's)
    damping_ratio = 0.015    # zeta in every mode (EN 1991-2 Table 6.6); default: the case's damping
    frequency_cutoff = 45.0  # Hz (default max(30 Hz, 1.5 n0, n3))
"""
from __future__ import annotations

import csv
import io
import math
import time
import warnings
from dataclasses import replace
from pathlib import Path

import numpy as np

from cases import Case, CaseError, Damping, ResolutionWarning, budget, load
from cases import train as trains
from cases.model import Load

from . import figures, methods, study
from .io import write_atomic

METHOD = "global-modes"
# EN 1990 A2.4.4.2.1(4)P: the peak deck acceleration limits, m/s^2 (gamma_bt, gamma_df)
ACCELERATION_LIMITS = {"ballasted": 3.5, "direct": 5.0}
# EN 1991-2 6.4.6.2: speeds from 40 m/s up to the maximum design speed, 1.2 x the line speed
MIN_SPEED = 40.0
DESIGN_SPEED_FACTOR = 1.2
# m/s between the coarse speeds: 10 km/h, the step common in practice (the standard asks for
# smaller steps near the resonances: REFINE times finer there)
SPEED_STEP = 10.0 / 3.6
REFINE = 4
# EN 1990 A2.4.4.2.1(4): frequencies up to max(30 Hz, 1.5 n0, n3) are considered
CUTOFF_FLOOR_HZ, CUTOFF_FUNDAMENTAL, CUTOFF_MODE = 30.0, 1.5, 3
# the third mode at the cutoff is kept: a count at its exact frequency would be ambiguous
CUTOFF_INCLUSIVE = 1e-9
# deck points an envelope samples per span (the quartic refines each point's extreme in time)
POINTS_PER_SPAN = 40
# the own error estimate recomputes the governing passage at this many times the samples a period
ESTIMATE_SAMPLES = 2
# bytes a work item holds in the parent: its row (a dozen values in a dict, ~60 bytes each) and
# its log line (an estimate for the memory budget, doubled for the containers)
BYTES_PER_ITEM = 2048
SPEED_DIGITS = 9  # speeds are keys: rounded so that a re-read float matches its grid value
KEYS = ("line_speed", "track", "trains", "speed_step", "min_speed", "damping_ratio", "frequency_cutoff")


def _number(value, field: str, what: str, low: float = 0.0, strict: bool = True, high: float = math.inf) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or (value <= low if strict else value < low) or value >= high:
        raise CaseError(f"bridge.{field}: must be {what}, got {value!r}")
    return float(value)


def deck(case: Case, x) -> np.ndarray:
    """Which points x (m from the first change) lie on the deck: a segment with k = 0."""
    x_left = case.to_left(np.asarray(x, float))
    mask = np.zeros(x_left.shape, bool)
    for (a, b), seg in zip(zip(case.edges, case.edges[1:]), case.foundation):
        if seg.k == 0.0 and (not seg.graded or seg.k_end == 0.0):
            mask |= (x_left >= a) & (x_left <= b)
    return mask


def grid(case: Case, settings: dict) -> np.ndarray:
    """The envelope's points, m from the first change: the beam's ``points`` evenly spaced."""
    return case.from_left(np.linspace(0.0, case.length, settings["options"]["points"]))


def with_train(case: Case, name: str, v: float) -> Case:
    """The case under a bundled train (its direction and start kept, if it has a load)."""
    axles = trains.train(name)
    if case.load is None:
        return replace(case, load=Load(P=None, v=v, axles=axles, train=name))
    return replace(case, load=replace(case.load, P=None, v=v, axles=axles, train=name, vehicle=None))


def damped(case: Case, settings: dict) -> Case:
    """The case with the study's damping: zeta in every mode (log decrement 2 pi zeta: the
    modal a_j = zeta omega_j), or the case's own."""
    zeta = settings.get("damping_ratio")
    return case if zeta is None else replace(case, damping=Damping(kind="log_decrement",
                                                                   log_decrement=2.0 * math.pi * zeta))


def speeds(low: float, high: float, step: float) -> list[float]:
    """low, low + step, ... up to high, and high itself."""
    n = int(math.floor((high - low) / step + 1e-9))
    out = [round(low + i * step, SPEED_DIGITS) for i in range(n + 1)]
    return out + ([round(high, SPEED_DIGITS)] if high - out[-1] > 1e-9 * high else [])


def passage(case: Case, settings: dict, name: str, v: float, finer: int = 1) -> dict:
    """One train at one speed: its deck's peak acceleration (either sign), where, and its
    largest deflections.

    Parameters
    ----------
    case : cases.Case
        The bridge (its k = 0 segments are the deck).
    settings : dict
        :meth:`Bridge.settings`: the damping, the frequency cutoff and the envelope's options.
    name : str
        A bundled train (``HSLM-A1`` ...).
    v : float
        m/s.
    finer : int
        Times the envelope's samples a period (2: the own estimate's run).

    Returns
    -------
    dict
        ``acceleration`` (m/s^2) and ``acceleration_x`` (m from the first change), the
        deflections ``deflection_down`` and ``deflection_up`` (m), the modes kept, the travel
        step, the run time and the resolution warnings.
    """
    tc = damped(with_train(case, name, v), settings)
    options = dict(settings["options"])
    if finer != 1:
        options["period_samples"] = finer * methods.get(METHOD).check_options({})["period_samples"]
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ResolutionWarning)
        e = methods.envelope(tc, METHOD, v, options)
    on = deck(tc, e.x)
    down, up = e.peak("down", on, "acceleration"), e.peak("up", on, "acceleration")
    acc = down if down["value"] >= up["value"] else up
    return {"train": name, "v": v, "acceleration": acc["value"], "acceleration_x": acc["x"],
            "deflection_down": e.peak("down", on)["value"], "deflection_up": e.peak("up", on)["value"],
            "modes": int(e.numerics["modes"]), "travel_step": float(e.numerics["travel_step"]),
            "runtime_s": e.runtime_s,
            "warnings": sorted({str(w.message) for w in caught})}


# the methods the governing passage is checked by, all with the case's own damping: the
# standard's truncated series, every mode the global modes keep by default, the finite elements
SPOT_METHODS = ("global-modes", "fem")


def spot_check(case: Case, settings: dict, name: str, v: float) -> dict:
    """The governing passage's peak deck acceleration by the study's series (the modes up to the
    cutoff), by the global modes' default count with the quasi-static correction, and by the
    finite elements, all with the case's own damping (the FE cannot carry a modal ratio): how
    the methods agree, and what the cutoff leaves out. A method that cannot represent the case
    is skipped with its reason."""
    tc = with_train(case, name, v)
    out = {"train": name, "v": v, "damping": tc.damping.kind, "peaks": {}, "skipped": {}, "warnings": {}}
    runs = [("global-modes up to the cutoff", METHOD, dict(settings["options"]))] + \
        [(m, m, {"rates": True}) for m in SPOT_METHODS]
    for label, method, options in runs:
        m = methods.get(method)
        reason = m.applicable(tc, v, m.check_options(methods.options_for(tc, method, options)))
        if reason:
            out["skipped"][label] = reason
            continue
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ResolutionWarning)
            e = methods.envelope(tc, method, v, options)
        on = deck(tc, e.x)
        out["peaks"][label] = max(e.peak(which, on, "acceleration")["value"] for which in ("down", "up"))
        out["warnings"][label] = sorted({str(w.message) for w in caught})
    return out


def passage_item(case: Case, settings: dict, item) -> dict:
    """A work item [train, v]: :func:`passage` (module-level: it runs on the workers).

    Parameters
    ----------
    case : cases.Case
        The bridge.
    settings : dict
        The study's settings.
    item : list
        [train's name, v in m/s].

    Returns
    -------
    dict
        The passage's row.
    """
    return passage(case, settings, *item)


class Bridge(study.Study):
    """The EN 1991-2 dynamic check (module docstring): the checklist of :mod:`compare.study`."""

    name = "bridge"
    table = "bridge"

    def settings(self, case: Case, overrides: dict | None = None) -> dict:
        table = case.extra.get(self.table)
        if not isinstance(table, dict):
            raise CaseError(f"bridge: case {case.name!r} has no [bridge] table (line_speed, track, ...)")
        unknown = sorted(set(table) - set(KEYS))
        if unknown:
            raise CaseError(f"bridge.{unknown[0]}: unknown setting (known: {', '.join(KEYS)})")
        given = {**table, **{k: v for k, v in (overrides or {}).items() if v is not None}}
        if "line_speed" not in given:
            raise CaseError("bridge.line_speed: missing: the maximum line speed, m/s")
        line = _number(given["line_speed"], "line_speed", "a finite positive speed (m/s)")
        track = given.get("track", "ballasted")
        if track not in ACCELERATION_LIMITS:
            raise CaseError(f"bridge.track: must be one of {', '.join(ACCELERATION_LIMITS)}, got {track!r}")
        names = given.get("trains", list(trains.HSLM_A))
        if isinstance(names, str) or not isinstance(names, (list, tuple)) or not names:
            raise CaseError(f"bridge.trains: must be a non-empty list of train names, got {names!r}")
        for name in names:
            if not isinstance(name, str) or name not in trains.TRAINS:
                raise CaseError(f"bridge.trains: unknown train {name!r} (bundled: {', '.join(trains.TRAINS)})")
        if len(set(names)) < len(names):
            raise CaseError(f"bridge.trains: a train is listed twice in {list(names)!r}")
        step = _number(given.get("speed_step", SPEED_STEP), "speed_step", "a finite positive speed step (m/s)")
        low = _number(given.get("min_speed", MIN_SPEED), "min_speed", "a finite positive speed (m/s)")
        high = DESIGN_SPEED_FACTOR * line
        if low >= high:
            raise CaseError(f"bridge.min_speed: {low:g} m/s is not below the maximum design speed "
                            f"{DESIGN_SPEED_FACTOR:g} x line_speed = {high:g} m/s")
        zeta = given.get("damping_ratio")
        if zeta is not None:
            zeta = _number(zeta, "damping_ratio", "a damping ratio in [0, 1) (0.015 = 1.5 %)", strict=False,
                           high=1.0)
        if not any(s.k == 0.0 for s in case.foundation):
            raise CaseError(f"bridge: the deck is the segments without foundation (k = 0); case {case.name!r} "
                            "has none")
        count = int(math.floor((high - low) / step + 1e-9)) + 2
        budget.require_bytes(count * len(names) * BYTES_PER_ITEM, "bridge.speed_step",
                             f"{count} speeds x {len(names)} trains' rows")
        grid = speeds(low, high, step)
        out = {"line_speed": line, "track": track, "limit": ACCELERATION_LIMITS[track], "trains": list(names),
               "speed_step": step, "min_speed": low, "max_speed": high, "speeds": grid, "damping_ratio": zeta}
        frequencies = self._frequencies(case, out)
        cutoff = given.get("frequency_cutoff")
        if cutoff is None:
            cutoff = max(CUTOFF_FLOOR_HZ, CUTOFF_FUNDAMENTAL * frequencies[0], frequencies[CUTOFF_MODE - 1]) \
                * (1.0 + CUTOFF_INCLUSIVE)
        cutoff = _number(cutoff, "frequency_cutoff", "a finite positive frequency (Hz)")
        if cutoff < frequencies[0]:
            raise CaseError(f"bridge.frequency_cutoff: {cutoff:g} Hz lies below the first mode (n0 = "
                            f"{frequencies[0]:.4g} Hz): no mode would be kept")
        span = min(s.length for s in case.foundation if s.k == 0.0)
        points = int(math.ceil(case.length / span * POINTS_PER_SPAN)) + 1
        out |= {"frequency_cutoff": cutoff, "n0": frequencies[0], f"n{CUTOFF_MODE}": frequencies[CUTOFF_MODE - 1],
                "options": {"frequency_cutoff": cutoff, "rates": True, "points": points, "static_correction": False}}
        return out

    @staticmethod
    def _frequencies(case: Case, settings: dict) -> list[float]:
        """The first CUTOFF_MODE natural frequencies, Hz (the global modes')."""
        ready = methods.prepare(damped(with_train(case, settings["trains"][0], settings["line_speed"]), settings),
                                METHOD)
        return [float(w) / (2.0 * math.pi) for w in ready.modes(CUTOFF_MODE).omega]

    def items(self, case: Case, settings: dict) -> list:
        return [[name, v] for name in settings["trains"] for v in settings["speeds"]]

    def expected(self, case: Case, settings: dict) -> int:
        """The items and the refinement's usual share: a peak between two coarse speeds adds the
        2 REFINE - 2 fine speeds around it that are not coarse ones.

        Parameters
        ----------
        case : cases.Case
            The bridge.
        settings : dict
            :meth:`settings`'s.

        Returns
        -------
        int
            Passages.
        """
        return len(self.items(case, settings)) + len(settings["trains"]) * (2 * REFINE - 2)

    @staticmethod
    def key(item) -> str:
        return f"{item[0]} @ {item[1]:.{SPEED_DIGITS}g} m/s"

    compute = staticmethod(passage_item)

    def more(self, case: Case, settings: dict, rows: list[dict]) -> list:
        """Each train's speeds within one coarse step of its largest acceleration, on the grid
        REFINE times finer (anchored at min_speed, so that a refined speed is found again).

        Parameters
        ----------
        case : cases.Case
            The bridge.
        settings : dict
            :meth:`settings`'s.
        rows : list of dict
            Every passage so far.

        Returns
        -------
        list
            [train, v] items.
        """
        fine = settings["speed_step"] / REFINE
        low, high = settings["min_speed"], settings["max_speed"]
        out = []
        for name in settings["trains"]:
            own = [r for r in rows if r["train"] == name]
            if not own:
                continue
            best = max(own, key=lambda r: r["acceleration"])["v"]
            m = round((best - low) / fine)
            for i in range(m - REFINE, m + REFINE + 1):
                v = round(low + i * fine, SPEED_DIGITS)
                if low <= v <= high:
                    out.append([name, v])
        return out

    def findings(self, case: Case, settings: dict, rows: list[dict]) -> dict:
        limit = settings["limit"]
        out = {"track": settings["track"], "limit": limit, "line_speed": settings["line_speed"],
               "max_speed": settings["max_speed"], "frequency_cutoff": settings["frequency_cutoff"],
               "n0": settings["n0"], f"n{CUTOFF_MODE}": settings[f"n{CUTOFF_MODE}"], "trains": {}}
        ready = methods.prepare(damped(with_train(case, settings["trains"][0], settings["line_speed"]), settings),
                                METHOD)
        modes = ready.modes(max(r["modes"] for r in rows))
        out["modes"] = {"frequency_hz": (modes.omega / (2 * math.pi)).tolist(),
                        "damping_ratio": (modes.modes.a / modes.omega).tolist()}
        for name in settings["trains"]:
            own = sorted((r for r in rows if r["train"] == name), key=lambda r: r["v"])
            acc = max(own, key=lambda r: r["acceleration"])
            dfl = max(own, key=lambda r: r["deflection_down"])
            tc = damped(with_train(case, name, acc["v"]), settings)
            x = grid(tc, settings)
            static_down, _ = methods.static_envelope(tc, tc.to_left(x))
            static = float(static_down[deck(tc, x)].max())
            finer = passage(case, settings, name, acc["v"], ESTIMATE_SAMPLES)
            out["trains"][name] = {
                "peak_acceleration": acc["acceleration"], "at_v": acc["v"], "at_x": acc["acceleration_x"],
                "acceleration_error_estimate": abs(finer["acceleration"] - acc["acceleration"]),
                "peak_deflection": dfl["deflection_down"], "deflection_at_v": dfl["v"],
                "static_deflection": static, "dynamic_factor": dfl["deflection_down"] / static,
                "verdict": "pass" if acc["acceleration"] <= limit else "fail", "speeds": len(own),
                "warnings": sorted({w for r in own for w in r["warnings"]})}
        worst = max(out["trains"], key=lambda n: out["trains"][n]["peak_acceleration"])
        out["governing"] = {"train": worst, "v": out["trains"][worst]["at_v"],
                            "peak_acceleration": out["trains"][worst]["peak_acceleration"]}
        most = max(out["trains"], key=lambda n: out["trains"][n]["dynamic_factor"])
        out["governing_dynamic_factor"] = {"train": most, "dynamic_factor": out["trains"][most]["dynamic_factor"]}
        out["verdict"] = "fail" if any(t["verdict"] == "fail" for t in out["trains"].values()) else "pass"
        out["spot_check"] = spot_check(case, settings, worst, out["trains"][worst]["at_v"])
        return out

    def write(self, folder: Path, case: Case, settings: dict, rows: list[dict], found: dict) -> None:
        buf = io.StringIO()
        writer = csv.writer(buf)
        writer.writerow(["train", "v (m/s)", "v (km/h)", "peak acceleration (m/s^2)", "at x (m)",
                         "max deflection down (m)", "max deflection up (m)", "dynamic factor"])
        for r in sorted(rows, key=lambda r: (settings["trains"].index(r["train"]), r["v"])):
            static = found["trains"][r["train"]]["static_deflection"]
            writer.writerow([r["train"], r["v"], 3.6 * r["v"], r["acceleration"], r["acceleration_x"],
                             r["deflection_down"], r["deflection_up"], r["deflection_down"] / static])
        write_atomic(folder / "bridge.csv", buf.getvalue())
        figures.bridge(folder / "bridge.png", case, rows, settings["trains"], found)

    def captions(self, found: dict) -> list[tuple[str, str]]:
        return [("bridge.png", f"Peak deck acceleration of every train against its speed, the {found['track']} "
                 f"track's limit of {found['limit']:g} m/s^2 dashed and the governing passage circled; below, "
                 "the largest deflection over the static one (the dynamic factor).")]

    def section(self, case: Case, settings: dict, found: dict) -> list[str]:
        g = found["governing"]
        L = ["", "## Dynamic check of the bridge (EN 1991-2 6.4.6, EN 1990 A2.4.4.2.1)", "",
             f"Every train of {', '.join(settings['trains'])} from {settings['min_speed']:g} m/s to "
             f"{DESIGN_SPEED_FACTOR:g} x the line speed = {settings['max_speed']:.2f} m/s "
             f"({3.6 * settings['max_speed']:.0f} km/h), every {settings['speed_step']:.3g} m/s and "
             f"{REFINE} times finer within a step of each train's peak; the global modes up to "
             f"{found['frequency_cutoff']:.2f} Hz (max(30 Hz, 1.5 n0, n3), n0 = {found['n0']:.3f} Hz, "
             f"n3 = {found['n3']:.2f} Hz: {len(found['modes']['frequency_hz'])} modes, damping ratios "
             f"{', '.join(f'{100 * z:.2f} %' for z in found['modes']['damping_ratio'])}).", "",
             f"**Verdict: {found['verdict']}.** The largest deck acceleration is {g['peak_acceleration']:.3f} m/s^2 "
             f"under {g['train']} at {g['v']:.2f} m/s ({3.6 * g['v']:.1f} km/h), against the {found['track']} "
             f"track's limit of {found['limit']:g} m/s^2.", "",
             "| train | peak acceleration (m/s^2) | own error estimate | at v (km/h) | at x (m) | "
             "max deflection (mm) | at v (km/h) | static (mm) | dynamic factor | verdict |",
             "|---|---|---|---|---|---|---|---|---|---|"]
        for name, t in found["trains"].items():
            L.append(f"| {name} | {t['peak_acceleration']:.3f} | {t['acceleration_error_estimate']:.1e} | "
                     f"{3.6 * t['at_v']:.1f} | {t['at_x']:.2f} | {1e3 * t['peak_deflection']:.3f} | "
                     f"{3.6 * t['deflection_at_v']:.1f} | {1e3 * t['static_deflection']:.3f} | "
                     f"{t['dynamic_factor']:.3f} | {t['verdict']} |")
        spot = found["spot_check"]
        L += ["", f"The governing passage ({spot['train']} at {3.6 * spot['v']:.1f} km/h) with the case's own "
              f"damping ({spot['damping']}), its peak deck acceleration by each method:", "",
              "| method | peak acceleration (m/s^2) |", "|---|---|"]
        L += [f"| {label} | {value:.4f} |" for label, value in spot["peaks"].items()]
        L += [f"| {label} | skipped: {reason} |" for label, reason in spot["skipped"].items()]
        return L


STUDY = Bridge()


def main(case_ref, overrides: dict | None = None, out="bridges", workers: int = 2, scheduler=None) -> int:
    """``beamjump bridge``: the check, its outputs in ``out/<case>/``; 1 if a train fails."""
    t0 = time.perf_counter()
    case = load(case_ref)
    settings, rows, found = study.run(STUDY, case, Path(out) / case.name, overrides, workers, scheduler)
    text = "\n".join(STUDY.section(case, settings, found))
    print(text)
    print(f"\nbridge check of {len(rows)} passages written to {out}/{case.name}/ in {time.perf_counter() - t0:.1f} s")
    return 1 if found["verdict"] == "fail" else 0
