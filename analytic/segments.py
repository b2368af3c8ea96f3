"""Exact dynamic stiffness and shapes of one uniform foundation segment, in scaled form.

On a segment of length l the free motion at frequency omega obeys, in xi = x / l,

    w'''' = p w,    p = (mu omega^2 - k) l^4 / EI   (= beta^4 l^4).

Three regimes, each with a basis that is well conditioned where it is used:

* |p| <= 16 (the transition, beta^4 ~ 0): Krylov functions
  y_j(xi) = sum_n p^n xi^(4n+j) / (4n+j)!, entire in p, so no 0/0 at p = 0.
* p > 16, propagating: sin, cos of beta xi and exp(-beta (1 - xi)), exp(-beta xi).
* p < -16, evanescent: exp(-g xi)(cos g xi, sin g xi) and the same anchored at
  xi = 1, g = (-p/4)^(1/4).

The exponentials are anchored at the end they grow towards, so every entry has
modulus <= 1 for beta l up to 1e4 and beyond: no overflow, no subtraction of
large numbers. End DOFs are (w_0, l w'_0, w_1, l w'_1) and end forces, from the
virtual work of the element, (EI w'''(0), -EI w''(0), -EI w'''(l), EI w''(l)) in
units of EI / l^3 (the static limit is the Hermite beam stiffness).

>>> import numpy as np
>>> np.round(stiffness(np.array([0.0]))[0]).tolist()      # static beam element, EI/l^3 units
[[12.0, 6.0, -12.0, 6.0], [6.0, 4.0, -6.0, 2.0], [-12.0, -6.0, 12.0, -6.0], [6.0, 2.0, -6.0, 4.0]]
"""
from __future__ import annotations

import math

import numpy as np

SERIES_LIMIT = 16.0  # |p| up to which the Krylov series is used (|beta l| <= 2)
_SERIES_TERMS = 24
_FACT = np.array([1.0 / math.factorial(i) for i in range(4 * _SERIES_TERMS + 4)])


def exponential_terms(p):
    """The exponential basis: rho (B, 4) complex, anchor (B, 4) in {0, 1}, imag (B, 4) bool.

    Basis function m is Re (or Im, where ``imag``) of exp(rho_m (xi - anchor_m)).
    """
    p = np.asarray(p, float)
    B = p.size
    rho = np.zeros((B, 4), complex)
    anchor = np.zeros((B, 4))
    imag = np.zeros((B, 4), bool)
    pos = p > 0
    bp = np.abs(p) ** 0.25
    g = (np.abs(p) / 4.0) ** 0.25
    # propagating: Re/Im exp(i beta xi), exp(beta (xi - 1)), exp(-beta xi)
    rho[pos] = np.stack([1j * bp[pos], 1j * bp[pos], bp[pos] + 0j, -bp[pos] + 0j], axis=1)
    anchor[pos] = [0.0, 0.0, 1.0, 0.0]
    imag[pos] = [False, True, False, False]
    # evanescent: Re/Im exp(g(-1+i) xi), Re/Im exp(g(1-i)(xi - 1))
    neg = ~pos
    r = g[neg] * (-1.0 + 1.0j)
    rho[neg] = np.stack([r, r, -r, -r], axis=1)
    anchor[neg] = [0.0, 0.0, 1.0, 1.0]
    imag[neg] = [False, True, False, True]
    return rho, anchor, imag


def _xi(xi):
    """xi as (1 or B, 1, P) for broadcasting against (B, 4, 1)."""
    return xi[None, None, :] if xi.ndim == 1 else xi[:, None, :]


def _exp_basis(p, xi, derivatives):
    """Values (D, B, 4, P) of the exponential basis's xi-derivatives ``derivatives`` at xi, (P,)
    or (B, P): one exponential, times rho^d for each derivative d."""
    rho, anchor, imag = exponential_terms(p)
    e = np.exp(rho[:, :, None] * (_xi(xi) - anchor[:, :, None]))
    out = np.empty((len(derivatives),) + e.shape)
    for i, derivative in enumerate(derivatives):
        z = rho[:, :, None] ** derivative * e
        out[i] = np.where(imag[:, :, None], z.imag, z.real)
    return out


