"""The method interface: every solver declared once (after scipy.integrate's ``OdeSolver``).

It lives beside :class:`~cases.result.RunResult` because ``analytic`` and ``fem`` may import
nothing but ``cases``. The registry (``compare.methods``) lists the classes; the CLI flags,
option validation, the ``beamjump methods`` listing and the numerics table of docs/guide/numerics.md all come from the
declarations below, and reports, figures and sweeps never ask for a method by name.

To implement a method:

1. Subclass :class:`Method` and set ``name`` (the ``--method`` value), ``style`` (matplotlib
   keywords for its curves) and ``summary`` (one line for listings).
2. Declare what it solves: ``judged = True`` if it solves the same finite beam as the
   others (its discrepancies are judged against the case's tolerances), ``analytic = True``
   if it is closed-form or semi-analytical (those pairs use the ``analytic`` tolerance).
3. Declare what it can represent: ``supports`` (allowed (left, right) pairs, or None for
   any), ``damping`` (kinds), ``segments`` ((fewest, most); most None for any number),
   ``graded`` (True if it represents a segment whose k varies along it), ``theories``
   (the beam theories it solves, of :data:`cases.model.THEORIES`) and ``static``
   (True if v = 0 is meaningful); ``instead`` says where to go otherwise.
   Conditions the declarations cannot say (a speed without a steady state, a foundation
   that is not homogeneous) go in :meth:`Method._applicability` ``(case, v, options)``,
   which returns the reason or None. Reports and sweeps call :meth:`Method.applicable`
   before computing; :meth:`Method.solve` raises :class:`NotApplicable` with the reason.
4. Declare ``options``: a tuple of :class:`Option` (name, kind, default, range, one-line
   doc). A default of None means "computed from the case" and the doc says how.
5. Implement :meth:`Method._solve` ``(case, run, options, times, prepared) -> Solution``. ``options``
   arrive validated and complete; ``times`` are the instants (s from the load's entry) at
   which w is wanted, any number of them, in any order, negative ones only for an
   ``unbounded`` method. Return a :class:`Solution`: x from the left end, the
   snapshots, the numerics actually used, the method's own error estimate (a fraction of
   the peak that bounds the true error) and any resolution warnings (:mod:`cases.resolution`
   has the shared checks). ``prepared`` is the :class:`Prepared` the call belongs to: keep in
   it, by :meth:`Prepared.kept`, whatever is costly and independent of the speed (modes, an
   FE system), so that every speed of one preparation shares it. Keep nothing that depends
   on the load or the speed, and give the stored value no other effect: a prepared run must
   equal the one-call :meth:`Method.solve` exactly (the contract test checks it).

6. Trains. By default the base class superposes a train exactly from one unit-force
   solve: axle j's response is the leading axle's delayed by offset_j / v, so ``_solve``
   gets a single unit force and the union of the delayed times (:func:`superpose`).
   Declare ``carries_axles = True`` if ``_solve`` takes the case's axles itself (the FE
   marches them all at once, an independent check of the superposition). An ``unbounded``
   method (an infinite beam) feels the axles that have not yet reached the entry point.

7. Vehicles (optional): declare ``vehicles = True`` if ``_solve`` carries a ``[vehicle]``
   (``case.load.vehicle``, :mod:`cases.vehicle`) coupled to the beam, following the rail
   profile ``case.irregularities``, and returns its :class:`~cases.vehicle.Trace` in
   ``Solution.vehicle``: at :func:`cases.vehicle.trace_times` from the entry until the
   vehicle leaves the beam, x from the left end (the base class converts it). ``P`` is then
   the vehicle's weight, so the case's load-based defaults still apply. A train of vehicles
   (``vehicle.offsets``) returns every axle's trace (:meth:`~cases.vehicle.Trace.from_steps`
   with one row per axle), each over its own time on the beam.

8. Envelopes (optional): declare ``envelopes = True`` and implement
   :meth:`Method._envelope` ``(case, v, options, t_first, t_last, prepared, x) -> EnvelopeSolution``,
   the largest downward and upward w at every point over the times [t_first, t_last]
   (s from the leading axle's entry), carrying the case's axles itself. ``x`` (from the
   left end) are the points asked for, or None for the method's own (its ``points`` grid,
   its nodes); a method that cannot evaluate between its own points raises
   :class:`NotApplicable`.

9. Traces (optional): declare ``traces = True`` and implement :meth:`Method._trace`
   ``(case, v, options, x, times, prepared) -> (w, warnings)``: w (len(times), len(x)) at
   the points x (from the left end) and the times (s from the load's entry, ascending),
   the space-time field a sweep takes its maxima from.

A study that runs one case at many speeds asks for :meth:`Method.prepare` once and calls
:meth:`Prepared.run` and :meth:`Prepared.envelope` per speed (the registry keeps the prepared
solvers, ``compare.methods.prepare``).

The base class does the rest: the timer, the option validation, the applicability,
velocity and position checks, the time grid, trains, warnings and the :class:`RunResult`.

>>> class Echo(Method):
...     name = "echo"
...     options = (Option("points", "int", 3, "output points", minimum=2),)
...     def _solve(self, case, run, options, times, prepared):
...         import numpy as np
...         x = np.linspace(0.0, case.length, options["points"])
...         return Solution(x=x, w=np.zeros((len(times), x.size)), numerics=dict(options))
>>> from cases import load
>>> Echo().solve(load("case_study_2"), Run(200.0, (0.0,))).w.shape
(1, 3)
>>> Echo().solve(load("case_study_2"), Run(200.0, (0.0,)), {"points": 1})
Traceback (most recent call last):
...
cases.model.CaseError: numerics.echo.points: must be an integer >= 2, got 1
"""
from __future__ import annotations

