"""What a track engineer reads off a vehicle run: the contact force's extremes, the dynamic
amplification, the body's acceleration and the loss of contact.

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

import numpy as np

from cases.load import DEFAULT_SWEEP_EXCLUDE


def away_from_ends(trace, ends, exclude: float) -> np.ndarray:
    """The trace's samples more than ``exclude`` m from either end of the beam (x from the first
    change, like ``ends``)."""
    lo, hi = ends
    return (trace.x > lo + exclude) & (trace.x < hi - exclude)


def summary(trace, weight: float, ends, exclude: float = DEFAULT_SWEEP_EXCLUDE) -> dict:
    """Peak and minimum contact force (N) and where (m from the first change), the dynamic
    amplification (peak / weight), the peak |body acceleration| (m/s^2), over the samples more
    than ``exclude`` m from the ends; the ends' own peak force; the intervals without contact."""
    keep = away_from_ends(trace, ends, exclude)
    if not keep.any():
        keep = np.ones(trace.t.size, bool)
    F, x = trace.contact_force[keep], trace.x[keep]
    i, j = int(np.argmax(F)), int(np.argmin(F))
    lost = trace.contact_lost
    return {"peak_force": float(F[i]), "peak_force_at": float(x[i]), "min_force": float(F[j]),
            "min_force_at": float(x[j]), "dynamic_amplification": float(F[i] / weight),
            "peak_body_acceleration": float(np.abs(trace.body_acceleration[keep]).max()),
            "end_peak_force": float(trace.contact_force[~keep].max()) if (~keep).any() else None,
            "exclude": float(exclude), "contact_lost": lost,
            "time_without_contact": float(sum(b - a for a, b in lost))}


def describe(s: dict) -> str:
    """One line for the CLI."""
    text = (f"contact force {s['min_force'] / 1e3:.1f} .. {s['peak_force'] / 1e3:.1f} kN (peak at "
            f"{s['peak_force_at']:g} m, amplification {s['dynamic_amplification']:.3f}), body "
            f"{s['peak_body_acceleration']:.3g} m/s^2, more than {s['exclude']:g} m from the ends")
    if s["end_peak_force"] is not None:
        text += f"; at the ends up to {s['end_peak_force'] / 1e3:.1f} kN"
    if s["contact_lost"]:
        text += (f"; contact lost {len(s['contact_lost'])} times, {s['time_without_contact'] * 1e3:.2f} ms "
                 "in all")
    return text
