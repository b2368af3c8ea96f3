"""The problem vocabulary: beam, foundation segments, supports, load, damping.

Everything here is physics in SI units (N, m, s, kg). Numerics (mode counts,
element sizes, time steps) are kept apart in :attr:`Case.numerics`, so one case
can be solved at several resolutions.

Positions: inside the code x runs from the beam's left end. Positions a user
writes (load positions of runs, the load's start point) are measured from the
first stiffness change, or from the midpoint of a single-segment beam;
:meth:`Case.to_left` and :meth:`Case.from_left` convert.

>>> from cases import load
>>> case = load("case_study_1")
>>> [round(v, 1) for v in case.critical_velocities()]
[197.6, 235.0]
"""
from __future__ import annotations

import functools
import hashlib
import math
import sys
from dataclasses import dataclass, field, fields

import numpy as np

SUPPORTS = ("pinned", "clamped", "free")
# What each support fixes at its end, as indices into that end's (w, w') pair.
CONSTRAINED = {"pinned": (0,), "clamped": (0, 1), "free": ()}
# What a case's numbers do not depend on: left out of its fingerprint (Case.fingerprint).
UNFINGERPRINTED = ("name", "title", "tolerances")


class CaseError(ValueError):
    """Bad input, or a case a method cannot represent. The message names the field and value."""


# The beam theories: Euler-Bernoulli (bending stiffness and translational inertia), Rayleigh
# (adds the section's rotary inertia mu I / A) and Timoshenko (adds shear flexibility kGA too).
THEORIES = ("euler-bernoulli", "rayleigh", "timoshenko")
# What each theory needs beyond E, I and mu.
THEORY_NEEDS = {"euler-bernoulli": (), "rayleigh": ("A",), "timoshenko": ("A", "G", "shear_coefficient")}


@dataclass(frozen=True)
class Beam:
    """The beam: E (Pa), I (m^4), mu (kg/m) and its theory.

    ``A`` (m^2, the section area: rotary inertia per unit length mu I / A = rho I),
    ``G`` (Pa) and ``shear_coefficient`` (kappa: the shear stiffness kappa G A) are section
    properties; a theory uses those it needs (:data:`THEORY_NEEDS`) and refuses to run without
    them, so one section can be solved under every theory.

    >>> b = Beam(210e9, 6110e-8, 119.87, theory="rayleigh", A=2 * 76.70e-4)
    >>> round(b.rotary_inertia / b.mu, 6), b.shear_stiffness     # r^2 = I / A, rigid in shear
    (0.003983, inf)
    """

    E: float  # Pa
    I: float  # m^4
    mu: float  # kg/m
    theory: str = "euler-bernoulli"  # one of THEORIES
    A: float | None = None  # m^2
    G: float | None = None  # Pa
    shear_coefficient: float | None = None  # kappa (Timoshenko's k'), dimensionless

    def __post_init__(self):
        if self.theory not in THEORIES:
            raise CaseError(f"beam.theory: must be one of {', '.join(THEORIES)}, got {self.theory!r}")
        for name in ("A", "G", "shear_coefficient"):
            value = getattr(self, name)
            if value is not None and not (isinstance(value, (int, float)) and not isinstance(value, bool)
                                          and math.isfinite(value) and value > 0):
                raise CaseError(f"beam.{name}: must be a positive number, got {value!r}")
        for name in THEORY_NEEDS[self.theory]:
            if getattr(self, name) is None:
                raise CaseError(f"beam.{name}: the {self.theory} theory needs it "
                                f"({', '.join(THEORY_NEEDS[self.theory])}), got none")

    @property
    def EI(self) -> float:
        """The bending stiffness E I, N m^2."""
        return self.E * self.I

    @property
    def rotary_inertia(self) -> float:
        """rho I = mu I / A (kg m): 0 for an Euler-Bernoulli beam."""
        return 0.0 if self.theory == "euler-bernoulli" else self.mu * self.I / self.A

    @property
    def shear_stiffness(self) -> float:
        """kappa G A (N): infinite (no shear strain) but for a Timoshenko beam."""
        return self.shear_coefficient * self.G * self.A if self.theory == "timoshenko" else math.inf

    def with_theory(self, theory: str) -> "Beam":
        """The same section under another theory (refused if the section lacks what it needs).

        Parameters
        ----------
        theory : str
            One of :data:`THEORIES`.

        Returns
        -------
        Beam
            The same section and material.
        """
        from dataclasses import replace
        return replace(self, theory=theory)


# How a graded segment's k runs from k to k_end over its length (s: 0 .. 1 along it).
GRADINGS = ("linear", "cosine")


