"""A vehicle coupled to the global modes: the contact force as one unknown per step.

The contact force F = W + dF splits into the weight W, a constant force moving with the
vehicle, and the increment dF(t) the vehicle's dynamics add. The weight's response is the
closed form of Section 2 (eqs 4, 8, with the quasi-static correction: :func:`modal.field`),
exact at any instant. The increment is held constant over each step of dt and fixed by the
contact condition at the step's end, as the half-beams fix their junction forces
(:mod:`analytic.junction`): every mode and the vehicle are propagated exactly over the step
(the damped oscillator's transition, :class:`analytic.junction.StepOperators`; the
vehicle's matrix exponential), so a step costs O(modes).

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
"""
from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
import scipy.linalg

from cases import Case, default_step_bound
from cases.vehicle import Profile, Trace, contact_frequency, passage_time

from . import duhamel, modal, statics
from .junction import StepOperators
from .uniform_grid import grid_sum

# Steps whose mode shapes are evaluated at once (modes x STEP_BLOCK numbers per array).
STEP_BLOCK = 1024


def line_shapes(modes: modal.ModeSet, x_first: float, dx: float, count: int) -> np.ndarray:
    """Mode shapes at the uniform grid x_first + b dx, b < count (from the left end): (N, count),
    as :meth:`modal.ModeSet.shapes` gives them (to 1.4e-9 of the terms' size:
    :mod:`analytic.uniform_grid`), segment by segment along the grid."""
    x = x_first + dx * np.arange(count)
    lo, hi = modes.segments[0].x0, modes.segments[-1].x1
    tol = 1e-12 * (hi - lo)
    x = np.clip(x, lo - tol, hi + tol)
    out = np.zeros((modes.count, count))
    for i, seg in enumerate(modes.segments):
        last = i == len(modes.segments) - 1
        inside = (x >= seg.x0 - (tol if i == 0 else 0.0)) & ((x <= seg.x1 + tol) if last else (x < seg.x1))
        idx = np.flatnonzero(inside)  # a run of consecutive points: the grid is monotonic
        if idx.size == 0:
            continue
        first, last = idx[0], idx[-1] + 1
        out[:, first:last] = grid_sum(seg.c, seg.rho * (x[first] - seg.x0 - seg.anchor), seg.rho * dx, last - first)
    return out


@dataclass(frozen=True)
class VehicleStep:
    """The vehicle's exact one-step map under a force increment held over the step: its state
    y = (z, z') goes to ``transition`` y + ``response`` dF (dF acting upward on the wheel)."""

    transition: np.ndarray  # (2n, 2n)
    response: np.ndarray  # (2n,)
    rates: np.ndarray  # (2n, 2n): y' = rates y + forcing dF
    forcing: np.ndarray  # (2n,)

    @classmethod
    def over(cls, vehicle, dt: float) -> "VehicleStep":
        M, C, K = vehicle.matrices()
        n = M.shape[0]
        Minv = np.linalg.inv(M)
        rates = np.block([[np.zeros((n, n)), np.eye(n)], [-Minv @ K, -Minv @ C]])
        forcing = np.concatenate([np.zeros(n), -Minv[:, -1]])  # -dF on the wheel, the last coordinate
        # expm of the augmented [[A, b], [0, 0]] dt gives exp(A dt) and int_0^dt exp(A s) ds b at once
        augmented = np.zeros((2 * n + 1, 2 * n + 1))
        augmented[:2 * n, :2 * n] = rates * dt
        augmented[:2 * n, -1] = forcing * dt
        E = scipy.linalg.expm(augmented)
        return cls(E[:2 * n, :2 * n], E[:2 * n, -1], rates, forcing)


@dataclass(frozen=True)
class Pass:
    """The weight's passage over one segment: the exponents of its modal force and its exact
    response over one full step (as in :func:`modal.coordinates_on_grid`)."""

    seg: modal.SegmentTerms
    s: np.ndarray  # (N, m): the modal force on the segment is Re sum_m c exp(e0 + s tau)
    e0: np.ndarray
    t_in: float
    t_out: float
    step_q: np.ndarray  # c times the response to exp(s tau) over one step, (N, m)
    step_v: np.ndarray


