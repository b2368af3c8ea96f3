"""Modal assurance criterion, one-to-one assignment and mode-order swaps.

>>> import numpy as np
>>> phi = np.eye(4)
>>> swaps(assign(mac(phi, phi[[1, 0, 2, 3]])))["pairs"]
[[1, 2], [2, 1]]
"""
from __future__ import annotations

import numpy as np
from scipy.optimize import linear_sum_assignment


def mac(reference: np.ndarray, other: np.ndarray, weights=None) -> np.ndarray:
    """MAC (n_ref, n_other) of mode shapes given as rows, optionally mass-weighted."""
    a = np.asarray(reference, float)
    b = np.asarray(other, float)
    wgt = np.ones(a.shape[1]) if weights is None else np.asarray(weights, float)
    cross = (a * wgt) @ b.T
    na = np.einsum("ij,ij,j->i", a, a, wgt)
    nb = np.einsum("ij,ij,j->i", b, b, wgt)
    return cross**2 / np.outer(na, nb)


def assign(M: np.ndarray) -> np.ndarray:
    """Optimal one-to-one match (linear_sum_assignment on the MAC): partner[i] of reference mode i."""
    rows, cols = linear_sum_assignment(-M)
    partner = np.full(M.shape[0], -1)
    partner[rows] = cols
    return partner


def swaps(partner: np.ndarray, M: np.ndarray | None = None, weak: float = 0.9) -> dict:
    """Reference modes whose partner sits elsewhere in the other set's order (1-based)."""
    idx = np.arange(partner.size)
    moved = np.flatnonzero((partner >= 0) & (partner != idx))
    out = {"count": int(moved.size),
           "pairs": [[int(i + 1), int(partner[i] + 1)] for i in moved],
           "lowest_swapped": int(moved[0] + 1) if moved.size else None}
    if M is not None:
        matched = np.flatnonzero(partner >= 0)
        values = M[matched, partner[matched]]
        out["weak"] = [[int(i + 1), int(partner[i] + 1), float(v)] for i, v in zip(matched, values) if v < weak]
    return out