import difflib
import math
import time
import warnings
from dataclasses import dataclass, field, replace

import numpy as np
import scipy.sparse

from . import budget, resolution
from .load import check_steady_entry
from .model import Case, CaseError, Run
from .result import EnvelopeResult, RunResult
from .vehicle import SAMPLE

DAMPING_KINDS = ("none", "viscous", "log_decrement", "rayleigh")
OPTION_KINDS = ("int", "float", "bool", "choice")


class ResolutionWarning(UserWarning):
    """A setting that runs but cannot resolve the problem (recorded in ``RunResult.warnings``)."""


class NotApplicable(CaseError):
    """The case (or speed) lies outside what a method can represent: not bad input."""


@dataclass(frozen=True)
class Option:
    """One numerical setting of a method.

    ``kind``: ``int`` (>= ``minimum``, <= ``maximum`` if given), ``float`` (within ``minimum`` .. ``maximum``;
    ``positive`` excludes 0), ``bool`` (true booleans only; the CLI's ``true``/``false``
    are converted by :meth:`parse`) or ``choice`` (one of ``choices``).
    """

    name: str
    kind: str
    default: object = None
    doc: str = ""
    minimum: float | None = None
    maximum: float | None = None
    positive: bool = False
    choices: tuple[str, ...] = ()

    def __post_init__(self):
        if self.kind not in OPTION_KINDS:
            raise ValueError(f"Option {self.name}: kind must be one of {OPTION_KINDS}, got {self.kind!r}")

    @property
    def flag(self) -> str:
        return "--" + self.name.replace("_", "-")

    def describe(self) -> str:
        """The accepted values, as the error messages and the listing say them."""
        if self.kind == "bool":
            return "true or false"
        if self.kind == "choice":
            return "one of " + ", ".join(self.choices)
        if self.kind == "int":
            return f"an integer >= {self.minimum:g}" + (f" and <= {self.maximum:g}" if self.maximum is not None else "")
        if self.positive:
            return "a positive number" + (f" <= {self.maximum:g}" if self.maximum is not None else "")
        lo = "-inf" if self.minimum is None else f"{self.minimum:g}"
        hi = "inf" if self.maximum is None else f"{self.maximum:g}"
        return f"a number in [{lo}, {hi}]"

    def parse(self, text: str):
        """A CLI string -> the value it names (validation comes after)."""
        if self.kind == "bool":
            return {"true": True, "false": False}.get(text.strip().lower(), text)
        if self.kind in ("int", "float"):
            try:
                value = float(text)
            except ValueError:
                return text
            return int(value) if self.kind == "int" and value.is_integer() else value
        return text

    def validate(self, value, method: str):
        """The value, checked; a CaseError naming ``numerics.<method>.<name>`` otherwise."""
        where = f"numerics.{method}.{self.name}"
        bad = CaseError(f"{where}: must be {self.describe()}, got {value!r}")
        if self.kind == "bool":
            if not isinstance(value, bool):
                raise bad
            return value
        if self.kind == "choice":
            if value not in self.choices:
                raise bad
            return value
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise bad
        if self.kind == "int":
            if int(value) != value or value < self.minimum or (self.maximum is not None and value > self.maximum):
                raise bad
            return int(value)
        if (self.positive and value <= 0) or (self.minimum is not None and value < self.minimum) \
                or (self.maximum is not None and value > self.maximum):
            raise bad
        return float(value)


# The settings every vehicle-carrying method shares (one name per concept).
VEHICLE_OPTIONS = (
    Option("sample", "float", SAMPLE, "vehicle runs: the trace's sampling interval, s (the contact force is "
           "interpolated linearly between samples)", positive=True),
)


@dataclass(frozen=True)
class EnvelopeSolution:
    """What :meth:`Method._envelope` returns: per point, max w and max -w and the times (s from
    the leading axle's entry) at which they occur."""

    x: np.ndarray  # from the left end
    down: np.ndarray
    up: np.ndarray
    t_down: np.ndarray
    t_up: np.ndarray
    numerics: dict
    warnings: tuple[str, ...] = ()
    # w's time derivatives, if the method gives them: {"velocity": (down, up, t_down, t_up),
    # "acceleration": ...}, positive downward like w
    rates: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Solution:
    """What :meth:`Method._solve` returns; the base class turns it into a RunResult."""

    x: np.ndarray  # from the left end
    w: np.ndarray  # (positions, len(x)), m, downward positive
    numerics: dict
    convergence: float | None = None
    warnings: tuple[str, ...] = ()
    extra: dict = field(default_factory=dict)
    x_relative: bool = False  # x already measured from the first stiffness change
    error: np.ndarray | None = None  # the estimate's signed error field, like w (for superposition)
    vehicle: object = None  # a vehicle run's cases.vehicle.Trace, x from the left end


