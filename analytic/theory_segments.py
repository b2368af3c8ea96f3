"""Exact dynamic stiffness of a uniform Rayleigh or Timoshenko segment on a Winkler foundation,
and its clamped-clamped count J0 (Wittrick-Williams), by exact subdivision.

At Omega = omega^2 the segment's state y = (w, theta, M, V) obeys y' = A y with, for
lambda = mu Omega - k, J = rho I and S = kappa G A (S = inf for Rayleigh, theta = w'):

    w' = theta + V / S,   theta' = M / EI,   M' = -V - J Omega theta,   V' = -lambda w.

(Timoshenko: theta = psi, V = S (w' - psi); Rayleigh: V = -EI w''' - J Omega w'.) In a
sub-member of length h the transfer matrix T = expm(A h) is exact; written on the scaled
state (w, h theta, h^2 M / EI, h^3 V / EI) it stays of order one while every characteristic
wavenumber r has |r| h <= SUBMEMBER_REACH. Its end forces (-V_0, -M_0, V_h, M_h) give the
sub-member's stiffness K = F D^-1 from the blocks of T:

    K = [[Q T12^-1 T11, -Q T12^-1], [Q (T21 - T22 T12^-1 T11), Q T22 T12^-1]],  Q = swap.

Two equal members make one of twice the length by condensing the middle node, and by
Wittrick-Williams J0(2h) = 2 J0(h) + s{D}, D the middle node's stiffness. The segment is
2^L sub-members, so L doublings give its stiffness and J0 exactly. The sub-member is short
enough that J0(h) = 0: its lowest clamped-clamped frequency is at least
min(EI pi^2 / (2 J h^2), (S a (pi/h)^2 / (2 S + a) + k) / mu) with a = EI (pi / h)^2 (a
Rayleigh-quotient bound: with w, psi = 0 at both ends, int psi'^2 >= (pi/h)^2 int psi^2,
int w'^2 >= (pi/h)^2 int w^2 and (w' - psi)^2 >= (1 - e) w'^2 - (1/e - 1) psi^2 at
e = 2 S / (2 S + a)). Doubling more than needed costs accuracy (each level divides the
static stiffness by 8 and loses about 3 bits), so L is the least that meets both limits.

Without rotary inertia and shear (J = 0, S = inf) this is the Euler-Bernoulli segment of
:func:`analytic.segments.stiffness` (tested to 1e-11 up to beta l = 100):

>>> import numpy as np
>>> from analytic import segments
>>> EI, mu, k, l = 1.283e7, 119.87, 1e7, 50.0
>>> K, J0 = stiffness(EI, np.inf, 0.0, k, mu, l, np.array([(1e4 * EI / l**4 + k) / mu]))
>>> bool(np.allclose(K, segments.stiffness(np.array([1e4])), rtol=1e-9)), int(J0[0])
(True, 2)
"""
from __future__ import annotations

import math

import numpy as np

# Largest |r| h of a sub-member: T = expm(A h) then has entries within e^2 of one.
SUBMEMBER_REACH = 1.0
# Most doublings: a 1 km segment at sub-members of 0.1 mm.
MAX_LEVELS = 24
_SWAP = np.array([[0.0, 1.0], [1.0, 0.0]])
# exp(X) by the [13/13] Pade approximant after scaling X by 2^-s, ||X 2^-s||_1 <= PADE_THETA:
# the largest 1-norm at which its backward error stays below the unit roundoff (Higham 2005,
# "The scaling and squaring method for the matrix exponential revisited", SIAM J. Matrix Anal.
# Appl. 26, Table 2.3), with the numerator's coefficients b_j = (26 - j)! 13! / (26! j! (13 - j)!)
# (ibid., eq. 2.2 with m = 13) scaled by 26! / 13!, so that b_13 = 1 and every b_j is an integer.
PADE_THETA = 5.371920351148152
PADE_13 = (64764752532480000.0, 32382376266240000.0, 7771770303897600.0, 1187353796428800.0,
           129060195264000.0, 10559470521600.0, 670442572800.0, 33522128640.0, 1323241920.0,
           40840800.0, 960960.0, 16380.0, 182.0, 1.0)
# The state components (w, theta, M, V) each support fixes.
BC_ROWS = {"pinned": (0, 2), "clamped": (0, 1), "free": (2, 3)}


