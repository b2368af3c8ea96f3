"""Each method's own error estimate against its true error on every shipped run: at least the
true error (it does not flatter) and within 10 times it (it is informative). The truth is the
global modes with three times their default modes (on a graded case: twice their staircase)."""
import functools

import numpy as np
import pytest

import cases
from analytic import global_modes, staircase
from compare import methods
from compare.metrics import resample

# every shipped run; of a graded case or a Rayleigh or Timoshenko beam its first (their truths,
# on twice the staircase or with 3 x the modes of the slower theory path, cost ~30 s each)
# (a vehicle case's estimates are checked in test_vehicles, on a short track: the truths here,
# three times the modes over a whole passage, would take many minutes)
RUNS = [(name, i) for name in cases.bundled_names() for i, _ in enumerate(cases.load(name).runs)
        if (i == 0 or not (cases.load(name).graded or cases.load(name).beam.theory != "euler-bernoulli"))
        and cases.load(name).load.vehicle is None]
ESTIMATING = ("global-modes", "half-beams", "fem", "homogeneous")
CHECKS = [(name, i, m) for name, i in RUNS for m in ESTIMATING
          if methods.get(m).applicable(cases.load(name), cases.load(name).runs[i].v) is None]


@functools.lru_cache(maxsize=None)
def truth(name, i):
    """One run's truth, computed once per worker (the tests of one case share an xdist group,
    tests/conftest.py, so it is computed once in all)."""
    case = cases.load(name)
    run = case.runs[i]
    modes = 3 * global_modes.default_modes(case, run.v)
    if case.graded:  # twice the staircase (extrapolated: ~1e-6 of the peak on the shipped wedges);
        # the modal part of the default's error is ~5e-7 there, so its modes suffice
        opts = {"staircase": 2 * staircase.default_steps(case, run.v)}
    else:
        opts = {"modes": modes}
    return methods.run(case, "global-modes", run, opts)




@pytest.mark.parametrize("name,i,method", CHECKS)
def test_own_estimate_bounds_the_true_error_within_a_factor_10(name, i, method):
    case = cases.load(name)
    run = case.runs[i]
    truth_run = truth(name, i)
    r = methods.run(case, method, run)
    error = np.abs(resample(r, truth_run.x) - truth_run.w).max() / np.abs(truth_run.w).max()
    assert error <= r.convergence <= 10.0 * error, (error, r.convergence)
