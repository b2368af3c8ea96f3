"""The FE method behind the ``run`` contract: snapshots at the load positions.

Numerics (``[numerics.fem]`` or CLI flags): ``element_size`` h (m), ``dt`` (s) or
``dt_factor`` (dt = dt_factor h / v), ``mass``, ``foundation``, ``load``, ``beta``,
``gamma``, ``alpha`` (HHT). Every result reports the h and dt it used.
"""
from __future__ import annotations

import time

import numpy as np

from cases import Case, CaseError, Run, RunResult, load_wavenumber
from cases import numerics as num

from . import assembly, mesh as meshing, splines
from .loads import MovingLoad
from .newmark import integrate

METHOD = "fem"
DEFAULTS = {"element": "hermite", "element_size": None, "dt": None, "dt_factor": None, "mass": "consistent",
            "foundation": "consistent", "load": "consistent", "beta": None, "gamma": None, "alpha": 0.0}


def _case_speed(case: Case) -> float:
    return max([case.load.v] + [r.v for r in case.runs])


def default_element_size(case: Case) -> float:
    """20 elements per shortest relevant wavelength at the case's highest speed, at most 0.25 m
    (one mesh for every run of a case, so their snapshots share x)."""
    return float(min(0.25, 2 * np.pi / load_wavenumber(case, _case_speed(case)) / 20))


def default_time_step(case: Case, v: float, h: float) -> float:
    """dt = 0.03 / omega_c, omega_c the free-wave frequency at that wavenumber, and at most h / (4 v).

    Newmark's period error, not the mesh, dominates (measured on case studies 1 and 2
    against global modes: dt = h/(4v) leaves up to 6 % of the peak, this default 0.2-0.4 %).
    """
    kappa = load_wavenumber(case, v)
    omega_c = np.sqrt((case.beam.EI * kappa**4 + max(s.k for s in case.foundation)) / case.beam.mu)
    return float(min(0.25 * h / v, 0.03 / omega_c))


def prepare(case: Case, v: float, numerics: dict | None):
    opts = num.options(numerics, METHOD, DEFAULTS)
    h = num.positive_float(opts, "element_size", METHOD, default=default_element_size(case))
    if opts["dt_factor"] is not None:
        dt_default = num.positive_float(opts, "dt_factor", METHOD) * h / v
    else:
        dt_default = default_time_step(case, v, h)
    dt = num.positive_float(opts, "dt", METHOD, default=dt_default)
    for key, allowed in (("element", ("hermite", "spline")), ("mass", ("consistent", "lumped")),
                         ("foundation", ("consistent", "nodal")), ("load", ("consistent", "nodal"))):
        num.choice(opts, key, METHOD, allowed)
    if opts["element"] == "spline":
        if (opts["mass"], opts["foundation"], opts["load"]) != ("consistent",) * 3:
            raise CaseError(f"numerics.{METHOD}: the spline element takes consistent mass, foundation and load")
        sysm = splines.system(case, h)
        return opts, h, dt, sysm.mesh, sysm
    mesh = meshing.build(case, h)
    sysm = assembly.system(case, mesh, opts["mass"], opts["foundation"], METHOD)
    return opts, h, dt, mesh, sysm


def solve(case: Case, run: Run, numerics: dict | None = None) -> RunResult:
    t0 = time.perf_counter()
    if run.v <= 0:
        raise CaseError(f"{METHOD}: v must be positive, got {run.v!r}")
    opts, h, dt, mesh, sysm = prepare(case, run.v, numerics)
    load = splines.SplineLoad(case, sysm, run.v) if opts["element"] == "spline" else \
        MovingLoad(case, mesh, sysm.free, run.v, opts["load"])
    times = np.array([case.time_at(p, run.v) for p in run.positions])
    hist = integrate(sysm, load, dt, float(times.max()) if times.size else 0.0, times,
                     beta=opts["beta"], gamma=opts["gamma"], alpha=opts["alpha"])
    order = np.argsort(times, kind="stable")
    if sysm.observe is not None:
        u = np.zeros((times.size, sysm.free.size))
        u[order] = hist.u
        w, slopes = (sysm.observe @ u.T).T, (sysm.observe_slope @ u.T).T
    else:
        full = np.zeros((times.size, mesh.n_dofs))
        full[np.ix_(order, sysm.free)] = hist.u
        w, slopes = full[:, 0::2], full[:, 1::2]
    return RunResult(method=METHOD, v=run.v, x=case.from_left(mesh.x), positions=np.asarray(run.positions),
                     w=w, runtime_s=time.perf_counter() - t0,
                     numerics={"element_size": float(mesh.h.max()), "dt": dt, "steps": hist.steps,
                               "dofs": int(sysm.free.size), "mass": opts["mass"],
                               "foundation": opts["foundation"], "load": opts["load"],
                               "beta": hist.beta, "gamma": hist.gamma, "alpha": opts["alpha"],
                               "element": opts["element"]},
                     extra={"slopes": slopes})
