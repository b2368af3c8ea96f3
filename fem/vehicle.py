"""A vehicle in the Newmark march: its coordinates beside the beam's, the contact force solved
at every step. (A vehicle on contact springs takes the Gauss-Legendre march of
:mod:`fem.vehicle_collocation` by default; this march carries every contact, rigid ones too.)

The beam carries the contact force F = W + dF through the shape functions N(x_c) of the
element under the contact point x_c(t) (:mod:`fem.beam_element`); the HHT-alpha step of
:mod:`fem.newmark` (alpha = 0: average acceleration) solves

    K_eff du = f_n + (1 + alpha) N_(n+1) F_(n+1) - alpha N_n F_n,
    so  du = du* + (1 + alpha) dF_(n+1) y,   y = K_eff^-1 N_(n+1),

with f_n the step's history terms and every force of the coupled system (the contact's, the
suspension's) weighted between the step's ends as HHT weights the beam's. y is a combination of the four columns of K_eff^-1 at the
element's DOFs, solved once per element the contact crosses, so a step costs one banded
solve as without the vehicle. Every quantity at the step's end is then affine in dF, and
the contact fixes dF:

* spring (k_contact): the wheel is a coordinate of the vehicle's own HHT step beside the
  body, loaded by -dF, and dF = k_c (z_w - N^T u - r(x_c)) (the spring is a stiffness like any
  other: its force is weighted as theirs); unilateral: dF = -W (F = 0) where W + dF < 0.
* rigid: the wheel moves with the contact point, z_w = N^T u + r, so its velocity and
  acceleration carry the moving-mass terms of the point travelling at x_c' = V (= +-v):

      z_w'  = N^T u' + V N'^T u + V r',
      z_w'' = N^T u'' + 2 V N'^T u' + V^2 N''^T u + V^2 r'',

  (N' and N'' the shape functions' x-derivatives in the element), and dF comes from the
  wheel's equation of motion, m_w z_w'' = (1 + alpha) (S - dF)_(n+1) - alpha (S - dF)_n with S
  = k_s (z_b - z_w) + c_s (z_b' - z_w') the suspension's force on it. The wheel's inertia then
  reads the beam's acceleration at the contact, so the beam's unresolved element modes must
  not ring there: with a rigid contact an HHT alpha < 0 damps them (average acceleration
  keeps their amplitude, and the contact force shows it).

The vehicle's coordinates are measured from static equilibrium (cases.vehicle), so the
weight W rides on the beam as a constant moving force and the vehicle feels dF only.

A train of vehicles (spring contacts) has one contact per axle, each with its own column y_a
(its own cache of K_eff^-1's columns) and its own vehicle: w_c,a is affine in every axle's
increment through (1 + alpha) N_a^T y_c, so the springs give an A x A system per step
(:meth:`VehicleMarch.springs`); an axle off the beam carries neither weight nor contact.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import cholesky_banded, lapack

from cases.vehicle import Profile

from .assembly import BAND, to_banded
from .newmark import Coefficients, _initial_acceleration, history_matrix



@dataclass(frozen=True)
class VehicleHistory:
    """Step-end values of a vehicle march."""

    t: np.ndarray
    x: np.ndarray  # contact position from the left end
    force: np.ndarray  # F = W + dF
    wheel: np.ndarray
    body: np.ndarray
    body_acceleration: np.ndarray
    steps: int
    # the four series' time derivatives at the step ends, where the march knows them (the
    # trace then interpolates by cubic Hermite polynomials); None: straight lines
    rates: tuple | None = None


class Affine:
    """A quantity a + b dF at the step's end (b: its sensitivity to the contact increment)."""

    __slots__ = ("a", "b")

    def __init__(self, a: float, b: float = 0.0):
        self.a, self.b = a, b

    def __add__(self, other):
        other = other if isinstance(other, Affine) else Affine(other)
        return Affine(self.a + other.a, self.b + other.b)

    __radd__ = __add__

    def __sub__(self, other):
        other = other if isinstance(other, Affine) else Affine(other)
        return Affine(self.a - other.a, self.b - other.b)

    def __mul__(self, c: float):
        return Affine(self.a * c, self.b * c)

    __rmul__ = __mul__

    def at(self, increment: float) -> float:
        return self.a + self.b * increment


