"""Modal superposition under a moving force (eqs 4, 7, 8), for any set of modes
whose shapes are sums of scaled exponentials on each foundation segment.

A :class:`ModeSet` holds, for N modes normalised to unit modal mass
(W_j = 1 in eq. 7), omega_j^2, the modal damping a_j (eq. 9) and, per segment,
the shape terms ``Re sum_m c[j, m] exp(rho[j, m] (xi - anchor[j, m]))`` with
xi the local coordinate. Every term has modulus <= |c| on its segment, so
thousands of modes stay finite.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cases import Case, CaseError

from . import duhamel


@dataclass
class SegmentTerms:
    x0: float  # left end of the segment, from the beam's left end
    x1: float
    c: np.ndarray  # (N, m) complex
    rho: np.ndarray  # (N, m) complex
    anchor: np.ndarray  # (N, m) local coordinate where the term has modulus |c|


@dataclass
class ModeSet:
    omega2: np.ndarray  # (N,)
    a: np.ndarray  # (N,) modal damping, 1/s
    segments: list[SegmentTerms]

    @property
    def count(self) -> int:
        return self.omega2.size

    def truncated(self, n: int) -> "ModeSet":
        return ModeSet(self.omega2[:n], self.a[:n],
                       [SegmentTerms(s.x0, s.x1, s.c[:n], s.rho[:n], s.anchor[:n])
                        for s in self.segments])

    def shapes(self, x, derivative: int = 0) -> np.ndarray:
        """Mode shapes (or their x-derivatives) at x from the left end: (N, len(x))."""
        x = np.asarray(x, float)
        out = np.zeros((self.count, x.size))
        for i, seg in enumerate(self.segments):
            last = i == len(self.segments) - 1
            inside = (x >= seg.x0) & ((x <= seg.x1) if last else (x < seg.x1))
            if not inside.any():
                continue
            xi = x[inside] - seg.x0
            phase = seg.rho[:, :, None] * (xi[None, None, :] - seg.anchor[:, :, None])
            out[:, inside] = np.einsum("nm,nmp->np", seg.c * seg.rho**derivative, np.exp(phase)).real
        return out


def modal_damping(case: Case, omega2: np.ndarray, method: str) -> np.ndarray:
    """a_j of eq. (9) for the damping kinds that keep the modes uncoupled."""
    d = case.damping
    if d.kind == "none":
        return np.zeros_like(omega2)
    if d.kind == "viscous":
        return np.full_like(omega2, d.c / (2.0 * case.beam.mu))
    if d.kind == "log_decrement":
        # omega_bj = theta f_j, f_j = omega_j / (2 pi)
        return d.log_decrement * np.sqrt(omega2) / (2.0 * np.pi)
    raise CaseError(f"{method}: damping kind {d.kind!r} cannot be represented "
                    f"(use none, c or log_decrement; Rayleigh damping is FE-only)")


def load_path(case: Case, v: float):
    """The load's passes over the segments: (segment index, t_in, t_out, xi_in)."""
    edges = np.asarray(case.edges)
    d = case.load.direction
    x = case.load_start
    t = 0.0
    i = case.segment_at(x) if d > 0 else _segment_left_of(case, x)
    passes = []
    while 0 <= i < len(case.foundation):
        x_exit = edges[i + 1] if d > 0 else edges[i]
        dt = abs(x_exit - x) / v
        if dt > 0:
            passes.append((i, t, t + dt, x - edges[i]))
        t += dt
        x = x_exit
        i += d
    return passes


def _segment_left_of(case: Case, x: float) -> int:
    for i, left in enumerate(case.edges[:-1]):
        if x <= case.edges[i + 1] and x > left:
            return i
    return 0


def coordinates(modes: ModeSet, case: Case, v: float, times) -> np.ndarray:
    """Modal coordinates P q_j(t), (N, T), the closed-form eq. (8) segment by segment.

    Each segment contributes its forced response while the load is on it and
    the free vibration from its exit state afterwards (summing states, never
    subtracting large exponentials).
    """
    times = np.atleast_1d(np.asarray(times, float))
    N = modes.count
    a = modes.a[:, None, None]
    w2 = modes.omega2[:, None, None]
    q = np.zeros((N, times.size))
    d = case.load.direction
    for i, t_in, t_out, xi_in in load_path(case, v):
        seg = modes.segments[i]
        s = seg.rho * (d * v)
        e0 = seg.rho * (xi_in - seg.anchor)
        span = t_out - t_in
        qe, dqe = duhamel.forced(s, e0, modes.a[:, None], modes.omega2[:, None], span)
        qe = np.einsum("nm,nm->n", seg.c, qe).real
        dqe = np.einsum("nm,nm->n", seg.c, dqe).real
        tau = times - t_in
        on = (tau >= 0) & (tau <= span)
        if on.any():
            chunk = max(1, int(4e6 // max(1, N * seg.c.shape[1])))
            idx = np.flatnonzero(on)
            for lo in range(0, idx.size, chunk):
                sel = idx[lo:lo + chunk]
                qq, _ = duhamel.forced(s[:, :, None], e0[:, :, None], a, w2, tau[sel][None, None, :])
                q[:, sel] += np.einsum("nm,nmt->nt", seg.c, qq).real
        off = tau > span
        if off.any():
            qf, _ = duhamel.free(qe[:, None], dqe[:, None], modes.a[:, None], modes.omega2[:, None],
                                 tau[off][None, :] - span)
            q[:, off] += qf
    return case.load.P * q


def deflection(modes: ModeSet, case: Case, v: float, x, times) -> np.ndarray:
    """w(x, t) = sum_j phi_j(x) P q_j(t): (len(times), len(x)), m, downward positive."""
    return (modes.shapes(x).T @ coordinates(modes, case, v, times)).T


def tail_estimate(modes: ModeSet, case: Case, v: float, x, times) -> tuple[np.ndarray, float]:
    """Deflection with all modes, and the change from dropping the upper half of
    them as a fraction of the peak |w| (the method's own convergence estimate)."""
    phi = modes.shapes(x)
    q = coordinates(modes, case, v, times)
    w = (phi.T @ q).T
    half = max(1, modes.count // 2)
    w_half = (phi[:half].T @ q[:half]).T
    peak = np.max(np.abs(w)) if w.size else 0.0
    change = float(np.max(np.abs(w - w_half)) / peak) if peak > 0 else 0.0
    return w, change
