"""The FE method behind the ``run`` contract: snapshots at the load positions.

Numerics (``[numerics.fem]`` or CLI flags): ``element`` (Hermite or spline), ``element_size``
h (m), ``dt`` (s) or ``dt_factor`` (dt = dt_factor h / v), ``mass``, ``foundation``, ``load``,
``beta``, ``gamma``, ``alpha`` (HHT), ``integrator`` (``newmark``, or ``gauss-legendre`` with
``stages``: the default for a vehicle on contact springs, :mod:`fem.vehicle_collocation`)
and ``estimate`` (the same run at 2 dt gives the method's own error estimate). Every result
reports the h, dt and integrator it used.

One set-up (:func:`setup`) serves every caller: the FE run, the frequency comparison,
the spectrum study and the sweeps' spot checks.

>>> from cases import load
>>> s = setup(load("case_study_2"), 200.0, {"element_size": 0.5})
>>> s.h, s.system.K.shape
(0.5, (800, 800))
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.interpolate import CubicHermiteSpline

from cases import (Case, CaseError, EnvelopeSolution, Method, NotApplicable, Option, Solution, budget,
                   default_step_bound, free_wave_frequency, ladder, load_wavenumber, resolution)
from cases.model import STEP_PERIOD_FRACTION
from cases.method import VEHICLE_OPTIONS, train_length, unit_case
from cases.model import THEORIES
from cases.steady import entry_field
from cases.vehicle import Trace, contact_frequency, passage_time

from . import assembly, collocation, eigen, mesh as meshing, splines, vehicle, vehicle_collocation
from .collocation import STAGES
from .loads import LOAD_KINDS, Delayed, LoadSet, MovingLoad
from .newmark import ALPHA_RANGE, hht_parameters, integrate
from .observers import Envelope, Snapshots

METHOD = "fem"
ELEMENTS = ("hermite", "spline")
# Default mesh: ELEMENTS_PER_WAVELENGTH elements per shortest excited wavelength, at most
# MAX_ELEMENT_SIZE (one mesh for every run of a case, so their snapshots share x).
ELEMENTS_PER_WAVELENGTH = 20
MAX_ELEMENT_SIZE = 0.25
# Default step: at most a quarter element of load travel per step, and the shared period bound.
STEP_ELEMENT_FRACTION = 0.25
# The mesh part of the own estimate (see _own_estimate).
# The largest mesh order the estimate fits. Hermite cubics converge at order 4 on smooth
# fields, but under a moving load the finest meshes showed 3: on design_bridge_approach at
# 300 km/h the error at h = 0.236 m and h / 2 is 2.4e-4 and 3.0e-5 of the peak, while the
# 2h / 4h difference fits 4, which left the estimate at 0.96 x the true error.
MAX_MESH_ORDER = 3.0
MESH_SAFETY = 2.0
# The mesh ladder's step, in steps dt of the run: its three meshes h, 2 h, 4 h march at the
# time part's 2 dt, so that the h mesh's rung is the time part's run and the coarse meshes take
# half the steps. Their differences are the mesh errors' plus the step error's change with the
# mesh, (2 dt)^2 (c(h) - c(2 h)), small beside both. Measured on the bundled cases' 18 runs
# (the vehicle's at 300 km/h) against the ladder at dt: the mesh part moved by 0.70 to 1.74
# times itself, the whole estimate by -11 % (slab track, 240 m/s) to +16 % (HSLM-A1, 138.9
# m/s), and a run with its estimate took 24 % less time (the estimate 0.9 to 1.5 runs instead
# of 1.4 to 2.3).
MESH_LADDER_STEP = 2

# Newmark / HHT marches every load; the Gauss-Legendre collocation (fem.collocation) marches a
# vehicle on contact springs by default, whose ringing needs its order (fem.vehicle_collocation),
# and moving forces when asked (integrator = "gauss-legendre").
NEWMARK, COLLOCATION = "newmark", "gauss-legendre"
INTEGRATORS = (NEWMARK, COLLOCATION)
COLLOCATION_STAGES = 3
# The Gauss-Legendre step under moving forces: omega_c dt at most this, 126 step ends a free-wave
# period, where the envelope is taken (a sampled extreme is short of the true one by at most
# 1 - cos(pi / 126) = 3.1e-4 of the wave's amplitude); its phase error is far smaller.
COLLOCATION_SAMPLING = 0.05

OPTIONS = (
    Option("element", "choice", "hermite", "discretisation: Hermite cubics or C2 cubic B-splines",
           choices=ELEMENTS),
    Option("element_size", "float", None, "element size h, m (default: min(0.25, wavelength / 20); 0.125 "
           "under a vehicle)", positive=True),
    Option("dt", "float", None, "time step, s (default: min(h / (4 v), 0.03 / omega_c), and under a vehicle "
           "at most 0.01 / its contact frequency; gauss-legendre: 0.3 (3 stages) or 0.1 (2 stages) / the contact "
           "frequency, or 0.05 / omega_c under moving forces, at most h / (4 v))",
           positive=True),
    Option("dt_factor", "float", None, "time step as a multiple of h / v (instead of dt)", positive=True),
    Option("mass", "choice", "consistent", "mass matrix", choices=assembly.MASS),
    Option("foundation", "choice", "consistent", "foundation springs", choices=assembly.FOUNDATION),
    Option("load", "choice", "consistent", "moving-load vector: shape functions or nearest node",
           choices=LOAD_KINDS),
    Option("beta", "float", None, "Newmark beta (default: HHT's (1 - alpha)^2 / 4); needs 2 beta >= gamma",
           positive=True),
    Option("gamma", "float", None, "Newmark gamma (default: HHT's 1/2 - alpha); needs gamma >= 1/2",
           minimum=0.5),
    Option("alpha", "float", 0.0, "HHT alpha (0: average acceleration)", minimum=ALPHA_RANGE[0],
           maximum=ALPHA_RANGE[1]),
    Option("rates", "bool", False, "envelopes: also the velocity and acceleration envelopes (the march's own "
           "at the step ends)"),
    Option("estimate", "bool", True, "own error estimate: the same run at 2 dt, and at 2 dt on meshes of 2 h "
           "and 4 h (costs 0.9 to 1.5 runs)"),
    Option("integrator", "choice", None, "time integration: newmark (Newmark / HHT) or gauss-legendre "
           "(collocation of order 2 x stages: moving forces, and vehicles on contact springs) (default: "
           "gauss-legendre for a vehicle on contact springs, else newmark)", choices=INTEGRATORS),
    Option("stages", "int", None, f"gauss-legendre stages: 2 (order 4) or 3 (order 6) (default: {COLLOCATION_STAGES})",
           minimum=min(STAGES), maximum=max(STAGES)),
)


def _case_speed(case: Case) -> float:
    return max([case.load.v] + [r.v for r in case.runs])


# A vehicle's contact point crossing the elements excites its contact's ringing; measured on
# case study 2's tracks shortened to 30 m + 30 m with its vehicle at 83.3 m/s (dt = 5e-6 s): the
# contact force 16.5 % of its range off the global modes at h = 0.25 m, 1.5 % at 0.125 m.
VEHICLE_ELEMENT_SIZE = 0.125
# ... and the crossing excites the ringing at the element-passing frequency: the mesh keeps
# v / h >= cases.resolution.PASSING_RATIO f_c at the case's slowest run (warned below it).


def default_element_size(case: Case) -> float:
    """20 elements per shortest relevant wavelength at the case's highest speed, at most 0.25 m
    (under a vehicle at most 0.125 m, and v / (resolution.PASSING_RATIO f_c) at its slowest
    moving run);
    one mesh for every run of a case, so their snapshots share x."""
    wavelength = 2 * np.pi / load_wavenumber(case, _case_speed(case))
    largest = MAX_ELEMENT_SIZE
    if case.load is not None and case.load.vehicle is not None:
        speeds = [v for v in [case.load.v] + [r.v for r in case.runs] if v > 0]
        passing = min(speeds) / (resolution.PASSING_RATIO * contact_frequency(case) / (2 * np.pi)) if speeds else np.inf
        largest = min(VEHICLE_ELEMENT_SIZE, passing)
    return float(min(largest, wavelength / ELEMENTS_PER_WAVELENGTH))


# Under a vehicle the step also resolves the contact's ringing: dt <= CONTACT_STEP_FRACTION /
# omega, omega the contact's frequency (cases.vehicle.contact_frequency). Newmark's period error
# accumulates over the passage on an undamped track: on case study 2 with its vehicle, h = 0.125 m,
# the contact force 6.2e-2 / 1.2e-2 of its range off the global modes at 200 / 500 m/s with
# dt = 1.0e-5 s (0.03 / omega), 6.8e-3 / 3.3e-3 with 3.5e-6 / 2e-6 s.
CONTACT_STEP_FRACTION = 0.01


def collocation_applies(case: Case) -> str | None:
    """None if the Gauss-Legendre march can carry the case's load, else why not."""
    vehicle = case.load.vehicle
    if vehicle is None:
        return None  # moving forces: fem.collocation.march
    if vehicle.rigid:
        return "a rigid contact's wheel rides on the beam's acceleration (give k_contact, or take newmark)"
    return None


