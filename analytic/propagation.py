"""The exact moving-force pass: modal coordinates under a moving force on a uniform time grid,
evaluated over whole blocks of steps as array operations (eq. 8).

A single moving force acts on one segment at a time, so the grid's span splits into
intervals, each with at most one pass (:func:`analytic.modal.load_path`) acting. On an
interval starting at t0 from the state (q0, q0') every mode's coordinate is, exactly,

    q(t0 + tau) = free(q0, q0', tau) + P Re sum_m c_m exp(e_m + s_m tau) * g_m(tau),

the free vibration of the state (:func:`analytic.duhamel.free`) plus the forced response
from rest to the pass's exponential forcing (:func:`analytic.duhamel.forced`, whose
divided differences stay exact at resonance, including an undamped track above v_cr).
The interval's grid times tau_i = delta + i dt are cut into blocks of B steps. The state
at each block's start comes from the closed form above (J evaluations), and inside a block
the same identity applied from the block's start gives, for i = 0 .. B - 1,

    q(tau_j + i dt) = (C + a S)(i dt) q_j + S(i dt) q_j'
                      + P Re sum_m [c_m exp(e_m + s_m (tau_j + A_m))] K_m(i dt),
    K_m(tau) = forced response to exp(s_m (tau - A_m)) from rest,

because the forced response is linear in the forcing's amplitude and invariant under a
shift of time. The free kernels (N, B) and K (N, m, B) are the same for every block of a
pass, so a pass of n steps costs O(sqrt n) closed-form evaluations and one batched matrix
product over the blocks, with no Python statement per step. The anchor A_m is 0 for a
decaying term and (B - 1) dt for a growing one (Re s > 0, a hyperbolic term on its way to
the end it is anchored at): both factors then have modulus at most 1 over the block (the
scaled forms of :mod:`analytic.modal`), so nothing overflows however long the block.

>>> import numpy as np
>>> from cases import load
>>> from analytic import global_modes, modal
>>> case = load("case_study_2")
>>> ms = global_modes.damped_modes(case, 40).modes
>>> grid = modal.coordinates_on_grid(ms, case, 100.0, 1e-3, 400)
>>> exact = modal.coordinates(ms, case, 100.0, 1e-3 * np.arange(401))
>>> bool(np.abs(grid - exact).max() < 1e-12 * np.abs(exact).max())
True
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import duhamel

# Complex temporaries (modes x terms x times) evaluated at once: 4e6 complex numbers are 64 MB,
# far below memory and large enough to vectorise (as modal.COORDINATE_CHUNK).
CHUNK = 4e6
# Intervals of at most this many grid times take the closed form at every time: the blocks'
# kernels would cost as much.
DIRECT_TIMES = 32


@dataclass(frozen=True)
class Pass:
    """The force's passage over one segment: its modal force is Re sum_m c exp(e0 + s tau),
    tau from t_in, while t_in <= t <= t_out (all (N, m) arrays but the times)."""

    c: np.ndarray
    s: np.ndarray
    e0: np.ndarray
    t_in: float
    t_out: float

    def shifted(self, t: float) -> np.ndarray:
        """The forcing's exponent at time t (>= t_in): e0 + s (t - t_in)."""
        return self.e0 + self.s * (t - self.t_in)


def intervals(path: list[Pass], t0: float = 0.0):
    """The timeline from t0 on as (start, end, the pass acting or None): consecutive, the last
    one open-ended (end = inf)."""
    out, now = [], t0
    for p in path:
        if p.t_out <= now:
            continue
        if p.t_in > now:
            out.append((now, p.t_in, None))
            now = p.t_in
        out.append((now, p.t_out, p))
        now = p.t_out
    out.append((now, math.inf, None))
    return out


