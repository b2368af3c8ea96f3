"""Free waves w = W exp(i (kappa x - omega t)) on an infinite beam on a Winkler foundation k,
per beam theory, and the critical velocity (the least phase velocity omega / kappa).

With m = mu, J = rho I = mu I / A (rotary inertia), S = kappa_s G A (shear stiffness):

* Euler-Bernoulli (eq. 10 at kappa = j pi / L):  mu omega^2 = EI kappa^4 + k.
* Rayleigh:  (mu + J kappa^2) omega^2 = EI kappa^4 + k.
* Timoshenko, from mu w'' - S (w'' - psi') + k w = 0 and J psi'' - EI psi'' - S (w' - psi) = 0:

      (S kappa^2 + k - mu W)(EI kappa^2 + S - J W) - S^2 kappa^2 = 0,   W = omega^2,

  a quadratic  mu J W^2 - (mu b + J a) W + c = 0  with a = S kappa^2 + k, b = EI kappa^2 + S,
  c = S EI kappa^4 + k EI kappa^2 + k S. Its lower root is the bending branch, the upper
  the shear branch (cut-off sqrt(S / J) at kappa = 0). The lower root is taken as
  2 c / (B + sqrt(B^2 - 4 mu J c)), which does not cancel where the roots are far apart.

A moving load resonates where the line omega = v kappa touches the bending branch: the
critical velocity is min over kappa of omega(kappa) / kappa. For Euler-Bernoulli that is
(4 k EI / mu^2)^(1/4); rotary inertia and shear lower it.

>>> from cases.model import Beam
>>> rail = Beam(210e9, 6110e-8, 119.87)
>>> round(critical_velocity(rail, 427e3), 1)
197.6
>>> deep = Beam(210e9, 6110e-8, 119.87, theory="timoshenko", A=2 * 76.70e-4, G=81e9, shear_coefficient=0.4)
>>> critical_velocity(deep, 100e6) < critical_velocity(rail, 100e6)
True
"""
from __future__ import annotations

import math

import numpy as np

from .model import Beam, CaseError

# Golden-section iterations on log kappa: the bracket shrinks by 0.618 per step, so 200
# steps take a decade-wide bracket far below double-precision resolution.
_GOLDEN_STEPS = 200
# The coarse scan that brackets the minimum: this many points over KAPPA_DECADES decades
# either side of the Euler-Bernoulli wavenumber (k / EI)^(1/4).
_SCAN_POINTS, KAPPA_DECADES = 801, 4.0


def branches(beam: Beam, k: float, kappa) -> tuple[np.ndarray, np.ndarray]:
    """omega^2 of the bending branch and of the shear branch (inf unless Timoshenko) at kappa."""
    kappa = np.asarray(kappa, float)
    EI, mu, J, S = beam.EI, beam.mu, beam.rotary_inertia, beam.shear_stiffness
    k2 = kappa * kappa
    if beam.theory != "timoshenko":
        return (EI * k2 * k2 + k) / (mu + J * k2), np.full(kappa.shape, np.inf)
    a, b = S * k2 + k, EI * k2 + S
    c = S * EI * k2 * k2 + k * EI * k2 + k * S
    B = mu * b + J * a
    root = np.sqrt(np.maximum(B * B - 4.0 * mu * J * c, 0.0))
    lower = 2.0 * c / (B + root)
    return lower, (B + root) / (2.0 * mu * J)  # the upper root: a sum, no cancellation


BENDING, SHEAR = "bending", "shear"  # the branches of a pinned beam's modes (pinned_frequencies)


