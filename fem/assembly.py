"""Global matrices as scipy.sparse CSR, with the end supports applied.

Beam, mass, foundation and damping matrices are assembled from the element
matrices of :mod:`fem.elements`; supports remove DOFs (pinned: w; clamped: w, w').
The free DOFs keep the node order, so every matrix has half-bandwidth 3.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from cases import Case, CaseError
from cases import free_dofs as _free_dofs

from . import beam_element, elements
from .mesh import Mesh

MASS = ("consistent", "lumped")
FOUNDATION = ("consistent", "nodal")


@dataclass(frozen=True)
class System:
    mesh: Mesh
    K: sp.csr_matrix  # beam + foundation stiffness on the free DOFs
    M: sp.csr_matrix
    C: sp.csr_matrix | None
    free: np.ndarray  # global DOF index of each free DOF
    options: dict
    observe: sp.csr_matrix | None = None  # free DOFs -> w at mesh.x (None: Hermite nodal w)
    observe_slope: sp.csr_matrix | None = None  # free DOFs -> w' at mesh.x
    space: object = None  # the spline space (splines only)
    element: object = None  # the beam theory's element (fem.beam_element); None: splines

    @property
    def to_free(self) -> np.ndarray:
        """Each DOF's index among the free DOFs, -1 where constrained: the mesh's Hermite DOFs, or
        the spline space's coefficients for the spline element."""
        return free_index(self.mesh.n_dofs if self.space is None else self.space.size, self.free)


def free_index(n_dofs: int, free: np.ndarray) -> np.ndarray:
    """Each of n_dofs DOFs' index among the ``free`` ones (their global indices), -1 where
    constrained: a global DOF d is free DOF free_index(n, free)[d].

    >>> free_index(5, np.array([1, 2, 4])).tolist()
    [-1, 0, 1, -1, 2]
    """
    out = np.full(n_dofs, -1)
    out[free] = np.arange(free.size)
    return out


def _assemble(mesh: Mesh, blocks: np.ndarray, n_dofs: int) -> sp.csr_matrix:
    dofs = 2 * np.arange(mesh.n_elements)[:, None] + np.arange(4)[None, :]
    rows = np.broadcast_to(dofs[:, :, None], blocks.shape).ravel()
    cols = np.broadcast_to(dofs[:, None, :], blocks.shape).ravel()
    return sp.coo_matrix((blocks.ravel(), (rows, cols)), shape=(n_dofs, n_dofs)).tocsr()


def free_dofs(case: Case, mesh: Mesh) -> np.ndarray:
    return _free_dofs(mesh.n_dofs, (case.supports.left, case.supports.right))


def damping(case: Case, M, K, dashpots, method: str = "fem"):
    """The damping matrix of the case's kind: ``dashpots(c)`` for distributed dashpots c (the
    discretisation's own pattern), alpha M + beta K for Rayleigh, None for none."""
    d = case.damping
    if d.kind == "none":
        return None
    if d.kind == "viscous":
        return dashpots(d.c)
    if d.kind == "rayleigh":
        return d.alpha * M + d.beta * K
    raise CaseError(f"{method}: damping kind {d.kind!r} cannot be represented "
                    "(modal log decrement is for the analytic methods; use c or alpha/beta)")


def system(case: Case, mesh: Mesh, mass: str = "consistent", foundation: str = "consistent",
           method: str = "fem") -> System:
    """The matrices of the beam's theory (:mod:`fem.beam_element`) on the mesh."""
    element = beam_element.for_beam(case.beam)
    n = mesh.n_dofs
    Kb = _assemble(mesh, element.stiffness(mesh.h), n)
    if foundation == "consistent":
        blocks = element.translational(mesh.k, mesh.h)
        blocks[mesh.graded] = element.translational(mesh.k_gauss, mesh.h[mesh.graded])
        Kf = _assemble(mesh, blocks, n)
    elif foundation == "nodal":
        Kf = _assemble(mesh, elements.lumped_mass(mesh.k, mesh.h), n)
    else:
        raise CaseError(f"numerics.{method}.foundation: must be consistent or nodal, got {foundation!r}")
    if mass == "consistent":
        M = _assemble(mesh, element.translational(np.full(mesh.n_elements, case.beam.mu), mesh.h)
                      + element.rotary(mesh.h), n)
    elif mass == "lumped":
        M = _assemble(mesh, elements.lumped_mass(case.beam.mu, mesh.h, case.beam.rotary_inertia), n)
    else:
        raise CaseError(f"numerics.{method}.mass: must be consistent or lumped, got {mass!r}")
    K = Kb + Kf
    C = damping(case, M, K, lambda c: _assemble(mesh, element.translational(np.full(mesh.n_elements, c), mesh.h), n),
                method)
    free = free_dofs(case, mesh)
    pick = lambda A: None if A is None else A[free][:, free].tocsr()  # noqa: E731
    return System(mesh, pick(K), pick(M), pick(C), free, {"mass": mass, "foundation": foundation},
                  element=element)


# The upper band of the beam's matrices: two DOFs a node coupled to the next node's (Hermite
# and Timoshenko elements, four DOFs an element), or a C2 cubic spline's four overlapping functions.
BAND = 3


# The marches' matrix-vector products stay CSR (scipy.sparse), not BLAS's symmetric banded
# dsbmv on this band, whose column-by-column kernel is the slower at every size measured
# (2026-12-24, one core of an AMD EPYC Zen 1): 800 DOFs 21.5 us against 28.9 us, 1692 DOFs 33.8
# against 45.5, 6844 DOFs (case study 2's vehicle mesh) 190 against 384.


def to_banded(A: sp.spmatrix, bandwidth: int = BAND) -> np.ndarray:
    """Upper banded storage for scipy.linalg.cholesky_banded: ab[u + i - j, j] = A[i, j]."""
    A = A.tocoo()
    keep = (A.col >= A.row) & (A.col - A.row <= bandwidth)
    ab = np.zeros((bandwidth + 1, A.shape[0]))
    np.add.at(ab, (bandwidth + A.row[keep] - A.col[keep], A.col[keep]), A.data[keep])
    return ab