def closed_form(modes, P: float, q0, dq0, t0: float, active: Pass | None, tau, velocity: bool = False):
    """(q, q') at t0 + tau (tau >= 0, (T,)) from the state (q0, q0') at t0, ``active`` the only
    pass acting over the times asked (or None: free vibration). (N, T) each; q' only with
    ``velocity`` (else None)."""
    tau = np.asarray(tau, float)
    a, w2 = modes.a[:, None], modes.omega2[:, None]
    q, dq = duhamel.free(q0[:, None], dq0[:, None], a, w2, tau[None, :])
    if active is None:
        return q, (dq if velocity else None)
    e = active.shifted(t0)
    step = max(1, int(CHUNK // max(1, active.c.size)))
    for lo in range(0, tau.size, step):
        sel = slice(lo, lo + step)
        fq, fv = duhamel.forced(active.s[:, :, None], e[:, :, None], a[:, :, None], w2[:, :, None],
                                tau[None, None, sel])
        q[:, sel] += P * np.einsum("nm,nmt->nt", active.c, fq).real
        if velocity:
            dq[:, sel] += P * np.einsum("nm,nmt->nt", active.c, fv).real
    return q, (dq if velocity else None)


def uniform(modes, P: float, q0, dq0, t0: float, active: Pass | None, delta: float, dt: float, n: int,
            velocity: bool = False):
    """q (and with ``velocity`` q') at t0 + delta + i dt, i < n, (N, n) each: by blocks of B steps
    (the module's identity, and its time derivative for q'), the closed form at the blocks'
    starts and at a last partial block."""
    if n <= DIRECT_TIMES:
        q, dq = closed_form(modes, P, q0, dq0, t0, active, delta + dt * np.arange(n), velocity)
        return (q, dq) if velocity else q
    B = int(math.ceil(math.sqrt(n)))
    J = n // B
    N = modes.count
    out = np.empty((N, n))
    dout = np.empty((N, n)) if velocity else None
    starts = delta + dt * B * np.arange(J)
    qj, dqj = closed_form(modes, P, q0, dq0, t0, active, starts, velocity=True)  # (N, J)
    i_dt = dt * np.arange(B)
    a, w2 = modes.a[:, None], modes.omega2[:, None]
    Fq, Fv, Gq, Gv = duhamel.transitions(a, w2, i_dt[None, :])  # (N, B): the free state's share at i dt, q and q' rows
    if active is not None:
        anchor = np.where(active.s.real > 0.0, (B - 1) * dt, 0.0)  # (N, m)
        K, Kv = duhamel.forced(active.s[:, :, None], (-active.s * anchor)[:, :, None], modes.a[:, None, None],
                               modes.omega2[:, None, None], i_dt[None, None, :])  # (N, m, B) each
        e = active.shifted(t0)
    rows = max(1, int(CHUNK // max(1, N * B * (1 if active is None else active.c.shape[1]))))
    for j0 in range(0, J, rows):
        j1 = min(J, j0 + rows)
        block = qj[:, j0:j1, None] * Fq[:, None, :] + dqj[:, j0:j1, None] * Fv[:, None, :]  # (N, J', B)
        if velocity:
            dblock = qj[:, j0:j1, None] * Gq[:, None, :] + dqj[:, j0:j1, None] * Gv[:, None, :]
        if active is not None:
            weight = active.c[:, :, None] * np.exp(e[:, :, None] + active.s[:, :, None] *
                                                   (starts[None, None, j0:j1] + anchor[:, :, None]))  # (N, m, J')
            weight = weight.transpose(0, 2, 1)
            block += P * np.matmul(weight, K).real
            if velocity:
                dblock += P * np.matmul(weight, Kv).real
        out[:, j0 * B:j1 * B] = block.reshape(N, -1)
        if velocity:
            dout[:, j0 * B:j1 * B] = dblock.reshape(N, -1)
    if J * B < n:
        q, dq = closed_form(modes, P, q0, dq0, t0, active, delta + dt * np.arange(J * B, n), velocity)
        out[:, J * B:] = q
        if velocity:
            dout[:, J * B:] = dq
    return (out, dout) if velocity else out


def on_grid(modes, P: float, path: list[Pass], dt: float, steps: int, initial, project=None,
            velocity: bool = False, first: int = 0):
    """P q_j(k dt), k = first .. steps, under the force P along ``path``, from the state
    ``initial`` = (q, q') at t = 0 (in the units of P q): (N, steps + 1 - first), or project @ q
    for an (R, N) ``project``; with ``velocity`` the pair (q, q'). The grid before ``first`` is
    never evaluated: the state crosses it interval by interval, in closed form."""
    t = dt * np.arange(steps + 1)
    q0, dq0 = (np.asarray(s, float) for s in initial)
    rows = modes.count if project is None else project.shape[0]
    out = np.empty((rows, steps + 1 - first))
    dout = np.empty((rows, steps + 1 - first)) if velocity else None
    # grid times per evaluation: the (modes x times) result stays within the chunk
    most = max(DIRECT_TIMES, int(CHUNK // max(1, modes.count)))
    for lo, hi, active in intervals(path):
        k0, k1 = np.searchsorted(t, lo, "left"), np.searchsorted(t, hi, "left")
        for a in range(max(k0, first), k1, most):
            b = min(k1, a + most)
            got = uniform(modes, P, q0, dq0, lo, active, t[a] - lo, dt, b - a, velocity)
            q, dq = got if velocity else (got, None)
            out[:, a - first:b - first] = q if project is None else project @ q
            if velocity:
                dout[:, a - first:b - first] = dq if project is None else project @ dq
        if math.isfinite(hi) and k1 <= steps:
            q, dq = closed_form(modes, P, q0, dq0, lo, active, [hi - lo], velocity=True)
            q0, dq0 = q[:, 0], dq[:, 0]
    return (out, dout) if velocity else out