def default_collocation_step(case: Case, v: float, h: float, stages: int) -> float:
    """The Gauss-Legendre march's dt: resolution.COLLOCATION_STEP_FRACTION[stages] / omega (a
    vehicle's contact estimate), at most h / (4 v), and at most the free-wave step whose phase error
    per step is Newmark's at the shared bound STEP_PERIOD_FRACTION / omega_c (C_1 0.03^3 =
    C_s theta^(2 s + 1)); and at most COLLOCATION_SAMPLING / omega_c for moving forces, whose
    envelope is sampled at the step ends."""
    travel = STEP_ELEMENT_FRACTION * h / v if v > 0 else np.inf
    without = replace(case, load=replace(case.load, vehicle=None))
    theta = (resolution.pade_phase_error(1) * STEP_PERIOD_FRACTION**3 / resolution.pade_phase_error(stages)) \
        ** (1.0 / (2 * stages + 1))
    if case.load.vehicle is None:
        theta = min(theta, COLLOCATION_SAMPLING)
    free_wave = default_step_bound(without, v) * theta / STEP_PERIOD_FRACTION if v > 0 else np.inf
    contact = resolution.COLLOCATION_STEP_FRACTION[stages] / contact_frequency(case) \
        if case.load.vehicle is not None else np.inf
    return float(min(travel, free_wave, contact))