class Method:
    """Base class of every method; see the module docstring for the checklist."""

    name: str = ""
    summary: str = ""
    style: dict = {}
    judged: bool = True
    analytic: bool = True
    options: tuple[Option, ...] = ()
    supports: frozenset | None = None
    damping: frozenset = frozenset({"none", "viscous", "log_decrement"})
    segments: tuple[int, int | None] = (1, None)
    static: bool = False
    entries: frozenset = frozenset({"rest"})  # initial states it can start from (``[load] entry``)
    instead: str = ""  # where to go for cases outside the declarations (appended to refusals)
    carries_axles: bool = False  # _solve takes a train's axles itself (else: superposed by the base)
    unbounded: bool = False  # an infinite beam: axles still behind the entry point load it too
    envelopes: bool = False  # implements _envelope (passage envelopes)
    graded: bool = False  # represents segments whose k varies along them (k_end)
    theories: frozenset = frozenset({"euler-bernoulli"})  # the beam theories it solves ([beam] theory)
    vehicles: bool = False  # carries a [vehicle] (a moving mass or oscillator) coupled to the beam
    traces: bool = False  # implements _trace (w at given points and times)

    # -- declarations turned into checks ----------------------------------------------
    def option(self, name: str) -> Option:
        """The declared option called ``name`` (KeyError if none).

        Parameters
        ----------
        name : str
            As in ``[numerics.<method>]``.

        Returns
        -------
        Option
            Its declaration.
        """
        for opt in self.options:
            if opt.name == name:
                return opt
        raise KeyError(name)

    def check_options(self, given: dict | None) -> dict:
        """Every given setting validated, unknown ones refused; defaults filled in (None = computed).

        Parameters
        ----------
        given : dict or None
            Option names and values.

        Returns
        -------
        dict
            Every option's value.

        Raises
        ------
        CaseError
            An unknown option (the nearest name suggested) or a bad value, named.
        """
        given = dict(given or {})
        known = {o.name: o for o in self.options}
        for key in given:
            if key not in known:
                near = difflib.get_close_matches(key, known, n=1)
                hint = f"; did you mean {near[0]!r}?" if near else ""
                raise CaseError(f"numerics.{self.name}.{key}: unknown setting {key!r} (allowed: "
                                f"{', '.join(sorted(known)) or 'none'}){hint}")
        out = {}
        for name, opt in known.items():
            value = given.get(name)
            if value is None:
                out[name] = None if opt.default is None else opt.validate(opt.default, self.name)
            else:
                out[name] = opt.validate(value, self.name)
        return out

    def applicable(self, case: Case, v: float | None = None, options: dict | None = None) -> str | None:
        """None if the method can represent the case (at speed v and with these options, if
        given), else the reason.

        Parameters
        ----------
        case : Case
            The problem.
        v : float, optional
            m/s.
        options : dict, optional
            The method's options.

        Returns
        -------
        str or None
            Why not, naming what to use instead; None if it can.
        """
        if case.load is None:
            return f"{self.name}: the case has no [load]"
        hint = f"; {self.instead}" if self.instead else ""
        n = len(case.foundation)
        lo, hi = self.segments
        if n < lo or (hi is not None and n > hi):
            want = f"exactly {_count(lo)}" if lo == hi else \
                (f"at least {_count(lo)}" if hi is None else f"{_count(lo)} to {_count(hi)}")
            return f"{self.name}: needs {want} segments, the case has {n}{hint}"
        graded = [i for i, s in enumerate(case.foundation) if s.graded]
        if graded and not self.graded:
            s = case.foundation[graded[0]]
            return (f"{self.name}: cannot represent a graded segment (foundation[{graded[0]}]: k {s.k:g} -> "
                    f"{s.k_end:g} N/m^2, {s.shape}); methods that can declare graded{hint}")
        if case.load.vehicle is not None and not self.vehicles:
            return (f"{self.name}: carries no vehicle (a constant force only); methods that do declare "
                    f"vehicles{hint}")
        if case.beam.theory not in self.theories:
            return (f"{self.name}: cannot solve a {case.beam.theory} beam (theories: "
                    f"{', '.join(sorted(self.theories))}){hint}")
        pair = (case.supports.left, case.supports.right)
        if self.supports is not None and pair not in self.supports:
            allowed = ", ".join(sorted(f"{a}-{b}" for a, b in self.supports))
            return (f"{self.name}: supports {pair[0]}-{pair[1]} cannot be represented (allowed: {allowed})"
                    f"{hint}")
        if case.damping.kind not in self.damping:
            return (f"{self.name}: damping kind {case.damping.kind!r} cannot be represented "
                    f"(allowed: {', '.join(sorted(self.damping))})")
        if case.load.entry not in self.entries:
            return (f"{self.name}: entry {case.load.entry!r} cannot be represented "
                    f"(allowed: {', '.join(sorted(self.entries))})")
        return self._applicability(case, v, options)

    def _applicability(self, case: Case, v: float | None, options: dict | None = None) -> str | None:
        return None

    # -- the common prologue ---------------------------------------------------------
    def prepare(self, case: Case, options: dict | None = None, store: dict | None = None) -> "Prepared":
        """This method made ready for ``case`` (options validated): its speed-independent work
        is done once and shared by every :meth:`Prepared.run` and :meth:`Prepared.envelope`
        (and by every preparation given the same ``store``: see :class:`Prepared`).

        Parameters
        ----------
        case : Case
            The problem.
        options : dict, optional
            The method's options (:attr:`options` declares them); missing ones take their defaults.
        store : dict, optional
            What is kept, shared with other preparations of this method and case structure.

        Returns
        -------
        Prepared
            Answers ``run``, ``envelope``, ``trace``, ``modes`` and ``size_envelope``.
        """
        return Prepared(self, case, self.check_options(options), store)

    def solve(self, case: Case, run: Run, options: dict | None = None, prepared: "Prepared | None" = None) -> RunResult:
        """Snapshots of w(x) when the load stands at each of the run's positions (within
        ``prepared``, if given: it must be this method's preparation of this case).

        Parameters
        ----------
        case : Case
            The problem.
        run : Run
            The speed (m/s) and the leading axle's positions (m from the first change).
        options : dict, optional
            The method's options; missing ones take their defaults.
        prepared : Prepared, optional
            This method's preparation of ``case`` under these options.

        Returns
        -------
        RunResult
            w (m, downward positive) per position along ``x``, the numerics used, the own
            error estimate, the warnings and (a vehicle) the trace.

        Raises
        ------
        CaseError
            A bad speed, position or option, named.
        NotApplicable
            The case lies outside the method's declarations (the reason given).
        """
        t0 = time.perf_counter()
        opts = self.check_options(options)
        prepared = _own(self, case, opts, prepared)
        v = run.v
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise CaseError(f"v: must be finite, got {v!r}")
        standing = v == 0 and case.load is not None and case.load.vehicle is not None and self.vehicles
        if v < 0 or (v == 0 and not (self.static or standing)):
            raise CaseError(f"v: must be positive for {self.name} (v = 0, a static solution, only for "
                            f"methods that declare it, or a vehicle standing still), got {v!r}")
        if v == 0 and case.load is not None and case.load.is_train:
            raise CaseError("v: a train needs a positive speed (its axles are placed by their delays), got 0")
        reason = self.applicable(case, v, opts)
        if reason:
            raise NotApplicable(reason)
        lo, hi = case.leading_axle_range()
        slack = 1e-9 * case.length
        for p in run.positions:
            if not (lo - slack <= p <= hi + slack):
                raise CaseError(f"positions: {p} m lies outside {_reach(case)} [{lo}, {hi}] m "
                                "(positions are relative to the first stiffness change)")
        if "points" in opts:  # the snapshots, the estimate's levels and the points' work arrays
            budget.require_array((len(run.positions) + 1, opts["points"], POINT_WORK), "points",
                                 f"{len(run.positions)} snapshots at {opts['points']} points")
        times = np.array([case.time_at(p, v) for p in run.positions]) if v > 0 else np.zeros(len(run.positions))
        entry_warnings = ()
        if case.load.entry == "steady":
            check_steady_entry(case, v)  # at this run's speed
            entry_warnings = resolution.entry(case, v, self.name) if self.judged else ()
        if case.load.is_train and not self.carries_axles:
            sol = self._train(case, run, opts, times, prepared)
        else:
            sol = self._solve(case, run, opts, times, prepared)
        sol = replace(sol, warnings=tuple(sol.warnings) + entry_warnings)
        for text in sol.warnings:
            warnings.warn(text, ResolutionWarning, stacklevel=2)
        x = np.asarray(sol.x, float)
        trace = sol.vehicle
        if case.load.vehicle is not None:
            if trace is None:
                raise RuntimeError(f"{self.name}: a vehicle run returned no trace (a bug)")
            trace = trace.converted(case.from_left)
        return RunResult(method=self.name, v=float(v), x=x if sol.x_relative else case.from_left(x),
                         positions=np.asarray(run.positions, float), w=np.asarray(sol.w, float),
                         runtime_s=time.perf_counter() - t0, numerics=dict(sol.numerics),
                         convergence=sol.convergence, warnings=tuple(sol.warnings), extra=dict(sol.extra),
                         vehicle=trace)

    def _solve(self, case: Case, run: Run, options: dict, times: np.ndarray, prepared: "Prepared") -> Solution:
        raise NotImplementedError

    def _train(self, case: Case, run: Run, options: dict, times: np.ndarray, prepared: "Prepared") -> Solution:
        """A train's snapshots: by default superposed from unit-force solves (:func:`superpose`);
        a method may sum the axles inside its own solution instead, the same superposition."""
        return superpose(self, case, run, options, times, prepared)

    def envelope(self, case: Case, v: float, options: dict | None = None, window=None,
                 prepared: "Prepared | None" = None, x=None) -> EnvelopeResult:
        """The passage envelope at speed v: from the leading axle's entry until the last axle
        leaves the beam, or over ``window`` = (first, last) leading-axle positions (m from the
        first change; the last may lie beyond the beam, where trailing axles still are); at
        the points ``x`` (m from the first change) if given, else on the method's own.

        Parameters
        ----------
        case : Case
            The problem (a force or a train of forces).
        v : float
            m/s, positive.
        options : dict, optional
            The method's options.
        window : tuple of float, optional
            (first, last) leading-axle positions, m from the first change.
        prepared : Prepared, optional
            This method's preparation of ``case`` under these options.
        x : array_like, optional
            Points on the beam, m from the first change.

        Returns
        -------
        EnvelopeResult
            The largest w and -w at every point and where the leading axle was then.

        Raises
        ------
        NotApplicable
            The method computes no envelopes, or none at the points asked for.
        """
        t0 = time.perf_counter()
        if not self.envelopes:
            raise NotApplicable(f"{self.name}: computes no passage envelopes (methods that do: the ones "
                                "declaring envelopes)")
        opts = self.check_options(options)
        prepared = _own(self, case, opts, prepared)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise CaseError(f"v: an envelope needs a positive finite speed, got {v!r}")
        reason = self.applicable(case, v, opts)
        if reason:
            raise NotApplicable(reason)
        if case.load.vehicle is not None:
            raise NotApplicable(f"{self.name}: a vehicle's passage is a run (its trace has the contact force; "
                                "envelopes are of constant forces)")
        first, last = passage(case, window)
        t_first, t_last = (case.time_along(p, v) for p in (first, last))
        at = None if x is None else _left_of(case, _points_on_beam(case, x, "x"))
        sol = self._envelope(case, v, opts, t_first, t_last, prepared, at)
        for text in sol.warnings:
            warnings.warn(text, ResolutionWarning, stacklevel=2)
        start, d = case.from_left(case.load_start), case.load.direction
        lead, lead_up = (start + d * v * np.asarray(t) for t in (sol.t_down, sol.t_up))
        rates = {name: {"down": np.asarray(down, float), "up": np.asarray(up, float),
                        "when_down": start + d * v * np.asarray(t_down), "when_up": start + d * v * np.asarray(t_up)}
                 for name, (down, up, t_down, t_up) in sol.rates.items()}
        return EnvelopeResult(method=self.name, v=float(v), x=case.from_left(np.asarray(sol.x, float)),
                              down=np.asarray(sol.down, float), up=np.asarray(sol.up, float),
                              when_down=lead, when_up=lead_up, window=(first, last),
                              runtime_s=time.perf_counter() - t0, numerics=dict(sol.numerics),
                              warnings=tuple(sol.warnings), velocity=rates.get("velocity"),
                              acceleration=rates.get("acceleration"))

    def _envelope(self, case: Case, v: float, options: dict, t_first: float, t_last: float,
                  prepared: "Prepared", x: np.ndarray | None = None) -> EnvelopeSolution:
        raise NotImplementedError

    def size_envelope(self, case: Case, v: float, options: dict | None = None, window=None, x=None) -> None:
        """Refuse, before anything is computed, an envelope at v (as :meth:`envelope` would
        take it) whose work arrays would exceed the memory budget: a CaseError naming the
        setting. A study of many envelopes sizes them all before computing the first.

        Parameters
        ----------
        case : Case
            The problem.
        v : float
            m/s, positive.
        options : dict, optional
            The method's options.
        window : tuple of float, optional
            As for :meth:`envelope`.
        x : array_like, optional
            As for :meth:`envelope`.

        Raises
        ------
        CaseError
            The envelope would exceed the memory budget (``--memory``), the setting named.
        """
        opts = self.check_options(options)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise CaseError(f"v: an envelope needs a positive finite speed, got {v!r}")
        first, last = passage(case, window)
        points = None if x is None else _points_on_beam(case, x, "x").size
        self._size_envelope(case, v, opts, *(case.time_along(p, v) for p in (first, last)), points)

    def _size_envelope(self, case: Case, v: float, options: dict, t_first: float, t_last: float,
                       points: int | None) -> None:
        """Checklist item 8's sizing: a method whose envelopes allocate by the case sizes them
        here (``points``: how many asked for, None for its own); by default nothing to size."""

    def trace(self, case: Case, v: float, x, times, options: dict | None = None,
              prepared: "Prepared | None" = None) -> np.ndarray:
        """w (m, downward positive) at the points ``x`` (m from the first change) and the
        ``times`` (s from the load's entry, ascending, none negative) at speed v: the traces
        w(x_i, t), (len(times), len(x)). A constant force only (a train's or a vehicle's
        passage is an envelope or a run).

        Parameters
        ----------
        case : Case
            The problem (one constant force).
        v : float
            m/s, positive.
        x : array_like
            Points on the beam, m from the first change.
        times : array_like
            s from the load's entry, ascending, none negative.
        options : dict, optional
            The method's options.
        prepared : Prepared, optional
            This method's preparation of ``case`` under these options.

        Returns
        -------
        ndarray
            w, m, (len(times), len(x)).

        Raises
        ------
        NotApplicable
            The method computes no traces, or the load is a train or a vehicle.
        """
        if not self.traces:
            raise NotApplicable(f"{self.name}: computes no traces (methods that do: the ones declaring traces)")
        opts = self.check_options(options)
        prepared = _own(self, case, opts, prepared)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise CaseError(f"v: a trace needs a positive finite speed, got {v!r}")
        reason = self.applicable(case, v, opts)
        if reason:
            raise NotApplicable(reason)
        load = case.require_load("a trace")
        if load.is_train or load.vehicle is not None:
            raise NotApplicable(f"{self.name}: traces are of one constant force (a train's or a vehicle's "
                                "passage is an envelope or a run)")
        t = np.asarray(times, float).ravel()
        if t.size == 0 or not np.all(np.isfinite(t)) or t.min() < 0 or np.any(np.diff(t) < 0):
            raise CaseError(f"times: must be finite, ascending and none negative, got {len(t)} values"
                            + (f" from {t.min():g} to {t.max():g} s" if t.size and np.all(np.isfinite(t)) else ""))
        at = _left_of(case, _points_on_beam(case, x, "x"))
        budget.require_array((t.size, at.size, POINT_WORK), "times",
                             f"traces at {at.size} points and {t.size} times")
        w, said = self._trace(case, v, opts, at, t, prepared)
        for text in said:
            warnings.warn(text, ResolutionWarning, stacklevel=2)
        return w

    def _trace(self, case: Case, v: float, options: dict, x: np.ndarray, times: np.ndarray,
               prepared: "Prepared") -> tuple[np.ndarray, tuple[str, ...]]:
        raise NotImplementedError

    def _modes(self, prepared: "Prepared", count: int):
        """The case's first ``count`` modes, kept in ``prepared`` (a method with modes)."""
        raise NotApplicable(f"{self.name}: has no modes to give")

    # -- listings --------------------------------------------------------------------
    def describe(self) -> dict:
        """The declarations as plain data (``beamjump methods --json``, the guide's numerics table).

        Returns
        -------
        dict
            name, summary, what it can represent and its options.
        """
        return {"name": self.name, "summary": self.summary, "judged": self.judged,
                "analytic": self.analytic,
                "supports": None if self.supports is None else sorted(f"{a}-{b}" for a, b in self.supports),
                "damping": sorted(self.damping), "segments": list(self.segments), "static": self.static,
                "entries": sorted(self.entries), "trains": "carried" if self.carries_axles else "superposed",
                "envelopes": self.envelopes, "graded": self.graded,
                "theories": sorted(self.theories), "vehicles": self.vehicles, "traces": self.traces,
                "options": [{"name": o.name, "kind": o.kind, "default": o.default, "accepts": o.describe(),
                             "doc": o.doc} for o in self.options]}


