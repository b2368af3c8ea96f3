"""Trains (issue 14): HSLM-A1 envelopes by global modes, their cost against one axle, their
sampling error, and the HSLM-A1..A10 sweep.

Prints, on case study 2's transition at 300 and 500 km/h with the envelope on a 0.1 m grid:
the single-axle and the 50-axle run times (best of three, modes included), their ratio, the
phases the offsets fall on, and the envelope's sampling error against 64 samples a free-wave
period. With ``--sweep`` also times the bundled HSLM sweep (100 speeds x 10 trains, 2 workers).
"""
import dataclasses
import sys
import tempfile
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

import numpy as np  # noqa: E402

import cases  # noqa: E402
from analytic import envelope, global_modes  # noqa: E402
from compare import methods  # noqa: E402
from timing import best_of  # noqa: E402  (benchmarks/timing.py)

GRID = {"points": 2001}  # 0.1 m on case study 2's 200 m


def main():
    case = cases.load("case_study_2")
    a1 = dataclasses.replace(case, load=dataclasses.replace(case.load, P=None, axles=cases.train.train("HSLM-A1"),
                                                           train="HSLM-A1"))
    gm = methods.get("global-modes")
    for v in (83.333, 138.889):
        t1, e1 = best_of(lambda: gm.envelope(case, v, GRID))
        t50, e50 = best_of(lambda: gm.envelope(a1, v, GRID))
        with warnings.catch_warnings():  # the rates warn that they carry no own estimate
            warnings.simplefilter("ignore", cases.ResolutionWarning)
            t_rates, _ = best_of(lambda: gm.envelope(a1, v, {**GRID, "rates": True}), repeat=1)
        step = e50.numerics["travel_step"]
        phases = len(envelope.phases([a.offset for a in a1.load.axles], v, 0.0, step / v))
        print(f"v = {v:g} m/s: one axle {t1:.2f} s, HSLM-A1 (50 axles) {t50:.2f} s, ratio {t50 / t1:.2f}; "
              f"travel step {step:.4g} m, {phases} phases; A1 max down {1e3 * e50.peak('down')['value']:.3f} mm; "
              f"with velocity and acceleration {t_rates:.2f} s")
        # the sampling error: the same envelope at 64 samples a period (the default is 24)
        ms = global_modes.damped_modes(a1, global_modes.default_modes(a1, v)).modes
        x = np.linspace(0.0, a1.length, GRID["points"])
        t_last = (a1.length + cases.train.length(a1.load.axles)) / v
        fine = envelope.envelope(ms, a1, v, x, 0.0, t_last, per_period=64)
        peak = fine[0].max()
        err = max(np.abs(e50.down - fine[0]).max(), np.abs(e50.up - fine[1]).max()) / peak
        print(f"  sampling error against 64 a period: {err:.2e} of the peak")
    print("targets: HSLM-A1 envelope under 2 s, under 3 x one axle")
    if "--sweep" in sys.argv:
        from compare import sweep
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            sweep.run_sweep("sweep_hslm_case_study_2", Path(out), workers=2)
            print(f"HSLM-A1..A10 sweep, 100 speeds, 2 workers: {time.perf_counter() - t0:.1f} s "
                  "(target under 300 s)")


if __name__ == "__main__":
    main()
