"""Each method's own error estimate against its true error on every shipped run: at least the
true error (it does not flatter) and within 10 times it (it is informative). The truth is the
global modes with three times their default modes."""
import numpy as np
import pytest

import cases
from analytic import global_modes
from compare import methods
from compare.metrics import resample

RUNS = [(name, i) for name in cases.bundled_names() for i, _ in enumerate(cases.load(name).runs)]
ESTIMATING = ("global-modes", "half-beams", "fem", "homogeneous")
CHECKS = [(name, i, m) for name, i in RUNS for m in ESTIMATING
          if methods.get(m).applicable(cases.load(name), cases.load(name).runs[i].v) is None]


@pytest.fixture(scope="module")
def truths():
    out = {}
    for name, i in RUNS:
        case = cases.load(name)
        run = case.runs[i]
        modes = 3 * global_modes.default_modes(case, run.v)
        out[name, i] = methods.run(case, "global-modes", run, {"modes": modes})
    return out


@pytest.mark.parametrize("name,i,method", CHECKS)
def test_own_estimate_bounds_the_true_error_within_a_factor_10(name, i, method, truths):
    case = cases.load(name)
    run = case.runs[i]
    truth = truths[name, i]
    r = methods.run(case, method, run)
    error = np.abs(resample(r, truth.x) - truth.w).max() / np.abs(truth.w).max()
    assert error <= r.convergence <= 10 * error, (error, r.convergence)
