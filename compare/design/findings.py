"""What a design study concludes: the zone length each shape needs, and whether longer helps.

``needed_length``: the shortest studied length from which every longer one keeps the
amplification within 1 + target, interpolated linearly between it and the next shorter
length (None when even the longest misses). ``counterexamples``: every pair of consecutive
lengths where a longer zone of the same shape raises the amplification by more than
MONOTONE_TOLERANCE (twice the study's own accuracy): the monotone expectation is measured.

>>> curve = [(0.0, 1.30), (10.0, 1.12), (20.0, 1.04), (30.0, 1.03)]
>>> needed_length(curve, 0.10)
12.5
>>> counterexamples([(0.0, 1.30), (10.0, 1.02), (20.0, 1.05)])
[(10.0, 20.0, 1.02, 1.05)]
"""
from __future__ import annotations

MONOTONE_TOLERANCE = 2e-3  # an increase smaller than twice the staircase's ~1e-3 is not resolved
QUANTITIES = ("down", "up")


def needed_length(curve, target: float) -> float | None:
    """curve: (length, amplification) ascending in length."""
    limit = 1.0 + target
    if not curve or curve[-1][1] > limit:
        return None
    i = len(curve) - 1
    while i > 0 and curve[i - 1][1] <= limit:
        i -= 1
    if i == 0:
        return curve[0][0]
    (l0, a0), (l1, a1) = curve[i - 1], curve[i]
    return l0 + (a0 - limit) / (a0 - a1) * (l1 - l0)


def counterexamples(curve) -> list[tuple]:
    """Consecutive (shorter, longer, its amplification, the longer one's) where longer is worse."""
    return [(l0, l1, a0, a1) for (l0, a0), (l1, a1) in zip(curve, curve[1:]) if a1 > a0 + MONOTONE_TOLERANCE]


def curves(results: list[dict], shape: str, v: float, quantity: str) -> list[tuple[float, float]]:
    """(length, amplification) of one shape at one speed; the sudden jump is every shape's length 0."""
    out = []
    for res in results:
        if res["shape"] in (shape, "sudden"):
            row = next(r for r in res["rows"] if r["v"] == v)
            out.append((res["length"], row[f"amplification_{quantity}"]))
    return sorted(out)


def findings(results: list[dict], shapes: list[str], speeds: list[float], target: float) -> dict:
    out = {"target": target, "needed_length": {}, "counterexamples": [], "amplification": {}}
    for shape in shapes:
        for v in speeds:
            for q in QUANTITIES:
                curve = curves(results, shape, v, q)
                key = f"{shape}@{v:g}:{q}"
                out["needed_length"][key] = needed_length(curve, target)
                out["amplification"][key] = curve
                out["counterexamples"] += [{"shape": shape, "v": v, "quantity": q, "shorter": a, "longer": b,
                                            "amplification_shorter": x, "amplification_longer": y}
                                           for a, b, x, y in counterexamples(curve)]
    return out


def conclusions(case, found: dict, shapes, speeds) -> list[str]:
    """The design report's markdown: per shape and speed, the zone length that keeps the
    amplification within the target."""
    target = found["target"]
    L = [f"## {case.name}: design", "", case.title, "",
         f"Zone length that keeps the amplification over the local steady state "
         f"within {100 * target:g} % (interpolated between the studied lengths; '-' beyond the longest):", "",
         "| shape | v (m/s) | v (km/h) | downward: length (m) | upward: length (m) |", "|---|---|---|---|---|"]
    for shape in shapes:
        for v in speeds:
            cells = []
            for q in QUANTITIES:
                need = found["needed_length"][f"{shape}@{v:g}:{q}"]
                cells.append("-" if need is None else f"{need:.1f}")
            L.append(f"| {shape} | {v:.1f} | {3.6 * v:.0f} | {cells[0]} | {cells[1]} |")
    bad = found["counterexamples"]
    L += ["", f"Longer zones that raise the amplification (by more than {MONOTONE_TOLERANCE:g}): "
          + (f"{len(bad)}." if bad else "none.")]
    for c in bad[:20]:
        L.append(f"- {c['shape']} at {c['v']:.1f} m/s ({c['quantity']}): {c['shorter']:g} m -> {c['longer']:g} m "
                 f"raises {c['amplification_shorter']:.4f} to {c['amplification_longer']:.4f}")
    return L