@dataclass(frozen=True)
class Segment:
    """A foundation segment: a Winkler modulus k (N/m^2 per unit beam length), uniform, or
    graded from ``k`` at its left end to ``k_end`` at its right end along ``shape``:
    ``linear``, or ``cosine`` (k + (k_end - k)(1 - cos(pi s)) / 2, no kink at either end).

    A ``k_end`` equal to ``k`` is a uniform segment (normalised away, so every method treats
    it exactly as one).

    >>> Segment(10.0, 1.0, k_end=3.0).k_at([0.0, 5.0, 10.0])
    array([1., 2., 3.])
    >>> Segment(10.0, 1.0, k_end=3.0, shape="cosine").k_at([2.5])
    array([1.29289322])
    """

    length: float  # m
    k: float  # N/m^2, Winkler modulus per unit beam length (at the left end, if graded)
    k_end: float | None = None  # N/m^2 at the right end of a graded segment; None: uniform
    shape: str = "linear"  # one of GRADINGS

    def __post_init__(self):
        if self.k_end is not None and self.k_end == self.k:
            object.__setattr__(self, "k_end", None)
        if self.shape not in GRADINGS:
            raise CaseError(f"foundation.shape: must be one of {', '.join(GRADINGS)}, got {self.shape!r}")

    @property
    def graded(self) -> bool:
        """Whether k varies along the segment."""
        return self.k_end is not None

    def k_at(self, s) -> np.ndarray:
        """k at local coordinates s (m from the segment's left end), N/m^2.

        Parameters
        ----------
        s : array_like
            m from the segment's left end.

        Returns
        -------
        ndarray
            N/m^2, like s.
        """
        s = np.asarray(s, float)
        if not self.graded:
            return np.full(s.shape, float(self.k))
        z = np.clip(s / self.length, 0.0, 1.0)
        ramp = z if self.shape == "linear" else 0.5 * (1.0 - np.cos(np.pi * z))
        return self.k + (self.k_end - self.k) * ramp

    @property
    def k_range(self) -> tuple[float, float]:
        """(smallest, largest) k on the segment: both shapes are monotone."""
        ends = (self.k, self.k if self.k_end is None else self.k_end)
        return min(ends), max(ends)


@dataclass(frozen=True)
class Supports:
    """The beam's end conditions: ``"pinned"``, ``"clamped"`` or ``"free"`` at each end."""

    left: str = "pinned"
    right: str = "pinned"


@dataclass(frozen=True)
class Load:
    """A constant force P (N, downward positive) moving at speed v (m/s), or a train of them.

    ``start`` is where the load enters, measured from the first stiffness change
    (``None``: the end it enters from); ``direction`` is +1 (moving right) or -1. ``entry``
    is the state of the beam at t = 0: at rest, or the steady state of the load moving on an
    infinite beam with the stiffness and damping of the start's segment (``"steady"``).

    A train gives ``axles`` (:class:`cases.train.Axle`: offset behind the leading axle, P)
    instead of P (which is then None); ``train`` names a bundled one. ``v``, ``start`` and
    ``direction`` are the leading axle's, and every axle enters at ``start`` when the leading
    axle has travelled its offset.
    """

    P: float | None
    v: float
    start: float | None = None
    direction: int = 1
    entry: str = "rest"  # "rest": the beam at rest at t = 0; "steady": in the steady state (cases.steady)
    axles: tuple = ()  # a train's axles (cases.train.Axle), offsets ascending from 0; () for one force P
    train: str = ""  # the bundled train's name, if any
    vehicle: object = None  # a cases.vehicle.Vehicle instead of a constant force (P is then its weight)

    @property
    def is_train(self) -> bool:
        """Whether the load is a train of forces (``axles``), not one force P."""
        return bool(self.axles)

    @property
    def axle_set(self) -> tuple:
        """The axles: the train's, or the single force as one axle at offset 0."""
        from .train import Axle
        return self.axles or (Axle(0.0, self.P),)


@dataclass(frozen=True)
class Damping:
    """One damping kind.

    * ``none``
    * ``viscous``: uniform distributed dashpots ``c`` (N s/m^2); a = c/(2 mu).
    * ``log_decrement``: modal, omega_bj = log_decrement * f_j (analytic methods only).
    * ``rayleigh``: ``alpha`` M + ``beta`` K (FE, and the methods of whole-beam modes, where
      it is modal: a_j = (alpha + beta omega_j^2) / 2).
    """

    kind: str = "none"
    c: float = 0.0
    log_decrement: float = 0.0
    alpha: float = 0.0
    beta: float = 0.0


