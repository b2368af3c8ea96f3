"""A vehicle coupled to the global modes: the contact force as one unknown per step.

The contact force F = W + dF splits into the weight W, a constant force moving with the
vehicle, and the increment dF(t) the vehicle's dynamics add. The weight's response is the
closed form of Section 2 (eqs 4, 8, with the quasi-static correction: :func:`modal.field`),
exact at any instant. The increment is held constant over each step of dt and fixed by the
contact condition at the step's end, as the half-beams fix their junction forces
(:mod:`analytic.junction`): every mode and the vehicle are propagated exactly over the step
(the beam's modes in their complex diagonal form, :mod:`analytic.diagonal`, a multiplication
a step, with the responses of :class:`analytic.junction.StepOperators`; the vehicle's matrix
exponential), so a step costs O(modes).

At the end of step k -> k + 1 the contact point x_(k+1) moves as

    w_c = w_W(x_(k+1), t_(k+1)) + sum_j phi_j(x_(k+1)) q_j + dF R(x_(k+1)),
    q_j = q_j^free + dF phi_j(x_mid) qc_j,

with q^free the increment's modal coordinates propagated freely over the step, qc_j the
response of mode j to a unit force held over it, x_mid the step's mid position (the force's
position over the step, second order) and R(x) = G(x, x) - sum_j phi_j(x)^2 / omega_j^2 the
residual flexibility of the modes left out (the static correction at the contact). The
wheel's displacement is z_w = z_w^free + dF gamma_w (gamma_w < 0: dF pushes the wheel up).
So w_c = a + b dF and z_w = z + gamma_w dF, and the contact gives dF:

    rigid:   z_w = w_c + r        ->  dF = (z - a - r) / (b - gamma_w),
    spring:  dF = k_c (z_w - w_c - r)  ->  dF = k_c (z - a - r) / (1 + k_c (b - gamma_w)),

and a unilateral contact takes dF = -W (F = 0) wherever W + dF would be negative. The force
held over the step is theta dF_(k+1) + (1 - theta) dF_k (the known share joins z and a, and b,
gamma_w carry theta). A spring contact holds the mean (theta = 1/2): the trapezoidal rule on the
coupling, second order and without numerical damping (with the end value the contact's ringing
decayed by a factor e at 168 Hz within 40 cycles at dt = 1e-5 s, 5 % of the force's range off
solve_ivp on a rigid track; the mean: 0.46 %). A rigid contact holds the end value (theta = 1):
first order and dissipative, but stable, since the residual flexibility R > 0 acts like a spring
in series (the mean, like the half-beams' linear junction forces, rings against the constraint:
4e-3 against 3.7e-4). :func:`run` extrapolates from dt and 2 dt (Richardson).

The vehicle's own coordinates march as modes beside the beam's (:class:`VehicleModes`: its rigid
translation and its body on the suspension, each stepped exactly), so one state vector carries
beam and vehicle, and w_c - z_w at a contact is one row product with it.

A train of vehicles (``vehicle.offsets``, one vehicle per axle) has A contacts and A unknown
increments per step. Each axle's weight is the leading axle's path delayed by its offset / v, and
the contacts couple through the modes (the held increment at x_mid,c moves w at x_a) and through
the residual flexibility R(x_a, x_c) = G(x_a, x_c) - sum_j phi_j(x_a) phi_j(x_c) / omega_j^2, so the
conditions form the A x A system (flexibility + I / k_c) dF = gap, its inverse built per step
before the march (:class:`Block`); an axle off the beam has dF = 0 and no weight. A unilateral
train solves it again without the contacts that would pull (:func:`lift_off`).
"""
from __future__ import annotations

import multiprocessing
import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg
from scipy.linalg.blas import ddot, zaxpy

from cases import Case, budget, default_step_bound, ladder
from cases.load import DEFAULT_SWEEP_EXCLUDE
from cases.vehicle import Profile, Trace, axle_windows, contact_frequency, passage_time

from . import diagonal, duhamel, modal, statics
from .junction import StepOperators
from .uniform_grid import Scratch, grid_sum

# Steps whose mode shapes are evaluated at once (modes x STEP_BLOCK numbers per array).
STEP_BLOCK = 1024


def line_shapes(modes: modal.ModeSet, x_first: float, dx: float, count: int, out: np.ndarray | None = None,
                scratch: Scratch | None = None) -> np.ndarray:
    """Mode shapes at the uniform grid x_first + b dx, b < count (from the left end): (count, N),
    as :meth:`modal.ModeSet.shapes` gives them (to 1.4e-9 of the terms' size:
    :mod:`analytic.uniform_grid`), segment by segment along the grid; 0 off the beam (a train's
    axle before it enters or after it leaves: not clipped to the ends, which would shift the
    uniform grid of the points on the beam). Into ``out`` if given (work arrays from
    ``scratch``)."""
    x = x_first + dx * np.arange(count)
    lo, hi = modes.segments[0].x0, modes.segments[-1].x1
    tol = 1e-12 * (hi - lo)
    if out is None:
        out = np.empty((count, modes.count))
    covered = [count, 0]  # the points on the beam: one run, the segments being adjacent
    for i, seg in enumerate(modes.segments):
        last = i == len(modes.segments) - 1
        inside = (x >= seg.x0 - (tol if i == 0 else 0.0)) & ((x <= seg.x1 + tol) if last else (x < seg.x1))
        idx = np.flatnonzero(inside)  # a run of consecutive points: the grid is monotonic
        if idx.size == 0:
            continue
        first, last = idx[0], idx[-1] + 1
        grid_sum(seg.c, seg.rho * (x[first] - seg.x0 - seg.anchor), seg.rho * dx, last - first, out[first:last],
                 scratch)
        covered = [min(covered[0], first), max(covered[1], last)]
    out[:min(covered[0], count)] = 0.0
    out[max(covered[1], covered[0]):] = 0.0
    return out


