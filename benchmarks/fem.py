"""FE model (issue 5): time per step on case study 1 at h = 0.25 m, dt = h / v.

Prints seconds per step, nanoseconds per DOF per step and the whole run time
(assembly, factorisation, ~3400 Newmark steps), plus the same at the default dt.
"""
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

import cases  # noqa: E402
from fem import solve as fem_solve  # noqa: E402
from fem.newmark import integrate  # noqa: E402


def main():
    case = cases.load("case_study_1")
    v = case.load.v
    h = 0.25
    for label, dt in (("dt = h / v", h / v), ("default dt", None)):
        t0 = time.perf_counter()
        s = fem_solve.setup(case, v, {"element_size": h, "dt": dt})
        h_used, dt_used, sysm = s.h, s.dt, s.system
        load = s.moving_load(case, v)
        t1 = time.perf_counter()
        hist = integrate(sysm, load, dt_used, case.length / v, [0.5 * case.length / v])
        t2 = time.perf_counter()
        per_step = (t2 - t1) / hist.steps
        print(f"case study 1, h = {h_used} m, {label} = {dt_used:.3e} s: {sysm.free.size} DOFs, "
              f"{hist.steps} steps")
        print(f"  {per_step * 1e6:.1f} us per step, {per_step / sysm.free.size * 1e9:.1f} ns per DOF per step, "
              f"whole run {t2 - t0:.2f} s (set-up {t1 - t0:.2f} s)")
    print("targets: whole run (dt = h/v) under 3 s, under 50 ns per DOF per step")


if __name__ == "__main__":
    main()
