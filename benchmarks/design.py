"""Transition design (issue 18): the design study's run time and the staircase's convergence.

Prints:

* the study of 5 lengths (0, 5, 10, 20, 30 m) x 3 shapes (linear, cosine, steps3) x 100
  speeds (40 .. 600 m/s, through both critical velocities) on the shipped bridge approach
  (case study 2's transition), with 2 workers: its wall time (target: under 5 minutes);
* the global modes on the 20 m linear wedge at 300 and 500 km/h, the staircase at 4 .. 64
  sub-segments, plain and extrapolated, against 128 extrapolated: the error and its rate;
* the FE's agreement with the global modes on the wedge at its default and at a third of its step.

``--quick`` skips the 100-speed study.
"""
import json
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # run from a checkout

import numpy as np  # noqa: E402

import cases  # noqa: E402
from compare import design, methods  # noqa: E402

CASE = "design_bridge_approach"
RUN_POSITIONS = (-1.0, 5.0, 10.0, 20.0, 30.0)


def study():
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        design.main(CASE, speeds=np.linspace(40.0, 600.0, 100).tolist(), out=out, workers=2)
        print(f"design study 5 lengths x 3 shapes x 100 speeds, 2 workers: {time.perf_counter() - t0:.1f} s "
              "(target 300 s)")
        found = json.loads((Path(out) / CASE / "findings.json").read_text())
        for shape in design.DEFAULT_SHAPES:  # where longer zones did worse, per shape
            bad = [c for c in found["counterexamples"] if c["shape"] == shape]
            speeds = sorted({c["v"] for c in bad})
            print(f"  {shape}: {len(bad)} counterexamples" +
                  (f", at {len(speeds)} speeds from {speeds[0]:.1f} to {speeds[-1]:.1f} m/s" if bad else ""))


def staircase_convergence():
    case = cases.load(CASE)
    for v in (83.333, 138.889):
        run = cases.Run(v, RUN_POSITIONS)
        ref = methods.run(case, "global-modes", run, {"staircase": 128})
        peak = np.abs(ref.w).max()
        for steps in (4, 8, 16, 32, 64):
            t0 = time.perf_counter()
            plain = methods.run(case, "global-modes", run, {"staircase": steps, "richardson": False})
            rich = methods.run(case, "global-modes", run, {"staircase": steps})
            print(f"v = {v:g} m/s, staircase {steps:3d}: plain {np.abs(plain.w - ref.w).max() / peak:.2e}, "
                  f"extrapolated {np.abs(rich.w - ref.w).max() / peak:.2e} "
                  f"(own estimate {rich.convergence:.2e}), {time.perf_counter() - t0:.1f} s")
        default = methods.run(case, "global-modes", run)
        print(f"  default staircase {default.numerics['staircase']}: {np.abs(default.w - ref.w).max() / peak:.2e} "
              f"of the peak, run {default.runtime_s:.1f} s")
        for dt in (None, 1.2e-5):
            fe = methods.run(case, "fem", run, {"estimate": False} | ({"dt": dt} if dt else {}))
            fw = np.array([np.interp(ref.x, fe.x, w) for w in fe.w])
            print(f"  fem (dt {fe.numerics['dt']:.3g} s): {np.abs(fw - ref.w).max() / peak:.2e} of the peak, "
                  f"run {fe.runtime_s:.1f} s")


if __name__ == "__main__":
    staircase_convergence()
    if "--quick" not in sys.argv:
        study()