@dataclass(frozen=True)
class Run:
    """What a report computes: snapshots when the load is at each position."""

    v: float
    positions: tuple[float, ...]


@dataclass(frozen=True)
class Case:
    """One problem: a beam on foundation segments with its supports, and optionally a load,
    damping, runs to report and numerics per method.

    Load with :func:`cases.load` (a bundled name or a TOML file) or :func:`cases.from_dict`.
    Positions in the case are measured from the first stiffness change (the midpoint of a
    single segment); inside the code x runs from the left end (:meth:`to_left`,
    :meth:`from_left`).

    Attributes
    ----------
    name, title : str
    beam : Beam
    foundation : tuple of Segment
        The segments from the left end.
    supports : Supports
    load : Load or None
        A force, a train or a vehicle; None where no load is needed (modes, spectra).
    damping : Damping
    runs : tuple of Run
        The snapshots a report computes.
    numerics : dict
        ``[numerics.<method>]`` settings, by method name.
    tolerances : dict
        The agreement the report judges, as fractions of the peak.
    extra : dict
        The optional tables: ``[sweep]``, ``[spectrum]``, ``[bridge]``, ``[report]`` flags,
        ``[transition]``.
    irregularities : tuple
        The rail profile a vehicle follows (:mod:`cases.vehicle`).

    Examples
    --------
    >>> import cases
    >>> case = cases.load("case_study_2")
    >>> [round(v, 1) for v in case.critical_velocities()]
    [517.0, 614.8]
    """

    name: str
    beam: Beam
    foundation: tuple[Segment, ...]
    supports: Supports
    load: Load | None = None  # None: no load (modes, spectra, info need none)
    damping: Damping = field(default_factory=Damping)
    runs: tuple[Run, ...] = ()
    numerics: dict = field(default_factory=dict, compare=False, hash=False)
    title: str = ""
    tolerances: dict = field(default_factory=dict, compare=False, hash=False)
    extra: dict = field(default_factory=dict, compare=False, hash=False)
    irregularities: tuple = ()  # the rail profile a vehicle follows (cases.vehicle), m from the first change

    # -- identity -----------------------------------------------------------
    # A graded zone's staircase may hold a million segments (a request the memory budget
    # refuses, tests/test_reliability.py): the geometry below and the content's hash, which
    # the registry keys its prepared solvers by, are computed once per case, not per call.
    _CACHED = ("_content_hash",)

    def __hash__(self) -> int:
        cached = self.__dict__.get("_content_hash")
        if cached is None:
            cached = hash(tuple(getattr(self, f.name) for f in fields(self)
                                if (f.compare if f.hash is None else f.hash)))
            object.__setattr__(self, "_content_hash", cached)
        return cached

    def __getstate__(self) -> dict:
        # str hashes differ between processes (PYTHONHASHSEED): a pickled case hashes afresh
        return {k: v for k, v in self.__dict__.items() if k not in self._CACHED}

    # -- geometry -----------------------------------------------------------
    @functools.cached_property
    def length(self) -> float:
        """The beam's length, the segments' sum, m."""
        return math.fsum(s.length for s in self.foundation)

    @functools.cached_property
    def edges(self) -> tuple[float, ...]:
        """Segment boundaries from the left end: 0, x_1, ..., L."""
        out, x = [0.0], 0.0
        for s in self.foundation:
            x += s.length
            out.append(x)
        out[-1] = self.length
        return tuple(out)

    @functools.cached_property
    def interfaces(self) -> tuple[float, ...]:
        """Positions of the stiffness changes from the left end."""
        return self.edges[1:-1]

    @functools.cached_property
    def origin(self) -> float:
        """Left-end coordinate of the reference point (first change, or midpoint)."""
        return self.interfaces[0] if len(self.foundation) > 1 else 0.5 * self.length

    def to_left(self, position):
        """Position relative to the first stiffness change -> from the left end.

        Parameters
        ----------
        position : float or ndarray
            m from the first change.

        Returns
        -------
        float or ndarray
            m from the left end.
        """
        return position + self.origin

    def from_left(self, x):
        """x from the left end -> relative to the first stiffness change (:meth:`to_left`'s inverse).

        Parameters
        ----------
        x : float or ndarray
            m from the left end.

        Returns
        -------
        float or ndarray
            m from the first change.
        """
        return x - self.origin

    def leading_axle_range(self) -> tuple[float, float]:
        """The positions (from the first change) a run's leading axle may take: the beam, and
        for a train of forces also past the end it leaves by, as far as the train is long, while
        its later axles are still on the beam (a 400 m train on a 20 m span is mostly there).

        Returns
        -------
        lo, hi : float
            m from the first change.
        """
        lo, hi = self.from_left(0.0), self.from_left(self.length)
        load = self.load
        if load is None or not load.is_train or load.vehicle is not None:
            return lo, hi
        beyond = max(a.offset for a in load.axles)
        return (lo, hi + beyond) if load.direction > 0 else (lo - beyond, hi)

    def fingerprint(self) -> str:
        """A digest of everything the case's numbers may depend on: every field but its name,
        title and tolerances, its numerics and optional tables included.

        A study's log line carries it, and a line made from another content is recomputed, not
        resumed: an edited case file never mixes its old rows with its new ones. The digest is
        of the fields' exact ``repr`` (floats round-trip), so it is the same in every process.

        Returns
        -------
        str
            16 hexadecimal digits.

        Examples
        --------
        >>> from dataclasses import replace
        >>> from cases import load
        >>> case = load("case_study_2")
        >>> case.fingerprint() == replace(case, name="renamed").fingerprint()
        True
        >>> case.fingerprint() == replace(case, damping=replace(case.damping, c=1.0)).fingerprint()
        False
        """
        content = [(f.name, getattr(self, f.name)) for f in fields(self) if f.name not in UNFINGERPRINTED]
        with np.printoptions(threshold=sys.maxsize):  # no array shortened to "..."
            text = repr(content)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    @property
    def homogeneous(self) -> bool:
        """One uniform k along the whole beam."""
        return len({s.k for s in self.foundation}) == 1 and not self.graded

    @property
    def graded(self) -> bool:
        """Any segment with a varying k."""
        return any(s.graded for s in self.foundation)

    @property
    def k_max(self) -> float:
        """The largest k anywhere, N/m^2."""
        return max(s.k_range[1] for s in self.foundation)

    @property
    def k_min(self) -> float:
        """The smallest k anywhere, N/m^2."""
        return min(s.k_range[0] for s in self.foundation)

    def k_at(self, x_left) -> np.ndarray:
        """The foundation modulus at x (from the left end; a boundary goes right), N/m^2.

        Parameters
        ----------
        x_left : array_like
            m from the left end.

        Returns
        -------
        ndarray
            N/m^2, like x_left.
        """
        x = np.asarray(x_left, float)
        flat = x.reshape(-1)
        seg = self.segments_at(flat)
        out = self.stiffnesses[seg].astype(float)
        edges = self.edges
        for i in np.flatnonzero([s.graded for s in self.foundation]):
            on = seg == i
            out[on] = self.foundation[i].k_at(flat[on] - edges[i])
        return out.reshape(x.shape)

    def segment_at(self, x_left: float) -> int:
        """Index of the segment containing x (from the left end); a boundary goes right.

        Parameters
        ----------
        x_left : float
            m from the left end.

        Returns
        -------
        int
            The segment's index in ``foundation``.
        """
        return int(self.segments_at(x_left))

    def segments_at(self, x_left):
        """Vectorised :meth:`segment_at`: the segment index of every x (from the left end).

        Parameters
        ----------
        x_left : array_like
            m from the left end.

        Returns
        -------
        ndarray of int
            Like x_left.
        """
        x = np.asarray(x_left, float)
        return np.clip(np.searchsorted(self.edges, x, side="right") - 1, 0, len(self.foundation) - 1)

    @property
    def stiffnesses(self) -> np.ndarray:
        """k of every segment (at its left end, if graded), N/m^2."""
        return np.array([s.k for s in self.foundation])

    # -- load path ----------------------------------------------------------
    def require_load(self, what: str) -> Load:
        """The case's load, or a CaseError saying that ``what`` needs one.

        Parameters
        ----------
        what : str
            What asks for it, for the message.

        Returns
        -------
        Load
            ``load``.
        """
        if self.load is None:
            raise CaseError(f"load: missing section ({what} needs a [load])")
        return self.load

    @property
    def load_start(self) -> float:
        """Where the load enters, from the left end."""
        if self.load.start is None:
            return 0.0 if self.load.direction > 0 else self.length
        return self.to_left(self.load.start)

    @property
    def load_exit_time(self) -> float:
        """When the (leading) load leaves the beam at the load's speed, s from its entry."""
        end = self.length if self.load.direction > 0 else 0.0
        return abs(end - self.load_start) / self.load.v

    def time_at(self, position: float, v: float | None = None) -> float:
        """Time at which the load stands at ``position`` (relative to the first change).

        Parameters
        ----------
        position : float
            m from the first change, on the load's path.
        v : float, optional
            m/s; default the load's.

        Returns
        -------
        float
            s from the entry.
        """
        v = self.require_load("a load position").v if v is None else v
        travelled = (self.to_left(position) - self.load_start) * self.load.direction
        if travelled < -1e-12 * self.length:
            raise CaseError(
                f"runs.positions: {position} m lies behind the load's start "
                f"({self.from_left(self.load_start)} m) for direction {self.load.direction:+d}")
        return max(travelled, 0.0) / v

    def time_along(self, position: float, v: float) -> float:
        """When the load, travelling on past the beam's end if need be, reaches ``position``
        (relative to the first change), s; negative behind the start.

        Parameters
        ----------
        position : float
            m from the first change.
        v : float
            m/s.

        Returns
        -------
        float
            s from the entry.
        """
        return (self.to_left(position) - self.load_start) * self.load.direction / v

    # -- derived physics ----------------------------------------------------
    def critical_velocities(self) -> list[float]:
        """Steady-state critical velocity of each segment (m/s).

        Returns
        -------
        list of float
            m/s, one per segment (of its k at the left end).
        """
        return [critical_velocity(self.beam, s.k) for s in self.foundation]

    def with_load(self, **changes) -> "Case":
        """The case with its load's fields changed.

        Parameters
        ----------
        **changes
            :class:`Load` fields and their new values.

        Returns
        -------
        Case
            A new case.
        """
        from dataclasses import replace
        return replace(self, load=replace(self.load, **changes))