def passes(modes: modal.ModeSet, case: Case, v: float, dt: float) -> list[Pass]:
    """The weight's passes over the segments (a vehicle standing still: one, for ever)."""
    d = case.load.direction
    out = []
    path = modal.load_path(case, v) if v > 0 else \
        [(case.segment_at(case.load_start), 0.0, np.inf, case.load_start - case.edges[case.segment_at(case.load_start)])]
    for i, t_in, t_out, xi_in in path:
        seg = modes.segments[i]
        s = seg.rho * (d * v)
        Qq, Qv = duhamel.forced(s, 0.0, modes.a[:, None], modes.omega2[:, None], dt)
        out.append(Pass(seg, s, seg.rho * (xi_in - seg.anchor), t_in, t_out, seg.c * Qq, seg.c * Qv))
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


def weight_steps(modes: modal.ModeSet, path: list[Pass], P: float, grid: np.ndarray, lo: int, hi: int):
    """The weight's contribution over each step k = lo .. hi - 1 (from rest at its start) to
    (q, q') at its end: (N, hi - lo) each. Full steps on one segment are exp(e0 + s (t_k -
    t_in)) times the precomputed step response, all at once; a step in which the weight
    changes segment is integrated exactly in parts (:func:`weight_part`)."""
    t0, t1 = grid[lo:hi], grid[lo + 1:hi + 1]
    dt = grid[1] - grid[0]
    dq = np.zeros((modes.count, hi - lo))
    dv = np.zeros((modes.count, hi - lo))
    straddles = np.zeros(hi - lo, bool)
    for p in path:
        inside = (t0 >= p.t_in) & (t1 <= p.t_out * (1 + 1e-12))
        straddles |= (t0 < p.t_out) & (t1 > p.t_in) & ~inside
        idx = np.flatnonzero(inside)  # consecutive steps
        if idx.size:
            first, last = idx[0], idx[-1] + 1
            # exp(e0 + s (t_k - t_in)): the shape terms at the step's start, along the uniform grid
            e0 = p.e0 + p.s * (t0[first] - p.t_in)
            dq[:, first:last], dv[:, first:last] = grid_sum(P * np.array([p.step_q, p.step_v]), e0, p.s * dt,
                                                            last - first)
    for b in np.flatnonzero(straddles):
        dq[:, b], dv[:, b] = weight_part(modes, path, P, t0[b], t1[b])
    return dq, dv


# The held force's share of the step-end increment: HELD_SPRING for a contact spring (the
# trapezoidal mean: second order, no numerical damping of the contact's ringing), HELD_RIGID for a
# rigid contact (the end value: first order and dissipative, but the mean would ring at 2 dt
# against the constraint: the junction's lesson).
HELD_SPRING, HELD_RIGID = 0.5, 1.0


def held_share(vehicle) -> float:
    return HELD_RIGID if vehicle.rigid else HELD_SPRING


@dataclass(frozen=True)
class March:
    """One march at one step: the step ends' values and the modal coordinates at the snapshot
    times."""

    t: np.ndarray  # step ends, 0 .. t_end
    force: np.ndarray  # F = W + dF at the step ends (dF held over the step before)
    wheel: np.ndarray  # z_w
    body: np.ndarray  # z_b (the wheel's for a mass)
    body_acceleration: np.ndarray
    snapshot_q: np.ndarray  # (modes, times): the modal coordinates (weight and increment)
    snapshot_force: np.ndarray  # (times,): F = W + dF held at each snapshot


