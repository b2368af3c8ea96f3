"""The FE under a train (issue 30): Newmark against Gauss-Legendre collocation on HSLM-A1
over case study 2 at 300 km/h (``train_case_study_2``), all computed here.

For each integrator and mesh prints a run's time and its snapshots' error against the global
modes (on the FE's nodes), and its passage envelope's time and difference from the global
modes' envelope (interpolated onto the FE's nodes), fractions of the peak. The rows: Newmark at
1.2e-5 s on the default mesh (the case's settings before), collocation on the default mesh,
and collocation on half of it (the case's settings since).
"""
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

import cases  # noqa: E402
from compare import methods  # noqa: E402
from compare.metrics import resample  # noqa: E402
from fem import solve as fem_solve  # noqa: E402

SPEED = 83.333  # 300 km/h


def main():
    case = cases.load("train_case_study_2")
    run = next(r for r in case.runs if r.v == SPEED)
    ref = methods.run(case, "global-modes", run)
    envelope = methods.get("global-modes").envelope(case, SPEED, methods.options_for(case, "global-modes"))
    h = fem_solve.default_element_size(case)
    rows = [("newmark, dt 1.2e-5 s", {"integrator": "newmark", "dt": 1.2e-5, "element_size": h}),
            ("gauss-legendre (2 stages), its default dt", {"integrator": "gauss-legendre", "stages": 2,
                                                           "element_size": h}),
            ("gauss-legendre (2 stages), its default dt, h / 2", {"integrator": "gauss-legendre", "stages": 2,
                                                                  "element_size": h / 2})]
    peak = np.abs(ref.w).max()
    top = max(envelope.down.max(), envelope.up.max())
    for label, options in rows:
        t0 = time.perf_counter()
        r = methods.get("fem").solve(case, run, {**options, "estimate": False})
        t_run = time.perf_counter() - t0
        error = np.abs(resample(r, ref.x) - ref.w).max() / peak
        t0 = time.perf_counter()
        e = methods.get("fem").envelope(case, SPEED, options)
        t_env = time.perf_counter() - t0
        down, up = np.interp(e.x, envelope.x, envelope.down), np.interp(e.x, envelope.x, envelope.up)
        off = max(np.abs(down - e.down).max(), np.abs(up - e.up).max()) / top
        print(f"{label}: h {r.numerics['element_size']:.4g} m, dt {r.numerics['dt']:.3g} s, {r.numerics['steps']} "
              f"steps; run {t_run:.1f} s, snapshots {error:.2e} off the global modes; envelope {t_env:.1f} s, "
              f"{off:.2e} off theirs")


if __name__ == "__main__":
    main()
