"""The closed-form Duhamel integrals of eq. (8) against quadrature, on every branch at once."""
import numpy as np
import pytest
from scipy.integrate import quad

from analytic import duhamel

# Modes of every kind (a, omega^2): under-damped, near-undamped, critically damped, over-damped
MODES = np.array([[0.5, 100.0], [1e-9, 400.0], [10.0, 100.0], [20.0, 100.0]])
# Forcing exponents s per mode with e0 keeping Re(e0 + s tau) <= 0 up to TAU_MAX: decaying,
# oscillating at resonance with the first mode, and growing (a hyperbolic term anchored at the
# end it grows towards), whose (s - r1) tau passes 1 and takes the large-exponent form
TAU_MAX = 0.8
FORCINGS = [(-2.0 + 0j, 0.0), (0.5 + np.sqrt(100.0 - 0.25) * 1j, 0.0), (6.0 + 3.0j, -6.0 * TAU_MAX)]
TAUS = np.array([0.0, 1e-9, 0.05, 0.3, TAU_MAX])  # the first two: the degenerate and the tiny z


def _impulse(a, omega2, t):
    """h(t) and h'(t) of q'' + 2 a q' + omega^2 q = delta(t), by the textbook cases."""
    b2 = omega2 - a * a
    if b2 > 0:
        b = np.sqrt(b2)
        h = np.exp(-a * t) * np.sin(b * t) / b
        return h, np.exp(-a * t) * np.cos(b * t) - a * h
    if b2 == 0:
        return t * np.exp(-a * t), (1 - a * t) * np.exp(-a * t)
    beta = np.sqrt(-b2)
    h = np.exp(-a * t) * np.sinh(beta * t) / beta
    return h, np.exp(-a * t) * np.cosh(beta * t) - a * h


def _by_quadrature(s, e0, a, omega2, tau):
    """(q, q') = int_0^tau h(tau - u) exp(e0 + s u) du (and h'), real and imaginary parts apart."""
    def part(derivative, take):
        def f(u):
            return take(_impulse(a, omega2, tau - u)[derivative] * np.exp(e0 + s * u))
        return quad(f, 0.0, tau, epsabs=1e-15, epsrel=1e-12, limit=200)[0] if tau > 0 else 0.0
    return tuple(part(d, np.real) + 1j * part(d, np.imag) for d in (0, 1))


def _arrays():
    """The modes x forcings x times arrays as the moving-force pass broadcasts them."""
    a, omega2 = MODES[:, :1, None], MODES[:, 1:, None]
    s = np.array([[f[0] for f in FORCINGS]] * len(MODES))[:, :, None]
    e0 = np.array([[f[1] for f in FORCINGS]] * len(MODES), complex)[:, :, None]
    return s, e0, a, omega2, TAUS[None, None, :]


def test_the_forced_response_is_the_duhamel_integral_by_quadrature_on_every_branch():
    s, e0, a, omega2, tau = _arrays()
    q, dq = duhamel.forced(s, e0, a, omega2, tau)
    rp, rm = duhamel.roots(a, omega2)
    z = (s - np.where(np.abs(s - rp) <= np.abs(s - rm), rp, rm)) * tau  # (s - r1) tau, r1 the root nearer s
    assert (z.real >= 1.0).any() and (z.real < 1.0).any()  # both forms of g[s, r1] are exercised
    for i, j, k in np.ndindex(q.shape):
        want_q, want_dq = _by_quadrature(s[i, j, 0], e0[i, j, 0], a[i, 0, 0], omega2[i, 0, 0], tau[0, 0, k])
        scale = max(1e-12, abs(want_q), TAUS[k] ** 2)
        assert abs(q[i, j, k] - want_q) <= 1e-9 * scale, (i, j, k)
        assert abs(dq[i, j, k] - want_dq) <= 1e-9 * max(scale, abs(want_dq)), (i, j, k)


def test_each_element_of_a_batched_pass_is_its_own_scalar_pass():
    # the batch takes each form only on its own elements: nothing may leak between them (the
    # scalar and the vectorised transcendental functions may differ in the last bit)
    s, e0, a, omega2, tau = _arrays()
    q, dq = duhamel.forced(s, e0, a, omega2, tau)
    for i, j, k in np.ndindex(q.shape):
        one = duhamel.forced(s[i, j, 0], e0[i, j, 0], a[i, 0, 0], omega2[i, 0, 0], tau[0, 0, k])
        for batched, alone in zip((q[i, j, k], dq[i, j, k]), one):
            assert abs(batched - alone) <= 1e-14 * abs(alone) + 1e-300, (i, j, k)


@pytest.mark.parametrize("z", [np.array([0.0, 1e-9, 1e-3 + 2j, -40.0]), np.array([1e-3, 2j])])
def test_phi1_is_the_series_near_zero_and_the_quotient_elsewhere(z):
    want = np.array([1.0 + 0.5 * v if abs(v) < 1e-8 else np.expm1(v) / v if v.imag == 0 else (np.exp(v) - 1) / v
                     for v in z.astype(complex)])
    assert np.allclose(duhamel.phi1(z), want, rtol=1e-12, atol=0)


def test_the_damped_pair_of_a_mixed_batch_is_each_mode_s_own():
    a, omega2 = MODES[:, :1], MODES[:, 1:]
    tau = TAUS[None, :]
    C, S = duhamel.damped_pair(a, omega2, tau)
    for i in range(len(MODES)):
        h, dh = _impulse(a[i, 0], omega2[i, 0], TAUS)
        assert np.allclose(S[i], h, rtol=1e-12, atol=1e-300)
        assert np.allclose(C[i] - a[i, 0] * S[i], dh, rtol=1e-12, atol=1e-15)
        assert np.array_equal(np.stack(duhamel.damped_pair(a[i:i + 1], omega2[i:i + 1], tau))[:, 0], np.stack([C[i], S[i]]))
