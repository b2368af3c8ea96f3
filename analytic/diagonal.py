"""The damped modes in their complex diagonal form: one multiplication a step.

A mode q'' + 2 a q' + omega^2 q = f has the characteristic roots p, m = -a +- sqrt(a^2 -
omega^2) (:func:`analytic.duhamel.roots`). Because p + m = -2 a and p m = omega^2, the
coordinate z = q' - m q obeys

    z' = q'' - m q' = f - (2 a + m) q' - omega^2 q = f + p (q' - m q) = p z + f,

so over a step of tau its free part is multiplied by exp(p tau), and a force's response from
rest (q, q') enters as z = q' - m q: the exact transition of (q, q') (the four numbers of
:func:`analytic.duhamel.transitions`) becomes one complex multiplication, and a step of every
mode under a held force two vector operations (a scaling and an axpy) instead of five. The
form is a change of coordinates, not an approximation: a march's numbers move by rounding.

Each slot holds y = z / (p - m) (twice that for an under-damped mode), scaled so that the
mode's coordinate is the real part of its slots' sum and its rate the real part of their
rates times them, q = Re sum y and q' = Re sum p y: a point's deflection is then a real
product with the real parts, sum_j phi_j Re y_j.

- An under-damped mode (a < omega) has m = conj(p), so z's companion q' - p q is conj(z) and
  one slot holds the mode: q = 2 Re(z / (p - m)) = Im z / b.
- An over-damped mode (a heavy Rayleigh damping gives the high modes) has real, distinct
  roots, and takes two slots: y_p = (q' - m q) / (p - m) (decaying at p) and y_m = -(q' - p
  q) / (p - m) (at m), whose sum is q and whose sum weighted by the rates is q'.
- A mode within CRITICAL_BAND of critical damping (p = m: a Jordan block, no diagonal form)
  is stepped as an under-damped one at b^2 = CRITICAL_BAND omega^2. Its transition moves by
  b^2 tau^2 exp(-a tau) / 2 at most, under 1e-10 of its size for any tau.

>>> import numpy as np
>>> from analytic import duhamel
>>> a, omega2 = np.array([0.1, 30.0, 2.0]), np.array([4.0, 100.0, 4.0])  # under, over, critical
>>> form = DiagonalForm.of(a, omega2)
>>> form.slots
4
>>> q0, v0 = np.array([1.0, -2.0, 0.5]), np.array([0.3, 4.0, -1.0])
>>> q, v = form.physical(form.propagator(0.7) * form.coordinates(q0, v0))
>>> qq, qv, vq, vv = duhamel.transitions(a, omega2, 0.7)
>>> bool(np.allclose(q, qq * q0 + qv * v0, rtol=1e-9) and np.allclose(v, vq * q0 + vv * v0, rtol=1e-9))
True
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import duhamel

# Relative distance |omega^2 - a^2| / omega^2 from critical damping within which a mode is
# stepped as under-damped at b^2 = CRITICAL_BAND omega^2 (the module's docstring): its error,
# under CRITICAL_BAND / 2 of the mode's size, is far below any march's.
CRITICAL_BAND = 1e-10


@dataclass(frozen=True)
class DiagonalForm:
    """The complex diagonal form of N damped modes: S slots y, each obeying y' = rate y +
    scale f under the mode's modal force f.

    A slot is y = scale (q' - shift q) of its mode's coordinate and rate, and the mode is the
    real part of its slots' sums, q = Re sum y and q' = Re sum rate y. Make one with
    :meth:`of`.

    Attributes
    ----------
    modes : int
        N, the modes.
    mode : ndarray of int, shape (S,)
        The mode of each slot: modes 0 .. N - 1 in order, then the second slot of every
        over-damped mode.
    rate : ndarray of complex, shape (S,)
        The slot's characteristic root p (its companion root for an over-damped mode's second
        slot), 1/s.
    shift : ndarray of complex, shape (S,)
        The other root: y is proportional to q' - shift q.
    scale : ndarray of complex, shape (S,)
        2 / (p - m) for an under-damped mode, 1 / (p - m) and -1 / (p - m) for an over-damped
        one's two slots.
    """

    modes: int
    mode: np.ndarray
    rate: np.ndarray
    shift: np.ndarray
    scale: np.ndarray

    @classmethod
    def of(cls, a, omega2) -> "DiagonalForm":
        """The form of N modes from their damping and squared frequencies.

        Parameters
        ----------
        a : array_like, shape (N,)
            The modal damping a_j, 1/s (>= 0).
        omega2 : array_like, shape (N,)
            omega_j^2, (rad/s)^2 (> 0).

        Returns
        -------
        DiagonalForm
            One slot per under-damped (or critically damped) mode, two per over-damped one.

        Raises
        ------
        ValueError
            A mode with omega^2 <= 0 (a rigid-body mode has no damped oscillator's roots: its
            slots would divide by p - m = 0) or with a non-finite value.
        """
        a, omega2 = np.asarray(a, float), np.asarray(omega2, float)
        bad = np.flatnonzero(~(np.isfinite(a) & np.isfinite(omega2) & (omega2 > 0.0)))
        if bad.size:
            j = int(bad[0])
            raise ValueError(f"diagonal form: mode {j} has a = {a[j]!r}, omega^2 = {omega2[j]!r}; "
                             "it needs finite values and omega^2 > 0")
        b2 = omega2 - a * a
        critical = np.abs(b2) <= CRITICAL_BAND * omega2
        p, m = duhamel.roots(a, np.where(critical, a * a + CRITICAL_BAND * omega2, omega2))
        over = np.flatnonzero(~critical & (b2 < 0.0))
        split = p - m
        under = np.ones(a.size, bool)
        under[over] = False
        mode = np.concatenate([np.arange(a.size), over])
        rate = np.concatenate([p, m[over]])
        shift = np.concatenate([m, p[over]])
        scale = np.concatenate([np.where(under, 2.0, 1.0) / split, -1.0 / split[over]])
        return cls(a.size, mode, rate, shift, scale)

    @property
    def slots(self) -> int:
        """S, the slots."""
        return self.mode.size

    def propagator(self, tau: float) -> np.ndarray:
        """Each slot's free transition over a time.

        Parameters
        ----------
        tau : float
            The time, s.

        Returns
        -------
        ndarray of complex, shape (S,)
            exp(rate tau): the free slots after tau are the slots times it.
        """
        return np.exp(self.rate * tau)

    def spread(self, values, weights, out=None) -> np.ndarray:
        """Each slot's weight times its mode's value.

        Parameters
        ----------
        values : array_like, shape (..., N)
            One value per mode (a mode shape at points, say).
        weights : ndarray, shape (S,)
            One weight per slot.
        out : ndarray of complex, shape (..., S), optional
            Where to write.

        Returns
        -------
        ndarray of complex, shape (..., S)
            values[..., mode] * weights.
        """
        values = np.asarray(values)
        N = self.modes
        if out is None:
            out = np.empty(values.shape[:-1] + (self.slots,), complex)
        np.multiply(values, weights[:N], out=out[..., :N])
        if self.slots > N:
            np.multiply(values[..., self.mode[N:]], weights[N:], out=out[..., N:])
        return out

    def coordinates(self, q, v, out=None) -> np.ndarray:
        """The slots of the modes' coordinates and rates.

        Parameters
        ----------
        q, v : array_like, shape (..., N)
            Each mode's coordinate and its rate (a state, or a force's response from rest).
        out : ndarray of complex, shape (..., S), optional
            Where to write.

        Returns
        -------
        ndarray of complex, shape (..., S)
            y = scale (q' - shift q), per slot.
        """
        q, v = np.asarray(q), np.asarray(v)
        out = self.spread(q, -self.shift, out)
        N = self.modes
        out[..., :N] += v
        if self.slots > N:
            out[..., N:] += v[..., self.mode[N:]]
        out *= self.scale
        return out

    def per_slot(self, values) -> np.ndarray:
        """Each slot's row of a per-mode array.

        Parameters
        ----------
        values : array_like, shape (N, ...)
            One row per mode.

        Returns
        -------
        ndarray, shape (S, ...)
            values[mode]: ``values`` itself when every mode has one slot.
        """
        values = np.asarray(values)
        return values if self.slots == self.modes else values[self.mode]

    def rows(self, shapes) -> np.ndarray:
        """Real rows that read a point's deflection from the slots' real parts.

        Parameters
        ----------
        shapes : array_like, shape (..., N)
            The mode shapes at the points.

        Returns
        -------
        ndarray, shape (..., S)
            r with r @ Re y = shapes @ q: ``shapes`` itself when every mode has one slot.
        """
        shapes = np.asarray(shapes)
        return shapes if self.slots == self.modes else shapes[..., self.mode]

    def physical(self, y):
        """The modes' coordinates and rates of the slots.

        Parameters
        ----------
        y : array_like of complex, shape (..., S)
            The slots.

        Returns
        -------
        q, v : ndarray, shape (..., N)
            q = Re sum y and q' = Re sum rate y over each mode's slots.
        """
        y = np.asarray(y)
        N = self.modes
        q = y[..., :N].real.copy()
        v = (y[..., :N] * self.rate[:N]).real
        if self.slots > N:
            extra = self.mode[N:]
            q[..., extra] += y[..., N:].real
            v[..., extra] += (y[..., N:] * self.rate[N:]).real
        return q, v
