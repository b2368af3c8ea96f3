"""The registry of methods: one place, one entry per method.

Every method is a :class:`cases.Method`; the registry lists the classes, and the CLI,
reports, figures and sweeps ask it, never a method's name. Numerics come from the case
file's ``[numerics.<method>]`` table, overridden by the caller.

>>> from cases import load
>>> r = solve(load("case_study_2"), "steady-state", v=200.0, positions=[-1.0, 8.0], points=11)
>>> r.w.shape, r.method
((2, 11), 'steady-state')
"""
from __future__ import annotations

import difflib
from collections import OrderedDict
from dataclasses import replace

from cases import Case, CaseError, Method, NotApplicable, Run, RunResult
from cases.method import Prepared

from analytic import envelope as _modal_envelope
from analytic import steady_state as _steady_state
from analytic.global_modes import GlobalModes
from analytic.half_beams import HalfBeams
from analytic.homogeneous import Homogeneous
from analytic.infinite import InfiniteBeam
from analytic.steady_state import SteadyState
from fem.solve import FiniteElements

# The order is the reports' order: the first judged method present is the reference.
METHODS = (GlobalModes, HalfBeams, FiniteElements, Homogeneous, SteadyState, InfiniteBeam)
REGISTRY: dict[str, Method] = {cls.name: cls() for cls in METHODS}


# Prepared solvers kept per process (the least recently used dropped first): a study's cases at
# once, each method's modes and FE systems, stay within a few hundred MB.
PREPARED_KEPT = 16
_PREPARED: OrderedDict = OrderedDict()
_STORES: OrderedDict = OrderedDict()  # per (method, case structure): what its preparations under any options share


def names() -> list[str]:
    return list(REGISTRY)


def get(name: str) -> Method:
    try:
        return REGISTRY[name]
    except KeyError:
        near = difflib.get_close_matches(str(name), REGISTRY, n=1)
        hint = f"; did you mean {near[0]!r}?" if near else ""
        raise CaseError(f"method: unknown method {name!r} (available: {', '.join(REGISTRY)}){hint}") from None


def check_numerics(case: Case) -> None:
    """Every ``[numerics.<method>]`` table names a method and holds only its valid settings."""
    for method, settings in case.numerics.items():
        if method not in REGISTRY:
            near = difflib.get_close_matches(method, REGISTRY, n=1)
            hint = f"; did you mean {near[0]!r}?" if near else ""
            raise CaseError(f"numerics.{method}: unknown method {method!r} "
                            f"(available: {', '.join(REGISTRY)}){hint}")
        REGISTRY[method].check_options(settings)


def runs_for(case: Case, v: float | None = None, positions=None) -> list[Run]:
    """The runs a call asks for: the case's [[runs]], with --v / --positions overriding."""
    load = case.require_load("a run")
    if positions is not None:
        return [Run(v=load.v if v is None else v, positions=tuple(positions))]
    base = list(case.runs) or [Run(v=load.v, positions=(0.0,))]
    if v is None:
        return base
    return [Run(v=v, positions=r.positions) for r in base]


def options_for(case: Case, method: str, overrides: dict | None = None) -> dict:
    """The case's ``[numerics.<method>]`` with the caller's non-None overrides on top."""
    out = dict(case.numerics.get(method, {}))
    out.update({k: v for k, v in (overrides or {}).items() if v is not None})
    return out


def prepare(case: Case, method: str, overrides: dict | None = None) -> Prepared:
    """The registered method made ready for the case (``Method.prepare``), kept per process
    by the case's content and the options: every speed of every study shares its modes and
    FE systems.

    Parameters
    ----------
    case : cases.Case
        The problem; its ``[numerics.<method>]`` table gives the options.
    method : str
        A registered method's name (``beamjump methods`` lists them).
    overrides : dict, optional
        Options on top of the case's numerics; None values are left out.

    Returns
    -------
    cases.method.Prepared
        Answers ``run(v, positions)``, ``envelope(v, window)`` and ``modes(count)``.

    Raises
    ------
    cases.CaseError
        An unknown method or option, or an option's bad value, named.

    Examples
    --------
    >>> from cases import load
    >>> ready = prepare(load("case_study_2"), "global-modes", {"points": 11})
    >>> [ready.run(v, [0.0]).w.shape for v in (100.0, 200.0)]
    [(1, 11), (1, 11)]
    """
    m = get(method)
    check_numerics(case)
    options = m.check_options(options_for(case, method, overrides))
    store = _kept(_STORES, (method, _structure(case)), dict)
    return _kept(_PREPARED, (method, case, tuple(sorted(options.items()))), lambda: m.prepare(case, options, store))


def _structure(case: Case) -> Case:
    """The case without what a preparation's store never depends on (its name, title, load and
    runs): cases that differ only there, a sweep's trains, share their modes and FE systems
    (:class:`cases.method.Prepared` keys what it keeps by what it depends on)."""
    return replace(case, name="", title="", load=None, runs=())


