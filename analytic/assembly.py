"""Assembly of segment dynamic stiffnesses into the beam's, with end supports.

Global DOFs per node are (w, l_ref w'), node 0 at the left end; each segment
block is rescaled from its own units (EI / l^3 on (w, l w')) to l_ref^3 / EI
units on (w, l_ref w'). Batched: B frequencies (and, for the static solutions
with an extra node under the load, B sets of segment lengths) at once.
"""
from __future__ import annotations

import numpy as np

from cases import free_dofs as _free_dofs

from . import segments


def free_dofs(n_nodes: int, supports) -> np.ndarray:
    """Indices of the unconstrained global DOFs ((w, l_ref w') at every node)."""
    return _free_dofs(2 * n_nodes, supports)


def assemble(EI, ks, lengths, t, supports, l_ref):
    """Reduced dynamic stiffness (B, n, n), clamped-segment counts J0 (B,), and p (B, S).

    The frequency enters as the excess t = mu omega^2 - k_ref (N/m^2, k_ref = min k), so
    p = (t + k_ref - k) l^4 / EI keeps full relative accuracy for the modes just above
    sqrt(k/mu), where mu omega^2 - k would cancel. ``lengths`` is (S,) or (B, S).
    """
    t = np.atleast_1d(np.asarray(t, float))
    B = t.size
    k_ref = min(ks)
    lengths = np.broadcast_to(np.asarray(lengths, float), (B, len(ks)))
    S = len(ks)
    K = np.zeros((B, 2 * (S + 1), 2 * (S + 1)))
    J0 = np.zeros(B, int)
    p_all = np.empty((B, S))
    for i, k in enumerate(ks):
        l = lengths[:, i]
        p = (t + (k_ref - k)) * l**4 / EI
        p_all[:, i] = p
        Ki = segments.stiffness(p)
        r = np.stack([np.ones(B), l / l_ref, np.ones(B), l / l_ref], axis=1)
        Ki = Ki * (r[:, :, None] * r[:, None, :]) * ((l_ref / l) ** 3)[:, None, None]
        K[:, 2 * i:2 * i + 4, 2 * i:2 * i + 4] += Ki
        J0 += segments.clamped_count(p)
    keep = free_dofs(S + 1, supports)
    return K[:, keep][:, :, keep], J0, p_all


def count_below(EI, ks, lengths, t, supports, l_ref):
    """Wittrick-Williams: the exact number of natural frequencies below each excess t."""
    K, J0, _ = assemble(EI, ks, lengths, t, supports, l_ref)
    neg = (np.linalg.eigvalsh(K) < 0).sum(axis=1) if K.shape[1] else 0
    return J0 + neg, J0