def march(modes: modal.ModeSet, case: Case, v: float, steps: int, times, theta: float | None = None) -> March:
    """Step the coupled modes and vehicle over the passage in ``steps`` steps; the modal
    coordinates at ``times``. The force held over a step is theta dF_(k+1) + (1 - theta) dF_k
    (default :func:`held_share`)."""
    theta = held_share(case.load.vehicle) if theta is None else theta
    vehicle = case.load.vehicle
    W = vehicle.weight
    t_end = passage_time(case, v)
    dt = t_end / steps
    grid = dt * np.arange(steps + 1)
    start, d = case.load_start, case.load.direction
    x_end = start + d * v * grid
    x_mid = start + d * v * (grid[1:] - 0.5 * dt)
    profile = Profile(case.irregularities)(case.from_left(x_end))
    op = StepOperators.over(modes.a, modes.omega2, dt)
    path = passes(modes, case, v, dt)
    vs = VehicleStep.over(vehicle, dt)
    n = len(vehicle.dofs)
    wheel, body = n - 1, 0
    gamma_w = float(vs.response[wheel])
    k_c = vehicle.k_contact

    times = np.asarray(times, float)
    order = np.argsort(times, kind="stable")
    snapshot_q = np.zeros((modes.count, times.size))
    snapshot_force = np.full(times.size, W)
    si = 0
    while si < times.size and times[order[si]] <= 0.0:
        si += 1
    next_snapshot = float(times[order[si]]) - 1e-9 * dt if si < times.size else np.inf

    # The modes' state as (2, N): row 0 the coordinates q, row 1 their rates. Over a step it goes
    # to A state + weight + held unit (:class:`Block`), A the free transition (diagonal in the
    # mode, 2 x 2 in (q, q'): state * diagonal + state[::-1] * across); so a step costs five
    # products over the modes.
    diagonal = np.array([op.qq, op.vv])
    across = np.array([op.qv, op.vq])
    state = np.zeros((2, modes.count))
    y = np.zeros(2 * n)
    y[:n] = profile[0]  # the vehicle at rest on the rail's profile at the entry
    states = np.zeros((steps + 1, 2 * n))
    states[0] = y
    dF = np.zeros(steps + 1)
    transition, response = vs.transition, vs.response
    unilateral = vehicle.unilateral
    increment = 0.0  # dF at the step ends, the latest
    for lo in range(0, steps, STEP_BLOCK):
        hi = min(steps, lo + STEP_BLOCK)
        block = Block.over(modes, case, path, op, grid, lo, hi, x_mid[lo], d * v * dt, theta, gamma_w,
                           profile[lo + 1:hi + 1])
        rows, weight, unit = block.rows, block.weight, block.unit
        known, through_modes, flexibility = block.known, block.through_modes, block.flexibility
        for b, k in enumerate(range(lo, hi)):
            previous = state
            free = diagonal * state + across * state[::-1]
            vehicle_free = transition @ y
            start_share = (1.0 - theta) * increment
            gap = float(vehicle_free[wheel]) + start_share * (gamma_w - through_modes[b]) - \
                float(rows[b] @ free[0]) - known[b]
            previous_increment = increment
            if k_c is None:
                increment = gap / flexibility[b]
            else:
                increment = k_c * gap / (1.0 + k_c * flexibility[b])
            if unilateral and W + increment < 0.0:
                increment = -W
            held = theta * increment + start_share
            state = free + weight[b]
            state += held * unit[b]
            y = vehicle_free + held * response
            states[k + 1] = y
            dF[k + 1] = increment
            while (k + 1) * dt >= next_snapshot:  # a snapshot within this step
                j = order[si]
                tau = min(max(times[j] - grid[k], 1e-300), dt)
                snapshot_q[:, j] = within_step(modes, path, W, previous, held * block.phi_mid[:, b], grid[k], tau)
                snapshot_force[j] = W + previous_increment + (tau / dt) * (increment - previous_increment)
                si += 1
                next_snapshot = float(times[order[si]]) - 1e-9 * dt if si < times.size else np.inf
    accelerations = states @ vs.rates.T + dF[:, None] * vs.forcing[None, :]
    return March(grid, W + dF, states[:, wheel], states[:, body], accelerations[:, n + body], snapshot_q,
                 snapshot_force)