def state_matrix(EI, S, J, k, mu, omega2, h) -> np.ndarray:
    """A h on the scaled state (w, h theta, h^2 M / EI, h^3 V / EI): (B, 4, 4)."""
    omega2 = np.atleast_1d(np.asarray(omega2, float))
    h = np.broadcast_to(np.asarray(h, float), omega2.shape)
    A = np.zeros((omega2.size, 4, 4))
    A[:, 0, 1] = 1.0
    A[:, 0, 3] = 0.0 if math.isinf(S) else EI / (S * h * h)
    A[:, 1, 2] = 1.0
    A[:, 2, 1] = -J * omega2 * h * h / EI
    A[:, 2, 3] = -1.0
    A[:, 3, 0] = -(mu * omega2 - k) * h**4 / EI
    return A


def largest_wavenumber(EI, S, J, k, mu, omega2) -> np.ndarray:
    """max |r| over the four roots of EI r^4 + b r^2 + c = 0 (b = lambda EI / S + J Omega,
    c = lambda (J Omega / S - 1)): the largest rate at which a free solution grows or turns (1/m)."""
    omega2 = np.atleast_1d(np.asarray(omega2, float))
    lam = mu * omega2 - k
    shear = 0.0 if math.isinf(S) else 1.0 / S
    b = lam * EI * shear + J * omega2
    c = lam * (J * omega2 * shear - 1.0)
    disc = np.sqrt((b * b - 4.0 * EI * c).astype(complex))
    s = np.stack([(-b + disc) / (2 * EI), (-b - disc) / (2 * EI)], axis=1)
    return np.sqrt(np.abs(s).max(axis=1))


def clamped_floor(EI, S, J, k, mu, h) -> np.ndarray:
    """A lower bound of the lowest clamped-clamped omega^2 of a member of length h (module doc)."""
    h = np.asarray(h, float)
    kap2 = (np.pi / h) ** 2
    a = EI * kap2
    rotation = np.inf if J == 0 else a / (2.0 * J)
    bending = (a * kap2 / 2.0 if math.isinf(S) else S * a * kap2 / (2.0 * S + a)) + k
    return np.minimum(rotation, bending / mu)


def levels(EI, S, J, k, mu, length, omega2) -> np.ndarray:
    """Doublings L per frequency: the least with |r| h <= SUBMEMBER_REACH and J0(h) = 0, h = l / 2^L."""
    omega2 = np.atleast_1d(np.asarray(omega2, float))
    reach = largest_wavenumber(EI, S, J, k, mu, omega2) * length / SUBMEMBER_REACH
    L = np.ceil(np.log2(np.maximum(reach, 1.0))).astype(int)
    for _ in range(MAX_LEVELS + 1):
        short = clamped_floor(EI, S, J, k, mu, length / 2.0**L) <= omega2
        if not short.any():
            return L
        L[short] += 1
    raise ValueError("theory segments: sub-members would be shorter than the double-precision limit")


def transfer(A) -> np.ndarray:
    """expm of every matrix of a batch (B, n, n), as array operations over the batch.

    scipy.linalg.expm takes a batch one matrix at a time (a sub-member's 4 x 4 costs ~90 us
    there, most of the global modes' time on a Rayleigh or Timoshenko beam). Here each is
    scaled by 2^-s to 1-norm <= PADE_THETA, r = p(X) / p(-X) with p the [13/13] Pade
    numerator (even and odd parts U, V: r = (V + U) / (V - U)), and squared s times back.
    Agrees with scipy's within a few units of rounding (tests/test_theories.py).
    """
    A = np.asarray(A, float)
    norm = np.abs(A).sum(axis=1).max(axis=1)
    s = np.maximum(0, np.ceil(np.log2(np.maximum(norm, 1e-300) / PADE_THETA))).astype(int)
    X = A * np.exp2(-s)[:, None, None]
    b = PADE_13
    eye = np.broadcast_to(np.eye(A.shape[-1]), A.shape)
    X2 = X @ X
    X4 = X2 @ X2
    X6 = X4 @ X2
    U = X @ (X6 @ (b[13] * X6 + b[11] * X4 + b[9] * X2) + b[7] * X6 + b[5] * X4 + b[3] * X2 + b[1] * eye)
    V = X6 @ (b[12] * X6 + b[10] * X4 + b[8] * X2) + b[6] * X6 + b[4] * X4 + b[2] * X2 + b[0] * eye
    R = np.linalg.solve(V - U, V + U)
    for level in range(1, int(s.max(initial=0)) + 1):
        more = s >= level
        R[more] = R[more] @ R[more]
    return R