class ContactColumns:
    """K_eff^-1 at the free DOFs of one element at a time (four banded solves when the contact
    enters a new element)."""

    def __init__(self, chol, to_free: np.ndarray, n_free: int):
        self.chol, self.to_free, self.n = chol, to_free, n_free
        self.element = -1
        self.columns = np.zeros((n_free, 4))

    def of(self, element: int):
        if element != self.element:
            dofs = self.to_free[2 * element + np.arange(4)]
            rhs = np.zeros((self.n, 4))
            free = dofs >= 0
            rhs[dofs[free], np.flatnonzero(free)] = 1.0
            cols, _ = lapack.dpbtrs(self.chol, rhs, lower=0)
            cols[:, ~free] = 0.0
            self.columns = cols
            self.element = element
        return self.columns


class Newmark:
    """The Newmark relations of any coordinate set (beam or vehicle) for one (beta, gamma, dt)."""

    def __init__(self, co: Coefficients, dt: float, gamma: float):
        self.co, self.dt, self.gamma = co, dt, gamma

    def acceleration(self, new, x, v, a):
        """a' = a0 (x' - x) - a2 v - a3 a."""
        return self.co.a0 * (new - x) - self.co.a2 * v - self.co.a3 * a

    def history(self, M, C, K, x, v, a, alpha):
        """The step's right-hand side from the state at its start (fem.newmark's HHT form)."""
        co = self.co
        rhs = -(K @ x) + M @ (co.a2 * v + co.a3 * a)
        if C is not None:
            rhs = rhs + C @ ((1 + alpha) * (co.a4 * v + co.a5 * a) + alpha * v)
        return rhs


