"""The pinned-pinned uniform beam on a uniform foundation in closed form, under every theory.

Pinned ends (w = 0, moment 0) admit w = W sin(kappa_j x), psi = Psi cos(kappa_j x),
kappa_j = j pi / L, for Euler-Bernoulli, Rayleigh and Timoshenko alike, so the natural
frequencies are the free-wave dispersion relation (:mod:`cases.dispersion`) sampled at
kappa_j: eq. (10) for Euler-Bernoulli, and for Timoshenko two per j, the bending and the
shear branch, and one more at j = 0: w = 0, psi = const (pure shear, omega^2 = S / J, the
cut-off), which the foundation does not feel. The rotation amplitude follows from the shear
equation, (S kappa^2 + k - mu omega^2) W = S kappa Psi (Rayleigh: Psi = kappa W, as psi = w'),
and the modal mass is (L / 2)(mu W^2 + J Psi^2) (J L Psi^2 at j = 0).

>>> from cases.model import Beam
>>> rail = Beam(210e9, 6110e-8, 119.87, theory="rayleigh", A=2 * 76.70e-4)
>>> m = modes(rail, 10e6, 100.0, 500)
>>> euler = modes(rail.with_theory("euler-bernoulli"), 10e6, 100.0, 500)
>>> [round(100 * (1 - float(m.omega[j - 1] / euler.omega[j - 1])), 2) for j in (100, 500)]
[1.91, 28.98]
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cases import Beam
from cases.dispersion import BENDING, SHEAR, pinned_frequencies

__all__ = ["BENDING", "SHEAR", "PinnedModes", "modes", "green"]  # the branch names, here as well


@dataclass(frozen=True)
class PinnedModes:
    omega: np.ndarray  # rad/s, ascending
    branch: np.ndarray  # BENDING or SHEAR per mode
    order: np.ndarray  # j: the mode's half-waves, kappa = j pi / L (0: the pure-shear mode)
    deflection: np.ndarray  # W of w = W sin(kappa x), unit modal mass (kg^-1/2)
    rotation: np.ndarray  # Psi of psi = Psi cos(kappa x), unit modal mass
    length: float  # m

    @property
    def kappa(self) -> np.ndarray:
        return self.order * np.pi / self.length


def modes(beam: Beam, k: float, length: float, count: int) -> PinnedModes:
    """The lowest ``count`` natural frequencies (:func:`cases.dispersion.pinned_frequencies`,
    both branches merged) and their shapes."""
    omega2, order, label = pinned_frequencies(beam, k, length, count)
    kappa = order * np.pi / length
    shear = beam.theory == "timoshenko"
    if shear:
        S = beam.shear_stiffness
        with np.errstate(divide="ignore", invalid="ignore"):  # j = 0: W = 0, Psi = 1
            ratio = (S * kappa**2 + k - beam.mu * omega2) / (S * kappa)
        W = np.where(order > 0, 1.0, 0.0)
        Psi = np.where(order > 0, ratio, 1.0)
    else:
        W, Psi = np.ones(count), (kappa if beam.theory == "rayleigh" else np.zeros(count))
    mass = np.where(order > 0, 0.5, 1.0) * length * (beam.mu * W**2 + beam.rotary_inertia * Psi**2)
    norm = 1.0 / np.sqrt(mass)
    return PinnedModes(np.sqrt(omega2), label, order.astype(int), W * norm, Psi * norm, length)


# Terms of the accelerated static series per retained mode order (see green): the summand
# left after the 1/kappa^2 tail is subtracted falls as kappa^-4, so its remainder after J
# terms is below (pi J)^-3 / 3 of the leading one.
GREEN_TERMS = 4096


def green(beam: Beam, k: float, length: float, x_load, x) -> np.ndarray:
    """Static deflection (len(x_load), len(x)) under a unit force, any theory, pinned ends.

    With psi condensed out, sine j has the static stiffness
    K_j = k + EI kappa^4 S / (S + EI kappa^2), and G = (2 / L) sum_j sin(kappa_j x_P) sin(kappa_j x) / K_j.
    Under shear (S finite) K_j ~ S kappa^2, a tail that converges like 1 / j; it is summed in
    closed form instead: (2 / L) sum_j sin sin / (S kappa_j^2) = g(x, x_P) / S with
    g = x_< (L - x_>) / L, the string's Green's function, and the series keeps only
    1 / K_j - 1 / (S kappa_j^2) = O(kappa^-4).
    """
    x_load = np.atleast_1d(np.asarray(x_load, float))
    x = np.atleast_1d(np.asarray(x, float))
    j = np.arange(1, GREEN_TERMS + 1, dtype=float)
    kappa = j * np.pi / length
    EI, S = beam.EI, beam.shear_stiffness
    shear = beam.theory == "timoshenko"
    K = k + (EI * kappa**4 * S / (S + EI * kappa**2) if shear else EI * kappa**4)
    weight = 1.0 / K - (1.0 / (S * kappa**2) if shear else 0.0)
    G = (2.0 / length) * (np.sin(np.outer(x_load, kappa)) * weight) @ np.sin(np.outer(kappa, x))
    if shear:
        lo, hi = np.minimum.outer(x_load, x), np.maximum.outer(x_load, x)
        G += lo * (length - hi) / (length * S)
    return G
