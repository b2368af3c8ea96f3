"""Why the FE's Gauss-Legendre march converges at about second order at a fixed mesh, not 2 s
(issue 16): the mesh's modes that the step does not resolve.

Case study 2's oscillator stands at the junction of its track shortened to 30 m + 30 m, on the
FE's default mesh for it. The march runs 0.1 s at the default step and at its halves (nested
grids), and each run's contact force at the coarsest grid's step ends, over 0.01 to 0.1 s, is
compared with the next run's. Two starts:

- ``released``: the weight on the undeflected rail, as every run starts;
- ``equilibrium``: the beam deflected statically under the weight, the vehicle at rest on it,
  only its body lifted by 1 mm (:func:`fem.vehicle_collocation.march`'s ``initial``).

Prints each halving's largest difference, as a fraction of the force's range, the ratio of
successive differences and the order it implies. Measured on 2026-12-21 (h = 0.058 m):
3 stages from dt = 1.0e-4 s, released 2.6 to 2.8 per halving (order 1.4 to 1.5; 8.1e-3 of the
range at the default step), in equilibrium 8.1 to 10.5 (order 3.0 to 3.4; 2.1e-5); 2 stages
from 3.35e-5 s, released 2.1 to 3.0, in equilibrium 7.9 to 8.8 (order 3.0 to 3.1). 32 s and
52 s.

With ``moving``, a vehicle at 50 m/s on the same track too, compared over -7.5 to 10 m from the
junction: entering at the pinned end (where its weight meets no deflection), and starting at
-10 m in static equilibrium. On 2026-12-21 (h = 0.058 m) both converged at about second order
(ratios 3.98, 3.70 and 2.78, 3.95; 5.1e-3 and 4.0e-3 of the range at the default step), so the
start does not limit a moving vehicle; the contact
crossing the elements, whose curvature jumps at every node, is the likely cause, untested.

``python benchmarks/collocation_order.py [STAGES] [moving]`` (default 3 stages, standing only).
"""
import sys
import tomllib
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

import cases  # noqa: E402
from fem import solve as fem_solve, vehicle_collocation  # noqa: E402

DURATION = 0.1  # s, standing
WINDOW = 0.01  # s: the standing comparison starts here
HALVINGS = 4
LIFT = 1e-3  # m, the body lifted above its equilibrium (w is positive downward)
SPEED = 50.0  # m/s, moving
MOVING_FROM, MOVING_TO = -7.5, 10.0  # m from the junction: the moving comparison's stretch


def track(start: float):
    """Case study 2's vehicle and track, cut to 30 m + 30 m, the vehicle starting at ``start`` (m
    from the junction)."""
    root = Path(__file__).resolve().parents[1] / "cases"
    data = tomllib.loads((root / "vehicle_case_study_2.toml").read_text())
    for segment in data["foundation"]:
        segment["length"] = 30.0
    data["load"]["start"] = start
    data["vehicle"]["duration"] = DURATION  # a standing run's (v = 0)
    data.pop("runs", None)
    return cases.from_dict(data)


def equilibrium(setup, case, lift: float):
    """The vehicle in static equilibrium on the deflected rail, its body lifted by ``lift``."""
    u, vel, state = vehicle_collocation.standing_equilibrium(setup.system, setup.mesh, case)
    state[0, 0] -= lift  # the body, the first coordinate
    return u, vel, state


def halvings(case, v: float, stages: int, start: str, t_end: float, count: int, lift: float = 0.0):
    """The contact force at the default step's ends over [0, t_end], run at that step and at its
    halves (nested grids): the set-up, the grid and one array per run."""
    setup = fem_solve.setup(case, v, {"estimate": False, "stages": stages})
    steps = int(np.ceil(t_end / setup.dt))
    initial = equilibrium(setup, case, lift) if start == "equilibrium" else None
    out = []
    for k in range(count + 1):
        history = vehicle_collocation.march(setup.system, setup.system.element, setup.mesh, case, v,
                                            t_end / (steps * 2**k), t_end, [], stages, initial)
        out.append(history.force[::2**k, 0])
    return setup, np.linspace(0.0, t_end, steps + 1), out


def report(label: str, setup, runs) -> None:
    force_range = np.ptp(runs[-1])
    differences = [np.abs(a - b).max() for a, b in zip(runs, runs[1:])]
    print(f"{label}, h = {setup.mesh.h.max():.3f} m, default dt {setup.dt:.3g} s, force range {force_range:.1f} N:")
    for k, difference in enumerate(differences):
        line = f"  dt / {2**k}: {difference / force_range:.2e} of the range"
        if k:
            ratio = differences[k - 1] / difference
            line += f", ratio {ratio:.2f} (order {np.log2(ratio):.2f})"
        print(line)


def main():
    args = sys.argv[1:]
    stages = int(next((a for a in args if a.isdigit()), 3))
    case = track(0.0)
    for start in ("released", "equilibrium"):
        setup, t, runs = halvings(case, 0.0, stages, start, DURATION, HALVINGS, LIFT)
        report(f"standing, {start}, {stages} stages", setup, [f[t >= WINDOW] for f in runs])
    if "moving" in args:
        for start, where in (("released", -30.0), ("equilibrium", -10.0)):
            moving = track(where)
            setup, t, runs = halvings(moving, SPEED, stages, start, (MOVING_TO - where) / SPEED, HALVINGS - 1)
            x = where + SPEED * t
            label = "entering at the pinned end" if start == "released" else f"from {where:g} m in equilibrium"
            report(f"moving at {SPEED:g} m/s, {label}, {stages} stages", setup, [f[x >= MOVING_FROM] for f in runs])


if __name__ == "__main__":
    main()