@dataclass(frozen=True)
class Block:
    """What the steps lo .. hi - 1 need, all known before they are taken: the shapes at the
    contact's end and mid positions (rows: (block, N), step b's end shapes contiguous), the
    weight's step (block, 2, N) and the modes' response to the unit force held at the mid
    position (block, 2, N); and, as Python floats, since the loop over the steps runs over
    scalars: w_c at the step's end from the weight's step, its static remainder W R and the
    profile (known); the end shapes' product with the held unit response (through_modes); the
    step's contact flexibility to the held share theta (flexibility: through the modes over
    the step, the left-out modes' residual R taking the increment, less the wheel's own
    theta gamma_w)."""

    phi_mid: np.ndarray
    rows: np.ndarray
    weight: np.ndarray
    unit: np.ndarray
    known: list
    through_modes: list
    flexibility: list

    @classmethod
    def over(cls, modes, case, path, op, grid, lo, hi, x_mid, dx, theta, gamma_w, profile) -> "Block":
        """The block of steps lo .. hi - 1 of ``grid``, its first mid position x_mid (from the
        left end), the contact's travel per step dx (signed) and the profile at the ends."""
        W = case.load.vehicle.weight
        # the shapes at the steps' mid and end positions, alternately on one grid of half steps
        both = line_shapes(modes, x_mid, 0.5 * dx, 2 * (hi - lo))
        phi_mid, phi_end = both[:, 0::2], both[:, 1::2]  # (N, block) each
        weight_q, weight_v = weight_steps(modes, path, W, grid, lo, hi)
        residual = _residual(case, modes, x_mid + 0.5 * dx + dx * np.arange(hi - lo), phi_end)
        through_modes = np.einsum("nb,nb->b", phi_end, phi_mid * op.qc[:, None])
        known = np.einsum("nb,nb->b", phi_end, weight_q) + W * residual + profile
        return cls(phi_mid, np.ascontiguousarray(phi_end.T), np.stack([weight_q.T, weight_v.T], axis=1),
                   np.array([op.qc, op.vc])[None, :, :] * phi_mid.T[:, None, :], known.tolist(),
                   through_modes.tolist(), (theta * through_modes + residual - theta * gamma_w).tolist())


def within_step(modes, path, W, previous, held_shape, t_start, tau):
    """The modal coordinates tau into a step from ``previous`` (2, N), under the held force's
    modal loads ``held_shape`` and the weight."""
    part = StepOperators.over(modes.a, modes.omega2, tau)
    return part.free(previous[0], previous[1])[0] + held_shape * part.qc + \
        weight_part(modes, path, W, t_start, t_start + tau)[0]


def _residual(case, modes, x, phi):
    """R(x) = G(x, x) - sum_j phi_j(x)^2 / omega_j^2, the left-out modes' static flexibility."""
    return statics.green_at_load(case, x) - np.einsum("nb,nb->b", phi, phi / modes.omega2[:, None])


def snapshots(modes: modal.ModeSet, case: Case, v: float, x, times, result: March, counts=None):
    """w(x, t) at the snapshot times, the series cut at each of ``counts`` modes (default: all):
    sum_j phi_j(x) q_j plus the force's quasi-static remainder F (G(x, x_c) - sum_j phi_j(x)
    phi_j(x_c) / omega_j^2)."""
    x = np.asarray(x, float)
    times = np.asarray(times, float)
    counts = counts or [modes.count]
    phi = modes.shapes(x)
    xc, on = modal.load_position(case, v, times)
    G = statics.green(case, xc[on], x) if on.any() else None
    phi_c = modes.shapes(xc[on]) / modes.omega2[:, None]
    out = []
    for n in counts:
        w = result.snapshot_q[:n].T @ phi[:n]
        if on.any():
            w[on] += result.snapshot_force[on][:, None] * (G - phi_c[:n].T @ phi[:n])
        out.append(w)
    return out


