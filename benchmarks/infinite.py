"""Infinite beam with a jump (issue 10): 5 load positions x 2000 points, case study 1,
and the finite beam's distance from it near the junction (undamped and damped)."""
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

import cases  # noqa: E402
from analytic import global_modes, infinite  # noqa: E402


def main():
    case = cases.load("case_study_1")
    run = cases.Run(188.65, (-1.0, 7.0, 60.0, 90.0, 150.0))
    t0 = time.perf_counter()
    infinite.solve(case, run, {"points": 2000})
    print(f"case study 1, 5 positions x 2000 points: {time.perf_counter() - t0:.2f} s   (target < 5 s)")
    for c in (0.0, 3e3, 3e4):
        damped = cases.from_dict({"beam": {"E": 210e9, "I": 6110e-8, "mu": 119.87},
                                  "foundation": [{"length": 400.0, "k": 427e3}, {"length": 400.0, "k": 854e3}],
                                  "supports": {"left": "pinned", "right": "pinned"},
                                  "load": {"P": 166.8e3, "v": 188.65}, "damping": {"c": c}})
        r = cases.Run(188.65, (-1.0, 7.0, 60.0, 90.0))
        a = infinite.solve(damped, r, {"points": 4001})
        b = global_modes.solve(damped, r, {"points": 4001})
        near = np.abs(a.x) <= 100
        d = np.abs(a.w - b.w)[:, near].max(axis=1) / np.abs(b.w).max()
        print(f"c = {c:g} N s/m^2: 800 m finite beam vs infinite within 100 m of the junction: "
              + ", ".join(f"{p:g} m: {e:.1e}" for p, e in zip(r.positions, d)))


if __name__ == "__main__":
    main()