def default_time_step(case: Case, v: float, h: float) -> float:
    """dt = 0.03 / omega_c, omega_c the free-wave frequency at that wavenumber, and at most h / (4 v).

    Newmark's period error, not the mesh, dominates (measured on case studies 1 and 2
    against global modes: dt = h/(4v) leaves up to 6 % of the peak, this default 0.2-0.4 %).
    Under a vehicle also at most CONTACT_STEP_FRACTION / omega, omega the contact's ringing,
    and small enough that the ringing's phase drifts by at most RINGING_DRIFT over the passage.
    """
    travel = STEP_ELEMENT_FRACTION * h / v if v > 0 else np.inf  # v = 0: a vehicle standing still
    contact = np.inf
    if case.load.vehicle is not None:
        omega = contact_frequency(case)
        # the ringing's phase drift omega T (omega dt)^2 / 12 over the passage T within the
        # warning's bound (cases.resolution.RINGING_DRIFT: about 0.5 % of the force's range)
        drift = np.sqrt(12.0 * resolution.RINGING_DRIFT / (omega**3 * passage_time(case, v)))
        contact = min(CONTACT_STEP_FRACTION / omega, drift)
    return float(min(travel, default_step_bound(case, v), contact))


def system(case: Case, h: float, element: str = "hermite", mass: str = "consistent",
           foundation: str = "consistent") -> assembly.System:
    """The FE matrices of one discretisation (the spline space takes consistent matrices only)."""
    if element == "spline":
        if (mass, foundation) != ("consistent", "consistent"):
            raise CaseError(f"numerics.{METHOD}: the spline element takes consistent mass and foundation")
        return splines.system(case, h)
    return assembly.system(case, meshing.build(case, h), mass, foundation, METHOD)


