"""The FE mesh: nodes on every stiffness change and support, uniform elements per segment.

>>> from cases import load
>>> m = build(load("case_study_2"), 0.3)
>>> m.n_elements, round(float(m.h.max()), 4)      # 100 m segments in 334 elements of 0.2994 m
(668, 0.2994)
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from cases import Case, CaseError

from . import elements


@dataclass(frozen=True)
class Mesh:
    x: np.ndarray  # node positions from the left end, m
    h: np.ndarray  # element lengths
    k: np.ndarray  # foundation modulus per element (its mean over a graded element), N/m^2
    segment: np.ndarray  # foundation segment of each element
    graded: np.ndarray = field(default_factory=lambda: np.zeros(0, int))  # elements with a varying k
    k_gauss: np.ndarray = field(default_factory=lambda: np.zeros((0, elements.GAUSS_POINTS)))  # their k

    @property
    def n_elements(self) -> int:
        return self.h.size

    @property
    def n_dofs(self) -> int:
        return 2 * self.x.size

    def locate(self, x):
        """Element index and local coordinate s in [0, h] of each point x."""
        x = np.asarray(x, float)
        e = np.clip(np.searchsorted(self.x, x, side="right") - 1, 0, self.n_elements - 1)
        return e, x - self.x[e]


def breaks(case: Case, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Element ends from the left end (a break at every stiffness change, the largest uniform
    element size not exceeding h on each segment), each element's length and segment."""
    if not (np.isfinite(h) and h > 0):
        raise CaseError(f"numerics.fem.element_size: must be a positive number, got {h!r}")
    xs, hs, segs = [np.array([0.0])], [], []
    x0 = 0.0
    for i, s in enumerate(case.foundation):
        n = max(1, int(np.ceil(s.length / h - 1e-9)))
        xs.append(x0 + s.length * np.arange(1, n + 1) / n)
        hs.append(np.full(n, s.length / n))
        segs.append(np.full(n, i))
        x0 += s.length
    x = np.concatenate(xs)
    x[-1] = case.length
    return x, np.concatenate(hs), np.concatenate(segs)


def build(case: Case, h: float) -> Mesh:
    """The Hermite mesh on :func:`breaks`; a graded segment's k at each element's Gauss points."""
    x, lengths, segment = breaks(case, h)
    k = case.stiffnesses[segment].astype(float)
    graded = np.flatnonzero(np.array([s.graded for s in case.foundation])[segment])
    s, wq = elements.gauss_points(lengths[graded])
    k_gauss = case.k_at(x[graded][:, None] + s)
    k[graded] = (wq * k_gauss).sum(axis=1) / lengths[graded]
    return Mesh(x=x, h=lengths, k=k, segment=segment, graded=graded, k_gauss=k_gauss)
