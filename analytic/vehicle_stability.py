"""Instability of a vehicle moving uniformly on an infinite damped beam: the D-decomposition.

Metrikine & Dieterman (JSV 1997) showed that a mass moving on a beam on a visco-elastic
foundation can vibrate unstably above the beam's critical velocity: the waves it radiates
by the anomalous Doppler effect feed its vibration (a negative equivalent damping). The
coupled free vibrations exp(i Omega t) are the roots of

    F(Omega) = G(Omega) (1 / chi(Omega, v) + 1 / k_contact) - 1 = 0,

chi the beam's dynamic stiffness at the moving contact (:mod:`cases.receptance`: analytic
for Im Omega <= 0 with c > 0) and G = m_w Omega^2 + G_body(Omega) the vehicle's
(:func:`cases.receptance.vehicle_receptance`). A root with Im Omega < 0 grows at the rate
-Im Omega. Splitting off the wheel's mass,

    m_w Omega^2 = H(Omega),   H = 1 / (1 / chi + 1 / k_contact) - G_body,

so a root lies on the real axis exactly where H(Omega) / Omega^2 is real: the D-decomposition
boundary in the (m_w, v) plane is m_w = Re H / Omega^2 at the real Omega > 0 with Im H = 0
(chi(-Omega) is conj(chi(Omega)), so Omega > 0 suffices). A massless wheel (m_w -> 0) has no
root where F = -1, so the least positive boundary value at each speed is the critical wheel
mass there: heavier wheels have a growing root (checked at each boundary point by following
the root off the axis: :func:`root`).
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import brentq

from cases.receptance import stiffness, vehicle_receptance

# Frequencies scanned for sign changes of Im H: geometric, this many per decade.
SCAN_PER_DECADE = 400
NEWTON_TOLERANCE = 1e-12
NEWTON_STEPS = 60


def wheel_balance(beam, k: float, c: float, v: float, vehicle, omega) -> np.ndarray:
    """H(Omega) = 1 / (1 / chi + 1 / k_contact) - G_body(Omega): what the wheel's inertia
    m_w Omega^2 balances at a free vibration."""
    chi = stiffness(beam, k, c, v, omega)
    track = chi if vehicle.rigid else 1.0 / (1.0 / chi + 1.0 / vehicle.k_contact)
    body = vehicle_receptance(replace(vehicle, m_wheel=1.0), omega) - np.asarray(omega, complex) ** 2
    return track - body


@dataclass(frozen=True)
class Crossing:
    """A root of the characteristic equation on the real axis: frequency (rad/s), wheel mass."""
    omega: float
    m_wheel: float


def crossings(beam, k: float, c: float, v: float, vehicle, omega_range=(1.0, 1e5)) -> list[Crossing]:
    """Every real Omega > 0 in ``omega_range`` where Im H = 0 with Re H > 0 (a positive wheel mass):
    the D-decomposition boundary's points at speed v, by sign changes on a geometric scan and
    Brent's method."""
    lo, hi = omega_range
    grid = np.geomspace(lo, hi, int(SCAN_PER_DECADE * np.log10(hi / lo)) + 1)
    H = wheel_balance(beam, k, c, v, vehicle, grid)
    out = []
    for i in np.flatnonzero(np.sign(H.imag[:-1]) * np.sign(H.imag[1:]) < 0):
        w = brentq(lambda x: wheel_balance(beam, k, c, v, vehicle, x)[0].imag, grid[i], grid[i + 1],
                   xtol=1e-14 * grid[i], rtol=1e-14)
        value = wheel_balance(beam, k, c, v, vehicle, w)[0].real
        if value > 0:
            out.append(Crossing(float(w), float(value / w**2)))
    return out


def critical_mass(beam, k: float, c: float, v: float, vehicle, omega_range=(1.0, 1e5)) -> Crossing | None:
    """The least wheel mass at which a root reaches the real axis at speed v (None: stable for
    every mass in the scanned band)."""
    found = crossings(beam, k, c, v, vehicle, omega_range)
    return min(found, key=lambda x: x.m_wheel) if found else None


def characteristic(beam, k: float, c: float, v: float, vehicle, omega) -> np.ndarray:
    """F(Omega) = G (1 / chi + 1 / k_contact) - 1."""
    chi = stiffness(beam, k, c, v, omega)
    contact = 0.0 if vehicle.rigid else 1.0 / vehicle.k_contact
    return vehicle_receptance(vehicle, omega) * (1.0 / chi + contact) - 1.0


def root(beam, k: float, c: float, v: float, vehicle, guess: complex) -> complex:
    """The root of F near ``guess`` (Newton with a complex-step-free central difference);
    Im < 0 grows at -Im."""
    w = complex(guess)
    for _ in range(NEWTON_STEPS):
        h = 1e-7 * max(abs(w), 1.0)
        f = characteristic(beam, k, c, v, vehicle, w)[0]
        slope = (characteristic(beam, k, c, v, vehicle, w + h)[0] -
                 characteristic(beam, k, c, v, vehicle, w - h)[0]) / (2 * h)
        step = f / slope
        w -= step
        if abs(step) < NEWTON_TOLERANCE * abs(w):
            return w
    raise RuntimeError(f"vehicle stability: Newton did not converge from {guess} (last {w})")


def growth(beam, k: float, c: float, v: float, vehicle, omega_range=(1.0, 1e5)) -> complex | None:
    """The growing root of this vehicle at speed v, followed from the boundary: the crossing of
    the least critical mass below the vehicle's wheel mass, its root continued in m_w up to the
    vehicle's (None if the wheel is lighter than every crossing)."""
    found = [x for x in crossings(beam, k, c, v, vehicle, omega_range) if x.m_wheel < vehicle.m_wheel]
    if not found:
        return None
    start = max(found, key=lambda x: x.m_wheel)  # the nearest boundary below the vehicle's mass
    w = complex(start.omega)
    for m in np.linspace(start.m_wheel, vehicle.m_wheel, 21)[1:]:
        w = root(beam, k, c, v, replace(vehicle, m_wheel=float(m)), w)
    return w
