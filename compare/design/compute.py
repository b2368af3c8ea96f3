"""One grading of a design study: the maxima near the transition at every speed.

The global modes of the graded track (the registry's, one preparation per grading), as a
staircase of STEPS_PER_WAVELENGTH sub-segments per shortest load wavelength at the fastest
speed and its half, extrapolated (Richardson) point by point, are computed once per grading;
at each speed the passage envelope (the train's axles delayed and summed) is
sampled PERIOD_SAMPLES times a free-wave period, without the quasi-static correction (the
modes reach 6 x the load wavenumber at the fastest speed), on the points every DX m within
``margin`` m of the zone.

Each maximum is set against the homogeneous steady state of the local stiffness: at every
point x near the zone, the envelope over the largest steady-state w on an infinite beam with
k(x) (the same load, speed and damping), and the amplification is the largest of those
ratios. The steady state depends on k and v only, so it is tabulated once per speed on
STEADY_NODES stiffnesses and interpolated in log k (:func:`steady_table`).
"""
from __future__ import annotations

import warnings
from dataclasses import replace

import numpy as np
from scipy.interpolate import CubicSpline

from cases import Case, CaseError, ResolutionWarning, load

from .. import methods

STEPS_PER_WAVELENGTH = 4  # with Richardson: ~1e-3 of the peak on a 20 m wedge (the method's 8 leave ~1e-4)
PERIOD_SAMPLES = 8  # as the train sweep: 1.5e-4 .. 5e-3 of the peak against the report's envelope
DX = 0.2  # m between points near the zone
STEADY_NODES = 17  # stiffnesses of the steady-state table (log-spaced; cubic in log k)
SUDDEN = "sudden"  # the label of a zone of length 0 (every shape is the same jump)


def graded_case(case: Case, length: float, shape: str, steps: int = 0) -> Case:
    """The case with its [transition] zone replaced (before and beam_length kept)."""
    design = case.extra.get("transition")
    if design is None:
        raise CaseError(f"transition: case {case.name!r} has no [transition] table (the design study grades it)")
    graded = design.with_grading(length, shape, steps)
    return replace(case, foundation=graded.segments(), extra={**case.extra, "transition": graded})


def near_zone(case: Case, margin: float) -> np.ndarray:
    """Points every DX m from ``margin`` before the zone to ``margin`` after it, from the left end."""
    design = case.extra["transition"]
    lo = max(0.0, design.before - margin)
    hi = min(case.length, design.before + design.length + margin)
    return np.linspace(lo, hi, int(round((hi - lo) / DX)) + 1)


def steady_table(case: Case, v: float) -> dict:
    """The steady state's largest w and -w on STEADY_NODES stiffnesses from k_min to k_max."""
    ks = np.geomspace(case.k_min, case.k_max, STEADY_NODES) if case.k_max > case.k_min else np.array([case.k_min])
    rows = [methods.steady_extremes(case, k, v) for k in ks]
    return {"v": float(v), "k": ks.tolist(), "down": [r[0] for r in rows], "up": [r[1] for r in rows]}


def steady_at(table: dict, k: np.ndarray, key: str) -> np.ndarray:
    """The tabulated steady-state extreme at stiffnesses k (cubic in log k, log of the value)."""
    ks, values = np.log(table["k"]), np.log(np.maximum(table[key], 1e-300))
    if ks.size == 1:
        return np.full(np.shape(k), np.exp(values[0]))
    return np.exp(CubicSpline(ks, values)(np.log(k)))


# The method a design study's envelopes come from, and its settings (the module docstring).
DESIGN_METHOD = "global-modes"


def prepared(case: Case, v_max: float):
    """The registry's preparation for one grading: the default modes and staircase resolved at
    the fastest speed, so that every speed shares them (kept per worker process)."""
    return methods.prepare(case, DESIGN_METHOD, {"static_correction": False, "period_samples": PERIOD_SAMPLES,
                                                 "staircase_density": STEPS_PER_WAVELENGTH, "resolve_at": v_max})


def size(case: Case, items, speeds, margin: float) -> None:
    """Every grading's staircase, modes and envelopes sized against the memory budget before
    any of them is computed (a CaseError naming the setting otherwise)."""
    v_max = max(speeds)
    for length, shape, steps in items:
        graded = graded_case(case, length, shape, steps)
        ready = prepared(graded, v_max)
        for v in speeds:
            ready.size_envelope(v, x=graded.from_left(near_zone(graded, margin)))


def envelope_near_zone(case: Case, v: float, ready, x: np.ndarray):
    """The envelope at v over the whole passage at the points x (from the left end) near the
    zone, extrapolated in the staircase's count (``ready``: :func:`prepared`)."""
    with warnings.catch_warnings():  # the study's resolution is its own, measured (module docstring)
        warnings.simplefilter("ignore", ResolutionWarning)
        return ready.envelope(v, x=case.from_left(x))


# The steady-state tables of the latest study in this process (a worker's items share them):
# (the case's fingerprint, the speeds) -> one table per speed.
_TABLES: dict = {}


def steady_tables(case: Case, speeds) -> tuple:
    """The steady state's tables at every speed (:func:`steady_table` on the case without its
    zone), made once per process for one case and set of speeds."""
    key = (case.fingerprint(), tuple(speeds))
    if key not in _TABLES:
        _TABLES.clear()
        _TABLES[key] = tuple(steady_table(graded_case(case, 0.0, "linear"), v) for v in speeds)
    return _TABLES[key]


def grading_item(case: Case, settings: dict, item) -> dict:
    """The design study's work item [length, shape, steps] (module-level: it runs on the
    workers): :func:`grading` at the settings' speeds and margin."""
    speeds = tuple(settings["speeds"])
    return grading(case, tuple(item), speeds, steady_tables(case, speeds), settings["margin"])


def grading(case_ref, item: tuple, speeds: tuple, tables: tuple, margin: float) -> dict:
    """Every speed of one grading ``item`` = (length, shape, steps): one row per speed with the
    largest downward and upward w near the zone, where, and their amplifications (``case_ref``
    a case or its name or path)."""
    length, shape, steps = item
    case = graded_case(case_ref if isinstance(case_ref, Case) else load(case_ref), length, shape, steps)
    ready, x = prepared(case, max(speeds)), near_zone(case, margin)
    k = case.k_at(x)
    rows = []
    for v, table in zip(speeds, tables):
        found = envelope_near_zone(case, v, ready, x)
        down, up = found.down, found.up
        row = {"v": float(v)}
        for key, values in (("down", down), ("up", up)):
            ratio = values / steady_at(table, k, key)
            i, j = int(np.argmax(values)), int(np.argmax(ratio))
            row |= {key: float(values[i]), f"{key}_at": float(case.from_left(x[i])),
                    f"amplification_{key}": float(ratio[j]), f"amplification_{key}_at": float(case.from_left(x[j]))}
        rows.append(row)
    numerics = found.numerics
    stairs = [numerics["staircase"], numerics["staircase"] // 2] if "staircase" in numerics else [1]
    return {"length": float(length), "shape": label(length, shape, steps), "rows": rows,
            "segments": [sum(n if s.graded else 1 for s in case.foundation) for n in stairs],
            "modes": numerics["modes"]}


def label(length: float, shape: str, steps: int) -> str:
    return SUDDEN if length == 0 else (f"steps{steps}" if shape == "steps" else shape)