def free_dofs(n_dofs: int, supports, right=None) -> np.ndarray:
    """The unconstrained DOFs of a discretisation whose left end's (w, w') are DOFs 0 and 1.

    ``right`` gives the right end's (w, w') DOF indices (default: n - 2, n - 1, as nodal
    (w, w') pairs have them; a spline space has w on its last control point: (n - 1, n - 2)).
    """
    left_dofs, right_dofs = (0, 1), (n_dofs - 2, n_dofs - 1) if right is None else right
    fixed = {left_dofs[d] for d in CONSTRAINED[supports[0]]}
    fixed |= {right_dofs[d] for d in CONSTRAINED[supports[1]]}
    return np.array([i for i in range(n_dofs) if i not in fixed], int)


def critical_velocity(beam: Beam, k: float) -> float:
    """The minimum phase velocity of free bending waves under the beam's theory (m/s):
    (4 k EI / mu^2)^(1/4) for Euler-Bernoulli (:mod:`cases.dispersion` for the others)."""
    from .dispersion import critical_velocity as under_theory  # it imports Beam from here
    return under_theory(beam, k)


def winkler_beta(beam: Beam, k: float) -> float:
    """beta = (k / (4 EI))^(1/4), the static decay wavenumber (1/m)."""
    return (k / (4.0 * beam.EI)) ** 0.25


