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


def spectrum(sysm: System, count: int | None = None) -> Spectrum:
    n = sysm.K.shape[0]
    if count is not None and count < n // 2 and n > 400:
        vals, vecs = scipy.sparse.linalg.eigsh(sysm.K.tocsc(), k=count, M=sysm.M.tocsc(), sigma=0.0,
                                               which="LM")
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
