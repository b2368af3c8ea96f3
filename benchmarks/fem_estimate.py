"""The FE's own estimate (issue 30): its mesh ladder marched at dt against at 2 dt, on every
bundled run (a vehicle case at its first speed), both computed here.

For each run prints the time part |w - w(2 dt)|, the mesh part from meshes of 2 h and 4 h
marched at dt (the ladder before fem.solve.MESH_LADDER_STEP) and at 2 dt (since), their fitted
orders, the whole estimates, the FE's difference from the global modes (theirs interpolated
linearly onto the FE's nodes, which adds its own error on a coarse grid), and
each march's time: the estimate's cost in runs, before and after. All fractions of the peak.
``python benchmarks/fem_estimate.py [CASE...]`` (default every bundled case with runs).
"""
import sys
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

import cases  # noqa: E402
from cases import ladder  # noqa: E402
from compare import methods  # noqa: E402
from fem import solve as fem_solve  # noqa: E402


def ladder_part(s, base, two_h, four_h, peak):
    """The mesh part of the estimate from the rungs h, 2 h, 4 h (fem.solve._own_estimate's)."""
    d1, d2 = np.abs(base - two_h).max(), np.abs(two_h - four_h).max()
    order = ladder.fitted_order(d1, d2, 1.0, fem_solve.MAX_MESH_ORDER)
    return float(np.abs(ladder.error(base, two_h, order, fem_solve.MESH_SAFETY)).max() / peak), order


def one(case, run):
    opts = fem_solve.FiniteElements().check_options(methods.options_for(case, "fem"))
    s = fem_solve.setup(case, run.v, opts)
    times = np.array([case.time_at(p, run.v) for p in run.positions])
    seconds = {}

    def march(h_factor, dt_factor):
        t0 = time.perf_counter()
        on = s if h_factor == 1 else replace(s, h=h_factor * s.h,
                                             system=fem_solve.kept_system(None, case, h_factor * s.h, s.options))
        w, slopes, _ = fem_solve._snapshots(on, case, run.v, dt_factor * s.dt, times)
        seconds[(h_factor, dt_factor)] = time.perf_counter() - t0
        return w if h_factor == 1 else fem_solve._on_nodes(s, on.mesh.x, w, slopes)

    w, w_2dt = march(1, 1), march(1, 2)
    rungs = {(f, d): march(f, d) for f in (2, 4) for d in (1, 2)}
    peak = np.abs(w).max()
    time_part = np.abs(w - w_2dt).max() / peak
    before, p_before = ladder_part(s, w, rungs[(2, 1)], rungs[(4, 1)], peak)
    after, p_after = ladder_part(s, w_2dt, rungs[(2, 2)], rungs[(4, 2)], peak)
    ref = methods.run(case, "global-modes", run)
    on_nodes = np.array([np.interp(case.from_left(s.mesh.x), ref.x, row) for row in ref.w])
    error = np.abs(w - on_nodes).max() / peak
    main_run = seconds[(1, 1)]
    cost_before = (seconds[(1, 2)] + seconds[(2, 1)] + seconds[(4, 1)]) / main_run
    cost_after = (seconds[(1, 2)] + seconds[(2, 2)] + seconds[(4, 2)]) / main_run
    print(f"{case.name} v = {run.v:g}: time part {time_part:.2e}; mesh part at dt {before:.2e} (order {p_before:.2f}), "
          f"at 2 dt {after:.2e} (order {p_after:.2f}), ratio {after / before:.2f}; estimate {time_part + before:.2e} "
          f"-> {time_part + after:.2e} ({(after - before) / (time_part + before):+.1%}); error against global modes "
          f"{error:.2e}; run {main_run:.1f} s, estimate {cost_before:.2f} -> {cost_after:.2f} runs")


def main():
    names = sys.argv[1:] or [n for n in cases.bundled_names() if cases.load(n).runs]
    for name in names:
        case = cases.load(name)
        for run in case.runs[:1] if case.load.vehicle is not None else case.runs:
            if methods.get("fem").applicable(case, run.v) is None:
                one(case, run)


if __name__ == "__main__":
    main()