def _krylov_basis(p, xi, derivatives):
    """Values (D, B, 4, P) of the Krylov functions' derivatives y_j^(d)(xi), d in
    ``derivatives``, xi (P,) or (B, P).

    y_j = xi^j sum_n (p xi^4)^n / (4n + j)! by Horner in p xi^4, once for j = 0..3; a derivative
    shifts the index, y_j' = y_(j-1), and y_0' = p y_3, so y_j^(d) = p^w y_((j - d) mod 4)
    with w the wraps past y_0: every derivative comes from the same four series.
    """
    p = np.asarray(p, float)
    X = np.broadcast_to(xi, (p.size, xi.shape[-1]))
    z = p[:, None] * X**4
    y = []
    for j in range(4):
        acc = np.full(X.shape, _FACT[4 * (_SERIES_TERMS - 1) + j])
        for n in range(_SERIES_TERMS - 2, -1, -1):
            acc = acc * z + _FACT[4 * n + j]
        y.append(acc * X**j)
    out = np.empty((len(derivatives), p.size, 4, X.shape[-1]))
    for i, derivative in enumerate(derivatives):
        for j in range(4):
            wraps = max(0, -((j - derivative) // 4))
            out[i, :, j, :] = p[:, None] ** wraps * y[(j - derivative) % 4]
    return out


def basis_derivatives(p, xi, derivatives=(0, 1, 2, 3), series=None):
    """Basis values (D, B, 4, P) of the derivatives ``derivatives`` at xi in [0, 1], (P,) or
    (B, P): Krylov for |p| <= 16, else exponential; each basis evaluated once for all of them
    (the same numbers as :func:`basis` one derivative at a time)."""
    p = np.atleast_1d(np.asarray(p, float))
    xi = np.atleast_1d(np.asarray(xi, float))
    series = np.abs(p) <= SERIES_LIMIT if series is None else series
    out = np.empty((len(derivatives), p.size, 4, xi.shape[-1]))
    for mask, fn in ((series, _krylov_basis), (~series, _exp_basis)):
        if mask.any():
            out[:, mask] = fn(p[mask], xi if xi.ndim == 1 else xi[mask], derivatives)
    return out


def basis(p, xi, derivative: int = 0, series=None):
    """Basis values (B, 4, P) at xi in [0, 1], (P,) or (B, P): Krylov for |p| <= 16, else exponential."""
    return basis_derivatives(p, xi, (derivative,), series)[0]


def end_matrices(p, series=None):
    """D (B, 4, 4): end DOFs of each basis function; F (B, 4, 4): its end forces."""
    v = basis_derivatives(p, np.array([0.0, 1.0]), series=series)  # (derivative, B, 4, 2)
    D = np.stack([v[0][:, :, 0], v[1][:, :, 0], v[0][:, :, 1], v[1][:, :, 1]], axis=1)
    F = np.stack([v[3][:, :, 0], -v[2][:, :, 0], -v[3][:, :, 1], v[2][:, :, 1]], axis=1)
    return D, F


def stiffness(p):
    """Dimensionless dynamic stiffness (B, 4, 4) in units of EI / l^3 on DOFs (w, l w')."""
    D, F = end_matrices(p)
    K = np.linalg.solve(np.swapaxes(D, 1, 2), np.swapaxes(F, 1, 2))
    K = np.swapaxes(K, 1, 2)
    return 0.5 * (K + np.swapaxes(K, 1, 2))


def clamped_count(p):
    """Number of natural frequencies of the clamped-clamped segment below p (Wittrick-Williams J_m).

    Its modes are beta l = lambda_n with cos(lambda) cosh(lambda) = 1; for beta l = x,
    J = i - (1 - (-1)^i sgn(1 - cosh x cos x)) / 2, i = floor(x / pi), with
    sgn(1 - cosh x cos x) = sgn(sech x - cos x) so nothing overflows.
    """
    p = np.asarray(p, float)
    x = np.where(p > 0, np.abs(p) ** 0.25, 0.0)
    i = np.floor(x / np.pi)
    sech = 1.0 / np.cosh(np.minimum(x, 700.0))
    sgn = np.sign(sech - np.cos(x))
    J = i - (1.0 - (-1.0) ** i * sgn) / 2.0
    # below the first root (4.730) sech x - cos x ~ x^4 / 6 rounds to zero or below for small
    # x: the count is 0 there (found by the property tests: J = -1 at beta l ~ 1e-4)
    return np.where((p > 0) & (x > 4.0), J, 0.0).astype(int)
