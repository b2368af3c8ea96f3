"""Newmark time integration (average acceleration by default, HHT-alpha optional).

The effective stiffness a0 M + (1 + alpha)(K + a1 C) is factorised once (banded
Cholesky); each step costs three sparse products and one banded solve, O(DOFs).
What a run records is up to its observers (:mod:`fem.observers`): snapshots between
steps (cubic Hermite interpolation of the displacement/velocity pair), the envelope
of w over the passage, the discrete energy.

Newmark's scheme (Newmark 1959):

    u_{n+1} = u_n + dt v_n + dt^2 ((1/2 - beta) a_n + beta a_{n+1}),
    v_{n+1} = v_n + dt ((1 - gamma) a_n + gamma a_{n+1}).

Solved for the new acceleration and velocity in terms of du = u_{n+1} - u_n:

    a_{n+1} = a0 du - a2 v_n - a3 a_n,    v_{n+1} = a1 du - a4 v_n - a5 a_n,
    a0 = 1/(beta dt^2), a1 = gamma/(beta dt), a2 = 1/(beta dt), a3 = 1/(2 beta) - 1,
    a4 = gamma/beta - 1, a5 = dt (gamma/(2 beta) - 1).

HHT-alpha (Hilber, Hughes & Taylor 1977) weights the elastic, damping and external
forces between the two ends of the step,

    M a_{n+1} + (1 + alpha)(C v_{n+1} + K u_{n+1}) - alpha (C v_n + K u_n)
        = (1 + alpha) F_{n+1} - alpha F_n,

which with the relations above is Keff du = (1 + alpha) F_{n+1} - alpha F_n - K u_n
+ M (a2 v_n + a3 a_n) + C ((1 + alpha)(a4 v_n + a5 a_n) + alpha v_n), Keff = a0 M +
(1 + alpha)(K + a1 C). For alpha = 0 the step solves for u_{n+1} directly (one product
fewer). Unconditionally stable and second order for alpha in [-1/3, 0] with
beta = (1 - alpha)^2 / 4, gamma = 1/2 - alpha (the defaults), and for alpha = 0 whenever
2 beta >= gamma >= 1/2.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.linalg
import scipy.sparse as sp
import scipy.sparse.linalg
from scipy.linalg import lapack

from cases.result import RATES

from .assembly import BAND, System, to_banded
from .observers import Energy, Envelope, Snapshots

ALPHA_RANGE = (-1.0 / 3.0, 0.0)


@dataclass(frozen=True)
class History:
    times: np.ndarray  # snapshot times
    u: np.ndarray  # (snapshots, free DOFs)
    w_max: np.ndarray  # running max of w per node over the passage (m)
    w_min: np.ndarray
    t_max: np.ndarray  # when each node's max occurs (s)
    t_min: np.ndarray
    energy: np.ndarray | None = None  # discrete energy 1/2 v'Mv + 1/2 u'Ku at every step
    steps: int = 0
    beta: float = 0.25
    gamma: float = 0.5
    # w's time derivatives' envelopes by name ("velocity", "acceleration"): (max, min, t_max, t_min)
    rates: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Coefficients:
    """The a0 .. a5 of the module docstring for one (beta, gamma, dt)."""
    a0: float
    a1: float
    a2: float
    a3: float
    a4: float
    a5: float

    @classmethod
    def of(cls, beta: float, gamma: float, dt: float) -> "Coefficients":
        return cls(1.0 / (beta * dt * dt), gamma / (beta * dt), 1.0 / (beta * dt), 1.0 / (2 * beta) - 1.0,
                   gamma / beta - 1.0, dt * (gamma / (2 * beta) - 1.0))


def hht_parameters(alpha: float, beta=None, gamma=None) -> tuple[float, float]:
    """beta, gamma: HHT's (1 - alpha)^2 / 4 and 1/2 - alpha unless given."""
    if not ALPHA_RANGE[0] <= alpha <= ALPHA_RANGE[1]:
        raise ValueError("HHT alpha must lie in [-1/3, 0]")
    return ((1 - alpha) ** 2 / 4 if beta is None else beta), (0.5 - alpha if gamma is None else gamma)


def integrate(sysm: System, load, dt: float, t_end: float, snapshot_times=(), beta=None, gamma=None,
              alpha=0.0, energy: bool = False, initial=None, envelope_from: float | None = None,
              rates: int = 0) -> History:
    """Integrate over [0, t_end] with step dt under the moving ``load``, from rest or from
    ``initial`` = (u, v) on the free DOFs: snapshots at ``snapshot_times``, the envelope of w
    from ``envelope_from`` on (None: no envelope; its fields are then None) and of its first
    ``rates`` time derivatives, and (``energy``) the discrete energy at every step."""
    beta, gamma = hht_parameters(alpha, beta, gamma)
    snaps = Snapshots(snapshot_times, sysm.K.shape[0])
    env = None if envelope_from is None else Envelope(sysm, envelope_from)
    moving = [] if envelope_from is None else [Envelope(sysm, envelope_from, rate) for rate in range(1, rates + 1)]
    energies = Energy(sysm) if energy else None
    observers = [o for o in (snaps, env, energies) if o is not None] + moving
    steps = march(sysm, load, dt, t_end, observers, beta, gamma, alpha, initial)
    if not snaps.complete:
        raise RuntimeError(f"fem: snapshots after t = {steps * dt} s were not reached (a bug)")
    w_max, w_min, t_max, t_min = (None,) * 4 if env is None else env.nodal()
    return History(snaps.times, snaps.u, w_max, w_min, t_max, t_min, None if energies is None else energies.values(),
                   steps, beta, gamma, {RATES[o.rate]: o.nodal() for o in moving})