# For the memory budget (estimates): float64 entries per DOF of the banded matrices and vectors
# a march holds at once (M, C, K and the factor in bands of 8, the state, the snapshots' rows)
WORK_PER_DOF = 64
# float64 entries per step and axle of a vehicle's precomputed contact paths (element, DOFs,
# shape functions and two derivatives, profile and its derivatives, at each stage and the end)
PATH_PER_STEP_AXLE_STAGE = 48
# Bytes per entry of the moving loads' precomputed vectors (a free-DOF index and its value, four
# entries an axle at every step, or at every stage of a step)
LOAD_TABLE_ITEM = 16


def size(case: Case, v: float, h: float, dt: float, stages: int | None) -> None:
    """Refuse a mesh, or a vehicle's paths, over the memory budget before assembling anything."""
    elements = math.ceil(case.length / h)
    budget.require_array((2 * (elements + 1), WORK_PER_DOF), "element_size",
                         f"{elements} elements of {h:g} m ({2 * (elements + 1)} DOFs)")
    if case.load is not None and case.load.vehicle is not None and v > 0:
        steps = math.ceil(passage_time(case, v) / dt)
        axles = len(case.load.vehicle.offsets)
        budget.require_array((steps + 1, axles, (stages or 1) + 1, PATH_PER_STEP_AXLE_STAGE),
                             "vehicle.offsets" if axles > 1 else "dt",
                             f"a vehicle's contact paths over {steps} steps of {dt:.3g} s for {axles} axles")
    elif case.load is not None and v > 0:  # moving forces: their load vectors over the whole passage
        steps = math.ceil((case.load_exit_time * case.load.v + train_length(case.load)) / v / dt)
        axles = len(case.load.axle_set)
        budget.require_array((steps + 1, stages or 1, 4 * axles), "dt",
                             f"the moving loads' vectors over {steps} steps of {dt:.3g} s for {axles} axles",
                             LOAD_TABLE_ITEM)


@dataclass(frozen=True)
class Setup:
    """Everything a run needs, resolved from the options: h, dt, Newmark parameters, matrices."""
    options: dict
    h: float
    dt: float
    beta: float
    gamma: float
    system: assembly.System
    integrator: str = NEWMARK
    stages: int | None = None  # the Gauss-Legendre march's (None: Newmark)

    @property
    def mesh(self) -> meshing.Mesh:
        return self.system.mesh

    def moving_load(self, case: Case, v: float):
        """The load vectors of this discretisation; a train's axles all at once (one march)."""
        if case.load.is_train:
            unit = self.moving_load(unit_case(case), v)
            return LoadSet([Delayed(unit, a.offset / v, a.P) for a in case.load.axles])
        if self.options["element"] == "spline":
            return splines.SplineLoad(case, self.system, v)
        return MovingLoad(case, self.mesh, self.system.free, v, self.options["load"])