class VehicleMarch:
    """The coupled step, one method per job: the beam's predictor, the contact (spring or
    rigid), the update of every state."""

    def __init__(self, sysm, element, mesh, case, v: float, dt: float, beta: float, gamma: float,
                 alpha: float):
        self.case, self.vehicle = case, case.load.vehicle
        self.W = self.vehicle.weight
        self.K, self.M, self.C = sysm.K, sysm.M, sysm.C
        self.n = self.K.shape[0]
        self.alpha, self.dt = alpha, dt
        co = Coefficients.of(beta, gamma, dt)
        self.co, self.newmark = co, Newmark(co, dt, gamma)
        Keff = co.a0 * self.M + (1 + alpha) * self.K
        if self.C is not None:
            Keff = Keff + (1 + alpha) * co.a1 * self.C
        # factored once: every step and every element's contact columns reuse it
        self.chol = cholesky_banded(to_banded(Keff, BAND), lower=False)
        # a step's right-hand side from the beam's state (u, u', u''): one CSR product (fem.newmark)
        self.H = history_matrix(self.K, self.M, self.C, co, alpha)
        self.to_free = sysm.to_free
        # one cache of K_eff^-1's columns per axle: each crosses its own elements
        self.columns = [ContactColumns(self.chol, self.to_free, self.n) for _ in case.load.vehicle.offsets]
        self.velocity_x = case.load.direction * v  # V = dx_c / dt
        self.mesh, self.element = mesh, element
        # the vehicle's own coordinates: body and wheel with a spring contact, the body alone
        # with a rigid one (the wheel is then the beam's contact point), nothing for a rigid mass
        Mv, Cv, Kv = self.vehicle.matrices()
        keep = slice(None) if not self.vehicle.rigid else slice(0, Mv.shape[0] - 1)
        self.Mv, self.Cv, self.Kv = Mv[keep, keep], Cv[keep, keep], Kv[keep, keep]
        own = self.Mv.shape[0]
        self.Kv_inv = np.linalg.inv(co.a0 * self.Mv + (1 + alpha) * (self.Kv + co.a1 * self.Cv)) if own \
            else np.zeros((0, 0))
        if not self.vehicle.rigid:
            self.own_map = OwnStep.of(self, gamma)

    # -- geometry along the path -------------------------------------------------------
    def path(self, grid, offset: float = 0.0):
        """An axle's contact path at the step ends ``grid`` (:func:`contact_path`)."""
        return contact_path(self.case, self.mesh, self.element, self.to_free, self.velocity_x, grid, offset)

    def load_vector(self, element: int, N: np.ndarray) -> np.ndarray:
        """N on the free DOFs (a full vector; constrained entries dropped)."""
        out = np.zeros(self.n + 1)
        dofs = self.to_free[2 * element + np.arange(4)]
        np.add.at(out, np.where(dofs >= 0, dofs, self.n), N)
        return out[:self.n]

    # -- the start --------------------------------------------------------------------
    def start(self, e0: int, N0: np.ndarray):
        """Beam at rest under the suddenly applied weight, vehicle in equilibrium: a(0) and dF(0)
        (a rigid wheel's inertia joins the beam's: (M + m_w N N^T) a = N W)."""
        N = self.load_vector(e0, N0)
        acc = _initial_acceleration(self.M, self.W * N)
        if not self.vehicle.rigid:
            return acc, 0.0
        Minv_N = _initial_acceleration(self.M, N)
        m_w = self.vehicle.m_wheel
        increment = -m_w * (N @ acc) / (1.0 + m_w * (N @ Minv_N))
        return acc + increment * Minv_N, increment

    # -- one step ---------------------------------------------------------------------
    def beam_predictor(self, state, elements, N, loads, old):
        """u* = u_n + du*, the beam's u_(n+1) with every increment 0, and the columns Y = K_eff^-1
        N_a on the free DOFs, (n, A): ``state`` the beam's (u, u', u'') stacked (3 n,),
        ``elements`` and ``N`` (A, 4) the axles' at the step's end, ``loads`` their weights there
        (0 off the beam); ``old`` the same (elements, N, forces W + dF) at the step's start, which
        HHT's alpha weights."""
        a = self.alpha
        if len(elements) == 1:  # one axle (on the beam throughout): its column alone
            Y = (self.columns[0].of(int(elements[0])) @ N[0])[:, None]
        else:
            Y = np.zeros((self.n, len(elements)))
            for j, (e, shape) in enumerate(zip(elements, N)):
                if loads[j]:
                    Y[:, j] = self.columns[j].of(int(e)) @ shape
        rhs = self.H @ state
        if a == 0.0:  # solve for u_(n+1) itself (fem.newmark's shortcut)
            u_star, _ = lapack.dpbtrs(self.chol, rhs, lower=0)
            u_star += Y.dot(loads)  # (dot: a small product's dispatch is a third of @'s)
            return u_star, Y
        for e_old, N_old, force_old in zip(*old):
            if force_old:
                rhs -= a * force_old * self.load_vector(e_old, N_old)
        du, _ = lapack.dpbtrs(self.chol, rhs, lower=0)
        du += (1 + a) * Y.dot(loads)
        du += state[:self.n]
        return du, Y

    def springs(self, w_c, coupling, ridge, own, increment_old, on):
        """The axles' increments dF through their contact springs and their vehicles' states
        (z, z', z'') at the step's end: w_c (A,) the contacts' deflection without the
        increments, ``coupling`` (A, A) its sensitivity to them (contact a's deflection per
        unit increment at c), own (A, 3n) and the on-beam mask ``on`` (A,). Each spring gives
        dF_a = k_c (z_w,a - w_c,a - r_a), and z_w,a = known_a + response_w dF_a, so

            (1 / k_c - response_w) dF_a + sum_c coupling_ac dF_c = known_a - w_c,a - r_a;

        a unilateral contact that would pull carries no force (dF = -W) and leaves the others to
        solve without it, until none pulls."""
        step = self.own_map
        known = own @ step.transition.T + increment_old[:, None] * step.previous
        wheel = step.wheel
        own_flexibility = 1.0 / self.vehicle.k_contact - step.response[wheel]
        target = known[:, wheel] - w_c - ridge
        if on.size == 1:  # one axle: its own condition, in scalars (a train's system below)
            increment = target[0] / (coupling[0, 0] + own_flexibility) if on[0] else 0.0
            if on[0] and self.vehicle.unilateral and self.W + increment < 0.0:
                increment = -self.W
            return np.array([increment]), known + increment * step.response
        system = coupling + own_flexibility * np.eye(on.size)
        increment = np.zeros(on.size)
        flying = np.zeros(on.size, bool)
        while True:
            touching = np.flatnonzero(on & ~flying)
            increment[flying] = -self.W
            if touching.size:
                rhs = target[touching] - system[np.ix_(touching, np.flatnonzero(flying))] @ increment[flying]
                increment[touching] = np.linalg.solve(system[np.ix_(touching, touching)], rhs)
            pulling = on & ~flying & (self.W + increment < 0.0) if self.vehicle.unilateral else on & False
            if not pulling.any():
                return increment, known + increment[:, None] * step.response
            flying |= pulling

    def rigid(self, beam: dict, ridge, own, previous: tuple):
        """dF of a rigid contact (the wheel on the beam's contact point) and the body: (dF, z_w,
        the body's coordinates, the suspension's force S on the wheel, the wheel's pull on the
        body k_s z_w + c_s z_w')."""
        V, a, co = self.velocity_x, self.alpha, self.co
        z = beam["w"] + ridge[0]
        z_dot = beam["w_dot"] + V * beam["slope"] + V * ridge[1]
        z_ddot = beam["w_ddot"] + 2 * V * beam["slope_dot"] + V * V * beam["curvature"] + V * V * ridge[2]
        increment_old, suspension_old, pull_old = previous
        suspension, pull, body = Affine(0.0), Affine(0.0), None
        if self.Mv.shape[0]:  # the body's HHT step, the wheel's motion its base
            y, yv, ya = own[0:1], own[1:2], own[2:3]
            k_s, c_s = self.vehicle.k_suspension, self.vehicle.c_suspension
            history = self.newmark.history(self.Mv, self.Cv, self.Kv, y, yv, ya, a)[0]
            pull = k_s * z + c_s * z_dot
            dy = (Affine(history - a * pull_old) + (1 + a) * pull) * self.Kv_inv[0, 0]
            body = dy + y[0]
            body_dot = co.a1 * dy - co.a4 * yv[0] - co.a5 * ya[0]
            suspension = k_s * (body - z) + c_s * (body_dot - z_dot)
        # m_w z'' = (1 + a)(S - dF)' - a (S - dF)_old  ->  dF' = S' - (m_w z'' + a (S - dF)_old) / (1 + a)
        balance = suspension - (self.vehicle.m_wheel * z_ddot + a * (suspension_old - increment_old)) * (1 / (1 + a))
        increment = balance.a / (1.0 - balance.b)
        y_new = np.zeros(0) if body is None else np.array([body.at(increment)])
        return increment, z.at(increment), y_new, suspension.at(increment), pull.at(increment)