class Prepared:
    """One method made ready for one case and its options (:meth:`Method.prepare`).

    It holds what is costly and independent of the speed, built on first use and kept for
    every later speed: the global modes (found once for the most asked, a truncated set being
    the same numbers), an FE system. :meth:`run` and :meth:`envelope` equal the one-call
    :meth:`Method.solve` and :meth:`Method.envelope` exactly. What is kept is keyed by all it
    depends on (the modes by the beam, foundation, supports and damping; an FE system by its
    mesh and matrices too), never by the options, so preparations of one method and case
    under other options may share one ``store`` (the registry's do).

    Parameters
    ----------
    method : Method
        The method made ready.
    case : Case
        The problem it is ready for.
    options : dict
        The method's checked options (:meth:`Method.check_options`).
    store : dict, optional
        What is kept, shared with other preparations of this method and case structure.

    Examples
    --------
    >>> from cases import load
    >>> from analytic.global_modes import GlobalModes
    >>> ready = GlobalModes().prepare(load("case_study_2"), {"points": 11})
    >>> [ready.run(v, [0.0]).w.shape for v in (100.0, 150.0)]
    [(1, 11), (1, 11)]
    """

    def __init__(self, method: Method, case: Case, options: dict, store: dict | None = None):
        self.method, self.case, self.options = method, case, options
        self._store: dict = {} if store is None else store

    def kept(self, key, build):
        """The value kept under ``key``, built by ``build()`` the first time it is asked for.

        Parameters
        ----------
        key : hashable
            Everything the value depends on.
        build : callable
            Makes the value, with no arguments.

        Returns
        -------
        object
            The kept value.
        """
        if key not in self._store:
            self._store[key] = build()
        return self._store[key]

    def replace_kept(self, key, value) -> None:
        """Keep ``value`` under ``key`` in place of what was there (a larger set of modes).

        Parameters
        ----------
        key : hashable
            As for :meth:`kept`.
        value : object
            What to keep.
        """
        self._store[key] = value

    def stored(self, key):
        """The value kept under ``key``, or None.

        Parameters
        ----------
        key : hashable
            As for :meth:`kept`.

        Returns
        -------
        object or None
            The kept value.
        """
        return self._store.get(key)

    def run(self, v: float | None = None, positions=None) -> RunResult:
        """Snapshots at the leading axle's ``positions`` (m from the first change) at speed v
        (default: the case's load speed and first run's positions, as :meth:`Method.solve`).

        Parameters
        ----------
        v : float, optional
            m/s.
        positions : sequence of float, optional
            m from the first change.

        Returns
        -------
        RunResult
            As :meth:`Method.solve`, exactly.
        """
        load = self.case.require_load("a run")
        chosen = Run(v=load.v if v is None else v,
                     positions=tuple(positions) if positions is not None else
                     (self.case.runs[0].positions if self.case.runs else (0.0,)))
        return self.method.solve(self.case, chosen, self.options, prepared=self)

    def envelope(self, v: float | None = None, window=None, x=None) -> EnvelopeResult:
        """The passage envelope at speed v (default: the case's), at the points ``x`` (m from
        the first change) if given, as :meth:`Method.envelope`.

        Parameters
        ----------
        v : float, optional
            m/s.
        window : tuple of float, optional
            (first, last) leading-axle positions, m from the first change.
        x : array_like, optional
            Points on the beam, m from the first change.

        Returns
        -------
        EnvelopeResult
            As :meth:`Method.envelope`, exactly.
        """
        speed = self.case.require_load("an envelope").v if v is None else v
        return self.method.envelope(self.case, speed, self.options, window, prepared=self, x=x)

    def size_envelope(self, v: float | None = None, window=None, x=None) -> None:
        """Refuse an envelope too large to compute, before computing it (:meth:`Method.size_envelope`).

        Parameters
        ----------
        v : float, optional
            m/s.
        window : tuple of float, optional
            As for :meth:`envelope`.
        x : array_like, optional
            As for :meth:`envelope`.
        """
        speed = self.case.require_load("an envelope").v if v is None else v
        self.method.size_envelope(self.case, speed, self.options, window, x)

    def trace(self, v: float, x, times) -> np.ndarray:
        """w at the points ``x`` (m from the first change) and ``times`` (s from the entry),
        (len(times), len(x)), as :meth:`Method.trace`.

        Parameters
        ----------
        v : float
            m/s.
        x : array_like
            Points on the beam, m from the first change.
        times : array_like
            s from the load's entry, ascending.

        Returns
        -------
        ndarray
            w, m.
        """
        return self.method.trace(self.case, v, x, times, self.options, prepared=self)

    def modes(self, count: int | None):
        """The method's first ``count`` modes of the case, kept (:meth:`Method._modes`); None:
        all a discrete method has (refused by a method whose modes are infinitely many).

        Parameters
        ----------
        count : int or None
            How many, from the lowest.

        Returns
        -------
        object
            The method's own: the global modes' ``Modes`` (omega, shapes, branches, a graded
            case's staircase), the FE's ``Spectrum`` (omega, nodal shapes, the mesh).
        """
        if count is not None and (isinstance(count, bool) or not isinstance(count, (int, np.integer)) or count < 1):
            raise CaseError(f"count: the modes asked for must be a positive integer, got {count!r}")
        return self.method._modes(self, count)


