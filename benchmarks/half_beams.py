"""Joined half-beams (issue 4): case study 1, 350 modes per half, 10^4 time steps.

Prints the integration time (junction stepping plus the load's step-by-step closed forms),
the whole solve with the default numerics, and the error against global modes at 200 modes
per half with and without the static correction, and the mode count needed for 1 %.
"""
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

import cases  # noqa: E402
from analytic import global_modes, half_beams  # noqa: E402


def main():
    case = cases.load("case_study_1")
    run = case.runs[0]
    times = np.array([case.time_at(p, run.v) for p in run.positions])
    halves = [half_beams.build_half(case, side, 350) for side in ("left", "right")]
    dt = times.max() / 1e4
    t0 = time.perf_counter()
    joint = half_beams.integrate(case, halves, run.v, dt, times)
    t1 = time.perf_counter()
    print(f"case study 1, 350 modes per half, {joint.steps} steps (dt = {dt:.3e} s): "
          f"{t1 - t0:.2f} s   (target < 3 s)")
    t0 = time.perf_counter()
    res = half_beams.solve(case, run, {"points": 2001})
    print(f"default numerics {res.numerics}: {time.perf_counter() - t0:.2f} s")
    ref = global_modes.solve(case, run, {"points": 2001})
    peak = np.abs(ref.w).max()
    for static in (True, False):
        r = half_beams.solve(case, run, {"points": 2001, "modes": 200, "static_correction": static})
        print(f"200 modes per half, static correction {static}: max error {np.abs(r.w - ref.w).max() / peak:.2e} of the peak")
    for n in (25, 50, 75, 100, 150, 200, 300):
        for static in (True, False):
            r = half_beams.solve(case, run, {"points": 2001, "modes": n, "static_correction": static})
            e = np.abs(r.w - ref.w).max() / peak
            print(f"  modes per half {n:4d}, static {static!s:5}: {e:.2e}")


if __name__ == "__main__":
    main()
