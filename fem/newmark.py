"""Newmark time integration (average acceleration by default, HHT-alpha optional).

The effective stiffness a0 M + (1 + alpha)(K + a1 C) is factorised once (banded
Cholesky); each step costs three sparse products and one banded solve, O(DOFs).
Snapshots between steps come from the cubic Hermite interpolant of the
displacement/velocity pair at the two ends of the step (fourth-order, well inside
Newmark's second-order error).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse.linalg
from scipy.linalg import lapack

from .assembly import System, to_banded


@dataclass
class History:
    times: np.ndarray  # snapshot times
    u: np.ndarray  # (snapshots, free DOFs)
    w_max: np.ndarray  # running max of w per node over the passage (m)
    w_min: np.ndarray
    field_t: np.ndarray | None = None
    field_u: np.ndarray | None = None  # (stored steps, free DOFs)
    energy: np.ndarray | None = None  # discrete energy 1/2 v'Mv + 1/2 u'Ku at every step
    steps: int = 0
    beta: float = 0.25
    gamma: float = 0.5


def integrate(sysm: System, load, dt: float, t_end: float, snapshot_times=(), beta=None, gamma=None,
              alpha=0.0, field_every: int = 0, energy: bool = False) -> History:
    """Integrate from rest over [0, t_end] with step dt under the moving ``load``.

    beta, gamma default to HHT's (1 - alpha)^2 / 4 and 1/2 - alpha (average acceleration
    for alpha = 0), which keep the scheme unconditionally stable and second order.
    """
    if not -1.0 / 3.0 <= alpha <= 0.0:
        raise ValueError("HHT alpha must lie in [-1/3, 0]")
    beta = (1 - alpha) ** 2 / 4 if beta is None else beta
    gamma = 0.5 - alpha if gamma is None else gamma
    K, M, C = sysm.K, sysm.M, sysm.C
    n = K.shape[0]
    a0, a1 = 1.0 / (beta * dt * dt), gamma / (beta * dt)
    a2, a3 = 1.0 / (beta * dt), 1.0 / (2 * beta) - 1.0
    a4, a5 = gamma / beta - 1.0, dt * (gamma / (2 * beta) - 1.0)
    Keff = a0 * M + (1 + alpha) * K
    if C is not None:
        Keff = Keff + (1 + alpha) * a1 * C
    chol = scipy.linalg.cholesky_banded(to_banded(Keff), lower=False)
    steps = int(np.ceil(t_end / dt - 1e-6))
    load_idx, load_val = load.table(dt * np.arange(steps + 1))
    u, v = np.zeros(n), np.zeros(n)
    F_old = np.zeros(n + 1)  # the last slot is a sink for unused load entries
    F_new = np.zeros(n + 1)
    np.add.at(F_old, load_idx[0], load_val[0])  # add.at: several loads may share a DOF
    F_old[n] = 0.0
    # initial acceleration from rest: M a(0) = F(0) (zero on DOFs without inertia)
    acc = _initial_acceleration(M, F_old[:n])
    obs = sysm.observe
    if obs is None:  # Hermite: w is a DOF at every node
        wdofs = np.flatnonzero(sysm.free % 2 == 0)
        node_of = sysm.free[wdofs] // 2
    else:
        node_of = np.arange(sysm.mesh.x.size)
    w_max = np.zeros(sysm.mesh.x.size)
    w_min = np.zeros(sysm.mesh.x.size)
    wmax_f, wmin_f = np.zeros(node_of.size), np.zeros(node_of.size)
    snaps = np.sort(np.asarray(snapshot_times, float))
    out = np.zeros((snaps.size, n))
    field_t, field_u = [], []
    energies = []
    si = 0
    for step in range(steps):
        t1 = (step + 1) * dt
        np.add.at(F_new, load_idx[step + 1], load_val[step + 1])
        F_new[n] = 0.0
        Fn = F_new[:n]
        if alpha == 0.0:  # solve for u_{n+1} directly: one product with M (and C)
            rhs = Fn + M @ (a0 * u + a2 * v + a3 * acc)
            if C is not None:
                rhs += C @ (a1 * u + a4 * v + a5 * acc)
            u_new, info = lapack.dpbtrs(chol, rhs, lower=0)
            du = u_new - u
        else:
            rhs = (1 + alpha) * Fn - alpha * F_old[:n] - K @ u + M @ (a2 * v + a3 * acc)
            if C is not None:
                rhs += C @ ((1 + alpha) * (a4 * v + a5 * acc) + alpha * v)
            du, info = lapack.dpbtrs(chol, rhs, lower=0)
            u_new = u + du
        a_new = a0 * du - a2 * v - a3 * acc
        v_new = v + dt * ((1 - gamma) * acc + gamma * a_new)
        t0 = t1 - dt
        while si < snaps.size and snaps[si] <= t1 + 1e-6 * dt:
            s = min(max((snaps[si] - t0) / dt, 0.0), 1.0)
            h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
            h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
            out[si] = h00 * u + h10 * dt * v + h01 * u_new + h11 * dt * v_new
            si += 1
        w_now = u_new[wdofs] if obs is None else obs @ u_new
        np.maximum(wmax_f, w_now, out=wmax_f)
        np.minimum(wmin_f, w_now, out=wmin_f)
        u, v, acc = u_new, v_new, a_new
        F_old[load_idx[step]] = 0.0  # clear the four entries of the older vector, then swap
        F_old, F_new = F_new, F_old
        if field_every and (step + 1) % field_every == 0:
            field_t.append(t1)
            field_u.append(u.copy())
        if energy:
            energies.append(0.5 * v @ (M @ v) + 0.5 * u @ (K @ u))
    if si < snaps.size:
        raise RuntimeError(f"fem: snapshots after t = {steps * dt} s were not reached (a bug)")
    w_max[node_of], w_min[node_of] = wmax_f, wmin_f
    return History(snaps, out, w_max, w_min,
                   np.array(field_t) if field_every else None,
                   np.array(field_u) if field_every else None,
                   np.array(energies) if energy else None, steps, beta, gamma)


def _initial_acceleration(M, F):
    if not F.any():
        return np.zeros_like(F)
    d = M.diagonal()
    if np.all(d > 0):
        return scipy.sparse.linalg.spsolve(M.tocsc(), F)
    out = np.zeros_like(F)  # lumped: massless rotations take no acceleration
    out[d > 0] = F[d > 0] / d[d > 0]
    return out
