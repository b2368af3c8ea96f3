"""Vehicles (issue 16): case study 2 with its oscillator at 300 km/h, the whole passage.

Prints each method's run time at its defaults (modes and steps, or mesh and step, included),
its user and system time, its steps, and the contact force's extremes more than 20 m from the
ends; then the difference between the two methods' contact forces there, as a fraction of its
range, and the FE march's floor: its banded stage solves alone. Targets (issue 30): the global
modes under 5 s, the FE at most 40 s at its defaults. ``python benchmarks/vehicles.py [METHOD...]`` (default both).

The FE marches this vehicle (on contact springs) by its Gauss-Legendre collocation
(:mod:`fem.vehicle_collocation`, 23 879 steps); its Newmark march (``integrator = "newmark"``)
takes 1 750 217 steps and took 1725 s. It also runs without its own estimate, as the bundled
case's report does.

The global modes also run at the settings the issue's 1 % would allow: the constant force's
modes (half the vehicle default) and twice the default step, timed and compared with the
default run. The default run is the reference there: against a run with twice its modes and
half its step (2032 modes, dt = 8.4e-6 s; 62 s) it was 2.9e-4 of the force's range off on
2026-12-15, the fast settings 3.1e-3.
"""
import resource
import sys
import time
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

import numpy as np  # noqa: E402

import cases  # noqa: E402
from analytic import vehicle_modes  # noqa: E402
from compare import methods, vehicles  # noqa: E402

SPEED = 83.33  # 300 km/h


def main():
    case = cases.load("vehicle_case_study_2")
    run = cases.Run(v=SPEED, positions=(-40.0, 8.0))  # two snapshots: the trace is the point
    traces = {}
    for name in sys.argv[1:] or ("global-modes", "fem"):
        t0, used = time.perf_counter(), resource.getrusage(resource.RUSAGE_SELF)
        result = methods.get(name).solve(case, run)
        elapsed, cpu = time.perf_counter() - t0, cpu_since(used)
        ends = (case.from_left(0.0), case.from_left(case.length))
        summary = vehicles.summary(result.vehicle, case.load.vehicle.weight, ends)
        sizes = ", ".join(f"{key} {result.numerics[key]}" for key in ("steps", "modes", "dofs", "element_size")
                          if key in result.numerics)
        print(f"{name}: {elapsed:.1f} s ({cpu}; dt {result.numerics['dt']:.3g} s, {sizes}); "
              f"{vehicles.describe(summary)}")
        traces[name] = result.vehicle
        if name == "global-modes":
            fast_settings(case, run, result, ends)
        if name == "fem":
            without_estimate(case, run, result, ends)
    if len(traces) == 2:
        (a, ta), (b, tb) = traces.items()
        diff = vehicles.force_difference(ta, tb, ends)
        print(f"{a} vs {b}: contact force within {diff:.2e} of its range (> 20 m from the ends)")
    print("targets: global modes under 5 s, fem at most 40 s with its floor reported")


def cpu_since(used) -> str:
    """The process's user and system time since ``used`` (getrusage): system time beyond a second
    or so is page faults of fresh large arrays (the global modes' geometry made them 6 to 8 s
    of it before its arrays were reused)."""
    now = resource.getrusage(resource.RUSAGE_SELF)
    return f"user {now.ru_utime - used.ru_utime:.1f} s, system {now.ru_stime - used.ru_stime:.1f} s"


def fast_settings(case, run, default, ends):
    """The global modes at the constant force's modes and twice the default step, against the
    default run (ten times as accurate: the module's docstring)."""
    modes = default.numerics["modes"] // vehicle_modes.VEHICLE_MODE_FACTOR
    dt = 2.0 * default.numerics["dt"]
    t0 = time.perf_counter()
    with warnings.catch_warnings():  # fewer modes than the vehicle default warn: meant here
        warnings.simplefilter("ignore")
        fast = methods.solve(case, "global-modes", v=run.v, positions=run.positions, modes=modes, dt=dt)
    elapsed = time.perf_counter() - t0
    diff = vehicles.force_difference(fast.vehicle, default.vehicle, ends)
    print(f"global-modes at {modes} modes and dt {dt:.3g} s: {elapsed:.1f} s, contact force within {diff:.2e} "
          "of its range of the default run (> 20 m from the ends)")


def without_estimate(case, run, default, ends):
    """The FE's march alone: its default run less the own estimate (the same run at 2 dt, and at
    2 dt on meshes of 2 h and 4 h), as the bundled case and its report run it."""
    t0 = time.perf_counter()
    alone = methods.solve(case, "fem", v=run.v, positions=run.positions, estimate=False)
    elapsed = time.perf_counter() - t0
    diff = vehicles.force_difference(default.vehicle, alone.vehicle, ends)
    print(f"fem without its own estimate ({alone.numerics['integrator']}): {elapsed:.1f} s, contact force "
          f"{diff:.1e} of its range from the default run's")
    floor, per_step = banded_solves(case, run.v, alone.numerics["steps"])
    print(f"  of which its stage systems' banded solves (the march's floor): {floor:.1f} s "
          f"({1e6 * per_step:.0f} us a step, {alone.numerics['steps']} steps)")


# Steps whose stage solves are timed (the march's own matrices and right-hand sides of its size).
TIMED_STEPS = 2000


def banded_solves(case, v, steps):
    """(s, s a step) of the default FE march's banded solves alone: one per kept eigenvalue of
    its Gauss-Legendre tableau a step (fem.collocation.StageMatrices.solve), timed over
    TIMED_STEPS steps and scaled to ``steps``."""
    from fem import solve as fem_solve
    from fem.collocation import GaussLegendre, StageMatrices
    from fem.vehicle import BAND
    s = fem_solve.setup(case, v, {})
    sysm = s.system
    matrices = StageMatrices(GaussLegendre.of(s.stages), sysm.M, sysm.C, sysm.K, s.dt, BAND)
    rhs = [np.random.default_rng(0).standard_normal(sysm.K.shape[0]) * (1.0 + 0.5j if mu.imag else 1.0)
           for mu in matrices.mu]
    t0 = time.perf_counter()
    for _ in range(TIMED_STEPS):
        for k, b in enumerate(rhs):
            matrices.solve(k, b)
    per_step = (time.perf_counter() - t0) / TIMED_STEPS
    return per_step * steps, per_step


if __name__ == "__main__":
    main()
