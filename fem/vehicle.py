"""A vehicle in the Newmark march: its coordinates beside the beam's, the contact force solved
at every step.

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
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.linalg import blas, cholesky_banded, lapack

from cases.vehicle import Profile

from .assembly import to_banded
from .newmark import Coefficients, _initial_acceleration

# The upper band of the beam's matrices (Hermite elements: two DOFs a node, four an element).
BAND = 3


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
        # M and C in the same banded storage: a step's products by BLAS's symmetric banded
        # matrix-vector product (scipy.sparse's dispatch costs more than the product here)
        self.M_band = np.asfortranarray(to_banded(self.M, BAND))
        self.C_band = np.asfortranarray(to_banded(self.C, BAND)) if self.C is not None else None
        self.to_free = np.full(mesh.n_dofs, -1)
        self.to_free[sysm.free] = np.arange(sysm.free.size)
        self.columns = ContactColumns(self.chol, self.to_free, self.n)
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
    def path(self, grid):
        """Contact positions, their elements, the shape functions and their x-derivatives
        (T, 4) and the rail profile with its derivatives at each step end."""
        case = self.case
        x = np.clip(case.load_start + self.velocity_x * grid, 0.0, self.mesh.x[-1])
        e, s = self.mesh.locate(x)
        dofs = self.to_free[2 * e[:, None] + np.arange(4)[None, :]]  # (T, 4), -1 where constrained
        free = dofs >= 0
        # zero at the constrained DOFs, so N @ u[index] reads the free DOFs only
        shapes = [np.where(free, self.element.shape_functions(s, self.mesh.h[e], d), 0.0) for d in range(3)]
        profile = Profile(case.irregularities)
        ridge = [profile(case.from_left(x), d) for d in range(3)]
        return x, e, np.where(free, dofs, 0), shapes, ridge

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
    def beam_predictor(self, state, e: int, N_old, e_old: int, N: np.ndarray, increment_old: float):
        """du* and the column y = K_eff^-1 N on the free DOFs."""
        u, vel, acc = state
        a, co = self.alpha, self.co
        cols = self.columns.of(int(e))
        y = cols @ N
        if a == 0.0:  # solve for u_(n+1) itself (fem.newmark's shortcut): one product fewer
            rhs = blas.dsbmv(BAND, 1.0, self.M_band, co.a0 * u + co.a2 * vel + co.a3 * acc)
            if self.C is not None:
                rhs += blas.dsbmv(BAND, 1.0, self.C_band, co.a1 * u + co.a4 * vel + co.a5 * acc)
            u_star, _ = lapack.dpbtrs(self.chol, rhs, lower=0)
            return u_star - u + self.W * y, y
        rhs = self.newmark.history(self.M, self.C, self.K, u, vel, acc, a)
        rhs -= a * (self.W + increment_old) * self.load_vector(e_old, N_old)
        du, _ = lapack.dpbtrs(self.chol, rhs, lower=0)
        return du + (1 + a) * self.W * y, y

    def spring(self, w_c: Affine, ridge: float, own: np.ndarray, increment_old: float):
        """dF of a contact spring, and the vehicle's state (z, z', z'') at the step's end."""
        step = self.own_map
        known = step.transition @ own + step.previous * increment_old
        wheel = step.wheel
        gap = Affine(known[wheel], step.response[wheel]) - w_c - ridge
        k_c = self.vehicle.k_contact
        increment = k_c * gap.a / (1.0 - k_c * gap.b)
        if self.vehicle.unilateral and self.W + increment < 0.0:
            increment = -self.W
        return increment, known + step.response * increment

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
    """The coupled march over [0, t_end] (t_end: the vehicle leaves the beam, or a standing
    vehicle's duration); the observers see the beam's free DOFs after every step, as in
    :func:`fem.newmark.march`."""
    steps = max(1, int(np.ceil(t_end / dt - 1e-9)))
    dt = t_end / steps  # land exactly on the exit
    run = VehicleMarch(sysm, element, mesh, case, v, dt, beta, gamma, alpha)
    vehicle, W, a, co, newmark = run.vehicle, run.W, alpha, run.co, run.newmark
    grid = dt * np.arange(steps + 1)
    x, e_all, index, shape, ridge = run.path(grid)
    acc, increment = run.start(int(e_all[0]), shape[0][0])
    u, vel = np.zeros(run.n), np.zeros(run.n)
    own_n = run.Mv.shape[0]
    own = np.concatenate([np.full(own_n, ridge[0][0]), np.zeros(2 * own_n)])  # (z, z', z'')
    suspension = pull = 0.0
    history = np.zeros((steps + 1, 4))  # F, z_w, z_b, z_b''
    history[0] = (W + increment, ridge[0][0], ridge[0][0], -increment / vehicle.m_wheel if vehicle.kind == "mass" else 0.0)
    for obs in observers:
        if hasattr(obs, "start"):
            obs.start(u, vel)
    for k in range(steps):
        N = shape[0][k + 1]
        du_star, y = run.beam_predictor((u, vel, acc), int(e_all[k + 1]), shape[0][k], int(e_all[k]), N, increment)
        at = index[k + 1]
        du_loc, u_loc, v_loc, a_loc = du_star[at], u[at], vel[at], acc[at]
        gain = (1 + a) * y[at]  # d(du)/d(dF) at the element's DOFs
        w_c = Affine(N @ (u_loc + du_loc), N @ gain)
        if not vehicle.rigid:
            increment_new, own = run.spring(w_c, ridge[0][k + 1], own, increment)
            wheel = own[own_n - 1]
        else:
            a_star = co.a0 * du_loc - co.a2 * v_loc - co.a3 * a_loc
            v_star = v_loc + dt * ((1 - gamma) * a_loc + gamma * a_star)
            N1, N2 = shape[1][k + 1], shape[2][k + 1]
            beam = {"w": w_c, "slope": Affine(N1 @ (u_loc + du_loc), N1 @ gain),
                    "curvature": Affine(N2 @ (u_loc + du_loc), N2 @ gain),
                    "w_dot": Affine(N @ v_star, co.a1 * (N @ gain)),
                    "slope_dot": Affine(N1 @ v_star, co.a1 * (N1 @ gain)),
                    "w_ddot": Affine(N @ a_star, co.a0 * (N @ gain))}
            increment_new, wheel, y_new, suspension, pull = run.rigid(
                beam, (ridge[0][k + 1], ridge[1][k + 1], ridge[2][k + 1]), own, (increment, suspension, pull))
            if own_n:
                y0, yv0, ya0 = own[:own_n], own[own_n:2 * own_n], own[2 * own_n:]
                ya_new = newmark.acceleration(y_new, y0, yv0, ya0)
                own = np.concatenate([y_new, yv0 + dt * ((1 - gamma) * ya0 + gamma * ya_new), ya_new])
        increment = increment_new
        u_new = u + du_star + ((1 + a) * increment) * y
        a_new = newmark.acceleration(u_new, u, vel, acc)
        v_new = vel + dt * ((1 - gamma) * acc + gamma * a_new)
        for obs in observers:
            obs.step((k + 1) * dt, dt, u, vel, u_new, v_new)
        u, vel, acc = u_new, v_new, a_new
        if vehicle.kind == "mass":
            body_z, body_a = wheel, -increment / vehicle.m_wheel
        else:
            body_z, body_a = own[0], own[2 * own_n]
        history[k + 1] = (W + increment, wheel, body_z, body_a)
    return VehicleHistory(grid, x, history[:, 0], history[:, 1], history[:, 2], history[:, 3], steps)