def _kept(kept: OrderedDict, key, build):
    """kept[key], built if missing, as the most recently used; the oldest dropped past
    PREPARED_KEPT."""
    value = kept.pop(key, None)
    kept[key] = build() if value is None else value
    while len(kept) > PREPARED_KEPT:
        kept.popitem(last=False)
    return kept[key]


def run(case: Case, method: str, run_: Run, overrides: dict | None = None) -> RunResult:
    """One run of one registered method, within its kept preparation (:func:`prepare`).

    Parameters
    ----------
    case : cases.Case
        The problem.
    method : str
        A registered method's name.
    run_ : cases.Run
        The speed (m/s) and the leading axle's positions (m from the first change).
    overrides : dict, optional
        Options on top of the case's numerics.

    Returns
    -------
    cases.RunResult
        The deflection w (m, downward positive) at every position, along ``x``.
    """
    return prepare(case, method, overrides).run(run_.v, run_.positions)


def envelope(case: Case, method: str, v: float | None = None, overrides: dict | None = None, window=None):
    """The passage envelope of one registered method (``Method.envelope``), within its kept
    preparation.

    Parameters
    ----------
    case : cases.Case
        The problem.
    method : str
        A registered method that computes envelopes (``Method.envelopes``).
    v : float, optional
        The speed, m/s; default the case's load speed.
    overrides : dict, optional
        Options on top of the case's numerics (``rates = true`` adds velocity and acceleration).
    window : tuple of float, optional
        (first, last) leading-axle positions, m from the first change; default the whole passage.

    Returns
    -------
    cases.EnvelopeResult
        The largest w and -w at every point, and where the load was when each occurred.

    Raises
    ------
    cases.NotApplicable
        The method computes no envelopes (the message names those that do).
    """
    m = get(method)
    if not m.envelopes:
        able = ", ".join(n for n, other in REGISTRY.items() if other.envelopes)
        raise NotApplicable(f"{method}: computes no passage envelopes (methods that do: {able})")
    return prepare(case, method, overrides).envelope(v, window)


def static_envelope(case: Case, x):
    """The largest static w and -w under the case's load standing anywhere on its passage,
    every axle at its offset: the exact Green's function of the finite beam
    (:func:`analytic.envelope.static_envelope`), the reference a dynamic factor divides by.

    Parameters
    ----------
    case : cases.Case
        The problem; its load (a force or a train of forces).
    x : array_like
        Points, m from the left end.

    Returns
    -------
    down, up : ndarray
        m, at each x.
    """
    return _modal_envelope.static_envelope(case, x)


def steady_extremes(case: Case, k: float, v: float) -> tuple[float, float]:
    """The largest steady-state w and -w of the case's load (every axle at its offset) on an
    infinite beam like the case's on modulus k, at speed v, with the case's viscous dashpots
    if it has them (:func:`analytic.steady_state.train_extremes`): the homogeneous track a
    transition's amplification is measured against.

    Parameters
    ----------
    case : cases.Case
        Its beam, damping and load.
    k : float
        The foundation modulus, N/m^2.
    v : float
        m/s.

    Returns
    -------
    down, up : float
        m.

    Raises
    ------
    cases.CaseError
        No steady state at this speed (at the critical speed of an undamped beam).
    """
    c = case.damping.c if case.damping.kind == "viscous" else 0.0
    return _steady_state.train_extremes(case.beam, float(k), v, c, case.load.axle_set)


def solve(case: Case, method: str, v: float | None = None, positions=None, **options) -> RunResult:
    """The notebook call: ``solve(case, "global-modes", v=200, positions=[-1, 8], modes=300)``.

    Parameters
    ----------
    case : cases.Case
        The problem.
    method : str
        A registered method's name.
    v : float, optional
        m/s; default the case's load speed.
    positions : sequence of float, optional
        The leading axle's positions, m from the first change; default the case's first run's
        (or 0).
    **options
        The method's numerics (``beamjump methods`` lists them), on top of the case's.

    Returns
    -------
    cases.RunResult
        One snapshot of w (m) per position.
    """
    chosen = runs_for(case, v, positions)[0]
    return run(case, method, chosen, options)


def markdown_table() -> str:
    """The numerics table of docs/guide/numerics.md, made from the declarations (a test keeps them equal)."""
    rows = ["| method | option | accepts | default | what it sets |", "|---|---|---|---|---|"]
    for m in REGISTRY.values():
        for o in m.options:
            default = "computed" if o.default is None else f"`{str(o.default).lower() if isinstance(o.default, bool) else o.default}`"
            rows.append(f"| `{m.name}` | `{o.name}` | {o.describe()} | {default} | {o.doc} |")
    return "\n".join(rows)
