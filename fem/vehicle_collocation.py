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
        self.element_dofs = to_free[2 * self.element[..., None] + np.arange(4)]  # -1 where constrained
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
        # The steps where every axle is on the beam at every stage, and in one element (the
        # rule on a single vehicle: a step travels a quarter element), and that element: their
        # contact system needs no search for the elements under the contacts.
        steps = shape[0]
        on_flat, element_flat = self.on.reshape(steps, -1), self.element.reshape(steps, -1)
        self.first_element = element_flat[np.arange(steps), on_flat.argmax(axis=1)]
        self.all_on = on_flat.all(axis=1)
        self.one_element = self.all_on & (element_flat == self.first_element[:, None]).all(axis=1)


class CollocationMarch:
    """The coupled step, one method per job: the beam's stages without the contacts
    (:meth:`free_stages`), the contacts' stage system (:meth:`coupling`, :meth:`increments`),
    the stages with the contact forces and the step's end (:meth:`end_of_step`)."""

    def __init__(self, sysm, element, mesh, case, v: float, grid, stages: int, t_end: float):
        vehicle = case.load.vehicle
        self.dt = dt = grid[1] - grid[0]
        self.rule = rule = GaussLegendre.of(stages)
        self.matrices = StageMatrices(rule, sysm.M, sysm.C, sysm.K, dt, BAND)
        mu = self.matrices.mu
        to_free = sysm.to_free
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
        self.springs = self.eye / self.k_c - self.R  # the contact system of a step with every axle on
        self.everyone = np.nonzero(np.ones((stages, A), bool))  # (stage, axle) of every contact

    def free_stages(self, u, vel) -> list:
        """Vt0_k: the transformed stages without the contact forces."""
        Mv_n, Ku_n = self.M @ vel, self.K @ u
        return [self.matrices.solve(j, self.from_velocity[j] * Mv_n - self.from_displacement[j] * Ku_n)
                for j in self.kept]

    def coupling(self, k: int, u, stage0):
        """Step k's contact stage displacements without the forces w0 (s, A), their sensitivity to
        the stage forces G ((s A) x (s A), stage-major) and the sources: per element under a
        contact on the beam, its (stage, axle) index arrays."""
        paths, dt, rule = self.paths, self.dt, self.rule
        on, el, dofs, N = paths.on[k], paths.element[k], paths.dofs[k], paths.N[k]
        # w0_ai = N_ai . (u_n + dt Re' sum_k T_ik lambda_k Vt0_k) at its element's DOFs
        w0 = (N * u[dofs]).sum(axis=-1)
        for j in self.kept:
            w0 += dt * rule.weight[j] * (self.P[:, j, None] * (N * stage0[j][dofs]).sum(axis=-1)).real
        if paths.one_element[k]:
            sources = {int(paths.first_element[k]): self.everyone}
        else:
            stage_of, axle_of = np.nonzero(on)
            sources = {int(e): (stage_of[el[stage_of, axle_of] == e], axle_of[el[stage_of, axle_of] == e])
                       for e in np.unique(el[stage_of, axle_of])}
        s, A = on.shape
        G = np.zeros((s, A, s, A))
        for j in self.kept:
            for e, (jj, c) in sources.items():
                window = self.matrices.columns(j, e, paths.element_dofs[k][jj[0], c[0]])
                seen = np.einsum("iad,iadq->iaq", N, window.at(dofs))  # N_ai . S_k^-1 at e's four DOFs
                G[:, :, jj, c] += (self.factor[j][:, None, jj] * (seen @ N[jj, c].T)).real
        return w0, G.reshape(s * A, s * A), sources

    def increments(self, k: int, w0, G, state):
        """The stage increments dF (s A, stage-major) of every axle's spring, 0 off the beam. A
        unilateral contact that would pull at a stage leaves the rail there (F = 0, dF = -W, its
        spring's condition dropped) and the others solve without it, until none pulls: the
        global modes' lift-off, stage by stage."""
        on = self.paths.on[k].ravel()
        z0 = (state @ self.own.Pz.T).T  # (s, A): the wheels' stage displacements without increments
        if self.paths.all_on[k]:
            system = self.springs + G
            rhs = (z0 - w0 - self.paths.ridge[k]).ravel() - G @ (on * self.W)
        else:  # an axle off the beam at a stage: its row dF = 0
            system = np.where(on[:, None], self.springs + G * on[None, :], self.eye)
            rhs = np.where(on, (z0 - w0 - self.paths.ridge[k]).ravel() - G @ (on * self.W), 0.0)
        increment = np.linalg.solve(system, rhs)
        if not self.unilateral:
            return increment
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

    def end_of_step(self, k: int, u, vel, stage0, sources, increment):
        """(u, u') at the step's end: the stages loaded by the contact forces F = W + dF."""
        N = self.paths.N[k]
        force = self.paths.on[k] * (self.W + increment.reshape(N.shape[:2]))
        u_new, v_new = u.copy(), self.share * vel
        for j in self.kept:
            u_new += (self.end_u[j] * stage0[j]).real
            v_new += (self.end_v[j] * stage0[j]).real
            for e, (jj, c) in sources.items():  # each element's forces, on its columns' window
                window = self.matrices.columns(j, e, self.paths.element_dofs[k][jj[0], c[0]])
                loaded = window.values @ ((self.loading[j, jj] * force[jj, c]) @ N[jj, c])
                span = slice(window.lo, window.lo + loaded.size)
                u_new[span] += (self.end_u[j] * loaded).real
                v_new[span] += (self.end_v[j] * loaded).real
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
    for k in range(steps):
        stage0 = run.free_stages(u, vel)
        w0, G, sources = run.coupling(k, u, stage0)
        increment = run.increments(k, w0, G, state)
        u_new, v_new = run.end_of_step(k, u, vel, stage0, sources, increment)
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