@dataclass(frozen=True)
class VehicleModes:
    """The vehicle's own free modes (without the contact), so that its coordinates march with the
    beam's as more modes: its M, C, K (cases.vehicle) have the rigid translation (omega = 0) and,
    for an oscillator, the body on its suspension over the wheel, in closed form:

        psi_rigid = (1, 1) / sqrt(m_b + m_w),   omega^2 = 0,
        psi_relative = (m_w, -m_b) / sqrt(m_b m_w (m_b + m_w)),
        omega^2 = k_s (m_b + m_w) / (m_b m_w),   2 a = c_s (m_b + m_w) / (m_b m_w),

    mass-normalised (psi^T M psi = 1; C and K are both multiples of the same coupling matrix, so
    the damping is classical). The contact force F acts on the wheel: dF pushes it up, so mode
    m feels -psi_wheel,m dF. A moving mass has the rigid mode alone, psi = 1 / sqrt(m_w).

    >>> from cases.vehicle import Vehicle
    >>> car = VehicleModes.of(Vehicle(kind="oscillator", m_wheel=1800.0, m_body=15203.0,
    ...                               k_suspension=6e5, c_suspension=3e4))
    >>> import numpy as np
    >>> M, C, K = car.vehicle.matrices()
    >>> bool(np.allclose(car.shapes.T @ K @ car.shapes, np.diag(car.omega2), atol=1e-9))
    True
    """

    vehicle: object
    shapes: np.ndarray  # (n, m): the vehicle's coordinates (cases.vehicle.Vehicle.dofs) per mode
    omega2: np.ndarray  # (m,)
    a: np.ndarray  # (m,)

    @classmethod
    def of(cls, vehicle) -> "VehicleModes":
        if vehicle.kind == "mass":
            return cls(vehicle, np.array([[1.0 / np.sqrt(vehicle.m_wheel)]]), np.zeros(1), np.zeros(1))
        m_b, m_w = vehicle.m_body, vehicle.m_wheel
        total = m_b + m_w
        shapes = np.array([[1.0, m_w / np.sqrt(m_b * m_w)], [1.0, -m_b / np.sqrt(m_b * m_w)]]) / np.sqrt(total)
        reduced = total / (m_b * m_w)
        return cls(vehicle, shapes, np.array([0.0, vehicle.k_suspension * reduced]),
                   np.array([0.0, 0.5 * vehicle.c_suspension * reduced]))

    @property
    def count(self) -> int:
        return self.omega2.size

    def operators(self, dt: float) -> dict:
        """Each mode's exact step (qq, qv, vq, vv) and its response from rest to a unit modal force
        held over dt (qc, vc), from the matrix exponential of [[0, 1, 0], [-omega^2, -2 a, 1],
        [0, 0, 0]] dt: exact for the rigid mode (qc = dt^2 / 2), and without the cancellation of
        (1 - cos) / omega^2 at the body's low frequency."""
        out = {name: np.zeros(self.count) for name in ("qq", "qv", "vq", "vv", "qc", "vc")}
        for j, (w2, a) in enumerate(zip(self.omega2, self.a)):
            E = scipy.linalg.expm(np.array([[0.0, 1.0, 0.0], [-w2, -2.0 * a, 1.0], [0.0, 0.0, 0.0]]) * dt)
            for name, value in zip(out, (E[0, 0], E[0, 1], E[1, 0], E[1, 1], E[0, 2], E[1, 2])):
                out[name][j] = value
        return out

    @property
    def wheel(self) -> np.ndarray:
        """psi at the wheel, the last coordinate: (m,)."""
        return self.shapes[-1]

    def coordinates(self, displacement) -> np.ndarray:
        """The modal coordinates of a displacement of every coordinate (..., n): psi^T M z."""
        M = self.vehicle.matrices()[0]
        return np.asarray(displacement) @ (M @ self.shapes)

    def physical(self, modal_state, increment):
        """Displacements, velocities and accelerations (..., n) of the vehicle's coordinates from
        the modal state (..., 2, m) and the contact increment (...) at the same instants."""
        q, dq = modal_state[..., 0, :], modal_state[..., 1, :]
        ddq = -2.0 * self.a * dq - self.omega2 * q - increment[..., None] * self.wheel
        return q @ self.shapes.T, dq @ self.shapes.T, ddq @ self.shapes.T


@dataclass(frozen=True)
class Pass:
    """The weight's passage over one segment: the exponents of its modal force and its exact
    response over one full step (as in :func:`modal.coordinates_on_grid`), the latter in the
    modes' diagonal form (:class:`analytic.diagonal.DiagonalForm`): each slot's y over the step
    is Re sum_m step[0] exp(e0 + s tau) + i Re sum_m step[1] exp(e0 + s tau), the exponents
    taken per slot (slot_s, slot_e0: s and e0 of each slot's mode)."""

    seg: modal.SegmentTerms
    s: np.ndarray  # (N, m): the modal force on the segment is Re sum_m c exp(e0 + s tau)
    e0: np.ndarray
    t_in: float
    t_out: float
    step: np.ndarray  # (2, S, m)
    slot_s: np.ndarray  # (S, m)
    slot_e0: np.ndarray


def passes(modes: modal.ModeSet, form: diagonal.DiagonalForm, case: Case, v: float, dt: float) -> list[Pass]:
    """The weight's passes over the segments (a vehicle standing still: one, for ever). A
    slot's y = scale (q' - shift q) is real-linear in the mode's (q, q'), so its real and
    imaginary parts over a step are each Re sum_m of the step's response coefficients, combined
    per slot: the weight's step comes out of :func:`grid_sum` in the diagonal form."""
    d = case.load.direction
    out = []
    path = modal.load_path(case, v) if v > 0 else \
        [(case.segment_at(case.load_start), 0.0, np.inf, case.load_start - case.edges[case.segment_at(case.load_start)])]
    for i, t_in, t_out, xi_in in path:
        seg = modes.segments[i]
        s = seg.rho * (d * v)
        Qq, Qv = duhamel.forced(s, 0.0, modes.a[:, None], modes.omega2[:, None], dt)
        e0 = seg.rho * (xi_in - seg.anchor)
        of_q, of_v = (form.per_slot(x) for x in (seg.c * Qq, seg.c * Qv))
        by_q, by_v = (-form.scale * form.shift)[:, None], form.scale[:, None]  # y = by_q q + by_v q'
        step = np.array([by_q.real * of_q + by_v.real * of_v, by_q.imag * of_q + by_v.imag * of_v])
        out.append(Pass(seg, s, e0, t_in, t_out, step, form.per_slot(s), form.per_slot(e0)))
    return out


