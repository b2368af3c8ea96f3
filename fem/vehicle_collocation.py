"""A vehicle on contact springs in the Gauss-Legendre march (:mod:`fem.collocation`): the
contact forces as unknowns at every stage.

Newmark's period error accumulates over a passage of an undamped track: the contact's ringing
(near a kHz) drifts in phase like omega T (omega dt)^2 / 12, which held the Newmark march to
~1.4e-6 s steps (1.75 million on case study 2 at 300 km/h). The s-stage collocation drifts like
omega T (omega dt)^(2 s) / 100800 for s = 3: below 1e-4 rad there at its default step, 73 times
Newmark's, which is set instead by the contact crossing the elements and the mesh's modes the
crossing excites (cases.resolution.COLLOCATION_STEP_FRACTION).

Each axle's contact spring joins the wheel (vehicle coordinate z_w) and the beam's contact
point x_c(t): the increment over the weight is dF = k_c (z_w - N(x_c)^T u - r(x_c)), the force
on the beam F = W + dF through the shape functions N(x_c) of the element under the contact,
and on the vehicle -dF at its wheel (its coordinates are measured from static equilibrium).
At the stages t_n + c_i dt, every stage displacement under the contact is affine in the stage
forces F_cj of every axle (collocation.py's transformed stages: one banded solve per kept
eigenvalue, and each element's four columns of the inverse, solved on a window of the DOFs
around it and cached as the contact crosses it):

    N_ai^T U_i = w0_ai + sum_cj G_ai,cj F_cj,
    G_ai,cj = dt sum_k Re'(T_ik lambda_k mu_k Tinv_kj N_ai^T S_k^-1 N_cj),

(Re' summing a conjugate pair), and so is the wheel's stage displacement in its own
increments, Zw_ai = z0_ai + sum_j R_ij dF_aj (:class:`OwnStages`, the vehicle's same
collocation in closed matrices). The springs then give the (s A) x (s A) system

    (I / k_c - R + G diag(on)) dF = z0 - w0 - G (on W) - r,

an axle off the beam at a stage carrying dF = 0 and no weight. The contact force reported at a
step's end is the spring's at the end state, and its rate there (the moving point's
N^T u' + V N'^T u) lets the trace interpolate the step by cubic Hermite polynomials instead of
straight lines.

A unilateral contact leaves the rail at the stages where its spring would pull (F = 0 there)
and lands where it would press again, stage by stage, as the global modes do step by step: a
loss or a landing falls inside a step, where the collocation polynomial does not hold, so the
march is of low order across it. Rigid contacts take the Newmark march (:mod:`fem.vehicle`).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse.linalg

from .collocation import GaussLegendre, StageMatrices, StageStep
from .assembly import BAND
from .vehicle import VehicleHistory, axles_on_beam, contact_path


@dataclass(frozen=True)
class OwnStages:
    """The vehicle's collocation step as affine maps of its state s = (z, z') (2 m) and its
    stage increments dF (s,): the wheel's stage displacements Zw = Pz s + R dF and the step's
    end state Q s + Qf dF, from

        (I (x) M + dt A (x) C + dt^2 A^2 (x) K) a = -1 (x) K z - (1 (x) C + dt A1 (x) K) z'
                                                    - I (x) e_w dF,
        Z = 1 (x) z + dt A1 (x) z' + dt^2 (A^2 (x) I) a,

    z_(n+1) = z + dt z' + dt^2 (b^T A (x) I) a, z'_(n+1) = z' + dt (b^T (x) I) a."""

    Pz: np.ndarray  # (s, 2m)
    R: np.ndarray  # (s, s)
    Q: np.ndarray  # (2m, 2m)
    Qf: np.ndarray  # (2m, s)

    @classmethod
    def of(cls, rule: GaussLegendre, Mv, Cv, Kv, dt: float) -> "OwnStages":
        s, m = rule.stages, Mv.shape[0]
        A, A2, one, eye = rule.A, rule.A @ rule.A, np.ones((s, 1)), np.eye(m)
        A1 = A @ one
        H = np.kron(np.eye(s), Mv) + dt * np.kron(A, Cv) + dt * dt * np.kron(A2, Kv)
        wheel = np.zeros((m, 1))
        wheel[-1] = 1.0
        from_state = np.hstack([-np.kron(one, Kv), -(np.kron(one, Cv) + dt * np.kron(A1, Kv))])
        acc_state = np.linalg.solve(H, from_state)  # (s m, 2 m)
        acc_force = np.linalg.solve(H, -np.kron(np.eye(s), wheel))  # (s m, s)
        stage_z = np.hstack([np.kron(one, eye), dt * np.kron(A1, eye)])
        lift = dt * dt * np.kron(A2, eye)
        pick = np.arange(s) * m + m - 1  # the wheel's row of each stage
        Z_state, Z_force = stage_z + lift @ acc_state, lift @ acc_force
        end_z = np.hstack([eye, dt * eye]) + dt * dt * np.kron(rule.b @ A, eye) @ acc_state
        end_v = np.hstack([np.zeros((m, m)), eye]) + dt * np.kron(rule.b, eye) @ acc_state
        Qf = np.vstack([dt * dt * np.kron(rule.b @ A, eye) @ acc_force, dt * np.kron(rule.b, eye) @ acc_force])
        return cls(Z_state[pick], Z_force[pick], np.vstack([end_z, end_v]), Qf)


