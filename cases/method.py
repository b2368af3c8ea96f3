"""The method interface: every solver declared once (after scipy.integrate's ``OdeSolver``).

It lives beside :class:`~cases.result.RunResult` because ``analytic`` and ``fem`` may import
nothing but ``cases``. The registry (``compare.methods``) lists the classes; the CLI flags,
option validation, the ``beamjump methods`` listing and the README table all come from the
declarations below, and reports, figures and sweeps never ask for a method by name.

To implement a method:

1. Subclass :class:`Method` and set ``name`` (the ``--method`` value), ``style`` (matplotlib
   keywords for its curves) and ``summary`` (one line for listings).
2. Declare what it solves: ``judged = True`` if it solves the same finite beam as the
   others (its discrepancies are judged against the case's tolerances), ``analytic = True``
   if it is closed-form or semi-analytical (those pairs use the ``analytic`` tolerance).
3. Declare what it can represent: ``supports`` (allowed (left, right) pairs, or None for
   any), ``damping`` (kinds), ``segments`` ((fewest, most); most None for any number), and
   ``static`` (True if v = 0 is meaningful); ``instead`` says where to go otherwise.
   Conditions the declarations cannot say (a speed without a steady state, a foundation
   that is not homogeneous) go in :meth:`Method._applicability` ``(case, v, options)``,
   which returns the reason or None. Reports and sweeps call :meth:`Method.applicable`
   before computing; :meth:`Method.solve` raises :class:`NotApplicable` with the reason.
4. Declare ``options``: a tuple of :class:`Option` (name, kind, default, range, one-line
   doc). A default of None means "computed from the case" and the doc says how.
5. Implement :meth:`Method._solve` ``(case, run, options, times) -> Solution``. ``options``
   arrive validated and complete; ``times`` are the instants at which the load stands at
   each of the run's positions. Return a :class:`Solution`: x from the left end, the
   snapshots, the numerics actually used, the method's own error estimate (a fraction of
   the peak that bounds the true error) and any resolution warnings (:mod:`cases.resolution`
   has the shared checks).

The base class does the rest: the timer, the option validation, the applicability,
velocity and position checks, the time grid, warnings and the :class:`RunResult`.

>>> class Echo(Method):
...     name = "echo"
...     options = (Option("points", "int", 3, "output points", minimum=2),)
...     def _solve(self, case, run, options, times):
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

from . import resolution
from .load import check_steady_entry
from .model import Case, CaseError, Run
from .result import RunResult

DAMPING_KINDS = ("none", "viscous", "log_decrement", "rayleigh")
OPTION_KINDS = ("int", "float", "bool", "choice")


class ResolutionWarning(UserWarning):
    """A setting that runs but cannot resolve the problem (recorded in ``RunResult.warnings``)."""


class NotApplicable(CaseError):
    """The case (or speed) lies outside what a method can represent: not bad input."""


@dataclass(frozen=True)
class Option:
    """One numerical setting of a method.

    ``kind``: ``int`` (>= ``minimum``), ``float`` (within ``minimum`` .. ``maximum``;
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
            return f"an integer >= {self.minimum:g}"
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
            if int(value) != value or value < self.minimum:
                raise bad
            return int(value)
        if (self.positive and value <= 0) or (self.minimum is not None and value < self.minimum) \
                or (self.maximum is not None and value > self.maximum):
            raise bad
        return float(value)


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

    # -- declarations turned into checks ----------------------------------------------
    def option(self, name: str) -> Option:
        for opt in self.options:
            if opt.name == name:
                return opt
        raise KeyError(name)

    def check_options(self, given: dict | None) -> dict:
        """Every given setting validated, unknown ones refused; defaults filled in (None = computed)."""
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
        given), else the reason."""
        if case.load is None:
            return f"{self.name}: the case has no [load]"
        hint = f"; {self.instead}" if self.instead else ""
        n = len(case.foundation)
        lo, hi = self.segments
        if n < lo or (hi is not None and n > hi):
            want = f"exactly {_count(lo)}" if lo == hi else \
                (f"at least {_count(lo)}" if hi is None else f"{_count(lo)} to {_count(hi)}")
            return f"{self.name}: needs {want} segments, the case has {n}{hint}"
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
    def solve(self, case: Case, run: Run, options: dict | None = None) -> RunResult:
        """Snapshots of w(x) when the load stands at each of the run's positions."""
        t0 = time.perf_counter()
        opts = self.check_options(options)
        v = run.v
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise CaseError(f"v: must be finite, got {v!r}")
        if v < 0 or (v == 0 and not self.static):
            raise CaseError(f"v: must be positive for {self.name} (v = 0, a static solution, only for "
                            f"methods that declare it), got {v!r}")
        reason = self.applicable(case, v, opts)
        if reason:
            raise NotApplicable(reason)
        lo, hi = case.from_left(0.0), case.from_left(case.length)
        slack = 1e-9 * case.length
        for p in run.positions:
            if not (lo - slack <= p <= hi + slack):
                raise CaseError(f"positions: {p} m lies outside the beam [{lo}, {hi}] m "
                                "(positions are relative to the first stiffness change)")
        times = np.array([case.time_at(p, v) for p in run.positions]) if v > 0 else np.zeros(len(run.positions))
        entry_warnings = ()
        if case.load.entry == "steady":
            check_steady_entry(case, v)  # at this run's speed
            entry_warnings = resolution.entry(case, v, self.name) if self.judged else ()
        sol = self._solve(case, run, opts, times)
        sol = replace(sol, warnings=tuple(sol.warnings) + entry_warnings)
        for text in sol.warnings:
            warnings.warn(text, ResolutionWarning, stacklevel=2)
        x = np.asarray(sol.x, float)
        return RunResult(method=self.name, v=float(v), x=x if sol.x_relative else case.from_left(x),
                         positions=np.asarray(run.positions, float), w=np.asarray(sol.w, float),
                         runtime_s=time.perf_counter() - t0, numerics=dict(sol.numerics),
                         convergence=sol.convergence, warnings=tuple(sol.warnings), extra=dict(sol.extra))

    def _solve(self, case: Case, run: Run, options: dict, times: np.ndarray) -> Solution:
        raise NotImplementedError

    # -- listings --------------------------------------------------------------------
    def describe(self) -> dict:
        """The declarations as plain data (``beamjump methods --json``, the README table)."""
        return {"name": self.name, "summary": self.summary, "judged": self.judged,
                "analytic": self.analytic,
                "supports": None if self.supports is None else sorted(f"{a}-{b}" for a, b in self.supports),
                "damping": sorted(self.damping), "segments": list(self.segments), "static": self.static,
                "entries": sorted(self.entries),
                "options": [{"name": o.name, "kind": o.kind, "default": o.default, "accepts": o.describe(),
                             "doc": o.doc} for o in self.options]}


def _count(n: int) -> str:
    return {1: "one", 2: "two", 3: "three"}.get(n, str(n))