@dataclass(frozen=True)
class OwnStep:
    """The vehicle's own HHT step (body and wheel on a contact spring) as one linear map of its
    state s = (z, z', z''): s_(n+1) = transition s_n + previous dF_n + response dF_(n+1), the
    wheel's load -dF weighted -(1 + alpha) dF_(n+1) + alpha dF_n like every force. The map is
    read off :meth:`of`'s explicit step applied to unit states, so it is that step exactly."""

    transition: np.ndarray  # (3n, 3n)
    previous: np.ndarray  # (3n,)
    response: np.ndarray  # (3n,)
    wheel: int  # the wheel's displacement in s

    @classmethod
    def of(cls, run: "VehicleMarch", gamma: float) -> "OwnStep":
        n, a, dt = run.Mv.shape[0], run.alpha, run.dt

        def step(state, increment_old, increment):
            y, yv, ya = state[:n], state[n:2 * n], state[2 * n:]
            rhs = run.newmark.history(run.Mv, run.Cv, run.Kv, y, yv, ya, a)
            rhs[-1] += a * increment_old
            y_new = y + run.Kv_inv @ rhs - (1 + a) * increment * run.Kv_inv[:, -1]
            ya_new = run.newmark.acceleration(y_new, y, yv, ya)
            return np.concatenate([y_new, yv + dt * ((1 - gamma) * ya + gamma * ya_new), ya_new])

        zero = np.zeros(3 * n)
        transition = np.column_stack([step(e, 0.0, 0.0) for e in np.eye(3 * n)])
        return cls(transition, step(zero, 1.0, 0.0), step(zero, 0.0, 1.0), n - 1)