def pinned_frequencies(beam: Beam, k: float, length: float, count: int):
    """The lowest ``count`` natural frequencies of a pinned-pinned uniform beam on a uniform
    foundation, under its theory: (omega^2, j, branch), ascending.

    Pinned ends admit w = W sin(kappa_j x), kappa_j = j pi / L, under every theory, so the
    frequencies are the dispersion relation (:func:`branches`) sampled at kappa_j: eq. (10)
    for Euler-Bernoulli; for Timoshenko both branches, merged by frequency, with the pure-shear
    mode j = 0 (w = 0, psi constant, omega^2 = S / J) between them.

    Parameters
    ----------
    beam : Beam
        The section and its theory.
    k : float
        The foundation modulus, N/m^2.
    length : float
        m.
    count : int
        How many, from the lowest.

    Returns
    -------
    omega2 : ndarray
        (rad/s)^2, ascending.
    j : ndarray
        Each mode's half-wave count (0: the pure-shear mode).
    branch : ndarray of str
        BENDING or SHEAR.
    """
    j = np.arange(1, count + 1, dtype=float)
    lower, upper = branches(beam, k, j * np.pi / length)
    omega2, order, label = lower, j, [BENDING] * count
    if beam.theory == "timoshenko":
        omega2 = np.concatenate([lower, [beam.shear_stiffness / beam.rotary_inertia], upper])
        order = np.concatenate([j, [0.0], j])
        label = label + [SHEAR] * (count + 1)
    pick = np.argsort(omega2, kind="stable")[:count]
    return omega2[pick], order[pick], np.array(label)[pick]


def phase_velocity(beam: Beam, k: float, kappa) -> np.ndarray:
    """omega / kappa of the bending branch (m/s)."""
    kappa = np.asarray(kappa, float)
    return np.sqrt(branches(beam, k, kappa)[0]) / kappa


def asymptotic_velocity(beam: Beam) -> float:
    """The bending branch's phase velocity as kappa -> infinity: inf (Euler-Bernoulli), the bar
    velocity sqrt(EI / rho I) (Rayleigh), or the lesser of that and the shear velocity sqrt(S / mu)."""
    if beam.theory == "euler-bernoulli":
        return math.inf
    bar = math.sqrt(beam.EI / beam.rotary_inertia)
    return bar if beam.theory == "rayleigh" else min(bar, math.sqrt(beam.shear_stiffness / beam.mu))


def critical_wavenumber(beam: Beam, k: float) -> float:
    """The wavenumber (1/m) at which the bending branch's phase velocity is least."""
    if k <= 0:
        raise CaseError(f"foundation.k: a critical velocity needs k > 0, got {k!r}")
    base = (k / beam.EI) ** 0.25
    if beam.theory == "euler-bernoulli":
        return base
    logs = np.log(base) + np.linspace(-KAPPA_DECADES, KAPPA_DECADES, _SCAN_POINTS) * math.log(10.0)
    c = phase_velocity(beam, k, np.exp(logs))
    i = int(np.argmin(c))
    if i == 0 or i == logs.size - 1:
        raise CaseError(f"beam.theory: the {beam.theory} beam's phase velocity on k = {k:g} N/m^2 has no "
                        f"minimum within {KAPPA_DECADES:g} decades of (k / EI)^(1/4) (it tends to "
                        f"{asymptotic_velocity(beam):.6g} m/s)")
    lo, hi = logs[i - 1], logs[i + 1]
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
    fa, fb = phase_velocity(beam, k, math.exp(a)), phase_velocity(beam, k, math.exp(b))
    for _ in range(_GOLDEN_STEPS):
        if fa < fb:
            hi, b, fb = b, a, fa
            a = hi - ratio * (hi - lo)
            fa = phase_velocity(beam, k, math.exp(a))
        else:
            lo, a, fa = a, b, fb
            b = lo + ratio * (hi - lo)
            fb = phase_velocity(beam, k, math.exp(b))
        if hi - lo <= 1e-15:
            break
    return math.exp(0.5 * (lo + hi))


def critical_velocity(beam: Beam, k: float) -> float:
    """min over kappa of omega / kappa on the bending branch (m/s); (4 k EI / mu^2)^(1/4) for
    Euler-Bernoulli."""
    if beam.theory == "euler-bernoulli":
        return (4.0 * k * beam.EI / beam.mu**2) ** 0.25
    return float(phase_velocity(beam, k, critical_wavenumber(beam, k)))


def available_theories(beam: Beam) -> tuple[str, ...]:
    """The theories the section has the properties for (Euler-Bernoulli always)."""
    from .model import THEORIES, THEORY_NEEDS
    return tuple(t for t in THEORIES if all(getattr(beam, need) is not None for need in THEORY_NEEDS[t]))


def critical_velocities(beam: Beam, k: float) -> dict[str, float]:
    """v_cr (m/s) on k under every theory the section allows, by theory name."""
    return {theory: critical_velocity(beam.with_theory(theory), k) for theory in available_theories(beam)}