def _own(method: Method, case: Case, options: dict, prepared: Prepared | None) -> Prepared:
    """``prepared`` if it is this method's preparation of this case with these options, a
    fresh one if None; anything else is a bug of the caller."""
    if prepared is None:
        return Prepared(method, case, options)
    if prepared.method is not method or prepared.case != case or prepared.options != options:
        raise ValueError(f"{method.name}: a preparation serves its own method, case and options only")
    return prepared


def _points_on_beam(case: Case, x, name: str) -> np.ndarray:
    """Positions (m from the first change) as a 1-D array, each on the beam, or a CaseError
    naming ``name`` and the first that is not."""
    at = np.atleast_1d(np.asarray(x, float)).ravel()
    if at.size == 0:
        raise CaseError(f"{name}: no points given")
    lo, hi = case.from_left(0.0), case.from_left(case.length)
    slack = 1e-9 * case.length
    outside = np.flatnonzero(~np.isfinite(at) | (at < lo - slack) | (at > hi + slack))
    if outside.size:
        raise CaseError(f"{name}: {at[outside[0]]} m lies outside the beam [{lo}, {hi}] m "
                        "(positions are relative to the first stiffness change)")
    return at


def _left_of(case: Case, positions: np.ndarray) -> np.ndarray:
    """Positions from the first change as x from the left end, kept on the beam (the change of
    origin may carry an end a rounding beyond it)."""
    return np.clip(case.to_left(positions), 0.0, case.length)