def setup(case: Case, v: float, options: dict | None = None, prepared=None) -> Setup:
    """Validated options -> the discretisation and time step of one run at speed v (its system
    kept in ``prepared``, a :class:`cases.method.Prepared`, if given)."""
    opts = FiniteElements().check_options(options)
    h = opts["element_size"] or default_element_size(case)
    integrator = _integrator(case, opts)
    if opts["dt_factor"] is not None and v > 0:
        dt = opts["dt"] or opts["dt_factor"] * h / v
    elif integrator == COLLOCATION:
        dt = opts["dt"] or default_collocation_step(case, v, h, opts["stages"] or COLLOCATION_STAGES)
    else:
        dt = opts["dt"] or default_time_step(case, v, h)
    if opts["element"] == "spline" and opts["load"] != "consistent":
        raise CaseError(f"numerics.{METHOD}.load: the spline element takes the consistent load, "
                        f"got {opts['load']!r}")
    beta, gamma = hht_parameters(opts["alpha"], opts["beta"], opts["gamma"])
    if 2 * beta < gamma:
        which = "beta" if opts["beta"] is not None else "gamma"
        raise CaseError(f"numerics.{METHOD}.{which}: Newmark needs 2 beta >= gamma for unconditional "
                        f"stability, got beta = {beta:g}, gamma = {gamma:g}")
    stages = (opts["stages"] or COLLOCATION_STAGES) if integrator == COLLOCATION else None
    size(case, v, h, dt, stages)
    return Setup(opts, h, dt, beta, gamma, kept_system(prepared, case, h, opts), integrator, stages)


def kept_system(prepared, case: Case, h: float, opts: dict) -> assembly.System:
    """The system of elements of size h, assembled once per preparation (``prepared`` None:
    assembled now). The matrices depend on the beam, foundation, supports and damping only,
    which a preparation fixes."""
    def build():
        return system(case, h, opts["element"], opts["mass"], opts["foundation"])
    if prepared is None:
        return build()
    return prepared.kept(("system", h, opts["element"], opts["mass"], opts["foundation"]), build)


def _integrator(case: Case, opts: dict) -> str:
    """The integrator asked for, or the default: Gauss-Legendre where it applies
    (:func:`collocation_applies`), else Newmark; settings of the other one refused."""
    why = collocation_applies(case) if case.load is not None else "the case has no load"
    on_springs = why is None and case.load.vehicle is not None  # the default there; Newmark elsewhere
    integrator = opts["integrator"] or (COLLOCATION if on_springs else NEWMARK)
    if integrator == COLLOCATION:
        if why:
            raise CaseError(f"numerics.{METHOD}.integrator: {COLLOCATION} cannot march this case: {why}; got "
                            f"{integrator!r}")
        for name in ("beta", "gamma"):
            if opts[name] is not None:
                raise CaseError(f"numerics.{METHOD}.{name}: a Newmark setting, but the integrator is {COLLOCATION} "
                                f"(set integrator = {NEWMARK!r} to use it), got {opts[name]!r}")
        if opts["alpha"] != 0.0:
            raise CaseError(f"numerics.{METHOD}.alpha: HHT's alpha is a Newmark setting, but the integrator is "
                            f"{COLLOCATION} (set integrator = {NEWMARK!r} to use it), got {opts['alpha']!r}")
    elif opts["stages"] is not None:
        raise CaseError(f"numerics.{METHOD}.stages: a {COLLOCATION} setting, but the integrator is {integrator} "
                        f"(set integrator = {COLLOCATION!r}), got {opts['stages']!r}")
    return integrator


def initial_state(s: Setup, case: Case, v: float):
    """(u, v) on the free DOFs at t = 0: None from rest; for ``entry = "steady"`` the Hermite
    interpolant of the steady field and of its velocity (w and w' at every node)."""
    if case.load.entry != "steady":
        return None
    x = s.mesh.x
    state = []
    for which in (0, 1):  # displacement, velocity
        nodal = np.zeros(s.mesh.n_dofs)
        nodal[0::2] = entry_field(case, v, x)[which]
        nodal[1::2] = entry_field(case, v, x, derivative=1)[which]
        state.append(nodal[s.system.free])
    return tuple(state)


def _snapshots(s: Setup, case: Case, v: float, dt: float, times: np.ndarray):
    """w and w' at the nodes (mesh.x) at each time, and the number of steps."""
    return _march(s, case, v, dt, times)[:3]


