"""The damped modes' complex diagonal form (analytic.diagonal) against the matrix exponential."""
import numpy as np
import pytest
import scipy.linalg

from analytic import diagonal

# Under-damped, undamped, over-damped (a Rayleigh-damped high mode), heavily over-damped,
# exactly critical and just inside and outside the critical band.
A = np.array([0.3, 0.0, 40.0, 3e3, 2.0, 2.0 * (1 - 1e-12), 2.0 * (1 - 1e-6)])
OMEGA2 = np.array([9.0, 4.0, 100.0, 1e4, 4.0, 4.0, 4.0])


def exact_step(a, omega2, tau):
    """expm of the mode's first-order system with a held unit force as a third state:
    (q, q', 1) -> (q, q', 1) over tau."""
    return scipy.linalg.expm(np.array([[0.0, 1.0, 0.0], [-omega2, -2.0 * a, 1.0], [0.0, 0.0, 0.0]]) * tau)


@pytest.mark.parametrize("tau", [1e-5, 3e-3, 0.4])
def test_a_step_in_the_diagonal_form_is_the_matrix_exponential_of_every_kind_of_mode(tau):
    form = diagonal.DiagonalForm.of(A, OMEGA2)
    assert form.slots == A.size + 2  # the two over-damped modes take two slots each
    rng = np.random.default_rng(3)
    q0, v0 = rng.standard_normal(A.size), rng.standard_normal(A.size)
    held = 0.7
    # the held force's response from rest, each mode's, put into the form as any state is
    unit = np.array([exact_step(a, w2, tau)[:2, 2] for a, w2 in zip(A, OMEGA2)])
    y = form.propagator(tau) * form.coordinates(q0, v0) + held * form.coordinates(unit[:, 0], unit[:, 1])
    q, v = form.physical(y)
    for j, (a, w2) in enumerate(zip(A, OMEGA2)):
        want = exact_step(a, w2, tau) @ np.array([q0[j], v0[j], held])
        size = np.abs(want[:2]).max()
        assert abs(q[j] - want[0]) < 1e-10 * size and abs(v[j] - want[1]) < 1e-10 * size, (j, q[j], v[j], want)


def test_the_coordinates_of_a_state_give_it_back_and_its_rows_its_deflection():
    form = diagonal.DiagonalForm.of(A, OMEGA2)
    rng = np.random.default_rng(4)
    q, v = rng.standard_normal((2, 5, A.size))
    y = form.coordinates(q, v)
    back = form.physical(y)
    assert np.allclose(back[0], q, rtol=0, atol=1e-12) and np.allclose(back[1], v, rtol=0, atol=1e-9)
    shapes = rng.standard_normal(A.size)
    assert np.allclose(form.rows(shapes) @ y.real.T, q @ shapes, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("a, omega2", [(0.0, 0.0), (0.1, -4.0), (np.nan, 4.0)])
def test_a_mode_without_two_roots_is_refused_with_its_number_not_stepped_as_nan(a, omega2):
    with pytest.raises(ValueError, match="mode 1 has"):
        diagonal.DiagonalForm.of([0.3, a], [9.0, omega2])