def passage(case: Case, window=None) -> tuple[float, float]:
    """(first, last) leading-axle positions (m from the first change) of a passage: from the
    entry until the last axle leaves the beam, or the given ``window`` (checked)."""
    start, d = case.from_left(case.load_start), case.load.direction
    if window is None:
        end = case.from_left(case.length if d > 0 else 0.0)
        return start, end + d * train_length(case.load)
    first, last = (float(w) for w in window)
    if not all(math.isfinite(w) for w in (first, last)) or (last - first) * d <= 0:
        raise CaseError(f"window: must be two finite leading-axle positions in the direction of travel, "
                        f"got {window!r}")
    if (first - start) * d < 0:
        raise CaseError(f"window: {first} m lies behind the load's start ({start} m)")
    return first, last


def _reach(case: Case) -> str:
    """What a leading-axle position must lie on, in words."""
    if case.leading_axle_range() == (case.from_left(0.0), case.from_left(case.length)):
        return "the beam"
    return "the beam or, for the train's leading axle, past its exit while an axle is still on it,"


def train_length(load) -> float:
    """Leading to last axle, m (0 for one force)."""
    return max(a.offset for a in load.axle_set)


def unit_case(case: Case) -> Case:
    """The case with its train replaced by one unit force at the leading axle."""
    return replace(case, load=replace(case.load, P=1.0, axles=(), train=""))