# The default step: HELD_STEP_FRACTION / omega, omega the contact's frequency
# (cases.vehicle.contact_frequency), and at most the free wave's bound. The modes are propagated
# exactly, so only the held force's history needs resolving: on case study 2's tracks shortened to
# 30 m + 30 m with its vehicle, 0.08 (dt = 2.7e-5 s) left 2.2e-3 / 1.1e-3 of the force's range at
# 83.3 / 200 m/s against dt = 7e-6 s with 300 modes, twice that step 1.8e-2 / 2.8e-3; on a drawn
# 500 kg wheel over 1e7 / 1.3e7 N/m^2 at 60 m/s, 0.08 left 5.0e-3 and dt = 1e-5 s (0.02) 2.2e-3.
HELD_STEP_FRACTION = 0.05


def default_steps(case: Case, v: float) -> int:
    """Steps over the passage (an even count, so that Richardson's 2 dt shares the grid)."""
    t_end = passage_time(case, v)
    dt = min(HELD_STEP_FRACTION / contact_frequency(case), default_step_bound(replace(case, load=replace(
        case.load, vehicle=None)), v))
    return 2 * int(np.ceil(t_end / dt / 2.0))


def run(modes: modal.ModeSet, case: Case, v: float, x, times, steps: int, sample: float, richardson: bool):
    """The snapshots (len(times), len(x)), the trace, the own error estimate (a fraction of the
    peak |w|) and the numerics of one vehicle run; with ``richardson`` both extrapolated from
    ``steps`` and ``steps / 2``: X + (X - X_2dt) / (2^p - 1), p the held force's order (2 for
    the mean of a spring contact, 1 for the end value of a rigid one). A unilateral contact
    that is lost in either march is not extrapolated (the expansion in dt does not hold across
    a loss or a landing): the fine march stands, its estimate the whole difference."""
    counts = [modes.count, max(1, modes.count // 2), max(1, modes.count // 4)]
    fine = march(modes, case, v, steps, times)
    w_levels = snapshots(modes, case, v, x, times, fine, counts)
    w = w_levels[0]
    path = trace(case, v, fine, sample)
    truncation, _ = modal.truncation_estimate(*w_levels)
    order = 2 if held_share(case.load.vehicle) == 0.5 else 1
    numerics = {"dt": float(fine.t[1] - fine.t[0]), "steps": steps, "richardson": richardson,
                "held_share": held_share(case.load.vehicle)}
    if not richardson:
        return w, path, truncation, numerics
    coarse = march(modes, case, v, steps // 2, times)
    w_coarse = snapshots(modes, case, v, x, times, coarse)[0]
    path_coarse = trace(case, v, coarse, sample)
    gain = 1.0 / (2.0**order - 1.0)
    peak = np.abs(w).max() if w.size else 0.0
    time_part = float(np.abs(w - w_coarse).max() * gain / peak) if peak > 0 else 0.0
    extrapolated = {name: getattr(path, name) + gain * (getattr(path, name) - getattr(path_coarse, name))
                    for name in Trace.FIELDS}
    lost = case.load.vehicle.unilateral and bool(path.contact_lost or path_coarse.contact_lost)
    numerics["richardson"] = not lost
    force_range = np.ptp(path.contact_force)
    numerics["force_change"] = float(np.abs(path.contact_force - path_coarse.contact_force).max() * gain /
                                     force_range) if force_range > 0 else 0.0
    if lost:  # the expansion in dt does not hold across the contact's losses and landings
        return w, path, truncation + time_part * (2.0**order - 1.0), numerics
    return (w + gain * (w - w_coarse), Trace(path.t, path.x, **extrapolated), truncation + time_part, numerics)


def trace(case: Case, v: float, result: March, sample: float) -> Trace:
    return Trace.from_steps(case, v, result.t, result.force, result.wheel, result.body, result.body_acceleration,
                            sample)
