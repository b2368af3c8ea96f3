"""One velocity of a sweep: the maxima of w over the passage by region, and the steady states.

The maxima come from the global modes sampled every DX along the beam and every DX_LOAD
of load travel (and a parabola through the best sample and its neighbours in x).
"""
from __future__ import annotations

import warnings

import numpy as np

from cases import Case, CaseError, ResolutionWarning, load

from .. import methods
from ..metrics import vertex

DX, DX_LOAD = 0.1, 0.5  # m: output spacing along the beam, load travel between samples
KEYS = ("soft_down", "soft_up", "strong_down", "strong_up")


def velocities(case: Case) -> np.ndarray:
    sw = case.extra.get("sweep")
    if not sw:
        raise CaseError(f"sweep: case {case.name!r} has no [sweep] section")
    return np.linspace(sw["v_min"], sw["v_max"], sw["count"])


def grid(case: Case, dx: float = DX) -> np.ndarray:
    """The sampling points along the beam, from the left end, every dx."""
    return np.linspace(0.0, case.length, int(round(case.length / dx)) + 1)


def travel_times(case: Case, v: float) -> np.ndarray:
    """The sampling instants: every DX_LOAD of load travel over the whole passage."""
    return DX_LOAD / v * np.arange(int(np.ceil(case.length / DX_LOAD)) + 1)


def regions(case: Case, x: np.ndarray) -> dict:
    """Masks of the soft and strong parts, without ``exclude`` m next to the supports."""
    ex = case.extra["sweep"]["exclude"]
    ks = case.stiffnesses
    seg = case.segments_at(x)
    inside = (x >= ex) & (x <= case.length - ex)
    soft = ks[seg] == ks.min()
    return {"soft": inside & soft, "strong": inside & ~soft}


def maxima(case: Case, x: np.ndarray, w: np.ndarray) -> dict:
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
                best = vertex(sub[t, i - 1], sub[t, i], sub[t, i + 1])
            out[f"{part}_{key}"] = max(best, 0.0)
    return out


# The method a sweep's maxima come from, and its settings: the default modes resolved at the
# sweep's fastest speed (every speed shares one preparation), w sampled every DX_LOAD of travel
# without the quasi-static correction (the modes reach 6 x the fastest load wavenumber).
SWEEP_METHOD = "global-modes"
SWEEP_SETTINGS = {"static_correction": False}


def prepared(case: Case):
    """The registry's preparation of the sweep's method for the case (kept per worker process)."""
    return methods.prepare(case, SWEEP_METHOD, {**SWEEP_SETTINGS, "resolve_at": case.extra["sweep"]["v_max"]})


def point(case_ref: str, v: float) -> dict:
    """One velocity of a sweep (runs in a worker process or on a Dask worker)."""
    case = load(case_ref)
    x = grid(case, DX)
    with warnings.catch_warnings():  # the sweep's resolution is its own (module docstring)
        warnings.simplefilter("ignore", ResolutionWarning)
        w = prepared(case).trace(v, case.from_left(x), travel_times(case, v))
    out = {"v": float(v), **maxima(case, x, w)}
    ks = sorted({s.k for s in case.foundation})
    for part, k in (("soft", ks[0]), ("strong", ks[-1])):
        try:
            down, up = methods.steady_extremes(case, k, v)
        except CaseError:
            down = up = None
        out[f"ss_{part}_down"], out[f"ss_{part}_up"] = down, up
    return out
