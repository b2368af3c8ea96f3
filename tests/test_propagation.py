"""The exact moving-force pass over blocks of steps (analytic.propagation) against the closed
form of eq. (8) at the same instants (analytic.modal.coordinates), term by term."""
import dataclasses
import math

import numpy as np
import pytest

import cases
from analytic import global_modes, modal, propagation, staircase
from cases import Damping

# The pass and the closed form evaluate the same expressions in a different order
AGREEMENT = 1e-12


def closed_form_on_grid(modes, case, v, dt, steps, t_start=0.0):
    """P q(k dt) by eq. (8) at each instant, the force entering at t_start (rest before)."""
    t = dt * np.arange(steps + 1) - t_start
    out = np.zeros((modes.count, t.size))
    after = t >= 0.0
    out[:, after] = modal.coordinates(modes, case, v, t[after])
    return out


def relative(a, b):
    return float(np.abs(a - b).max() / np.abs(b).max())


@pytest.mark.parametrize("t_start", [0.0, 0.37e-3])
def test_the_pass_equals_the_closed_form_when_the_load_changes_segment_mid_step(t_start):
    case = cases.load("case_study_2")
    ms = global_modes.damped_modes(case, 80).modes
    v, dt = 97.0, 1.41e-3
    steps = int(case.length / v / dt) + 300  # and free vibration after the exit
    for edge in case.edges:  # the entry, the change and the exit all fall between two steps
        assert 0.1 < ((edge / v + t_start) / dt) % 1.0 < 0.9 or edge + t_start == 0.0
    grid = modal.coordinates_on_grid(ms, case, v, dt, steps, t_start=t_start)
    assert relative(grid, closed_form_on_grid(ms, case, v, dt, steps, t_start)) < AGREEMENT


def test_the_pass_stays_exact_at_the_resonance_of_an_undamped_beam_above_the_critical_speed():
    case = cases.load("homogeneous_pinned")
    case = dataclasses.replace(case, damping=Damping(kind="none"))
    ms = global_modes.damped_modes(case, 60).modes
    # mode 40 of the pinned beam is sin(40 pi x / L): the force at v = omega_40 / kappa_40 drives
    # it at its own frequency (s = i omega exactly), and that speed lies above v_cr
    kappa = 40 * math.pi / case.length
    v = math.sqrt(ms.omega2[39]) / kappa
    assert v > cases.critical_velocity(case.beam, case.foundation[0].k)
    dt = 0.9e-3
    steps = int(case.length / v / dt) + 100
    grid = modal.coordinates_on_grid(ms, case, v, dt, steps)
    exact = closed_form_on_grid(ms, case, v, dt, steps)
    assert relative(grid, exact) < AGREEMENT
    # the resonant mode grows linearly in time while the force is on: its peak is the largest
    assert np.argmax(np.abs(exact).max(axis=1)) == 39


def test_the_pass_equals_the_closed_form_over_a_staircase_of_passes_shorter_than_a_step():
    case = cases.load("design_bridge_approach")
    stepped = staircase.staircase(case, 64)
    ms = global_modes.damped_modes(stepped, 60).modes
    v = 70.0
    widths = np.diff(stepped.edges)
    dt = 1.5 * widths.min() / v  # the narrowest stair is crossed within one step
    steps = int(stepped.length / v / dt) + 50
    grid = modal.coordinates_on_grid(ms, stepped, v, dt, steps)
    assert relative(grid, closed_form_on_grid(ms, stepped, v, dt, steps)) < AGREEMENT


def test_the_pass_from_the_steady_state_equals_the_closed_form():
    case = cases.load("case_study_1_steady")
    ms = global_modes.damped_modes(case, 80).modes
    v, dt = 150.0, 1.1e-3
    steps = int((case.length - case.load_start) / v / dt) + 40
    grid = modal.coordinates_on_grid(ms, case, v, dt, steps)
    assert relative(grid, closed_form_on_grid(ms, case, v, dt, steps)) < AGREEMENT


def test_long_blocks_of_many_modes_stay_finite_and_exact():
    # 600 modes: hyperbolic terms growing by exp(Re s B dt) over a block, held by the anchor
    case = cases.load("case_study_2")
    ms = global_modes.damped_modes(case, 600).modes
    v, dt = 138.889, 0.0375 / 138.889
    steps = int(case.length / v / dt) + 10
    grid = modal.coordinates_on_grid(ms, case, v, dt, steps)
    assert np.isfinite(grid).all()
    picks = np.linspace(0, steps, 97).astype(int)
    exact = modal.coordinates(ms, case, v, dt * picks)
    assert relative(grid[:, picks], exact) < AGREEMENT


def test_a_projected_pass_is_the_projection_of_the_pass():
    case = cases.load("case_study_2")
    ms = global_modes.damped_modes(case, 50).modes
    project = ms.shapes(np.array([90.0, 100.0, 107.0])).T  # (points, modes)
    full = modal.coordinates_on_grid(ms, case, 120.0, 2e-3, 900)
    assert relative(modal.coordinates_on_grid(ms, case, 120.0, 2e-3, 900, project=project), project @ full) < 1e-14


def test_the_timeline_holds_each_pass_once_and_ends_open():
    case = cases.load("case_study_2")
    ms = global_modes.damped_modes(case, 10).modes
    path = modal.passes(ms, case, 100.0, t_start=0.5)
    spans = propagation.intervals(path)
    assert [s[2] for s in spans] == [None, *path, None]
    assert all(a[1] == b[0] for a, b in zip(spans, spans[1:]))
    assert spans[0][0] == 0.0 and spans[-1][1] == math.inf