def march(sysm, element, mesh, case, v: float, dt: float, t_end: float, observers, beta: float, gamma: float,
          alpha: float = 0.0) -> VehicleHistory:
    """The coupled march over [0, t_end] (t_end: the last axle leaves the beam, or a standing
    vehicle's duration); the observers see the beam's free DOFs after every step, as in
    :func:`fem.newmark.march`. A train of vehicles (``vehicle.offsets``) carries one vehicle
    per axle, each entering at the load's entry point when the leading axle has travelled its
    offset, on the beam until it leaves (its weight and contact spring act only there)."""
    steps = max(1, int(np.ceil(t_end / dt - 1e-9)))
    dt = t_end / steps  # land exactly on the exit
    run = VehicleMarch(sysm, element, mesh, case, v, dt, beta, gamma, alpha)
    vehicle, W, a, co, newmark = run.vehicle, run.W, alpha, run.co, run.newmark
    grid = dt * np.arange(steps + 1)
    offsets = vehicle.offsets
    paths = [run.path(grid, offset) for offset in offsets]
    x = np.stack([p[0] for p in paths], axis=1)  # (steps + 1, A)
    elements = np.stack([p[1] for p in paths], axis=1)
    index = np.stack([p[2] for p in paths], axis=1)  # (steps + 1, A, 4)
    shape = [np.stack([p[3][d] for p in paths], axis=1) for d in range(3)]  # (steps + 1, A, 4) each
    ridge = [np.stack([p[4][d] for p in paths], axis=1) for d in range(3)]
    on = axles_on_beam(case, v, grid, offsets, t_end)  # (steps + 1, A)
    acc, increment0 = run.start(int(elements[0, 0]), shape[0][0, 0])
    increment = np.zeros(len(offsets))
    increment[0] = increment0
    u, vel = np.zeros(run.n), np.zeros(run.n)
    own_n = run.Mv.shape[0]
    own = np.zeros((len(offsets), 3 * own_n))
    own[:, :own_n] = ridge[0][0, 0]  # every axle at rest on the profile at the entry
    suspension = pull = 0.0
    history = np.zeros((steps + 1, 4, len(offsets)))  # F, z_w, z_b, z_b''
    history[0] = ((W + increment) * on[0], ridge[0][0], ridge[0][0], np.zeros(len(offsets)))
    if vehicle.kind == "mass":
        history[0, 3] = -increment / vehicle.m_wheel
    for obs in observers:
        if hasattr(obs, "start"):
            obs.start(u, vel)
    for k in range(steps):
        now = on[k + 1]
        u_loc, Y = run.beam_predictor(np.concatenate([u, vel, acc]), elements[k + 1], shape[0][k + 1], W * now,
                                      (elements[k], shape[0][k], (W + increment) * on[k]))
        at = index[k + 1]  # (A, 4)
        N = shape[0][k + 1]
        if not vehicle.rigid:
            # w_c and contact a's deflection per unit increment at c, (1 + alpha) N_a . y_c (0 off the beam)
            w_c = (N[:, None, :] @ u_loc[at][:, :, None])[:, 0, 0] * now
            coupling = (1 + a) * (N[:, None, :] @ Y[at])[:, 0, :]
            increment, own = run.springs(w_c, coupling, ridge[0][k + 1] * now, own, increment * on[k], now)
            wheel, body_z, body_a = own[:, own_n - 1], own[:, 0], own[:, 2 * own_n]
        else:  # one axle (cases.vehicle refuses a train of rigid contacts)
            at0, N0, g0 = at[0], N[0], (1 + a) * Y[at[0], 0]
            u0, v0, a0, u_at = u[at0], vel[at0], acc[at0], u_loc[at0]
            du_loc = u_at - u0
            w_c = Affine(N0 @ u_at, N0 @ g0)
            a_star = co.a0 * du_loc - co.a2 * v0 - co.a3 * a0
            v_star = v0 + dt * ((1 - gamma) * a0 + gamma * a_star)
            N1, N2 = shape[1][k + 1, 0], shape[2][k + 1, 0]
            beam = {"w": w_c, "slope": Affine(N1 @ u_at, N1 @ g0), "curvature": Affine(N2 @ u_at, N2 @ g0),
                    "w_dot": Affine(N0 @ v_star, co.a1 * (N0 @ g0)),
                    "slope_dot": Affine(N1 @ v_star, co.a1 * (N1 @ g0)),
                    "w_ddot": Affine(N0 @ a_star, co.a0 * (N0 @ g0))}
            increment_new, wheel_z, y_new, suspension, pull = run.rigid(
                beam, (ridge[0][k + 1, 0], ridge[1][k + 1, 0], ridge[2][k + 1, 0]), own[0],
                (increment[0], suspension, pull))
            if own_n:
                y0, yv0, ya0 = own[0, :own_n], own[0, own_n:2 * own_n], own[0, 2 * own_n:]
                ya_new = newmark.acceleration(y_new, y0, yv0, ya0)
                own[0] = np.concatenate([y_new, yv0 + dt * ((1 - gamma) * ya0 + gamma * ya_new), ya_new])
            increment = np.array([increment_new])
            wheel = np.array([wheel_z])
            body_z, body_a = (own[:, 0], own[:, 2 * own_n]) if own_n else (wheel, -increment / vehicle.m_wheel)
        u_new = u_loc + (1 + a) * Y.dot(increment)
        a_new = newmark.acceleration(u_new, u, vel, acc)
        v_new = vel + dt * ((1 - gamma) * acc + gamma * a_new)
        for obs in observers:
            obs.step((k + 1) * dt, dt, u, vel, u_new, v_new)
        u, vel, acc = u_new, v_new, a_new
        if vehicle.kind == "mass" and not vehicle.rigid:
            body_z, body_a = wheel, -increment / vehicle.m_wheel
        history[k + 1] = ((W + increment) * now, wheel, body_z, body_a)
    return VehicleHistory(grid, x, history[:, 0], history[:, 1], history[:, 2], history[:, 3], steps)