class StagePaths:
    """Every axle's contact at every stage of every step, and at the step ends: elements, DOFs,
    shapes (and at the ends their x-derivative), profile, on the beam or not."""

    def __init__(self, case, mesh, element, to_free, velocity_x, v, grid, rule, t_end):
        offsets = case.load.vehicle.offsets
        dt = grid[1] - grid[0]
        stage_t = grid[:-1, None] + rule.c[None, :] * dt  # (steps, s)
        stage = [contact_path(case, mesh, element, to_free, velocity_x, stage_t.ravel(), o) for o in offsets]
        end = [contact_path(case, mesh, element, to_free, velocity_x, grid, o) for o in offsets]
        shape = stage_t.shape
        # (steps, s, A) and (steps, s, A, 4)
        self.element = np.stack([p[1].reshape(shape) for p in stage], axis=-1)
        self.dofs = np.stack([p[2].reshape(shape + (4,)) for p in stage], axis=-2)  # 0 where constrained
        self.N = np.stack([p[3][0].reshape(shape + (4,)) for p in stage], axis=-2)
        self.ridge = np.stack([p[4][0].reshape(shape) for p in stage], axis=-1)
        self.on = axles_on_beam(case, v, stage_t.ravel(), offsets, t_end).reshape(shape + (len(offsets),))
        # (steps + 1, A), (steps + 1, A, 4)
        self.x_end = np.stack([p[0] for p in end], axis=1)
        self.dofs_end = np.stack([p[2] for p in end], axis=1)
        self.N_end = np.stack([p[3][0] for p in end], axis=1)
        self.slope_end = np.stack([p[3][1] for p in end], axis=1)
        self.ridge_end = np.stack([p[4][0] for p in end], axis=1)
        self.ridge_slope_end = np.stack([p[4][1] for p in end], axis=1)
        self.on_end = axles_on_beam(case, v, grid, offsets, t_end)


@dataclass(frozen=True)
class CouplingBlock:
    """What the contacts' path alone fixes over the steps k0 .. k0 + K - 1, made ahead for the
    block (a Python statement per element crossed, not per step): the contacts' stage
    displacements' sensitivity to the stage forces, and each contact's response at the step's
    end per unit stage force, on a span of the free DOFs (contacts stage-major, like G)."""

    k0: int
    # the springs' (s A) x (s A) system (I / k_c - R + G diag(on)), an axle off the beam at a
    # stage its row dF = 0, and its inverse
    system: np.ndarray  # (K, sA, sA)
    inverse: np.ndarray  # (K, sA, sA)
    held: np.ndarray  # (K, sA): G (on W), the weights' share in the stage displacements
    start: np.ndarray  # (K, sA): the first free DOF of each contact's span
    shared: np.ndarray  # (K,): every contact's span starts at the same DOF
    response_u: np.ndarray  # (K, sA, L): u_(n+1) per unit stage force, on the span
    response_v: np.ndarray  # (K, sA, L): u'_(n+1) likewise