def _march(s: Setup, case: Case, v: float, dt: float, times: np.ndarray):
    """w and w' at the nodes (mesh.x) at each time, the number of steps and, for a vehicle, its
    step-end history (:mod:`fem.vehicle`; else None)."""
    sysm = s.system
    history = None
    if case.load.vehicle is not None:
        snaps = Snapshots(times, sysm.K.shape[0])
        if s.integrator == COLLOCATION:
            history = vehicle_collocation.march(sysm, sysm.element, s.mesh, case, v, dt, passage_time(case, v),
                                                [snaps], s.stages)
        else:
            history = vehicle.march(sysm, sysm.element, s.mesh, case, v, dt, passage_time(case, v), [snaps],
                                    s.beta, s.gamma, s.options["alpha"])
        hist = snaps
        steps = history.steps
    elif s.integrator == COLLOCATION:
        hist = Snapshots(times, sysm.K.shape[0])
        steps = collocation.march(sysm, s.moving_load(case, v), dt, float(times.max()) if times.size else 0.0,
                                  [hist], s.stages, initial_state(s, case, v))
    else:
        hist = integrate(sysm, s.moving_load(case, v), dt, float(times.max()) if times.size else 0.0, times,
                         beta=s.beta, gamma=s.gamma, alpha=s.options["alpha"], initial=initial_state(s, case, v))
        steps = hist.steps
    order = np.argsort(times, kind="stable")
    if sysm.observe is not None:
        u = np.zeros((times.size, sysm.free.size))
        u[order] = hist.u
        return (sysm.observe @ u.T).T, (sysm.observe_slope @ u.T).T, steps, history
    full = np.zeros((times.size, s.mesh.n_dofs))
    full[np.ix_(order, sysm.free)] = hist.u
    return full[:, 0::2], sysm.element.nodal_slopes(s.mesh.h, full), steps, history


def _on_nodes(s: Setup, x, w, slopes) -> np.ndarray:
    """Snapshots given at nodes x (with slopes) on this set-up's nodes, by the Hermite cubics."""
    return np.array([CubicHermiteSpline(x, row, d)(s.mesh.x) for row, d in zip(w, slopes)])


def _own_estimate(s: Setup, case: Case, v: float, times, w, prepared=None) -> float:
    """The FE's own error estimate as a fraction of the peak: time step plus mesh.

    Time: Newmark is second order, so the same run at 2 dt differs from this one by about 3
    times its step error; the whole difference is taken. Mesh: meshes of 2 h and 4 h at that
    same 2 dt (MESH_LADDER_STEP), against the 2 dt run on this mesh; with an error ~ h^p,
    err(h) ~ |w_h - w_2h| / (2^p - 1), p fitted from the two differences within
    [1, MAX_MESH_ORDER] (see MAX_MESH_ORDER), times MESH_SAFETY.
    """
    peak = np.abs(w).max()
    if peak == 0:
        return 0.0
    coarse_dt, _, _ = _snapshots(s, case, v, MESH_LADDER_STEP * s.dt, times)
    time_part = np.abs(w - coarse_dt).max()
    levels = [coarse_dt]
    for factor in (2, 4):
        h = factor * s.h
        coarse = replace(s, h=h, system=kept_system(prepared, case, h, s.options))
        wc, sc, _ = _snapshots(coarse, case, v, MESH_LADDER_STEP * s.dt, times)
        levels.append(_on_nodes(s, coarse.mesh.x, wc, sc))
    d1, d2 = np.abs(levels[0] - levels[1]).max(), np.abs(levels[1] - levels[2]).max()
    order = ladder.fitted_order(d1, d2, 1.0, MAX_MESH_ORDER)
    return float((time_part + np.abs(ladder.error(levels[0], levels[1], order, MESH_SAFETY)).max()) / peak)


