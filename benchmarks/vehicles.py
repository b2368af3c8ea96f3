"""Vehicles (issue 16): case study 2 with its oscillator at 300 km/h, the whole passage.

Prints each method's run time at its defaults (modes and steps, or mesh and step, included),
its steps, and the contact force's extremes more than 20 m from the ends; then the difference
between the two methods' contact forces there, as a fraction of its range. Targets: each method
under 5 s on this machine. ``python benchmarks/vehicles.py [METHOD...]`` (default both; the FE
at its default mesh and step takes about half an hour).
"""
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

import cases  # noqa: E402
from compare import methods, vehicles  # noqa: E402

SPEED = 83.33  # 300 km/h


def main():
    case = cases.load("vehicle_case_study_2")
    run = cases.Run(v=SPEED, positions=(-40.0, 8.0))  # two snapshots: the trace is the point
    traces = {}
    for name in sys.argv[1:] or ("global-modes", "fem"):
        t0 = time.perf_counter()
        result = methods.get(name).solve(case, run)
        elapsed = time.perf_counter() - t0
        ends = (case.from_left(0.0), case.from_left(case.length))
        summary = vehicles.summary(result.vehicle, case.load.vehicle.weight, ends)
        sizes = ", ".join(f"{key} {result.numerics[key]}" for key in ("steps", "modes", "dofs", "element_size")
                          if key in result.numerics)
        print(f"{name}: {elapsed:.1f} s (dt {result.numerics['dt']:.3g} s, {sizes}); {vehicles.describe(summary)}")
        traces[name] = result.vehicle
    if len(traces) == 2:
        (a, ta), (b, tb) = traces.items()
        diff = vehicles.force_difference(ta, tb, ends)
        print(f"{a} vs {b}: contact force within {diff:.2e} of its range (> 20 m from the ends)")
    print("targets: each method under 5 s")


if __name__ == "__main__":
    main()
