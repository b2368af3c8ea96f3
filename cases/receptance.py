"""The dynamic stiffness of an infinite beam at a point moving with a harmonic force.

An Euler-Bernoulli beam on a Winkler foundation k with dashpots c carries a force
exp(i Omega t) moving at speed v. In the moving frame xi = x - v t the deflection is
W(xi) exp(i Omega t); with W = (1/2 pi) int W^(kappa) exp(i kappa xi) d kappa the beam's
equation gives

    D(kappa) W^ = 1,   D(kappa) = EI kappa^4 - mu (Omega - kappa v)^2 + i c (Omega - kappa v) + k,

a quartic in kappa. For real Omega with c > 0, and for every Omega with Im Omega < 0 (a
growing vibration, exp(i Omega t)), D has no real root (its imaginary part vanishes only
at Omega = kappa v, where the real part is EI kappa^4 + k + mu b^2 + c b > 0 with
b = -Im Omega >= 0), so closing the contour in the upper half-plane,

    W(0) = (1/2 pi) int d kappa / D = i sum_(Im kappa_j > 0) 1 / D'(kappa_j),

and the beam's dynamic stiffness at the force is chi(Omega, v) = 1 / W(0): the Laplace
transform's continuation from strongly growing Omega, where the classification by Im kappa
is the causal one, to the real axis. At v = 0, Omega = 0 it is Hetenyi's 2 k / beta.

A vehicle that the beam carries at that point adds its own dynamic stiffness
(:func:`vehicle_receptance`): G(Omega), the force a wheel driven at z exp(i Omega t) needs,
per unit z; their free vibrations are the roots of 1 / chi + 1 / k_contact - 1 / G = 0
(:mod:`analytic.vehicle_stability`).

>>> from cases import Beam
>>> beam = Beam(210e9, 6110e-8, 119.87)
>>> beta = (20e6 / (4 * beam.EI)) ** 0.25
>>> round(float(abs(stiffness(beam, 20e6, 0.0, 0.0, 0.0)[0] / (2 * 20e6 / beta))), 12)
1.0
"""
from __future__ import annotations

import numpy as np


def stiffness(beam, k: float, c: float, v: float, omega) -> np.ndarray:
    """chi(Omega, v), N/m, for each (complex) Omega with Im Omega <= 0 (c > 0 where Omega is real
    and v exceeds the undamped beam's critical velocity)."""
    omega = np.atleast_1d(np.asarray(omega, complex))
    EI, mu = beam.EI, beam.mu
    # the monic quartic kappa^4 + c2 kappa^2 + c1 kappa + c0, every Omega at once: the roots are
    # the eigenvalues of its companion matrices, stacked
    c2 = np.full(omega.shape, -mu * v * v / EI, complex)
    c1 = (2 * mu * omega * v - 1j * c * v) / EI
    c0 = (k - mu * omega * omega + 1j * c * omega) / EI
    companion = np.zeros(omega.shape + (4, 4), complex)
    companion[..., 1:, :3] = np.eye(3)
    companion[..., :, 3] = -np.stack([c0, c1, c2, np.zeros(omega.shape)], axis=-1)
    roots = np.linalg.eigvals(companion)  # (..., 4)
    slope = EI * (4 * roots**3 + 2 * c2[..., None] * roots + c1[..., None])  # D'(kappa)
    return 1.0 / (1j * np.sum(np.where(roots.imag > 0, 1.0 / slope, 0.0), axis=-1))

def vehicle_receptance(vehicle, omega) -> np.ndarray:
    """G(Omega): the force a wheel needs per unit displacement z exp(i Omega t), N/m.

    Mass: G = m_w Omega^2. Oscillator: with s = k_s + i Omega c_s the suspension's stiffness,
    the body moves z_b = s z / (s - m_b Omega^2), so G = m_w Omega^2 + s m_b Omega^2 / (s - m_b Omega^2).
    """
    omega = np.asarray(omega, complex)
    G = vehicle.m_wheel * omega**2
    if vehicle.kind == "oscillator":
        s = vehicle.k_suspension + 1j * omega * vehicle.c_suspension
        G = G + s * vehicle.m_body * omega**2 / (s - vehicle.m_body * omega**2)
    return G

