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
52 s. ``python benchmarks/collocation_order.py [STAGES]`` (default 3).
"""
import sys
import tomllib
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

import cases  # noqa: E402
from fem import solve as fem_solve, vehicle_collocation  # noqa: E402

DURATION = 0.1  # s
WINDOW = 0.01  # s: the comparison starts here
HALVINGS = 4
LIFT = 1e-3  # m, the body lifted above its equilibrium (w is positive downward)


def standing_case():
    root = Path(__file__).resolve().parents[1] / "cases"
    data = tomllib.loads((root / "vehicle_case_study_2.toml").read_text())
    for segment in data["foundation"]:
        segment["length"] = 30.0
    data["load"]["start"] = 0.0  # at the junction; the runs stand still (v = 0)
    data["vehicle"]["duration"] = DURATION
    data.pop("runs", None)
    return cases.from_dict(data)


def equilibrium(setup, case):
    """The standing vehicle in static equilibrium on the deflected rail, its body lifted by LIFT."""
    u, vel, state = vehicle_collocation.standing_equilibrium(setup.system, setup.mesh, case)
    state[0, 0] -= LIFT  # the body, the first coordinate
    return u, vel, state


def forces(case, stages: int, start: str):
    setup = fem_solve.setup(case, 0.0, {"estimate": False, "stages": stages})
    steps = int(np.ceil(DURATION / setup.dt))
    initial = equilibrium(setup, case) if start == "equilibrium" else None
    out = []
    for k in range(HALVINGS + 1):
        history = vehicle_collocation.march(setup.system, setup.system.element, setup.mesh, case, 0.0,
                                            DURATION / (steps * 2**k), DURATION, [], stages, initial)
        out.append(history.force[::2**k, 0])
    t = np.linspace(0.0, DURATION, steps + 1)
    return setup, [f[t >= WINDOW] for f in out]


def main():
    stages = int(sys.argv[1]) if len(sys.argv) > 1 else 3
    case = standing_case()
    for start in ("released", "equilibrium"):
        setup, runs = forces(case, stages, start)
        force_range = np.ptp(runs[-1])
        differences = [np.abs(a - b).max() for a, b in zip(runs, runs[1:])]
        print(f"{start}, {stages} stages, h = {setup.mesh.h.max():.3f} m, default dt {setup.dt:.3g} s, "
              f"force range {force_range:.1f} N:")
        for k, difference in enumerate(differences):
            line = f"  dt / {2**k}: {difference / force_range:.2e} of the range"
            if k:
                ratio = differences[k - 1] / difference
                line += f", ratio {ratio:.2f} (order {np.log2(ratio):.2f})"
            print(line)


if __name__ == "__main__":
    main()
