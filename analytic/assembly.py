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


# From this many segments the continuity and stiffness matrices are factored banded, each
# frequency's LU or LDL^T in O(S), not dense in O(S^3) (measured on 500 frequencies: 3 segments
# 0.017 s dense against 0.020 s banded, 6 even, 14 segments 0.15 s against 0.036 s). Below it
# the dense factorisations stay, and a uniform case's modes keep their bits.
BANDED_SEGMENTS = 6
# The half-bandwidth of the assembled stiffness: a segment joins its two nodes' four DOFs.
STIFFNESS_BAND = 3


def segment_blocks(EI, ks, lengths, t, l_ref):
    """Every segment's dynamic stiffness (B, S, 4, 4) in l_ref^3 / EI units on (w, l_ref w'),
    the clamped-segment counts J0 (B,), and p (B, S), at every excess t at once.

    The frequency enters as the excess t = mu omega^2 - k_ref (N/m^2, k_ref = min k), so
    p = (t + k_ref - k) l^4 / EI keeps full relative accuracy for the modes just above
    sqrt(k/mu), where mu omega^2 - k would cancel. ``lengths`` is (S,) or (B, S).
    """
    t = np.atleast_1d(np.asarray(t, float))
    B, S = t.size, len(ks)
    k_ref = min(ks)
    lengths = np.broadcast_to(np.asarray(lengths, float), (B, S))
    p_all = (t[:, None] + (k_ref - np.asarray(ks, float))[None, :]) * lengths**4 / EI
    blocks = segments.stiffness(p_all.ravel()).reshape(B, S, 4, 4)
    ones = np.ones((B, S))
    r = np.stack([ones, lengths / l_ref, ones, lengths / l_ref], axis=-1)
    blocks = blocks * (r[..., :, None] * r[..., None, :]) * ((l_ref / lengths) ** 3)[..., None, None]
    return blocks, segments.clamped_count(p_all).sum(axis=1), p_all


def assemble(EI, ks, lengths, t, supports, l_ref):
    """Reduced dynamic stiffness (B, n, n), clamped-segment counts J0 (B,), and p (B, S)
    (:func:`segment_blocks`, assembled dense)."""
    blocks, J0, p_all = segment_blocks(EI, ks, lengths, t, l_ref)
    B, S = p_all.shape
    K = np.zeros((B, 2 * (S + 1), 2 * (S + 1)))
    for i in range(S):  # a node's entries are the sum of its two segments' (exact in either order)
        K[:, 2 * i:2 * i + 4, 2 * i:2 * i + 4] += blocks[:, i]
    keep = free_dofs(S + 1, supports)
    return K[:, keep][:, :, keep], J0, p_all


def assemble_band(blocks, supports) -> np.ndarray:
    """The reduced dynamic stiffness in upper band storage (B, n, STIFFNESS_BAND + 1),
    band[:, i, d] = K[i, i + d], from :func:`segment_blocks`' blocks."""
    B, S = blocks.shape[:2]
    keep = free_dofs(S + 1, supports)
    reduced = np.full(2 * (S + 1), -1)
    reduced[keep] = np.arange(keep.size)
    band = np.zeros((B, keep.size, STIFFNESS_BAND + 1))
    a, b = np.triu_indices(4)
    for i in range(S):
        rows, cols = reduced[2 * i + a], reduced[2 * i + b]
        kept = (rows >= 0) & (cols >= 0)
        band[:, rows[kept], cols[kept] - rows[kept]] += blocks[:, i, a[kept], b[kept]]
    return band


def upper_band(K: np.ndarray, width: int) -> np.ndarray:
    """Upper band storage (B, n, width + 1) of symmetric matrices K (B, n, n) of that half-bandwidth."""
    n = K.shape[1]
    band = np.zeros(K.shape[:2] + (width + 1,))
    for d in range(min(width, n - 1) + 1):
        band[:, :n - d, d] = np.diagonal(K, d, axis1=1, axis2=2)
    return band


def negative_pivots(band: np.ndarray) -> np.ndarray:
    """Negative eigenvalues (B,) of symmetric banded matrices (upper band storage, (B, n, w + 1)),
    by Sylvester's law of inertia: the negative pivots of their LDL^T, eliminated without
    interchanges as Wittrick and Williams count them (an exact zero pivot, a frequency at which
    the beam cut after that DOF is clamped there and resonant, counts as positive). O(n w^2) a
    matrix, vectorised over the batch."""
    U = band.copy()
    B, n, w1 = U.shape
    negative = np.zeros(B, int)
    for j in range(n):
        pivot = U[:, j, 0]
        negative += pivot < 0.0
        safe = np.where(pivot == 0.0, np.finfo(float).tiny, pivot)
        row = U[:, j, 1:]  # K[j, j + 1 .. j + w]
        for a in range(1, min(w1, n - j)):  # the trailing rows j + a: K[j+a, j+c] -= K[j, j+a] K[j, j+c] / pivot
            U[:, j + a, :w1 - a] -= (row[:, a - 1] / safe)[:, None] * row[:, a - 1:]
    return negative


def count_below(EI, ks, lengths, t, supports, l_ref):
    """Wittrick-Williams: the exact number of natural frequencies below each excess t (the
    stiffness's negative eigenvalues by LDL^T from BANDED_SEGMENTS segments, else dense)."""
    if len(ks) >= BANDED_SEGMENTS:
        blocks, J0, _ = segment_blocks(EI, ks, lengths, t, l_ref)
        return J0 + negative_pivots(assemble_band(blocks, supports)), J0
    K, J0, _ = assemble(EI, ks, lengths, t, supports, l_ref)
    neg = (np.linalg.eigvalsh(K) < 0).sum(axis=1) if K.shape[1] else 0
    return J0 + neg, J0