def contact_path(case, mesh, element, to_free, velocity_x: float, t, offset: float = 0.0):
    """An axle's contact positions at the instants t (``offset`` m behind the leading axle,
    moving at ``velocity_x`` = dx_c / dt; held at the beam's ends while off it), their elements,
    their free DOFs (t.shape + (4,), 0 where constrained), the shape functions and their first
    two x-derivatives (t.shape + (4,) each, zero at the constrained DOFs, so that N @ u[dofs]
    reads the free DOFs only) and the rail profile with its first two derivatives."""
    x = np.clip(case.load_start + velocity_x * np.asarray(t, float) - case.load.direction * offset, 0.0, mesh.x[-1])
    e, s = mesh.locate(x)
    dofs = to_free[2 * e[..., None] + np.arange(4)]  # -1 where constrained
    free = dofs >= 0
    shapes = [np.where(free, element.shape_functions(s, mesh.h[e], d), 0.0) for d in range(3)]
    profile = Profile(case.irregularities)
    ridge = [profile(case.from_left(x), d) for d in range(3)]
    return x, e, np.where(free, dofs, 0), shapes, ridge


def axles_on_beam(case, v: float, grid, offsets, t_end: float) -> np.ndarray:
    """Whether each axle is on the beam at the step ends: (steps + 1, A). An axle enters when the
    leading axle has travelled its offset and stays for the leading axle's own passage."""
    if v == 0:
        return np.ones((grid.size, 1), bool)
    delay = np.asarray(offsets, float) / v
    stay = t_end - delay[-1]
    tol = 1e-9 * (grid[1] - grid[0])
    return (grid[:, None] >= delay[None, :] - tol) & (grid[:, None] <= delay[None, :] + stay + tol)