def delayed_times(case: Case, times, v: float, unbounded: bool = False):
    """Each axle's own time, t - offset_j / v: (T, J), and which of them count (the axle has
    entered; every axle counts on an ``unbounded`` beam)."""
    offsets = np.array([a.offset for a in case.load.axle_set])
    shifted = np.asarray(times, float)[:, None] - offsets[None, :] / v
    return shifted, (np.ones(shifted.shape, bool) if unbounded else shifted >= 0.0)


def delayed_weights(case: Case, times, v: float, unbounded: bool = False):
    """The distinct own times of the axles at the snapshot times (those that count:
    :func:`delayed_times`), ascending, and the sparse (T, U) weights: snapshot t takes P_j of
    unit time u where axle j's own time is unique[u]. A train's response is the weights times
    the unit force's at the unique times."""
    # each snapshot's own time of each axle, whether it counts, and the sort that finds the
    # distinct ones: DELAYED_WORK float64 arrays of snapshots x axles
    budget.require_array((len(times), len(case.load.axle_set), DELAYED_WORK), "positions",
                         f"{len(times)} snapshots of {len(case.load.axle_set)} axles' delayed times")
    shifted, counts = delayed_times(case, times, v, unbounded)
    unique, inverse = np.unique(shifted[counts], return_inverse=True)
    P = np.broadcast_to(np.array([a.P for a in case.load.axle_set]), shifted.shape)[counts]
    at = (np.nonzero(counts)[0], inverse.ravel())
    return unique, scipy.sparse.csr_matrix((P, at), shape=(len(times), unique.size))