class FiniteElements(Method):
    """The finite-element model: Hermite-cubic (or C2-spline, or Timoshenko) elements,
    consistent or lumped mass, consistent or nodal foundation, Newmark / HHT or Gauss-Legendre
    collocation for a vehicle on contact springs; the independent check that shares no code
    with the analytic methods. It marches a train's axles at once."""

    name = METHOD
    summary = ("Hermite-cubic (or C2 spline) FE, consistent or lumped mass, consistent or nodal "
               "foundation, Newmark / HHT (a vehicle on contact springs: Gauss-Legendre collocation), moving "
               "load consistent or node to node")
    style = dict(color="tab:red", lw=1.0, ls=":")
    analytic = False
    damping = frozenset({"none", "viscous", "rayleigh"})
    entries = frozenset({"rest", "steady"})
    carries_axles = True  # a train's axles in one march (LoadSet): superposition checked, not assumed
    envelopes = True
    graded = True  # a varying k integrated in each element (fem.elements.varying_mass)
    theories = frozenset(THEORIES)  # Hermite (Euler-Bernoulli, Rayleigh) or Timoshenko (fem.beam_element)
    vehicles = True  # its coordinates in the Newmark march, the contact force solved per step (fem.vehicle)
    options = OPTIONS + VEHICLE_OPTIONS

    def _applicability(self, case, v, options=None):
        if case.load.vehicle is not None:
            if (options or {}).get("element") == "spline":
                return (f"{METHOD}: a vehicle's contact point moves on the Hermite shape functions; the spline "
                        "element carries constant forces only (use element = hermite)")
        if case.beam.theory != "euler-bernoulli" and (options or {}).get("element") == "spline":
            return (f"{METHOD}: the spline element is Euler-Bernoulli only; a {case.beam.theory} beam takes "
                    "element = hermite (its theory's two-node element)")
        if case.load.entry == "steady" and (options or {}).get("element") == "spline":
            return (f"{METHOD}: a steady entry is interpolated by the Hermite element's nodal values and "
                    "slopes; the spline element starts from rest only (use element = hermite)")
        return None

    def _modes(self, prepared, count):
        """The lowest ``count`` modes of the case's system at the prepared element size, mass and
        foundation (:func:`fem.eigen.spectrum`: omega ascending, nodal w at unit modal mass,
        the mesh), found once per count and kept; count None: every mode the system has (a
        dense solve), else at most all but two (the sparse shift-invert's limit)."""
        opts = prepared.options
        h = opts["element_size"] or default_element_size(prepared.case)
        sysm = kept_system(prepared, prepared.case, h, opts)
        count = None if count is None else int(min(count, sysm.free.size - 2))
        return prepared.kept(("spectrum", h, opts["element"], opts["mass"], opts["foundation"], count),
                             lambda: eigen.spectrum(sysm, count=count))

    def _solve(self, case, run, options, times, prepared):
        s = setup(case, run.v, options, prepared)
        w, slopes, steps, history = _march(s, case, run.v, s.dt, times)
        change = _own_estimate(s, case, run.v, times, w, prepared) if s.options["estimate"] else None
        collocation = s.integrator == COLLOCATION
        stages = s.stages if collocation else 1
        warned = resolution.element_size(case, run.v, float(s.mesh.h.max()), METHOD) + \
            resolution.time_step(case, run.v, s.dt, METHOD) + \
            resolution.ringing_drift(case, run.v, s.dt, METHOD, stages) + \
            (resolution.collocation_step(case, s.dt, METHOD, stages) if collocation else ()) + \
            resolution.element_passing(case, run.v, float(s.mesh.h.max()), METHOD)
        trace = None if history is None else Trace.from_steps(
            case, run.v, history.t, history.force.T, history.wheel.T, history.body.T, history.body_acceleration.T,
            options["sample"], None if history.rates is None else [rate.T for rate in history.rates])
        integration = {"integrator": s.integrator, "stages": stages} if collocation else \
            {"integrator": s.integrator, "beta": s.beta, "gamma": s.gamma, "alpha": s.options["alpha"]}
        return Solution(x=s.mesh.x, w=w, convergence=change, warnings=warned, extra={"slopes": slopes}, vehicle=trace,
                        numerics={"element_size": float(s.mesh.h.max()), "dt": s.dt, "steps": steps,
                                  "dofs": int(s.system.free.size), "mass": s.options["mass"],
                                  "foundation": s.options["foundation"], "load": s.options["load"],
                                  **integration, "element": s.options["element"]})

    def _envelope(self, case, v, options, t_first, t_last, prepared, x=None):
        if x is not None:  # its extremes are taken node by node as the march goes
            raise NotApplicable(f"{METHOD}: envelopes on its own nodes only (set element_size for their spacing)")
        s = setup(case, v, options, prepared)
        if s.integrator == COLLOCATION:
            w_max, w_min, t_max, t_min, steps = _collocation_envelope(s, case, v, t_first, t_last)
            rates = {}
        else:
            hist = integrate(s.system, s.moving_load(case, v), s.dt, t_last, (), beta=s.beta, gamma=s.gamma,
                             alpha=s.options["alpha"], initial=initial_state(s, case, v), envelope_from=t_first,
                             rates=2 if s.options["rates"] else 0)
            w_max, w_min, t_max, t_min, steps = hist.w_max, hist.w_min, hist.t_max, hist.t_min, hist.steps
            rates = {name: (hi, -lo, t_hi, t_lo) for name, (hi, lo, t_hi, t_lo) in hist.rates.items()}
        warned = resolution.element_size(case, v, float(s.mesh.h.max()), METHOD) + \
            resolution.time_step(case, v, s.dt, METHOD) + resolution.envelope_rates(s.options["rates"], METHOD) + \
            (_sampling(case, v, s.dt) if s.integrator == COLLOCATION else ())
        return EnvelopeSolution(x=s.mesh.x, down=w_max, up=-w_min, t_down=t_max, t_up=t_min,
                                warnings=warned, rates=rates,
                                numerics={"element_size": float(s.mesh.h.max()), "dt": s.dt, "steps": steps,
                                          "element": s.options["element"], "integrator": s.integrator,
                                          "axles": len(case.load.axle_set)})