def load_wavenumber(case: "Case", v: float) -> float:
    """The largest wavenumber a moving load excites (1/m): sqrt(2) beta of the stiffest
    segment (the static shape's) or v sqrt(mu / EI) (bending waves keeping pace with the load).
    Methods size their modes, meshes and steps from it."""
    kmax = case.k_max
    return max(math.sqrt(2.0) * winkler_beta(case.beam, kmax), v * math.sqrt(case.beam.mu / case.beam.EI))


# Fewest modes any default rule gives (short or static problems still get a full basis).
MIN_DEFAULT_MODES = 50
# Fraction of a free-wave period per step in the time-stepping methods' default dt (the
# FE's Newmark period error and the half-beams' held junction forces both scale with it).
STEP_PERIOD_FRACTION = 0.03


def default_modes(case: "Case", v: float, factor: float, length: float) -> int:
    """Modes up to ``factor`` times the load wavenumber on a beam (or half) of ``length``:
    mode j has a wavenumber of about j pi / length."""
    kappa = load_wavenumber(case, v)
    return int(max(MIN_DEFAULT_MODES, math.ceil(factor * kappa * length / math.pi)))


def free_wave_frequency(case: "Case", v: float) -> float:
    """omega_c (rad/s) of a free bending wave at the load wavenumber on the stiffest segment."""
    kappa = load_wavenumber(case, v)
    kmax = case.k_max
    return math.sqrt((case.beam.EI * kappa**4 + kmax) / case.beam.mu)


def default_step_bound(case: "Case", v: float) -> float:
    """STEP_PERIOD_FRACTION / omega_c: the accuracy bound every stepping method's dt obeys; with a
    vehicle, omega_c is at least its contact's frequency (:func:`cases.vehicle.contact_frequency`)."""
    omega = free_wave_frequency(case, v)
    if case.load is not None and case.load.vehicle is not None:
        from .vehicle import contact_frequency
        omega = max(omega, contact_frequency(case))
    return STEP_PERIOD_FRACTION / omega
