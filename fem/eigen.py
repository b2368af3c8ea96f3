"""FE eigen-analysis: the whole spectrum (dense generalised problem) or the lowest n
(sparse shift-invert), with nodal mode shapes normalised to unit modal mass.

With lumped mass the rotations carry no inertia; they are condensed out exactly
(massless DOFs) before the dense solve.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.sparse.linalg

from .assembly import System


@dataclass
class Spectrum:
    omega: np.ndarray  # rad/s, ascending
    w: np.ndarray  # (modes, nodes): nodal deflections, unit modal mass
    x: np.ndarray  # node positions from the left end
    element_sizes: np.ndarray  # m, each element's (the mesh the spectrum is of)
    dofs: int  # free degrees of freedom of the system (its largest number of modes)


# Eigenpairs one shift-invert Lanczos call finds (a slice of the spectrum). ARPACK's work grows
# as n ncv^2 with ncv = 2 k + 1 Lanczos vectors, so many modes come cheaper in slices: the lowest
# 520 of case study 1's 6400 DOFs took 7.0 s in one call and 0.44 s a slice of 130 (one BLAS
# thread; a slice of 65 cost as much as one of 130, the factorisation's and restarts' share).
SLICE = 180
# A slice's shift is where the eigenvalue SLICE_ADVANCE x SLICE places above the highest found
# is predicted, by the power law lambda ~ n^p through the last half slice found (a beam's
# lambda = omega^2 grows as n^4 towards the shear-free limit, so the spacing grows as one goes
# up: a shift by mean spacing advanced a quarter slice a call). Its window of SLICE nearest
# eigenvalues then reaches below the highest found, as the slices' union needs.
SLICE_ADVANCE = 0.5
# Halvings of a shift that overshot (its window did not reach the highest found) before giving up.
SLICE_RETRIES = 30
# Eigenvalues of two slices within this relative distance are the same one if their shapes
# are (M-inner product above one half), else a close pair.
SLICE_SAME = 1e-8


def lowest(K, M, count: int):
    """The lowest ``count`` eigenpairs of K phi = lambda M phi (K, M sparse symmetric, K positive
    definite): ascending values and M-orthonormal vectors (n, count), by shift-invert Lanczos in
    slices of SLICE.

    The first slice is the SLICE eigenvalues nearest 0, the lowest. A later slice at shift
    sigma holds the SLICE nearest sigma, which are every eigenvalue within its radius r: a
    contiguous run. Its shift is placed so that sigma - r lies below the highest eigenvalue
    found (halved towards it until it does), so the runs overlap and their union has no gap;
    the overlap's eigenvalues, known already, are dropped by value and shape.
    """
    first = min(count, SLICE)
    vals, vecs = _slice(K, M, first, 0.0)
    while vals.size < count:
        top, n = vals[-1], vals.size
        run = max(2, min(n, SLICE) // 2)
        power = np.log(top / vals[-run]) / np.log(n / (n - run + 1.0))
        shift = top * ((n + SLICE_ADVANCE * SLICE) / n) ** power
        for _ in range(SLICE_RETRIES):
            more, shapes = _slice(K, M, SLICE, shift)
            if more[0] <= top:
                break
            shift = top + 0.5 * (shift - top)
        else:
            raise RuntimeError("fem: the spectrum's slices do not overlap (a bug)")
        near = np.abs(more[:, None] - vals[None, :]) <= SLICE_SAME * top  # (new, known)
        overlap = np.abs(shapes.T @ (M @ vecs)) > 0.5  # the same shape
        new = ~(near & overlap).any(axis=1) & (more >= vals[0])
        vals = np.concatenate([vals, more[new]])
        vecs = np.concatenate([vecs, shapes[:, new]], axis=1)
        order = np.argsort(vals, kind="stable")
        vals, vecs = vals[order], vecs[:, order]
    return vals[:count], vecs[:, :count]


def _slice(K, M, k: int, shift: float):
    """The k eigenpairs nearest ``shift``, ascending."""
    vals, vecs = scipy.sparse.linalg.eigsh(K, k=k, M=M, sigma=shift, which="LM")
    order = np.argsort(vals)
    return vals[order], vecs[:, order]


def spectrum(sysm: System, count: int | None = None) -> Spectrum:
    n = sysm.K.shape[0]
    if count is not None and count < n // 2 and n > 400:
        vals, vecs = lowest(sysm.K.tocsc(), sysm.M.tocsc(), count)
    else:
        K, M = sysm.K.toarray(), sysm.M.toarray()
        massless = np.flatnonzero(np.abs(np.diag(M)) == 0)
        if massless.size:
            keep = np.setdiff1d(np.arange(n), massless)
            Kc = K[np.ix_(keep, keep)] - K[np.ix_(keep, massless)] @ np.linalg.solve(
                K[np.ix_(massless, massless)], K[np.ix_(massless, keep)])
            vals, vk = scipy.linalg.eigh(Kc, M[np.ix_(keep, keep)])
            vecs = np.zeros((n, vals.size))
            vecs[keep] = vk
            vecs[massless] = -np.linalg.solve(K[np.ix_(massless, massless)], K[np.ix_(massless, keep)] @ vk)
        else:
            vals, vecs = scipy.linalg.eigh(K, M)
        if count is not None:
            vals, vecs = vals[:count], vecs[:, :count]
    order = np.argsort(vals)
    vals, vecs = vals[order], vecs[:, order]
    vecs = vecs / np.sqrt(np.einsum("im,im->m", vecs, sysm.M @ vecs))
    omega = np.sqrt(np.maximum(vals, 0.0))
    if sysm.observe is not None:  # splines: w at the breaks from the control points
        return Spectrum(omega, (sysm.observe @ vecs).T, sysm.mesh.x, sysm.mesh.h, int(sysm.free.size))
    full = np.zeros((sysm.mesh.n_dofs, vals.size))
    full[sysm.free] = vecs
    return Spectrum(omega, full[0::2].T, sysm.mesh.x, sysm.mesh.h, int(sysm.free.size))
