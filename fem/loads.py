"""Moving-load vectors: the force's nodal equivalents at each time step.

``consistent``: the point force mapped through the shape functions of the beam theory's
element (:mod:`fem.beam_element`) that holds it, at its exact position (forces and moments). ``nodal``: the
whole force on the node nearest to the load, as the paper moved it in ANSYS.
"""
from __future__ import annotations

import numpy as np

from cases import Case, CaseError

from . import beam_element
from .assembly import free_index
from .mesh import Mesh

LOAD_KINDS = ("consistent", "nodal")


class MovingLoad:
    def __init__(self, case: Case, mesh: Mesh, free: np.ndarray, v: float, kind: str = "consistent"):
        if kind not in LOAD_KINDS:
            raise CaseError(f"numerics.fem.load: must be consistent or nodal, got {kind!r}")
        self.kind, self.mesh, self.v = kind, mesh, v
        self.element = beam_element.for_beam(case.beam)
        self.P, self.start, self.d = case.load.P, case.load_start, case.load.direction
        self.t_exit = abs((case.length if self.d > 0 else 0.0) - self.start) / v
        self.n_free = free.size
        self.to_free = free_index(mesh.n_dofs, free)

    def position(self, t):
        return self.start + self.d * self.v * np.asarray(t, float)

    def table(self, times):
        """Load vectors at many times at once: free-DOF indices (T, 4) and values (T, 4).

        Unused slots (constrained DOFs, the nodal kind's other three, the load off the
        beam) point at the sink index ``n_free``, so a step only scatters four numbers.
        """
        times = np.asarray(times, float)
        on = (times >= 0) & (times <= self.t_exit * (1 + 1e-12))
        x = np.clip(self.position(times), 0.0, self.mesh.x[-1])
        if self.kind == "nodal":
            right = np.clip(np.searchsorted(self.mesh.x, x), 1, self.mesh.x.size - 1)
            node = np.where(x - self.mesh.x[right - 1] <= self.mesh.x[right] - x, right - 1, right)
            dofs = np.full((times.size, 4), -1)
            dofs[:, 0] = 2 * node
            val = np.zeros((times.size, 4))
            val[:, 0] = self.P
        else:
            e, s = self.mesh.locate(x)
            dofs = 2 * e[:, None] + np.arange(4)[None, :]
            val = self.P * self.element.shape_functions(s, self.mesh.h[e])
        mapped = np.where(dofs >= 0, self.to_free[np.clip(dofs, 0, None)], -1)
        ok = (mapped >= 0) & on[:, None]
        return np.where(ok, mapped, self.n_free), np.where(ok, val, 0.0)


class Delayed:
    """A moving load entering ``delay`` s later, scaled by ``P``: one axle of a train, made of
    the unit force's load vectors (its table at t - delay)."""

    def __init__(self, load, delay: float, P: float):
        self.load, self.delay, self.P = load, delay, P

    def table(self, times):
        idx, val = self.load.table(np.asarray(times, float) - self.delay)
        return idx, self.P * val


class LoadSet:
    """Several moving loads at once: their tables side by side (the integrator adds them)."""

    def __init__(self, loads):
        self.loads = list(loads)

    def table(self, times):
        parts = [ld.table(times) for ld in self.loads]
        return np.concatenate([p[0] for p in parts], axis=1), np.concatenate([p[1] for p in parts], axis=1)
