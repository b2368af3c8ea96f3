"""What a Newmark run records, one observer per concept (:func:`fem.newmark.march` calls
``step(t1, dt, u, v, u_new, v_new)`` after every step, t1 the step's end)."""
from __future__ import annotations

import numpy as np

from .assembly import System

# A snapshot time within this fraction of a step after a step's end belongs to that step.
SNAPSHOT_SLACK = 1e-6


class Snapshots:
    """The free-DOF vector at given times, from the cubic Hermite interpolant of the
    displacement/velocity pair at the two ends of the step (fourth order, well inside
    Newmark's second-order error)."""

    def __init__(self, times, n_free: int):
        self.times = np.sort(np.asarray(times, float))
        self.u = np.zeros((self.times.size, n_free))
        self._next = 0

    @property
    def complete(self) -> bool:
        return self._next >= self.times.size

    def start(self, u, v):
        """Snapshots at t <= 0 are the initial state."""
        while self._next < self.times.size and self.times[self._next] <= 0.0:
            self.u[self._next] = u
            self._next += 1

    def step(self, t1, dt, u, v, u_new, v_new):
        t0 = t1 - dt
        while self._next < self.times.size and self.times[self._next] <= t1 + SNAPSHOT_SLACK * dt:
            s = min(max((self.times[self._next] - t0) / dt, 0.0), 1.0)
            h00, h10 = 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s
            h01, h11 = -2 * s**3 + 3 * s**2, s**3 - s**2
            self.u[self._next] = h00 * u + h10 * dt * v + h01 * u_new + h11 * dt * v_new
            self._next += 1


# Step ends an envelope keeps before folding them into its running extremes (a block is
# ENVELOPE_BLOCK x nodes): a step then costs one copy, not a comparison and four masked writes.
ENVELOPE_BLOCK = 256


class Envelope:
    """The running maximum and minimum of w at every node (mesh.x) over the steps that end at
    or after ``after`` (s), and the step-end times at which they occur (the first, where a value
    recurs); with ``rate`` 1 or 2 those of w's velocity or acceleration (the march's own, at the
    step ends), which the march hands to :meth:`accelerate` for rate 2. The step ends are kept
    in blocks and folded in a block at a time."""

    def __init__(self, sysm: System, after: float = 0.0, rate: int = 0):
        self.observe = sysm.observe
        self.n_nodes = sysm.mesh.x.size
        self.after = after
        self.rate = rate
        if self.observe is None:  # Hermite: w is a DOF at every node
            self.wdofs = np.flatnonzero(sysm.free % 2 == 0)
            self.node_of = sysm.free[self.wdofs] // 2
        else:
            self.node_of = np.arange(self.n_nodes)
        self.w_max = np.full(self.node_of.size, -np.inf)
        self.w_min = np.full(self.node_of.size, np.inf)
        self.t_max = np.zeros(self.node_of.size)
        self.t_min = np.zeros(self.node_of.size)
        self._rows = np.empty((ENVELOPE_BLOCK, self.node_of.size))
        self._times = np.empty(ENVELOPE_BLOCK)
        self._kept = 0

    def start(self, u, v):
        """The initial state counts when the window opens at t = 0."""
        if self.after <= 0.0 and self.rate < 2:
            self._record(0.0, (u, v)[self.rate])

    def step(self, t1, dt, u, v, u_new, v_new):
        if self.rate < 2 and t1 >= self.after - SNAPSHOT_SLACK * dt:
            self._record(t1, (u_new, v_new)[self.rate])

    def accelerate(self, t1, dt, a_new):
        """The acceleration at the step's end t1 (t1 = 0: the initial one)."""
        if t1 >= self.after - SNAPSHOT_SLACK * dt:
            self._record(t1, a_new)

    def _record(self, t, u):
        row = self._rows[self._kept]
        if self.observe is None:
            np.take(u, self.wdofs, out=row)
        else:
            row[:] = self.observe @ u
        self._times[self._kept] = t
        self._kept += 1
        if self._kept == ENVELOPE_BLOCK:
            self._fold()

    def _fold(self):
        """The kept step ends into the running extremes: a block's first extreme where it beats
        the earlier blocks' (strictly: an earlier time is kept on a tie)."""
        block, times = self._rows[:self._kept], self._times[:self._kept]
        self._kept = 0
        if block.shape[0] == 0:
            return
        cols = np.arange(block.shape[1])
        for pick, best, when, beats in ((np.argmax, self.w_max, self.t_max, np.greater),
                                        (np.argmin, self.w_min, self.t_min, np.less)):
            row = pick(block, axis=0)
            value = block[row, cols]
            better = beats(value, best)
            best[better], when[better] = value[better], times[row[better]]

    def nodal(self):
        """(w_max, w_min, t_max, t_min) at every node; constrained nodes keep w = 0."""
        self._fold()
        out = [np.zeros(self.n_nodes) for _ in range(4)]
        for o, values in zip(out, (self.w_max, self.w_min, self.t_max, self.t_min)):
            o[self.node_of] = values
        return tuple(out)


class Energy:
    """The discrete energy 1/2 v'Mv + 1/2 u'Ku after every step."""

    def __init__(self, sysm: System):
        self.M, self.K = sysm.M, sysm.K
        self._values = []

    def step(self, t1, dt, u, v, u_new, v_new):
        self._values.append(0.5 * v_new @ (self.M @ v_new) + 0.5 * u_new @ (self.K @ u_new))

    def values(self) -> np.ndarray:
        return np.array(self._values)
