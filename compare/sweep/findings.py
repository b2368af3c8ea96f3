"""What a sweep shows: local maxima, amplification over the steady state, and the paper's
three conclusions of Section 5 tested on our results."""
from __future__ import annotations

import numpy as np

from cases import Case, critical_velocity

from .compute import KEYS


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
    checked = list(dict.fromkeys(k for _, _, checks, _ in summary for c in checks for k in c if k != "v"))
    L += ["", f"## Spot checks ({', '.join(checked)} maxima against global modes, fraction of the peak)", "",
          "| case | v (m/s) | " + " | ".join(checked) + " |", "|---|---|" + "---|" * len(checked)]
    for case, _, checks, _ in summary:
        for c in checks:
            cells = [c.get(k, "-") if isinstance(c.get(k, "-"), str) else f"{c[k]:.2e}" for k in checked]
            L.append(f"| {case.name} | {c['v']:.1f} | " + " | ".join(cells) + " |")
    L += ["", "## The paper's conclusions", ""]
    L += _test_conclusions(summary)
    return "\n".join(L) + "\n"


def _test_conclusions(summary) -> list[str]:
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