def weight_part(modes: modal.ModeSet, path: list[Pass], P: float, t0: float, t1: float):
    """The weight's contribution over [t0, t1] to (q, q') at t1 from rest at t0, exactly."""
    q = np.zeros(modes.count)
    dq = np.zeros(modes.count)
    for p in path:
        lo, hi = max(t0, p.t_in), min(t1, p.t_out)
        if hi <= lo:
            continue
        fq, fv = duhamel.forced(p.s, p.e0 + p.s * (lo - p.t_in), modes.a[:, None], modes.omega2[:, None], hi - lo)
        fq, fv = duhamel.free(np.einsum("nm,nm->n", p.seg.c, fq).real, np.einsum("nm,nm->n", p.seg.c, fv).real,
                              modes.a, modes.omega2, t1 - hi)
        q, dq = q + P * fq, dq + P * fv
    return q, dq


def weight_steps(modes: modal.ModeSet, form: diagonal.DiagonalForm, path: list[Pass], P: float, grid: np.ndarray,
                 lo: int, hi: int, out: np.ndarray | None = None, scratch: Scratch | None = None):
    """The weight's contribution over each step k = lo .. hi - 1 (from rest at its start) to
    the slots y at its end: (hi - lo, S), complex, into ``out`` if given (work arrays from
    ``scratch``). Full steps on one segment are exp(e0 + s (t_k - t_in)) times the
    precomputed step response, all at once, their real and imaginary parts written in place;
    a step in which the weight changes segment is integrated exactly in parts
    (:func:`weight_part`)."""
    t0, t1 = grid[lo:hi], grid[lo + 1:hi + 1]
    dt = grid[1] - grid[0]
    if out is None:
        out = np.empty((hi - lo, form.slots), complex)
    out[...] = 0.0
    parts = np.moveaxis(out.view(float).reshape(hi - lo, form.slots, 2), -1, 0)  # (2, steps, S): Re, Im
    straddles = np.zeros(hi - lo, bool)
    for p in path:
        inside = (t0 >= p.t_in) & (t1 <= p.t_out * (1 + 1e-12))
        straddles |= (t0 < p.t_out) & (t1 > p.t_in) & ~inside
        idx = np.flatnonzero(inside)  # consecutive steps
        if idx.size:
            first, last = idx[0], idx[-1] + 1
            # exp(e0 + s (t_k - t_in)): the shape terms at the step's start, along the uniform grid
            e0 = p.slot_e0 + p.slot_s * (t0[first] - p.t_in)
            grid_sum(P * p.step, e0, p.slot_s * dt, last - first, parts[:, first:last], scratch)
    for b in np.flatnonzero(straddles):
        out[b] = form.coordinates(*weight_part(modes, path, P, t0[b], t1[b]))
    return out


# The held force's share of the step-end increment: HELD_SPRING for a contact spring (the
# trapezoidal mean: second order, no numerical damping of the contact's ringing), HELD_RIGID for a
# rigid contact (the end value: first order and dissipative, but the mean would ring at 2 dt
# against the constraint: the junction's lesson).
HELD_SPRING, HELD_RIGID = 0.5, 1.0


def held_share(vehicle) -> float:
    return HELD_RIGID if vehicle.rigid else HELD_SPRING


def windows_of(case: Case, v: float) -> np.ndarray:
    """Every axle's [t_in, t_out] on the beam (a vehicle standing still: from 0 for ever)."""
    return axle_windows(case, v) if v > 0 else np.array([[0.0, np.inf]])


@dataclass(frozen=True)
class Axles:
    """The vehicle's axles along the march (one for a single vehicle): their offsets behind the
    leading axle (m), their windows on the beam [t_in, t_out] (s) and each one's weight path,
    the leading axle's passes delayed by its t_in (time-shift invariance: an axle is the
    leading axle delayed)."""

    offsets: np.ndarray  # (A,)
    windows: np.ndarray  # (A, 2)
    paths: list  # per axle, its list of Pass
    form: diagonal.DiagonalForm | None = None  # the modes' diagonal form, of the weights' steps

    @classmethod
    def of(cls, modes: modal.ModeSet, form: diagonal.DiagonalForm, case: Case, v: float, dt: float) -> "Axles":
        lead = passes(modes, form, case, v, dt)
        windows = windows_of(case, v)
        paths = [[replace(p, t_in=p.t_in + t_in, t_out=p.t_out + t_in) for p in lead] for t_in in windows[:, 0]]
        return cls(np.asarray(case.load.vehicle.offsets, float), windows, paths, form)

    @property
    def count(self) -> int:
        return self.offsets.size

    def on_beam(self, t) -> np.ndarray:
        """Whether each axle carries its contact at the instants t: (T, A). An axle enters after
        t_in (the step ending there still finds it off) and leaves at t_out."""
        t = np.asarray(t, float)[:, None]
        lo, hi = self.windows[:, 0], self.windows[:, 1]
        return (t > lo * (1 + 1e-12) + 1e-15) & (t <= hi * (1 + 1e-12) + 1e-15)

    def positions(self, case: Case, v: float, t) -> np.ndarray:
        """Each axle's position from the left end at the instants t: (T, A)."""
        return case.load_start + case.load.direction * (v * np.asarray(t, float)[:, None] - self.offsets[None, :])

    def weight_steps(self, modes, W, grid, lo, hi, out=None, scratch: Scratch | None = None):
        """Every axle's weight over the steps lo .. hi - 1, summed: (hi - lo, S), the slots'
        y, into ``out`` if given (work arrays from ``scratch``)."""
        scratch = scratch or Scratch()
        if out is None:
            out = np.empty((hi - lo, self.form.slots), complex)
        on = [path for (t_in, t_out), path in zip(self.windows, self.paths) if t_in < grid[hi] and t_out > grid[lo]]
        if not on:
            out[...] = 0.0
        for i, path in enumerate(on):  # the first axle's into out itself, the others' added
            if i == 0:
                weight_steps(modes, self.form, path, W, grid, lo, hi, out, scratch)
            else:
                out += weight_steps(modes, self.form, path, W, grid, lo, hi,
                                    scratch.array("axle", out.shape, complex), scratch)
        return out

    def weight_part(self, modes, W, t0, t1):
        q, dq = np.zeros(modes.count), np.zeros(modes.count)
        for path in self.paths:
            fq, fv = weight_part(modes, path, W, t0, t1)
            q, dq = q + fq, dq + fv
        return q, dq