class CollocationMarch:
    """The coupled step, one method per job: the beam's stages without the contacts
    (:meth:`free_stages`) and their displacements at the contacts (:meth:`free_displacements`),
    the contacts' stage system (:meth:`increments`), the stages with the contact forces and the
    step's end (:meth:`end_of_step`). What the contacts' path alone fixes (the system's matrix
    and each contact's response) is made ahead, a block of steps at a time (:meth:`block`)."""

    # A block of couplings holds at most this many bytes (G and the responses on their spans: some
    # 40 kB a step for one axle on case study 2, whose slowest window spans some 770 DOFs), or one
    # step's if that is more: the first block is one step, since its spans' length is known only
    # once it is made. (A step's share, (s A)^2 + 2 s A L numbers for windows of L DOFs, is what the
    # step itself works on: its system and each contact's response.)
    BLOCK_BYTES = 8 * 2**20
    MAX_BLOCK_STEPS = 4096

    def __init__(self, sysm, element, mesh, case, v: float, grid, stages: int, t_end: float):
        vehicle = case.load.vehicle
        self.dt = dt = grid[1] - grid[0]
        self.rule = rule = GaussLegendre.of(stages)
        self.matrices = StageMatrices(rule, sysm.M, sysm.C, sysm.K, dt, BAND)
        mu = self.matrices.mu
        self.n, self.to_free = sysm.K.shape[0], sysm.to_free
        to_free = self.to_free
        self.velocity_x = case.load.direction * v
        self.paths = StagePaths(case, mesh, element, to_free, self.velocity_x, v, grid, rule, t_end)
        self.Mv, self.Cv, self.Kv = vehicle.matrices()
        self.own = OwnStages.of(rule, self.Mv, self.Cv, self.Kv, dt)
        self.W, self.k_c, self.unilateral = vehicle.weight, vehicle.k_contact, vehicle.unilateral
        self.axles = A = len(vehicle.offsets)
        # C enters through the stage matrices alone (the stages' velocities are the unknowns);
        # M and K stay CSR: their products beat BLAS's banded dsbmv (fem.assembly, beside BAND)
        self.M, self.K = sysm.M, sysm.K
        self.kept = range(rule.lam.size)
        self.P = rule.T * rule.lam  # (s, kept): T Lambda
        step = StageStep.of(rule, dt)
        self.from_velocity, self.from_displacement = step.from_velocity, step.from_displacement
        # u_(n+1) = u_n + Re sum_k end_u_k Vt_k, v_(n+1) = share v_n + Re sum_k end_v_k Vt_k
        self.end_u, self.end_v, self.share = step.end_u, step.end_v, step.share
        # G's stage factors dt Re'(T_ik lambda_k mu_k Tinv_kj): (kept, s, s)
        self.factor = dt * rule.weight[:, None, None] * self.P.T[:, :, None] * \
            (mu[:, None, None] * rule.Tinv[:, None, :])
        self.loading = step.loading  # a stage force's share in Vt_k: mu_k Tinv_kj, (kept, s)
        self.R = np.kron(self.own.R, np.eye(A))  # axle a's stage j to its stage i (stage-major, like G)
        self.eye = np.eye(stages * A)
        self.springs = self.eye / self.k_c - self.R  # the contact system without the beam's share G
        self.block_steps = 1  # then as many as BLOCK_BYTES hold (:meth:`block`)

    def free_stages(self, u, vel) -> list:
        """Vt0_k: the transformed stages without the contact forces."""
        Mv_n, Ku_n = self.M @ vel, self.K @ u
        return [self.matrices.solve(j, self.from_velocity[j] * Mv_n - self.from_displacement[j] * Ku_n)
                for j in self.kept]

    def block(self, k0: int) -> CouplingBlock:
        """The couplings of the steps from k0 on, as many as BLOCK_BYTES hold. A contact (i, a)
        on the beam in element e is a source: for each kept eigenvalue k, S_k^-1's columns at
        e's DOFs on their window give every contact's sensitivity to it,

            G_(ia, jc) += Re'(factor_k,ij N_ia^T S_k^-1[dofs_ia, e] N_jc),

        and its response at the step's end, Re sum_k end_k loading_k,j S_k^-1[:, e] N_jc, on the
        span that holds every kept eigenvalue's window of e. Grouped by source element, each
        element's columns are read once for all the block's steps that load it."""
        paths, matrices, n = self.paths, self.matrices, self.n
        s, A = paths.on.shape[1:]
        C = s * A
        k1 = min(paths.on.shape[0], k0 + self.block_steps)
        on = paths.on[k0:k1].reshape(-1, C)
        element = paths.element[k0:k1].reshape(-1, C)
        dofs, N = paths.dofs[k0:k1].reshape(-1, C, 4), paths.N[k0:k1].reshape(-1, C, 4)
        K = on.shape[0]
        steps, contacts = np.nonzero(on)
        order = np.argsort(element[steps, contacts], kind="stable")
        steps, contacts = steps[order], contacts[order]
        sources, first = np.unique(element[steps, contacts], return_index=True)
        groups = np.split(np.arange(steps.size), first[1:])
        windows = {(j, int(e)): matrices.columns(j, int(e), self.to_free[2 * int(e) + np.arange(4)])
                   for e in sources for j in self.kept}
        span_lo = {int(e): min(windows[j, int(e)].lo for j in self.kept) for e in sources}
        length = max((max(windows[j, e].lo + windows[j, e].values.shape[0] for j in self.kept) - lo
                      for e, lo in span_lo.items()), default=1)
        G = np.zeros((K, C, C))
        start = np.zeros((K, C), np.int64)
        response_u, response_v = np.zeros((K, C, length)), np.zeros((K, C, length))
        stage_of = np.repeat(np.arange(s), A)  # contact -> its stage
        for e, group in zip(sources, groups):
            kk, cc = steps[group], contacts[group]
            lo = min(span_lo[int(e)], n - length)
            start[kk, cc] = lo
            for j in self.kept:
                window = windows[j, int(e)]
                # every contact of the source's steps reads the columns at its own DOFs
                seen = np.einsum("mtd,mtdq->mtq", N[kk], window.at(dofs[kk]))
                seen = np.einsum("mtq,mq->mt", seen, N[kk, cc])
                G[kk, :, cc] += (self.factor[j][stage_of[None, :], stage_of[cc][:, None]] * seen).real
                loaded = (N[kk, cc] @ window.values.T) * self.loading[j, stage_of[cc]][:, None]  # (m, window)
                span = slice(window.lo - lo, window.lo - lo + window.values.shape[0])
                response_u[kk, cc, span] += (self.end_u[j] * loaded).real
                response_v[kk, cc, span] += (self.end_v[j] * loaded).real
        # an axle off the beam: no force, no span of its own; it shares the step's first one
        first_on = np.where(on.any(axis=1), start[np.arange(K), on.argmax(axis=1)], 0)
        start = np.where(on, start, first_on[:, None])
        self.block_steps = int(np.clip(self.BLOCK_BYTES // (8 * C * (C + 2 * length)), 1, self.MAX_BLOCK_STEPS))
        system = np.where(on[:, :, None], self.springs + G * on[:, None, :], self.eye)
        held = np.einsum("kij,kj->ki", G, on * self.W)
        shared = (start == start[:, :1]).all(axis=1)
        return CouplingBlock(k0, system, np.linalg.inv(system), held, start, shared, response_u, response_v)

    def free_displacements(self, k: int, u, stage0):
        """w0 (s, A): step k's contact stage displacements without the contact forces,
        w0_ai = N_ai . (u_n + dt Re' sum_k T_ik lambda_k Vt0_k) at its element's DOFs."""
        paths, dt, rule = self.paths, self.dt, self.rule
        dofs, N = paths.dofs[k], paths.N[k]
        w0 = (N * u[dofs]).sum(axis=-1)
        for j in self.kept:
            w0 += dt * rule.weight[j] * (self.P[:, j, None] * (N * stage0[j][dofs]).sum(axis=-1)).real
        return w0

    def increments(self, k: int, w0, block: CouplingBlock, state):
        """The stage increments dF (s A, stage-major) of every axle's spring, 0 off the beam. A
        unilateral contact that would pull at a stage leaves the rail there (F = 0, dF = -W, its
        spring's condition dropped) and the others solve without it, until none pulls: the
        global modes' lift-off, stage by stage."""
        i = k - block.k0
        on = self.paths.on[k].ravel()
        z0 = (state @ self.own.Pz.T).T  # (s, A): the wheels' stage displacements without increments
        rhs = np.where(on, (z0 - w0 - self.paths.ridge[k]).ravel() - block.held[i], 0.0)
        increment = block.inverse[i] @ rhs
        if not self.unilateral:
            return increment
        system = block.system[i]
        lost = np.zeros(on.size, bool)
        while True:
            pulling = on & ~lost & (self.W + increment < 0.0)
            if not pulling.any():
                return increment
            lost |= pulling
            keep = np.flatnonzero(~lost)
            increment = np.where(lost, -self.W, 0.0)
            increment[keep] = np.linalg.solve(system[np.ix_(keep, keep)],
                                              rhs[keep] - system[np.ix_(keep, np.flatnonzero(lost))] @ increment[lost])

    def end_of_step(self, k: int, u, vel, stage0, block: CouplingBlock, increment):
        """(u, u') at the step's end: the free stages, plus each contact's force F = W + dF times
        its response on its span (one product where the contacts share their span)."""
        force = self.paths.on[k].ravel() * (self.W + increment)
        u_new, v_new = u.copy(), self.share * vel
        for j in self.kept:
            u_new += (self.end_u[j] * stage0[j]).real
            v_new += (self.end_v[j] * stage0[j]).real
        i = k - block.k0
        length = block.response_u.shape[2]
        if block.shared[i]:
            span = slice(block.start[i, 0], block.start[i, 0] + length)
            u_new[span] += force @ block.response_u[i]
            v_new[span] += force @ block.response_v[i]
            return u_new, v_new
        for c in np.flatnonzero(force):
            span = slice(block.start[i, c], block.start[i, c] + length)
            u_new[span] += force[c] * block.response_u[i, c]
            v_new[span] += force[c] * block.response_v[i, c]
        return u_new, v_new


def march(sysm, element, mesh, case, v: float, dt: float, t_end: float, observers, stages: int,
          initial=None) -> VehicleHistory:
    """The coupled march over [0, t_end] in steps of about dt (landing on t_end), every axle on
    its contact spring; the observers see the beam's free DOFs after every step, as in
    :func:`fem.newmark.march`. It starts from the beam at rest and every axle at rest on the
    profile, or from ``initial``: the beam's free DOFs and their rates, and every axle's state
    (A, 2 m: its coordinates, then their rates; benchmarks/collocation_order.py starts a
    standing vehicle in static equilibrium)."""
    steps = max(1, int(np.ceil(t_end / dt - 1e-9)))
    grid = (t_end / steps) * np.arange(steps + 1)
    run = CollocationMarch(sysm, element, mesh, case, v, grid, stages, t_end)
    paths, own, A, m = run.paths, run.own, run.axles, run.Mv.shape[0]
    u, vel = np.zeros(sysm.K.shape[0]), np.zeros(sysm.K.shape[0])
    state = np.zeros((A, 2 * m))
    state[:, :m] = paths.ridge_end[0][:, None]  # every axle at rest on the profile at the entry
    if initial is not None:
        u, vel, state = (np.array(part, float) for part in initial)
    states = np.zeros((steps + 1, A, 2 * m))
    states[0] = state
    at_contacts = np.zeros((steps + 1, 2, A, 4))  # the beam at each contact's end DOFs: (u, u')
    at_contacts[0, 0], at_contacts[0, 1] = u[paths.dofs_end[0]], vel[paths.dofs_end[0]]
    for obs in observers:
        if hasattr(obs, "start"):
            obs.start(u, vel)
    block = run.block(0)
    for k in range(steps):
        if k - block.k0 == block.system.shape[0]:
            block = run.block(k)
        stage0 = run.free_stages(u, vel)
        w0 = run.free_displacements(k, u, stage0)
        increment = run.increments(k, w0, block, state)
        u_new, v_new = run.end_of_step(k, u, vel, stage0, block, increment)
        state = state @ own.Q.T + increment.reshape(-1, A).T @ own.Qf.T
        for obs in observers:
            obs.step(grid[k + 1], run.dt, u, vel, u_new, v_new)
        u, vel = u_new, v_new
        states[k + 1] = state
        at_contacts[k + 1, 0], at_contacts[k + 1, 1] = u[paths.dofs_end[k + 1]], vel[paths.dofs_end[k + 1]]
    ends = _ends(paths, at_contacts, states, run.Mv, run.Cv, run.Kv, run.W, run.k_c, run.velocity_x, run.unilateral)
    return VehicleHistory(grid, paths.x_end, *ends[:4], steps, rates=ends[4:])


def standing_equilibrium(sysm, mesh, case):
    """``initial`` for :func:`march`: a single vehicle at its start in static equilibrium, the
    beam's free DOFs deflected under the weight at the contact (K u = N W), their rates 0, and the
    vehicle at rest on the deflected rail (every coordinate at N^T u plus the profile, so that
    the spring carries the weight alone and the suspension nothing more). A standing vehicle
    stays there; a moving one starts from a state whose mismatch with its motion is smooth, not
    from the undeflected rail."""
    if len(case.load.vehicle.offsets) != 1:
        raise ValueError("standing_equilibrium: one vehicle, not a train")
    _, _, dofs, shapes, ridge = contact_path(case, mesh, sysm.element, sysm.to_free, 0.0, np.zeros(1))
    dofs, N = dofs[0], shapes[0][0]  # a constrained DOF reads index 0 with N = 0
    force = np.zeros(sysm.free.size)
    np.add.at(force, dofs, case.load.vehicle.weight * N)
    u = scipy.sparse.linalg.spsolve(sysm.K.tocsc(), force)
    rail = float(N @ u[dofs]) + float(ridge[0][0])
    m = len(case.load.vehicle.dofs)
    state = np.zeros((1, 2 * m))
    state[0, :m] = rail
    return u, np.zeros_like(u), state


def _ends(paths, at_contacts, states, Mv, Cv, Kv, W, k_c, velocity_x, unilateral):
    """Every axle's F, z_w, z_b and z_b'' at the step ends, then their rates ((steps + 1, A)
    each), from the beam at the contacts' DOFs (steps + 1, 2, A, 4) and the vehicles' states
    (steps + 1, A, 2 m): the spring's increment k_c (z_w - N^T u - r) and its rate k_c (z_w' -
    N^T u' - V N'^T u - V r') at the moving point, the body's acceleration and jerk from its
    equation of motion M z'' + C z' + K z = -e_w dF (a unilateral wheel off the rail: dF = -W)."""
    m = Mv.shape[0]
    on, N, slope = paths.on_end, paths.N_end, paths.slope_end
    u, vel = at_contacts[:, 0], at_contacts[:, 1]
    z, zv = states[..., :m], states[..., m:]
    w = (N * u).sum(axis=-1)
    w_rate = (N * vel).sum(axis=-1) + velocity_x * (slope * u).sum(axis=-1)
    increment = on * k_c * (z[..., -1] - w - paths.ridge_end)
    rate = on * k_c * (zv[..., -1] - w_rate - velocity_x * paths.ridge_slope_end)
    if unilateral:  # a wheel off the rail: no force, and none changing
        flying = W + increment < 0.0
        increment, rate = np.where(flying, -W, increment), np.where(flying, 0.0, rate)
    wheel = np.zeros(m)
    wheel[-1] = 1.0
    Minv = np.linalg.inv(Mv)
    za = -(zv @ Cv.T + z @ Kv.T + increment[..., None] * wheel) @ Minv.T
    zj = -(za @ Cv.T + zv @ Kv.T + rate[..., None] * wheel) @ Minv.T
    return on * (W + increment), z[..., -1], z[..., 0], za[..., 0], rate, zv[..., -1], zv[..., 0], zj[..., 0]