def march(sysm: System, load, dt: float, t_end: float, observers, beta: float, gamma: float,
          alpha: float = 0.0, initial=None) -> int:
    """The step loop: every observer's ``step(t1, dt, u, v, u_new, v_new)`` after each step
    (t1 the step's end).
    Returns the number of steps.

    A step is one sparse product (:func:`history_matrix`), a handful of whole-vector operations
    and the banded solve, whose two triangular sweeps are its floor (a chain of dependent rows:
    156 us of a 210 us step on 6400 DOFs).
    """
    K, M, C = sysm.K, sysm.M, sysm.C
    n = K.shape[0]
    co = Coefficients.of(beta, gamma, dt)
    Keff = co.a0 * M + (1 + alpha) * K
    if C is not None:
        Keff = Keff + (1 + alpha) * co.a1 * C
    chol = scipy.linalg.cholesky_banded(to_banded(Keff, BAND), lower=False)
    H = history_matrix(K, M, C, co, alpha)
    steps = int(np.ceil(t_end / dt - 1e-6))
    load_idx, load_val = load.table(dt * np.arange(steps + 1))
    u, v = (np.zeros(n), np.zeros(n)) if initial is None else (np.array(initial[0]), np.array(initial[1]))
    F_old = np.zeros(n + 1)  # the last slot is a sink for unused load entries
    F_new = np.zeros(n + 1)
    np.add.at(F_old, load_idx[0], load_val[0])  # add.at: several loads may share a DOF
    F_old[n] = 0.0
    # initial acceleration: M a(0) = F(0) - K u(0) - C v(0) (zero on DOFs without inertia)
    residual = F_old[:n] if initial is None else F_old[:n] - K @ u - (0.0 if C is None else C @ v)
    acc = _initial_acceleration(M, residual)
    state = np.concatenate([u, v, acc])  # (u, v, a): H's operand; u, v, acc are views of it
    accelerating = [obs for obs in observers if getattr(obs, "rate", 0) == 2]
    for obs in observers:
        if hasattr(obs, "start"):
            obs.start(u, v)
    for obs in accelerating:
        obs.accelerate(0.0, dt, acc)
    for step in range(steps):
        np.add.at(F_new, load_idx[step + 1], load_val[step + 1])
        F_new[n] = 0.0
        Fn = F_new[:n]
        u, v, acc = state[:n], state[n:2 * n], state[2 * n:]
        if alpha == 0.0:  # solve for u_{n+1} directly
            u_new, info = lapack.dpbtrs(chol, Fn + H @ state, lower=0)
            du = u_new - u
        else:
            du, info = lapack.dpbtrs(chol, (1 + alpha) * Fn - alpha * F_old[:n] + H @ state, lower=0)
            u_new = u + du
        new = np.empty(3 * n)  # a fresh state: an observer may hold the last one's views
        new[:n] = u_new
        a_new = new[2 * n:]
        a_new[:] = co.a0 * du - co.a2 * v - co.a3 * acc
        v_new = new[n:2 * n]
        v_new[:] = v + dt * ((1 - gamma) * acc + gamma * a_new)
        for obs in observers:
            obs.step((step + 1) * dt, dt, u, v, new[:n], v_new)
        for obs in accelerating:
            obs.accelerate((step + 1) * dt, dt, a_new)
        state = new
        F_old[load_idx[step]] = 0.0  # clear the four entries of the older vector, then swap
        F_old, F_new = F_new, F_old
    return steps


def history_matrix(K, M, C, co: Coefficients, alpha: float) -> sp.csr_matrix:
    """The step's right-hand side from its start state s = (u_n, v_n, a_n) as one sparse
    (n, 3 n) matrix H (the module docstring's terms; scipy's dispatch of a product costs as much
    as the product itself on a small mesh, so one product a step, not two):

        alpha = 0:  K_eff u_(n+1) = F_(n+1) + H s,
                    H = [a0 M + a1 C,  a2 M + a4 C,  a3 M + a5 C];
        otherwise:  K_eff du = (1 + alpha) F_(n+1) - alpha F_n + H s,
                    H = [-K,  a2 M + ((1 + alpha) a4 + alpha) C,  a3 M + (1 + alpha) a5 C].
    """
    if alpha == 0.0:
        blocks = [co.a0 * M, co.a2 * M, co.a3 * M]
        damping = (co.a1, co.a4, co.a5)
    else:
        blocks = [-K, co.a2 * M, co.a3 * M]
        damping = (0.0, (1 + alpha) * co.a4 + alpha, (1 + alpha) * co.a5)
    if C is not None:
        blocks = [b + d * C if d else b for b, d in zip(blocks, damping)]
    return sp.hstack(blocks, format="csr")


def _initial_acceleration(M, F):
    if not F.any():
        return np.zeros_like(F)
    d = M.diagonal()
    if np.all(d > 0):
        return scipy.sparse.linalg.spsolve(M.tocsc(), F)
    out = np.zeros_like(F)  # lumped: massless rotations take no acceleration
    out[d > 0] = F[d > 0] / d[d > 0]
    return out