def superpose(method: Method, case: Case, run: Run, options: dict, times, prepared: Prepared) -> Solution:
    """A train's snapshots from one unit-force solve, by superposition of delayed responses.

    w(x, t) = sum_j P_j w_1(x, t - offset_j / v), w_1 the response to a unit force entering
    at t = 0 (zero before: the track is at rest until the axle arrives). The unit solve is
    asked for the union of the delayed times only. A method that returns its estimate's error
    field has it superposed the same way (the train's estimate is its max over the train's
    peak); otherwise the unit estimate e_1 (a fraction of its peak p_1) becomes a bound: each
    axle adds at most P_j e_1 p_1, so e_1 p_1 max_t sum_(entered) |P_j| over the train's peak.

    The sum is a sparse (times x unit times) matrix of the P_j times the unit rows, so no
    times x axles x points array is ever made. A train with more distinct delayed times than
    UNIT_ROWS_BYTES of unit rows hold is solved in blocks of them (each block a unit solve of
    its own, its rows summed in and dropped): the peak memory follows the block, not the
    train's length (a 100 000-axle train is one block of rows at a time).
    """
    unique, weights = delayed_weights(case, times, run.v, method.unbounded)
    block = max(1, int(UNIT_ROWS_BYTES // (8 * _points(options)))) if _points(options) else max(1, unique.size)
    unit = unit_case(case)
    first, w, error, unit_peak, convergence, warned = None, None, None, 0.0, None, []
    for lo in range(0, max(1, unique.size), block):
        part = method._solve(unit, run, options, unique[lo:lo + block], prepared)
        rows = np.asarray(part.w, float)
        if first is None:
            first = part
            w = np.zeros((len(times), rows.shape[1] if rows.ndim == 2 else 0))
            error = np.zeros_like(w) if part.error is not None and unique.size else None
        if rows.size:
            w += weights[:, lo:lo + block] @ rows
            unit_peak = max(unit_peak, float(np.abs(rows).max()))
            if error is not None:
                error += weights[:, lo:lo + block] @ np.asarray(part.error, float)
        if part.convergence is not None:
            convergence = part.convergence if convergence is None else max(convergence, part.convergence)
        warned += [text for text in part.warnings if text not in warned]
    peak = np.abs(w).max() if w.size else 0.0
    if error is not None:
        convergence = float(np.abs(error).max() / peak) if peak > 0 else 0.0
    elif convergence is not None and peak > 0:
        entered = float(np.asarray(abs(weights).sum(axis=1)).max())  # max_t sum_(entered) |P_j|
        convergence = float(convergence * unit_peak * entered / peak)
    return replace(first, w=w, convergence=convergence, error=error, warnings=tuple(warned),
                   numerics={**first.numerics, "axles": len(case.load.axle_set), "unit_times": int(unique.size)})


# float64 arrays of snapshots x axles a train's superposition holds at once (the delayed times,
# their mask, the sort's copy and index, the sparse weights' entries): an estimate for the budget
DELAYED_WORK = 6
# float64 arrays of (snapshots + 1) x points a run holds at once: w, the error field at three
# levels of the estimate, the static correction and the points' terms (an estimate for the budget)
POINT_WORK = 8
# Unit rows (unit times x points) one block of a train's superposition holds: 64 MB. A unit solve
# holds about 12 times its rows in temporaries (its field at N, N / 2 and N / 4 modes, G, the
# shapes): measured 3.0 GiB peak at 256 MB (global modes, 8000 times x 4001 points).
UNIT_ROWS_BYTES = 64e6


def _points(options: dict) -> int:
    """The points a unit solve returns, if the method declares them (else 0: one block)."""
    return int(options.get("points") or 0)


def _count(n: int) -> str:
    return {1: "one", 2: "two", 3: "three"}.get(n, str(n))
