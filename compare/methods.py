"""The registry of methods: one place, one entry per method.

Every method is ``solve(case, run, numerics) -> RunResult``. Numerics come from
the case file's ``[numerics.<method>]`` table, overridden by the caller.
"""
from __future__ import annotations

import math

from cases import Case, CaseError, Run, RunResult

from analytic import global_modes, half_beams, homogeneous, infinite, steady_state
from fem import solve as fem_solve

REGISTRY = {
    homogeneous.METHOD: homogeneous.solve,
    global_modes.METHOD: global_modes.solve,
    half_beams.METHOD: half_beams.solve,
    fem_solve.METHOD: fem_solve.solve,
    steady_state.METHOD: steady_state.solve,
    infinite.METHOD: infinite.solve,
}


def names() -> list[str]:
    return list(REGISTRY)


def runs_for(case: Case, v: float | None = None, positions=None) -> list[Run]:
    """The runs a call asks for: the case's [[runs]], with --v / --positions overriding."""
    if positions is not None:
        return [Run(v=case.load.v if v is None else v, positions=tuple(positions))]
    base = list(case.runs) or [Run(v=case.load.v, positions=(0.0,))]
    if v is None:
        return base
    return [Run(v=v, positions=r.positions) for r in base]


def solve(case: Case, method: str, run: Run, overrides: dict | None = None) -> RunResult:
    try:
        fn = REGISTRY[method]
    except KeyError:
        raise CaseError(f"method: unknown method {method!r} (available: {', '.join(REGISTRY)})") from None
    numerics = dict(case.numerics.get(method, {}))
    numerics.update({k: v for k, v in (overrides or {}).items() if v is not None})
    if not math.isfinite(run.v):
        raise CaseError(f"v: must be finite, got {run.v!r}")
    if run.v < 0 or (run.v == 0 and method != steady_state.METHOD):
        raise CaseError(f"v: must be positive for {method} (v = 0, a static solution, only "
                        f"for {steady_state.METHOD}), got {run.v!r}")
    for p in run.positions:
        lo, hi = case.from_left(0.0), case.from_left(case.length)
        if not (lo - 1e-9 * case.length <= p <= hi + 1e-9 * case.length):
            raise CaseError(f"positions: {p} m lies outside the beam [{lo}, {hi}] m "
                            "(positions are relative to the first stiffness change)")
    return fn(case, run, numerics)