@dataclass(frozen=True)
class March:
    """One march at one step: the step ends' values (every axle's: (steps + 1, A)) and the modal
    coordinates at the snapshot times."""

    t: np.ndarray  # step ends, 0 .. t_end
    force: np.ndarray  # F = W + dF at the step ends (dF held over the step before)
    wheel: np.ndarray  # z_w
    body: np.ndarray  # z_b (the wheel's for a mass)
    body_acceleration: np.ndarray
    snapshot_q: np.ndarray  # (modes, times): the modal coordinates (weights and increments)
    snapshot_force: np.ndarray  # (times, A): F = W + dF held at each snapshot (0 off the beam)


class Marcher:
    """One march of the coupled modes and vehicle (every axle's) over the passage in ``steps``
    steps, block by block (:meth:`advance`), and the modal coordinates at ``times``. The force
    held over a step is theta dF_(k+1) + (1 - theta) dF_k (default :func:`held_share`).

    The beam's modes march in their complex diagonal form (:class:`analytic.diagonal.DiagonalForm`:
    y, one slot per mode, two for an over-damped one), so their free transition over a step is
    one multiplication, y *= exp(rate dt), and a step adds the weights' response and the held
    increments' (:class:`Block`, in the same form). The axles' own modes (:class:`VehicleModes`,
    whose rigid translation has no diagonal form) march beside them as (2, A m) real
    coordinates and rates. One axle's own modes are Python floats, and its step is scalar
    arithmetic around three vector operations and a dot product."""

    def __init__(self, modes: modal.ModeSet, case: Case, v: float, steps: int, times, theta: float | None = None):
        self.theta = held_share(case.load.vehicle) if theta is None else theta
        self.modes, self.case, self.v, self.steps = modes, case, v, steps
        vehicle = case.load.vehicle
        self.W = vehicle.weight
        self.dt = dt = passage_time(case, v) / steps
        self.grid = dt * np.arange(steps + 1)
        self.form = diagonal.DiagonalForm.of(modes.a, modes.omega2)
        self.axles = axles = Axles.of(modes, self.form, case, v, dt)
        A, N = axles.count, modes.count
        self.own = own = VehicleModes.of(vehicle)
        self.x_mid = case.load_start + case.load.direction * v * (self.grid[1:] - 0.5 * dt)  # the leading axle's
        self.active = axles.on_beam(self.grid)  # (steps + 1, A), at the step ends
        self.profile = Profile(case.irregularities)(case.from_left(axles.positions(case, v, self.grid)))
        self.beam_op = StepOperators.over(modes.a, modes.omega2, dt)
        self.own_op = own.operators(dt)
        self.propagator = self.form.propagator(dt)
        self.times = np.asarray(times, float)
        self.order = np.argsort(self.times, kind="stable")
        self.snapshot_q = np.zeros((N, self.times.size))
        self.snapshot_force = np.where(axles.on_beam(self.times), self.W, 0.0)
        self.next = int(np.sum(self.times <= 0.0))  # the next snapshot, in time order
        self.z = np.zeros(self.form.slots, complex)  # the beam at rest
        at_rest = own.coordinates(np.repeat(self.profile[0][:, None], len(vehicle.dofs), axis=1))  # on the profile
        self.own_state = np.zeros((2, A * own.count))
        self.own_state[0] = at_rest.ravel()
        self.vehicle_states = np.zeros((steps + 1, 2, A * own.count))
        self.vehicle_states[0] = self.own_state
        self.dF = np.zeros((steps + 1, A))
        self.increment = 0.0 if A == 1 else np.zeros(A)  # dF at the step ends, the latest
        self.space = Workspace.of(self.form, self.beam_op, own, self.own_op, axles)
        self.geometry_spaces = [None, None]  # made by the first blocks that need them (geometry)

    def blocks(self):
        """(lo, hi) of every block of steps."""
        return [(lo, min(self.steps, lo + STEP_BLOCK)) for lo in range(0, self.steps, STEP_BLOCK)]

    def geometry(self, lo: int, hi: int) -> "Geometry":
        """The steps lo .. hi - 1's geometry, in the space of the block's parity: it stays valid
        while the next block's is made (:func:`prefetched` holds at most these two)."""
        parity = (lo // STEP_BLOCK) % 2
        if self.geometry_spaces[parity] is None:
            self.geometry_spaces[parity] = GeometrySpace.of(self.axles.count, STEP_BLOCK, self.modes.count,
                                                            self.form.slots)
        return Geometry.over(self.modes, self.case, self.axles, self.grid, lo, hi, self.x_mid[lo],
                             self.case.load.direction * self.v * self.dt, self.profile[lo + 1:hi + 1],
                             self.active[lo + 1:hi + 1], self.geometry_spaces[parity])

    def advance(self, geometry: "Geometry", lo: int, hi: int) -> None:
        """Take the steps lo .. hi - 1 over their ``geometry``."""
        block = Block.over(geometry, self.modes, self.own, self.case, self.axles, self.beam_op, self.theta,
                           self.space)
        if self.axles.count == 1:
            self._advance_one(block, lo, hi)
        else:
            self._advance_train(block, lo, hi)

    def _next_snapshot(self) -> float:
        """The next snapshot's time, a hair early (a snapshot at a step's end is taken in it)."""
        return float(self.times[self.order[self.next]]) - 1e-9 * self.dt if self.next < self.times.size else np.inf

    def _snapshot(self, block, b, k, previous_z, previous_increment, increment, held) -> None:
        """The modal coordinates and forces at the snapshot within step k (block row b), from
        the beam's slots at the step's start."""
        j = self.order[self.next]
        tau = min(max(self.times[j] - self.grid[k], 1e-300), self.dt)
        q, dq = self.form.physical(previous_z)
        self.snapshot_q[:, j] = within_step(self.modes, self.axles, self.W, (q, dq), np.atleast_1d(held) @
                                            block.phi_mid[:, b], self.grid[k], tau)
        self.snapshot_force[j] += (previous_increment + (tau / self.dt) * (increment - previous_increment)) * \
            (self.snapshot_force[j] > 0)
        self.next += 1

    def _advance_one(self, block, lo: int, hi: int) -> None:
        """One axle's steps: its increment and own modes as Python floats."""
        theta, W, dt, z, propagator = self.theta, self.W, self.dt, self.z, self.propagator
        unilateral = self.case.load.vehicle.unilateral
        rows, unit, weight = block.rows[:, 0], block.unit[:, 0], block.weight
        known, share, start, solve = (x.ravel().tolist() for x in (block.known, block.share, block.start,
                                                                    block.solve))
        op, wheel = self.own_op, self.own.wheel.tolist()
        qq, qv, vq, vv = (op[name].tolist() for name in ("qq", "qv", "vq", "vv"))
        up_q, up_v = (-self.own.wheel * op["qc"]).tolist(), (-self.own.wheel * op["vc"]).tolist()  # dF lifts the wheel
        own_q, own_v = self.own_state[0].tolist(), self.own_state[1].tolist()
        mine = range(len(own_q))
        increment, history = self.increment, []
        real_parts, slots = z.view(float), z.size  # Re z: every other float
        next_snapshot = self._next_snapshot()
        for b, k in enumerate(range(lo, hi)):
            previous_z = z.copy() if (k + 1) * dt >= next_snapshot else None
            z *= propagator
            z += weight[b]
            at_wheel = 0.0
            for i in mine:
                q, v = own_q[i], own_v[i]
                own_q[i], own_v[i] = qq[i] * q + qv[i] * v, vq[i] * q + vv[i] * v
                at_wheel += wheel[i] * own_q[i]
            gap = start[b] * increment - (ddot(rows[b], real_parts, slots, 0, 1, 0, 2) - at_wheel) - known[b]
            previous_increment, increment = increment, solve[b] * gap
            if unilateral and W + increment < 0.0:
                increment = -W
            held = theta * increment + share[b] * previous_increment
            zaxpy(unit[b], z, a=held)
            for i in mine:
                own_q[i] += held * up_q[i]
                own_v[i] += held * up_v[i]
            history.append(own_q + own_v)
            self.dF[k + 1] = increment
            while (k + 1) * dt >= next_snapshot:  # a snapshot within this step
                self._snapshot(block, b, k, previous_z, previous_increment, increment, held)
                next_snapshot = self._next_snapshot()
        self.vehicle_states[lo + 1:hi + 1] = np.reshape(history, (hi - lo, 2, -1))
        self.own_state[0], self.own_state[1] = own_q, own_v
        self.increment = increment

    def _advance_train(self, block, lo: int, hi: int) -> None:
        """A train's steps: the A increments as one vector, its A x A conditions solved per step."""
        theta, W, dt, z, propagator = self.theta, self.W, self.dt, self.z, self.propagator
        unilateral = self.case.load.vehicle.unilateral
        rows, unit, weight, known, start, share, solve = (block.rows, block.unit, block.weight, block.known,
                                                          block.start, block.share, block.solve)
        A, m = self.axles.count, self.own.count
        op = self.own_op
        diagonal_own = np.tile(np.array([op["qq"], op["vv"]]), A)  # (2, A m)
        across_own = np.tile(np.array([op["qv"], op["vq"]]), A)
        up = np.tile(-self.own.wheel * np.array([op["qc"], op["vc"]]), A).reshape(2, A, m)
        wheel = self.own.wheel
        own, increment = self.own_state, self.increment
        next_snapshot = self._next_snapshot()
        for b, k in enumerate(range(lo, hi)):
            previous_z = z.copy() if (k + 1) * dt >= next_snapshot else None
            z *= propagator
            z += weight[b]
            own = diagonal_own * own + across_own * own[::-1]
            gap = start[b] @ increment - (rows[b] @ z.real - own[0].reshape(A, m) @ wheel) - known[b]
            previous_increment, increment = increment, solve[b] @ gap
            if unilateral and (W + increment < 0.0).any():
                increment = lift_off(block.flexibility[b], gap, W, self.active[k + 1])  # the others feel them go
            held = theta * increment + share[b] * previous_increment
            z += held @ unit[b]
            own = own + (held[:, None] * up).reshape(2, -1)
            self.vehicle_states[k + 1] = own
            self.dF[k + 1] = increment
            while (k + 1) * dt >= next_snapshot:  # a snapshot within this step
                self._snapshot(block, b, k, previous_z, previous_increment, increment, held)
                next_snapshot = self._next_snapshot()
        self.own_state, self.increment = own, increment

    def result(self) -> March:
        own, A, steps = self.own, self.axles.count, self.steps
        modal_states = self.vehicle_states.reshape(steps + 1, 2, A, own.count).transpose(0, 2, 1, 3)
        z, _, acceleration = own.physical(modal_states, self.dF)
        wheel, body = len(self.case.load.vehicle.dofs) - 1, 0
        return March(self.grid, self.W + self.dF, z[..., wheel], z[..., body], acceleration[..., body],
                     self.snapshot_q, self.snapshot_force)


# Whether a march may make its next block's geometry in a worker thread (see geometry_thread);
# a parallel test run's workers set it off (tests/conftest.py).
GEOMETRY_THREAD = True


def geometry_thread() -> bool:
    """Whether the geometry's worker thread can pay: more than one core, and this process not
    itself one of a pool's workers (a sweep's), whose siblings already fill the cores. Case
    study 2 at 300 km/h alone: 12.7 to 14.2 s with it, 18.7 to 20.6 s without; two runs at once
    gained nothing (10.1 to 11.8 s against 9.8 to 11.1 s)."""
    return GEOMETRY_THREAD and (os.cpu_count() or 1) > 1 and multiprocessing.parent_process() is None


def prefetched(marcher: Marcher, ahead: bool | None = None):
    """(lo, hi, geometry) of the marcher's blocks in order. With ``ahead`` (default
    :func:`geometry_thread`) the next block's geometry is made in a worker thread while the
    caller marches the current one: the geometry is large array arithmetic (numpy releases the
    GIL there) and reads only what the marcher fixed at its start, the march a Python loop of
    small products, so the two overlap on two cores, and the numbers are the same as made one
    after the other."""
    blocks = marcher.blocks()
    if not (geometry_thread() if ahead is None else ahead):
        for lo, hi in blocks:
            yield lo, hi, marcher.geometry(lo, hi)
        return
    with ThreadPoolExecutor(max_workers=1) as pool:
        coming = pool.submit(marcher.geometry, *blocks[0]) if blocks else None
        for i, (lo, hi) in enumerate(blocks):
            geometry = coming.result()
            if i + 1 < len(blocks):
                coming = pool.submit(marcher.geometry, *blocks[i + 1])
            yield lo, hi, geometry


def march(modes: modal.ModeSet, case: Case, v: float, steps: int, times, theta: float | None = None) -> March:
    """One march in ``steps`` steps (:class:`Marcher`)."""
    marcher = Marcher(modes, case, v, steps, times, theta)
    for lo, hi, geometry in prefetched(marcher):
        marcher.advance(geometry, lo, hi)
    return marcher.result()


def marches(modes: modal.ModeSet, case: Case, v: float, steps: int, times) -> tuple[March, March]:
    """The march in ``steps`` steps and Richardson's in steps / 2, block by block together: the
    coarse steps' mid and end positions are the fine steps' end positions, so the coarse march
    takes its shapes, residual flexibility and profile from the fine one's blocks, and its
    weight steps as two fine ones composed (:meth:`Geometry.coarsened`), computing none of its
    own (``steps`` is even, and so is every block but the last)."""
    fine, coarse = Marcher(modes, case, v, steps, times), Marcher(modes, case, v, steps // 2, times)
    for lo, hi, geometry in prefetched(fine):
        fine.advance(geometry, lo, hi)
        coarse.advance(geometry.coarsened(fine.propagator), lo // 2, hi // 2)
    return fine.result(), coarse.result()


def lift_off(flexibility, gap, W, active):
    """A unilateral step's increments: the contacts that would pull leave the rail (F = 0, dF =
    -W) and the others solve their conditions with them gone, until none pulls: flexibility
    (A, A) and gap (A,) of the step (``solve``'s matrix before inversion)."""
    lost = active & False
    while True:
        keep = np.flatnonzero(active & ~lost)
        increment = np.where(lost, -W, 0.0)
        if keep.size:
            rhs = gap[keep] - flexibility[np.ix_(keep, np.flatnonzero(lost))] @ increment[lost]
            increment[keep] = np.linalg.solve(flexibility[np.ix_(keep, keep)], rhs)
        pulling = active & ~lost & (W + increment < 0.0)
        if not pulling.any():
            return increment
        lost = lost | pulling


@dataclass(frozen=True)
class Geometry:
    """What the steps lo .. hi - 1 take from the path, for A axles: the mode shapes at each
    contact's mid positions (phi_mid) and end positions (phi_end), (A, block, N) each, 0 off the
    beam; the weights' step from rest (weight: (block, S), in the modes' diagonal form); the residual flexibility
    between the contacts at the end positions (residual: (block, A, A)); the profile and whether
    each axle is on the beam at the step ends ((block, A))."""

    phi_mid: np.ndarray
    phi_end: np.ndarray
    weight: np.ndarray
    residual: np.ndarray
    profile: np.ndarray
    active: np.ndarray

    @classmethod
    def over(cls, modes, case, axles, grid, lo, hi, x_mid, dx, profile, active,
             space: "GeometrySpace | None" = None) -> "Geometry":
        """The steps lo .. hi - 1 of ``grid``, the leading axle's first mid position x_mid (from
        the left end) and the contacts' travel per step dx (signed); its large arrays views of
        ``space`` if given (valid until the space makes another block)."""
        B, A, N = hi - lo, axles.count, modes.count
        d = case.load.direction
        space = space or GeometrySpace.of(A, B, N, axles.form.slots)
        # the shapes at the steps' mid and end positions, alternately on one grid of half steps
        both = space.shapes[:, :2 * B]
        for a, offset in enumerate(axles.offsets):
            if active[:, a].any():
                line_shapes(modes, x_mid - d * offset, 0.5 * dx, 2 * B, both[a], space.scratch)
            else:
                both[a] = 0.0
        phi_mid, phi_end = both[:, 0::2], both[:, 1::2]
        weight = axles.weight_steps(modes, case.load.vehicle.weight, grid, lo, hi, space.weight[:B], space.scratch)
        x_end = x_mid + 0.5 * dx + dx * np.arange(B)[:, None] - d * axles.offsets[None, :]  # (B, A)
        return cls(phi_mid, phi_end, weight, _residual(case, modes, x_end, phi_end), profile, active)

    def coarsened(self, fine_propagator) -> "Geometry":
        """The same stretch in steps twice as long: step m's mid position is the fine step 2m's
        end and its end the fine step 2m + 1's; the weight over it is the fine step 2m's response
        carried over the fine step 2m + 1 (``fine_propagator``, the slots' free transition over a
        fine step) plus that step's."""
        weight = self.weight[0::2] * fine_propagator
        weight += self.weight[1::2]
        return Geometry(self.phi_end[:, 0::2], self.phi_end[:, 1::2], weight, self.residual[1::2], self.profile[1::2],
                        self.active[1::2])


@dataclass(frozen=True)
class GeometrySpace:
    """The large arrays of one block's :class:`Geometry`, made once per march and reused
    (:class:`uniform_grid.Scratch`: fresh ones cost more in page faults than in arithmetic):
    the shapes at the half-step grid (A, 2 block, N), the weights' step in the modes' S slots
    (block, S) and the work arrays of their sums of exponentials. A march alternates two, one filled in the
    geometry's worker thread while the other is marched (:func:`prefetched`)."""

    shapes: np.ndarray
    weight: np.ndarray
    scratch: Scratch

    @classmethod
    def of(cls, axles: int, block: int, modes: int, slots: int) -> "GeometrySpace":
        return cls(np.empty((axles, 2 * block, modes)), np.empty((block, slots), complex), Scratch())


@dataclass(frozen=True)
class Block:
    """What the steps lo .. hi - 1 need, all known before they are taken, for A axles
    (:class:`Marcher`): the shapes at the contacts' mid positions (phi_mid: (A, block, N)); in
    the beam's diagonal form (:class:`analytic.diagonal.DiagonalForm`, S slots y), the contact
    rows (rows: (block, A, S), real: rows @ Re y is the beam's deflection at each contact's end
    position), the weights' step (weight: (block, S)) and the response of every slot to a unit
    increment held at each contact (unit: (block, A, S), down on the beam at the mid position);
    and per step: the weights' static remainder through the residual flexibility plus the
    profile (known: (block, A)); the start increments' share of the held force (share: (block,
    A), 0 off the beam) and their effect on the gaps (start: (block, A, A)); the contacts'
    flexibility to the increments (flexibility: each contact's deflection less its wheel's
    under the unit responses to the held share theta, the left-out modes' residual R(x_a, x_c)
    taking the increment, plus 1 / k_c of a contact spring) and its inverse on the axles on the
    beam (solve: the increments are solve @ gap, gap = start @ dF_k - (w_c - z_w)^free -
    known). The wheels' own rows and unit responses are the same at every step (the
    marcher's)."""

    phi_mid: np.ndarray
    rows: np.ndarray
    weight: np.ndarray
    unit: np.ndarray
    known: np.ndarray
    share: np.ndarray
    start: np.ndarray
    flexibility: np.ndarray
    solve: np.ndarray

    @classmethod
    def over(cls, geometry: Geometry, modes, own, case, axles, op, theta, space: "Workspace") -> "Block":
        """The block of the steps ``geometry`` covers; ``op`` the beam's step operators. Its
        large arrays are views of ``space``, valid until the next block."""
        vehicle = case.load.vehicle
        active, W, A = geometry.active, vehicle.weight, axles.count
        B = active.shape[0]
        form = space.form
        # an axle off the beam holds no force
        phi_mid = geometry.phi_mid if active.all() else geometry.phi_mid * active.T[:, :, None]
        ends, mids = geometry.phi_end.transpose(1, 0, 2), phi_mid.transpose(1, 0, 2)  # (B, A, N)
        held = np.multiply(mids, op.qc, out=space.held[:B])  # each mode's q under a unit held at each contact
        through = np.einsum("bai,bci->bac", ends, held)  # (B, A, A): w_c - z_w per unit held
        through[:, range(A), range(A)] += space.own_flexibility * active  # the wheel's own rise
        known = np.einsum("bac,bc->ba", geometry.residual, W * active) + geometry.profile
        eye = np.eye(A)
        flexibility = theta * through + geometry.residual
        if not vehicle.rigid:
            flexibility = flexibility + eye / vehicle.k_contact
        # off the beam an axle's increment is 0: its row and column of the inverse vanish
        mask = active[:, :, None] & active[:, None, :]
        solve = np.linalg.inv(np.where(mask, flexibility, eye)) * mask
        share = (1.0 - theta) * active
        rows = form.rows(ends)
        unit = form.spread(mids, space.unit_slots, out=space.unit[:B])
        weight = geometry.weight
        return cls(phi_mid, rows, weight, unit, known, share, -through * share[:, None, :], flexibility, solve)


@dataclass(frozen=True)
class Workspace:
    """The blocks' large arrays, made once per march (a block's fresh arrays cost more in page
    faults than in arithmetic): in the beam's diagonal form ``form`` the unit responses
    (STEP_BLOCK, A, S), and the real unit responses
    (STEP_BLOCK, A, N); and what every block shares: each slot's response to a unit held force
    (unit_slots: (S,)) and a wheel's rise under its own unit increment (own_flexibility:
    psi_wheel^2 qc summed over the vehicle's own modes)."""

    form: diagonal.DiagonalForm
    unit: np.ndarray
    held: np.ndarray
    unit_slots: np.ndarray
    own_flexibility: float

    @classmethod
    def of(cls, form, beam_op, own, own_op, axles) -> "Workspace":
        A, S = axles.count, form.slots
        return cls(form, np.empty((STEP_BLOCK, A, S), complex), np.empty((STEP_BLOCK, A, form.modes)),
                   form.coordinates(beam_op.qc, beam_op.vc),
                   float(np.sum(own.wheel ** 2 * own_op["qc"])))


def within_step(modes, axles, W, previous, held_shape, t_start, tau):
    """The modal coordinates tau into a step from ``previous`` (2, N), under the held forces'
    modal loads ``held_shape`` (N,) and the weights."""
    part = StepOperators.over(modes.a, modes.omega2, tau)
    return part.after(previous[0], previous[1], held_shape)[0] + axles.weight_part(modes, W, t_start, t_start + tau)[0]


def _residual(case, modes, x, phi):
    """R(x_a, x_c) = G(x_a, x_c) - sum_j phi_j(x_a) phi_j(x_c) / omega_j^2, the left-out modes'
    static flexibility between the contacts at x (B, A), with their shapes phi (A, B, N):
    (B, A, A), symmetric."""
    B, A = x.shape
    out = np.empty((B, A, A))
    for a in range(A):
        for c in range(a, A):
            pair = statics.green_pairs(case, x[:, c], x[:, a]) - \
                np.einsum("bn,bn->b", phi[a], phi[c] / modes.omega2)
            out[:, a, c] = out[:, c, a] = pair
    return out


def snapshots(modes: modal.ModeSet, case: Case, v: float, x, times, result: March, counts=None, phi=None):
    """w(x, t) at the snapshot times, the series cut at each of ``counts`` modes (default: all):
    sum_j phi_j(x) q_j plus every contact force's quasi-static remainder F (G(x, x_c) - sum_j
    phi_j(x) phi_j(x_c) / omega_j^2); ``phi`` the shapes at x if already made (both Richardson
    levels share them)."""
    x = np.asarray(x, float)
    times = np.asarray(times, float)
    counts = counts or [modes.count]
    phi = modes.shapes(x) if phi is None else phi
    axles = Axles(np.asarray(case.load.vehicle.offsets, float), windows_of(case, v), [])
    positions = axles.positions(case, v, times)
    on_beam = axles.on_beam(times)
    out = [result.snapshot_q[:n].T @ phi[:n] for n in counts]
    for a in range(axles.count):
        on = on_beam[:, a]
        if not on.any():
            continue
        for w, r in zip(out, modal.residual(modes, case, positions[on, a], x, phi, counts)):
            w[on] += result.snapshot_force[on, a][:, None] * r
    return out


# The default step: HELD_STEP_FRACTION / omega, omega the contact's frequency
# (cases.vehicle.contact_frequency), and at most the free wave's bound. The modes are propagated
# exactly, so only the held force's history needs resolving: on case study 2's tracks shortened to
# 30 m + 30 m with its vehicle, 0.08 (dt = 2.7e-5 s) left 2.2e-3 / 1.1e-3 of the force's range at
# 83.3 / 200 m/s against dt = 7e-6 s with 300 modes, twice that step 1.8e-2 / 2.8e-3; on a drawn
# 500 kg wheel over 1e7 / 1.3e7 N/m^2 at 60 m/s, 0.08 left 5.0e-3 and dt = 1e-5 s (0.02) 2.2e-3.
HELD_STEP_FRACTION = 0.05


# A vehicle run takes VEHICLE_MODE_FACTOR times the constant force's modes (which are set by the
# deflection's wavenumbers): the contact forces converge in the modes like N^-2.3 to N^-2.8, and
# every contact's ringing and every axle's entry excite the modes. Measured against runs with
# four times the modes and a quarter of the step: case study 2's vehicle on 30 m + 30 m at
# 100 m/s erred 1.8e-3 of the force's range at the constant force's 153 modes and 2.5e-4 at 306;
# a bogie there (axles 2.5 m apart) 6.6e-3 / 9.2e-3 and 1.3e-3 / 1.5e-3; a 1 t wheel under a
# 2 t body at 3 Hz on 2.4e9 N/m over 2e7 / 1.57e7 N/m^2 of 10 m each at 60 m/s (a force range of
# only a third of the weight) 1.13e-2 at 50 modes and 9.8e-4 at 100.
VEHICLE_MODE_FACTOR = 2


def default_count(case: Case, constant_force: int) -> int:
    """The default modes of a vehicle run from the constant force's default."""
    return VEHICLE_MODE_FACTOR * constant_force


def default_steps(case: Case, v: float) -> int:
    """Steps over the passage (an even count, so that Richardson's 2 dt shares the grid)."""
    t_end = passage_time(case, v)
    dt = min(HELD_STEP_FRACTION / contact_frequency(case), default_step_bound(replace(case, load=replace(
        case.load, vehicle=None)), v))
    return 2 * int(np.ceil(t_end / dt / 2.0))


# float64 entries per step and axle the marchers hold for the whole passage (the axles' windows
# on the grid, positions, profile; the coarse march's share), for the memory budget (an estimate)
WORK_PER_STEP_AXLE = 8


def size(case: Case, steps: int) -> None:
    """Refuse a vehicle run whose per-step, per-axle arrays would exceed the memory budget."""
    axles = len(case.load.vehicle.offsets)
    budget.require_array((steps + 1, axles, WORK_PER_STEP_AXLE), "vehicle.offsets" if axles > 1 else "dt",
                         f"a vehicle run of {steps} steps for {axles} axles")


def run(modes: modal.ModeSet, case: Case, v: float, x, times, steps: int, sample: float, richardson: bool):
    """The snapshots (len(times), len(x)), the trace, the own error estimate (a fraction of the
    peak |w|) and the numerics of one vehicle run; with ``richardson`` both extrapolated from
    ``steps`` and ``steps / 2``: X + (X - X_2dt) / (2^p - 1), p the held force's order (2 for
    the mean of a spring contact, 1 for the end value of a rigid one). A unilateral contact
    that is lost in either march is not extrapolated (the expansion in dt does not hold across
    a loss or a landing): the fine march stands, its estimate the whole difference."""
    counts = [modes.count, max(1, modes.count // 2), max(1, modes.count // 4)]
    fine, coarse = marches(modes, case, v, steps, times) if richardson else (march(modes, case, v, steps, times), None)
    phi = modes.shapes(np.asarray(x, float))
    w_levels = snapshots(modes, case, v, x, times, fine, counts, phi)
    w = w_levels[0]
    path = trace(case, v, fine, sample)
    truncation, _ = modal.truncation_estimate(*w_levels)
    order = 2 if held_share(case.load.vehicle) == 0.5 else 1
    numerics = {"dt": float(fine.t[1] - fine.t[0]), "steps": steps, "richardson": richardson,
                "held_share": held_share(case.load.vehicle)}
    if not richardson:
        return w, path, truncation, numerics
    w_coarse = snapshots(modes, case, v, x, times, coarse, phi=phi)[0]
    path_coarse = trace(case, v, coarse, sample)
    peak = np.abs(w).max() if w.size else 0.0
    time_part = float(np.abs(ladder.error(w, w_coarse, order)).max() / peak) if peak > 0 else 0.0
    pairs = list(zip(path.every_axle(), path_coarse.every_axle()))
    extrapolated = {name: [ladder.richardson(getattr(f, name), getattr(c, name), order=order) for f, c in pairs]
                    for name in Trace.FIELDS}
    lost = case.load.vehicle.unilateral and any(f.contact_lost or c.contact_lost for f, c in pairs)
    numerics["richardson"] = not lost
    exclude = support_margin(case)
    ends = (0.0, case.length)  # the march's traces: x from the left end
    numerics["force_change"] = max(_force_change(f, c, order, ends, exclude) for f, c in pairs)
    numerics["force_change_exclude"] = exclude
    if lost:  # the expansion in dt does not hold across the contact's losses and landings
        return w, path, truncation + float(np.abs(w - w_coarse).max() / peak if peak > 0 else 0.0), numerics
    return (ladder.richardson(w, w_coarse, order=order), path.with_fields(**extrapolated), truncation + time_part,
            numerics)


def support_margin(case: Case) -> float:
    """How far from the supports (m) a contact force is judged: the sweeps' 20 m
    (cases.load.DEFAULT_SWEEP_EXCLUDE), at most a quarter of a short beam. With pinned ends the
    wheel is forced back to w = 0 in the last half metre and F spikes to ~10 W, and an axle's
    exit there rings through the axles behind it."""
    return min(DEFAULT_SWEEP_EXCLUDE, 0.25 * case.length)


def _force_change(fine: Trace, coarse: Trace, order: int, ends, exclude: float) -> float:
    """Richardson's correction of one axle's contact force (its error at the held force's
    ``order``), a fraction of its range, over its samples more than ``exclude`` m from the
    ends (x from the left end, like ``ends``)."""
    keep = (fine.x > ends[0] + exclude) & (fine.x < ends[1] - exclude)
    if not keep.any():
        return 0.0
    force_range = np.ptp(fine.contact_force[keep])
    change = np.abs(ladder.error(fine.contact_force, coarse.contact_force, order))[keep]
    return float(change.max() / force_range) if force_range > 0 else 0.0


def trace(case: Case, v: float, result: March, sample: float) -> Trace:
    return Trace.from_steps(case, v, result.t, result.force.T, result.wheel.T, result.body.T,
                            result.body_acceleration.T, sample)