def _submember(T) -> np.ndarray:
    T11, T12, T21, T22 = T[:, :2, :2], T[:, :2, 2:], T[:, 2:, :2], T[:, 2:, 2:]
    eye = np.broadcast_to(np.eye(2), T11.shape)
    X = np.linalg.solve(T12, np.concatenate([T11, eye], axis=2))
    t11, inv = X[:, :, :2], X[:, :, 2:]  # T12^-1 T11, T12^-1
    K = np.empty(T.shape)
    K[:, :2, :2] = _SWAP @ t11
    K[:, :2, 2:] = -_SWAP @ inv
    K[:, 2:, :2] = _SWAP @ (T21 - T22 @ t11)
    K[:, 2:, 2:] = _SWAP @ T22 @ inv
    return K


# From the units of a member of length h (EI / h^3 on (w, h theta)) to those of 2h.
_DOUBLED_UNITS = 8.0 / np.outer([1.0, 2.0, 1.0, 2.0], [1.0, 2.0, 1.0, 2.0])


def _double(K) -> tuple[np.ndarray, np.ndarray]:
    """Two equal members in a row -> one, its middle node condensed; and s{D} of that node.

    D = C + A is the middle node's symmetric 2 x 2 stiffness: its inverse by cofactors (forward
    stable for 2 x 2), and its negative eigenvalues by Sylvester's inertia, 1 where det D < 0,
    else 2 where D_00 < 0, else 0 (one call per level for the whole batch: a LAPACK call per
    2 x 2 cost more than the arithmetic).
    """
    A, B, C = K[:, :2, :2], K[:, :2, 2:], K[:, 2:, 2:]
    D = C + A
    det = D[:, 0, 0] * D[:, 1, 1] - D[:, 0, 1] * D[:, 1, 0]
    if np.any(det == 0.0):  # a middle node exactly at a clamped frequency: as LAPACK refuses it
        raise np.linalg.LinAlgError("theory segments: singular middle node")
    inverse = np.empty(D.shape)
    inverse[:, 0, 0], inverse[:, 1, 1] = D[:, 1, 1], D[:, 0, 0]
    inverse[:, 0, 1], inverse[:, 1, 0] = -D[:, 0, 1], -D[:, 1, 0]
    inverse /= det[:, None, None]
    Bt = np.swapaxes(B, 1, 2)
    DBt, DB = inverse @ Bt, inverse @ B
    out = np.empty(K.shape)
    out[:, :2, :2] = A - B @ DBt
    out[:, :2, 2:] = -B @ DB
    out[:, 2:, :2] = -Bt @ DBt
    out[:, 2:, 2:] = C - Bt @ DB
    out *= _DOUBLED_UNITS
    negative = np.where(det < 0.0, 1, np.where(D[:, 0, 0] < 0.0, 2, 0))
    return 0.5 * (out + np.swapaxes(out, 1, 2)), negative


def stiffness(EI, S, J, k, mu, length, omega2) -> tuple[np.ndarray, np.ndarray]:
    """The segment's dynamic stiffness (B, 4, 4) in units of EI / l^3 on (w, l theta), and J0 (B,)."""
    omega2 = np.atleast_1d(np.asarray(omega2, float))
    L = levels(EI, S, J, k, mu, length, omega2)
    # every frequency's sub-member at once, then the doublings level by level: frequency b
    # joins at level max(L) - L_b, so that all end together (one call per level, not per depth)
    K = _submember(transfer(state_matrix(EI, S, J, k, mu, omega2, length / 2.0**L)))
    K = 0.5 * (K + np.swapaxes(K, 1, 2))
    J0 = np.zeros(omega2.size, int)
    deepest = int(L.max(initial=0))
    for level in range(deepest):
        sel = np.flatnonzero(L >= deepest - level)
        K[sel], negative = _double(K[sel])
        J0[sel] = 2 * J0[sel] + negative
    return K, J0