def _collocation_envelope(s: Setup, case: Case, v: float, t_first: float, t_last: float):
    """(w_max, w_min, t_max, t_min, steps) at the nodes over t_first .. t_last, taken at the
    Gauss-Legendre march's step ends (its rates are refused: the march has no step-end
    acceleration)."""
    if s.options["rates"]:
        raise CaseError(f"numerics.{METHOD}.rates: the {COLLOCATION} march of moving forces gives w at its step "
                        f"ends only (set integrator = {NEWMARK!r} for the velocity and acceleration envelopes), "
                        "got true")
    env = Envelope(s.system, t_first)
    steps = collocation.march(s.system, s.moving_load(case, v), s.dt, t_last, [env], s.stages,
                              initial_state(s, case, v))
    return (*env.nodal(), steps)


def _sampling(case: Case, v: float, dt: float) -> tuple[str, ...]:
    """A Gauss-Legendre envelope sampled too coarsely at its step ends (COLLOCATION_SAMPLING)."""
    omega = free_wave_frequency(case, v)
    if omega * dt <= 2.0 * COLLOCATION_SAMPLING * (1 + 1e-9):
        return ()
    short = 1.0 - math.cos(0.5 * omega * dt)
    return (f"{METHOD}: dt = {dt:g} s is {omega * dt:.3g} / omega_c of the free wave, and the {COLLOCATION} envelope "
            f"is taken at the step ends: an extreme may be short by {short:.2g} of the wave's amplitude "
            f"(dt = {COLLOCATION_SAMPLING / omega:.3g} s keeps it within {1.0 - math.cos(0.5 * COLLOCATION_SAMPLING):.1g})",)


solve = FiniteElements().solve
