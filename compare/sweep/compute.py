"""One velocity of a sweep: the maxima of w over the passage by region, and the steady states.

The maxima come from the global modes sampled every DX along the beam and every DX_LOAD
of load travel (and a parabola through the best sample and its neighbours in x).
"""
from __future__ import annotations

import numpy as np

from analytic import global_modes, modal, steady_state
from cases import Case, CaseError, load

DX, DX_LOAD = 0.1, 0.5  # m: output spacing along the beam, load travel between samples
KEYS = ("soft_down", "soft_up", "strong_down", "strong_up")
_MODES: dict = {}  # per worker process: the modes and shapes of each case


def velocities(case: Case) -> np.ndarray:
    sw = case.extra.get("sweep")
    if not sw:
        raise CaseError(f"sweep: case {case.name!r} has no [sweep] section")
    return np.linspace(sw["v_min"], sw["v_max"], sw["count"])


def grid(case: Case) -> np.ndarray:
    """The sampling points along the beam, from the left end, every DX."""
    return np.linspace(0.0, case.length, int(round(case.length / DX)) + 1)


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
        ms = global_modes.damped_modes(case, global_modes.default_modes(case, sw["v_max"])).modes
        x = grid(case)
        _MODES[key] = (ms, x, ms.shapes(x))
    return _MODES[key]


def point(case_ref: str, v: float) -> dict:
    """One velocity of a sweep (runs in a worker process or on a Dask worker)."""
    case = load(case_ref)
    ms, x, phi = _modes(case_ref, case)
    q = modal.coordinates_on_grid(ms, case, v, DX_LOAD / v, int(np.ceil(case.length / DX_LOAD)))
    w = q.T @ phi
    out = {"v": float(v), **maxima(case, x, w)}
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
