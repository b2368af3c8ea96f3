"""Passage envelopes of a modal series under a train: max w and max -w at every point.

The train's modal coordinates are the unit force's, delayed and summed (eq. 8 is linear
and time-invariant): q(t) = sum_j P_j q_1(t - tau_j), tau_j = offset_j / v. On the
sampling grid t_k = t_first + k dt the delayed times are (k + n_j) dt + phi_j with a
phase phi_j in [0, dt); axles sharing a phase share one evaluation of q_1 on the grid
m dt + phi (closed form, :func:`analytic.modal.coordinates`), and each axle is a slice
of it. A train whose offsets are multiples of the travel step has one phase, so its cost
is one unit solve plus the slices, not axles x a single run.

The quasi-static correction (:func:`analytic.modal.field`) is superposed the same way:
each axle on the beam adds P_j (G(x, s_j) - sum_N phi(x) phi(s_j) / omega^2), with G and
the shapes evaluated once per phase on the positions the axles pass through.

The envelope samples the load's travel every ``step`` m (:func:`travel_step`) and refines
each point's extreme by the quartic through the best sample and two neighbours each side.

>>> import numpy as np
>>> t = 0.3 + 2 * np.pi / 16 * np.arange(-4, 5)   # 16 samples a period, the peak between two
>>> top, row = refined_extremes(np.cos(t)[:, None], np.ones(t.size, bool))
>>> round(float(top[0]), 4), abs(round(float(0.3 + 2 * np.pi / 16 * (row[0] - 4)), 3))
(1.0, 0.0)
"""
from __future__ import annotations

import bisect
import math
from collections import Counter
from dataclasses import dataclass

import numpy as np
from scipy.linalg.blas import daxpy

from cases import Case, budget, free_wave_frequency, load_wavenumber
from cases.method import delayed_weights, unit_case
from cases.result import RATES

from . import modal, statics

# Load travel between samples: at most ENVELOPE_STEP m, at least SAMPLES_PER_WAVELENGTH samples
# per shortest excited wavelength 2 pi / kappa, and SAMPLES_PER_PERIOD per period 2 pi / omega_c
# of the free waves (they, not the load's own shape, set the rate: the waves each axle's entry
# and the transition radiate). Measured with quartic refinement against 96 a period, HSLM-A1
# over case study 2 at 300 km/h: 12 a period leave 2.2e-3 of the peak, 24 leave 2.4e-4, 48
# leave 3.5e-5 (one force: 12 leave 2.1e-4 at 300 and 4.1e-4 at 500 km/h).
ENVELOPE_STEP = 0.1
SAMPLES_PER_WAVELENGTH = 32
SAMPLES_PER_PERIOD = 24
# Phases closer than this fraction of a step are one phase (offsets typed to the mm).
PHASE_TOLERANCE = 1e-9
# Samples per block of the envelope (a block of w is TIME_BLOCK x points).
TIME_BLOCK = 512


# Offsets are put on a grid of OFFSET_RESOLUTION m to find their common step.
OFFSET_RESOLUTION = 1e-6


def travel_step(case: Case, v: float, per_period: int | None = None, frequency: float | None = None) -> float:
    """Load travel between envelope samples, m: the resolution bounds, made commensurate with
    the train's offsets (:func:`commensurate_step`) so that few phases arise. ``frequency``
    (rad/s) is the one sampled ``per_period`` times a period: by default the free wave's; a
    series cut at a frequency (a bridge's modes up to a cutoff) samples the highest it keeps,
    which on a span without foundation lies far above the free wave at the load's speed."""
    omega = free_wave_frequency(case, v) if frequency is None else frequency
    bound = min(ENVELOPE_STEP, 2.0 * math.pi / load_wavenumber(case, v) / SAMPLES_PER_WAVELENGTH,
                v * 2.0 * math.pi / omega / (per_period or SAMPLES_PER_PERIOD))
    return commensurate_step([a.offset for a in case.load.axle_set], bound)


def commensurate_step(offsets, bound: float) -> float:
    """The largest step <= bound that is m g or g / m, g the offsets' common divisor.

    With step = m g the offsets fall on at most m phases of the sampling grid; with
    step = g / m on one. HSLM-A offsets share g = 0.025 m: a bound of 0.08 m gives 0.075 m
    and three phases.

    >>> commensurate_step([0.0, 3.0, 14.0, 20.525], 0.08)
    0.075
    """
    ticks = [round(o / OFFSET_RESOLUTION) for o in offsets if o > 0]
    if not ticks:
        return bound
    g = math.gcd(*ticks) * OFFSET_RESOLUTION
    if g <= bound:
        return math.floor(bound / g + 1e-9) * g
    return g / math.ceil(g / bound - 1e-9)


@dataclass(frozen=True)
class Phase:
    """Axles whose delayed times fall on the grid m dt + phi: their indices and m offsets n_j."""

    phi: float
    axles: tuple[int, ...]
    shifts: tuple[int, ...]


def phases(offsets, v: float, t_first: float, dt: float) -> list[Phase]:
    groups: dict = {}
    for j, off in enumerate(offsets):
        u = (t_first * v - off) / (dt * v)  # in travel: offsets and step share their divisor
        n = math.floor(u + PHASE_TOLERANCE)
        phi = max(0.0, (u - n) * dt)
        key = round(phi / dt / PHASE_TOLERANCE)
        groups.setdefault(key, []).append((j, n, phi))
    return [Phase(items[0][2], tuple(i for i, _, _ in items), tuple(n for _, n, _ in items))
            for items in groups.values()]


@dataclass(frozen=True)
class TrainSeries:
    """The train's modal coordinates on the grid, time-major (K, N), and, per phase, what the
    static correction needs: the positions' rows of G (M, X), their first grid index, and the
    shifts. Time-major because an axle is a block of whole rows: one in-place BLAS axpy.

    With rates, ``q`` and each phase's rows of G hold one entry per time derivative (0: w, 1:
    its velocity, 2: its acceleration): the modal coordinates' derivatives, and the quasi-static
    remainder's, which moves with the force: d/dt R(x, s(t)) = (ds/dt) dR/ds, and
    d^2/dt^2 R = v^2 d^2R/ds^2 (s moves at constant speed; R = G - sum phi phi / omega^2 is
    twice differentiable in s, G having its first jump in the third derivative).
    """

    q: list  # per derivative: (K, N)
    static: list  # per phase: (G rows per derivative [(M, X)], the grid index m of row 0, the axles' P, shifts)


def train_series(modes: modal.ModeSet, case: Case, v: float, x, t_first: float, dt: float, samples: int,
                 static: bool = True, cache: dict | None = None, rates: int = 0) -> TrainSeries:
    """The train's coordinates at t_first + k dt, k < samples, and (``static``) the rows of G
    its axles pass through: one unit solve a phase, each axle a slice of it. ``cache`` keeps
    the unit solves between trains at the same v and dt (a sweep's trains share phases);
    ``rates`` time derivatives (0, 1 or 2) come with them (:class:`TrainSeries`)."""
    unit = unit_case(case)
    axles = case.load.axle_set
    P = np.array([a.P for a in axles])
    q = [np.zeros((samples, modes.count)) for _ in range(rates + 1)]
    t_exit = unit.load_exit_time * unit.load.v / v
    travel = unit.load.direction * v  # ds/dt of every axle
    corrections = []
    for ph in phases([a.offset for a in axles], v, t_first, dt):
        shifts = np.array(ph.shifts)
        m_lo, m_hi = max(0, int(shifts.min())), int(shifts.max()) + samples - 1
        if m_hi < m_lo:
            continue  # none of these axles has entered within the window
        own = ph.phi + dt * np.arange(m_lo, m_hi + 1)
        Q = _cached_unit(cache, modes, unit, v, dt, ph.phi, m_lo, m_hi, rates)
        for d in range(rates + 1):
            add_comb(q[d], Q[d], [n - m_lo for n in ph.shifts], P[list(ph.axles)])
        if not static:
            continue
        on = np.flatnonzero(own <= t_exit * (1 + 1e-12))  # own >= 0 already
        if on.size == 0:
            continue
        positions = unit.load_start + travel * own[on]
        # G itself as the deflection always had it; its derivatives along the load in one pass
        G = [statics.green(case, positions, x)]
        if rates:  # (the rates' own static solve, for unit forces standing at the points x)
            G += [travel**d * g for d, g in zip(range(1, rates + 1),
                                                statics.green_along_load(case, positions, x, range(1, rates + 1)))]
        G = [np.ascontiguousarray(g) for g in G]
        for d in range(rates + 1):
            share = np.ascontiguousarray((travel**d * modes.shapes(positions, d) / modes.omega2[:, None]).T)
            add_comb(q[d], share, [n - m_lo - int(on[0]) for n in ph.shifts], -P[list(ph.axles)])
        corrections.append((G, m_lo + int(on[0]), P[list(ph.axles)], shifts))
    return TrainSeries(q, corrections)


def unit_coordinates(modes: modal.ModeSet, unit: Case, v: float, dt: float, phi: float, m_lo: int,
                     m_hi: int, rates: int = 0) -> list:
    """q_1 at the own times m dt + phi, m_lo <= m <= m_hi, time-major: [(M, N)], and its first
    ``rates`` time derivatives after it.

    By the exact moving-force pass (:func:`analytic.modal.coordinates_on_grid`, equal to the
    closed form within 1e-12): on its grid t_k = k dt the force enters at dt - phi, so t_k is
    own time (k - 1) dt + phi. A steady entry's initial state belongs to own time 0, so it
    takes the closed form. The acceleration is the modal equation's:
    q'' = phi_j(s(t)) - 2 a q' - omega^2 q while the unit force is on the beam.
    """
    own = phi + dt * np.arange(m_lo, m_hi + 1)
    velocity = rates >= 1  # q' costs as much as q: only when asked
    if unit.load.entry == "steady":
        got = modal.coordinates(modes, unit, v, own, velocity=velocity)
    elif phi == 0.0:
        got = modal.coordinates_on_grid(modes, unit, v, dt, m_hi, velocity=velocity, first=m_lo)
    else:
        got = modal.coordinates_on_grid(modes, unit, v, dt, m_hi + 1, t_start=dt - phi, velocity=velocity,
                                        first=m_lo + 1)
    q, dq = got if velocity else (got, None)
    out = [q, dq][:rates + 1]
    if rates >= 2:
        force = np.zeros_like(q)
        position, on = modal.load_position(unit, v, own)
        if on.any():
            force[:, on] = modes.shapes(position[on])
        out.append(force - 2.0 * modes.a[:, None] * dq - modes.omega2[:, None] * q)
    return [np.ascontiguousarray(part.T) for part in out]


def _cached_unit(cache, modes, unit, v, dt, phi, m_lo, m_hi, rates=0):
    """unit_coordinates, kept in ``cache`` by (v, dt, phase, rates) and sliced for shorter needs."""
    if cache is None or unit.load.entry == "steady":
        return unit_coordinates(modes, unit, v, dt, phi, m_lo, m_hi, rates)
    key = (v, dt, round(phi / dt / PHASE_TOLERANCE), rates)
    have = cache.get(key)
    if have is None or have[0].shape[0] <= m_hi:
        have = cache[key] = unit_coordinates(modes, unit, v, dt, phi, 0, m_hi, rates)
    return [part[m_lo:m_hi + 1] for part in have]


# Axles of equal load whose shifts step by one stride, at least COMB_RUN of them, are added as one
# running sum along the stride (three row passes, not one per axle): HSLM-A's N + 1 bogies a
# coach length apart are two such runs of 19 to 25 axles. Below this a run gains nothing.
COMB_RUN = 6
# Strides tried from each axle: to its next few neighbours of equal load, enough for runs that
# interleave (HSLM-A's bogies make two, 2 to 3.5 m apart).
COMB_NEIGHBOURS = 3


def comb_runs(shifts, weights) -> tuple[list, list]:
    """The axles (``shifts`` in rows, ``weights`` their loads) as runs (first shift, stride,
    count, weight) of at least COMB_RUN equal loads at equal strides, and the rest as (shift,
    weight): greedily, from the first shift on, each axle's longest run to one of its next
    COMB_NEIGHBOURS of equal load.

    >>> comb_runs([0, 3, 10, 20, 30, 40, 50, 60, 61], [1.0] * 9)
    ([(0, 10, 7, 1.0)], [(3, 1.0), (61, 1.0)])
    """
    left = Counter(zip((int(n) for n in shifts), (float(w) for w in weights)))
    by_weight: dict = {}
    for n, w in sorted(left):
        by_weight.setdefault(w, []).append(n)
    runs, rest = [], []
    for n0, w in sorted(left):
        same = by_weight[w]
        while left[(n0, w)] > 0:
            after = bisect.bisect_right(same, n0)  # the next few of equal load not yet taken
            later = [n for n in same[after:after + 4 * COMB_NEIGHBOURS] if left[(n, w)] > 0][:COMB_NEIGHBOURS]
            best, stride = 1, 0
            for n in later:
                count = 1
                while left[(n0 + count * (n - n0), w)] > 0:
                    count += 1
                if count > best:
                    best, stride = count, n - n0
            if best < COMB_RUN:
                rest.append((n0, w))
                left[(n0, w)] -= 1
                continue
            runs.append((n0, stride, best, w))
            for i in range(best):
                left[(n0 + i * stride, w)] -= 1
    return runs, rest


def add_comb(out: np.ndarray, values: np.ndarray, shifts, weights) -> None:
    """out[k] += sum_j weights_j values[k + shifts_j] wherever both rows exist: the runs of
    :func:`comb_runs` by :func:`_add_run`, the other axles one by one."""
    runs, rest = comb_runs(shifts, weights)
    for n0, stride, count, w in runs:
        _add_run(out, values, n0, stride, count, w)
    for n, w in rest:
        _add_shifted(out, values, n, w)


def _add_run(out: np.ndarray, values: np.ndarray, n0: int, stride: int, count: int, weight: float) -> None:
    """out[k] += weight sum_(i < count) values[k + n0 + i stride] (rows outside values are zero).

    The sum T(k) obeys T(k + L) = T(k) + V(k + n0 + count L) - V(k + n0), L the stride: the
    first L rows take the count shifted rows, and every later block of L rows the block before
    it, one row entering and one leaving. Its rounding grows with the blocks, some K / L eps
    of the run's largest row (measured: the HSLM sweep's maxima moved by at most 9.4e-15 of
    themselves against the axle-by-axle sum)."""
    K, L = out.shape[0], stride
    if K <= 2 * L:  # too short for the recurrence to gain
        for i in range(count):
            _add_shifted(out, values, n0 + i * L, weight)
        return
    total = np.zeros((L,) + out.shape[1:])
    for i in range(count):
        _add_shifted(total, values, n0 + i * L)
    _axpy(weight, total, out[:L])
    for k in range(L, K, L):
        rows = min(L, K - k)
        block = total[:rows]
        _add_shifted(block, values, k - L + n0 + count * L)  # the row entering
        _add_shifted(block, values, k - L + n0, -1.0)  # and the one leaving
        _axpy(weight, block, out[k:k + rows])


def _add_shifted(out: np.ndarray, values: np.ndarray, shift: int, scale: float = 1.0) -> None:
    """out[k] += scale values[k + shift] wherever both rows exist (C-contiguous 2-D arrays)."""
    k_lo = max(0, -shift)
    k_hi = min(out.shape[0], values.shape[0] - shift)
    if k_hi > k_lo:
        _axpy(scale, values[k_lo + shift:k_hi + shift], out[k_lo:k_hi])


def _axpy(a: float, x: np.ndarray, y: np.ndarray) -> None:
    """y += a x in place for row blocks of C-contiguous arrays (BLAS daxpy: no temporary,
    8 x faster than the sliced numpy expression on a 50-axle train)."""
    y_flat = y.reshape(-1)  # a view: whole rows of a C-contiguous array are contiguous
    if not np.shares_memory(y_flat, y):
        raise ValueError("_axpy: y must be a block of whole rows of a C-contiguous array")
    daxpy(np.ascontiguousarray(x).reshape(-1), y_flat, a=a)


def static_block(series: TrainSeries, k0: int, k1: int, points: int, rate: int = 0) -> np.ndarray:
    """sum_j P_j G(x, s_j(t_k)) (or its ``rate``-th time derivative) for k0 <= k < k1: (k1 - k0, X),
    each phase's axles as a comb (:func:`add_comb`): row k takes G row k0 + k + n_j - m_first."""
    out = np.zeros((k1 - k0, points))
    for rows, m_first, P, shifts in series.static:
        add_comb(out, rows[rate], [k0 + n - m_first for n in shifts], P)
    return out


# The static correction's rows are made STATIC_STRETCH_STRIDES times the longest run's stride at a
# time (:class:`StaticRows`), never fewer than TIME_BLOCK: a run's running sum (_add_run) gains
# only over more than twice its stride, and HSLM-A's coach (18 to 27 m: 720 rows and more at the
# 0.025 m of travel a sample of HSLM-A1 on case study 2) is longer than a TIME_BLOCK. A stretch
# holds at most STATIC_STRETCH_ENTRIES numbers (64 MB: 2001 points take 4000 rows).
STATIC_STRETCH_STRIDES = 4
STATIC_STRETCH_ENTRIES = 8_000_000


class StaticRows:
    """:func:`static_block`'s rows of one ``rate`` for the envelope's time blocks, made a stretch
    at a time up to ``samples`` (the blocks ask for overlapping, rising ranges), so that every
    run of axles is summed along its stride over a stretch longer than a block."""

    def __init__(self, series: TrainSeries, points: int, samples: int, rate: int = 0):
        self.series, self.points, self.samples, self.rate = series, points, samples, rate
        strides = [stride for _, _, P, shifts in series.static for _, stride, _, _ in comb_runs(shifts, P)[0]]
        longest = STATIC_STRETCH_STRIDES * max(strides, default=0)
        self.stretch = min(max(TIME_BLOCK, longest), self.largest_stretch(points))
        self.first, self.rows = 0, np.zeros((0, points))

    @staticmethod
    def largest_stretch(points: int) -> int:
        """The most rows a stretch of ``points`` holds (for the memory budget)."""
        return max(TIME_BLOCK, STATIC_STRETCH_ENTRIES // max(1, points))

    def block(self, k0: int, k1: int) -> np.ndarray:
        """The rows k0 <= k < k1: (k1 - k0, X), a view of the stretch holding them."""
        if k0 < self.first or k1 > self.first + self.rows.shape[0]:
            self.first = k0
            self.rows = static_block(self.series, k0, max(k1, min(self.samples, k0 + self.stretch)), self.points,
                                     self.rate)
        return self.rows[k0 - self.first:k1 - self.first]


# The quartic through five samples around each point's best sample is evaluated on this many
# sub-samples of [-1, 1] (the peak lies within half a sample of the best, so inside) and its
# best sub-sample refined by a parabola: the envelope's
# sampling error falls from the parabola's 8e-3 of a radiated wave's amplitude at 8 samples
# a period to 1e-3 (1.7e-5 at 16), measured on cosines of every phase.
SUBSAMPLES = 81
_S = np.linspace(-1.0, 1.0, SUBSAMPLES)
_QUARTIC = np.array([[np.prod([(s - m) / (n - m) for m in range(-2, 3) if m != n]) for n in range(-2, 3)]
                     for s in _S])  # (SUBSAMPLES, 5) Lagrange basis on the rows k - 2 .. k + 2


def train_field(modes: modal.ModeSet, case: Case, v: float, x, times, static: bool = True) -> np.ndarray:
    """w (len(times), len(x)) of the case's train at uniformly spaced times (from the leading
    axle's entry), by the same delayed series as the envelope."""
    times = np.asarray(times, float)
    dt = times[1] - times[0] if times.size > 1 else 1.0
    series = train_series(modes, case, v, x, float(times[0]), dt, times.size, static)
    w = series.q[0] @ modes.shapes(x)
    return w + static_block(series, 0, times.size, x.size) if static else w


# Distinct own times from which a uniformly spaced set (equally spaced axles) is propagated on
# its grid by the exact pass (:func:`unit_coordinates`) instead of evaluated time by time in
# closed form: both equal eq. (8) within 1e-12, the pass at a fraction of the cost
GRID_TIMES = 256
# Own times a block of :func:`train_snapshots` holds: 64 MB of unit coordinates (times x modes)
UNIT_BLOCK_BYTES = 64e6


def train_snapshots(modes: modal.ModeSet, case: Case, v: float, x, times, static: bool = True,
                    estimate: bool = False, phi=None):
    """w (len(times), len(x)) of the case's train at its snapshot times (the leading axle's
    entry at 0), as :func:`analytic.modal.field` gives one force's; with ``estimate`` also its
    truncation estimate: (w, estimate, error).

    The superposition is done inside the series: the train's coordinates are
    sum_j P_j q_1(t - tau_j), the weights (:func:`cases.method.delayed_weights`) times the unit
    force's coordinates at the distinct own times, and its quasi-static correction
    sum_j P_j R(x, s_j(t)) is the static deflection under all the axles on the beam at once
    (:func:`analytic.statics.loaded`) less the kept modes' share. Nothing of own times x
    points is made: a snapshot of U distinct own times costs O(U N) and O(U + X), where the
    superposition of unit snapshots costs O(U X) (100 000 axles at 4001 points).

    Parameters
    ----------
    modes : analytic.modal.ModeSet
        The kept modes.
    case : cases.Case
        The beam and its train.
    v : float
        m/s.
    x : array_like
        Points, m from the left end.
    times : array_like
        s from the leading axle's entry.
    static, estimate : bool
        As :func:`analytic.modal.field`.
    phi : ndarray, optional
        As :func:`analytic.modal.field`.

    Returns
    -------
    w or (w, estimate, error)
        As :func:`analytic.modal.field` returns them, of the whole train.
    """
    x = np.asarray(x, float)
    unit = unit_case(case)
    unique, weights = delayed_weights(case, times, v)
    N = modes.count
    levels = [N, max(1, N // 2), max(1, N // 4)] if estimate else [N]
    q = np.zeros((len(times), N))
    block = max(1, int(UNIT_BLOCK_BYTES // (8 * N)))
    grid = _uniform_grid(unique)
    for lo in range(0, unique.size, block):
        hi = min(unique.size, lo + block)
        if grid is None:
            Q = modal.coordinates(modes, unit, v, unique[lo:hi]).T
        else:
            dt, phi, m0 = grid
            Q = unit_coordinates(modes, unit, v, dt, phi, m0 + lo, m0 + hi - 1)[0]
        q += weights[:, lo:hi] @ Q
    phi_x = modes.shapes(x) if phi is None else phi
    w = [q[:, :n] @ phi_x[:n] for n in levels]
    if static:
        on = np.flatnonzero(unique <= unit.load_exit_time * unit.load.v / v * (1 + 1e-12))
        if on.size:
            positions = unit.load_start + unit.load.direction * v * unique[on]
            loads = weights[:, on]
            G = statics.loaded(case, positions, loads, x)
            share = np.zeros((len(times), N))  # sum_j P_j phi(s_j) / omega^2 per snapshot
            for lo in range(0, on.size, block):
                share += loads[:, lo:lo + block] @ (modes.shapes(positions[lo:lo + block]) / modes.omega2[:, None]).T
            for wn, n in zip(w, levels):
                wn += G - share[:, :n] @ phi_x[:n]
    if not estimate:
        return w[0]
    return (w[0], *modal.truncation_estimate(*w))


def _uniform_grid(times) -> tuple[float, float, int] | None:
    """(dt, phi, m0) with times[i] = (m0 + i) dt + phi, if there are GRID_TIMES or more of them
    evenly spaced (to 1e-9 of the spacing), else None."""
    if times.size < GRID_TIMES:
        return None
    dt = (times[-1] - times[0]) / (times.size - 1)
    if dt <= 0 or np.abs(np.diff(times) - dt).max() > 1e-9 * dt:
        return None
    m0 = int(math.floor(times[0] / dt + PHASE_TOLERANCE))
    return dt, max(0.0, times[0] - m0 * dt), m0


def refined_extremes(w: np.ndarray, own: np.ndarray, window=(-np.inf, np.inf), sign: float = 1.0):
    """Per column of ``sign`` w (samples, X): the largest value over the rows marked ``own`` and
    its (fractional) row, refined by the quartic through the best row and two neighbours on each
    side (the best row itself where they do not exist). Rows are one step apart; ``window``
    bounds the fractional rows the refinement may pick (in rows). ``sign`` -1 finds the extremes
    of -w without making it (the first of equal values, as of -w)."""
    rows = np.flatnonzero(own)
    lo, hi = rows[0], rows[-1] + 1
    owned = w[lo:hi] if rows.size == hi - lo else w[rows]  # a view where the rows run on
    best = np.argmax(owned, axis=0) if sign > 0 else np.argmin(owned, axis=0)
    k = rows[best]
    cols = np.arange(w.shape[1])
    value = sign * w[k, cols].astype(float)
    where = k.astype(float)
    inner = (k >= 2) & (k <= w.shape[0] - 3)
    if inner.any():
        c, kk = cols[inner], k[inner]
        samples = sign * np.stack([w[kk + n, c] for n in range(-2, 3)])  # (5, C)
        sub = _QUARTIC @ samples  # (SUBSAMPLES, C)
        at = kk[None, :] + _S[:, None]
        sub = np.where((at >= window[0]) & (at <= window[1]), sub, -np.inf)
        j = np.clip(np.argmax(sub, axis=0), 1, SUBSAMPLES - 2)
        a, b, d = (sub[j + n, np.arange(c.size)] for n in (-1, 0, 1))
        den = a - 2 * b + d
        ok = np.isfinite(a) & np.isfinite(d) & (b >= a) & (b >= d) & (den < 0)
        safe = np.where(ok, den, -1.0)
        vertex = np.where(ok, b - 0.125 * (a - d) ** 2 / safe, b)
        shift = _S[j] + np.where(ok, (_S[1] - _S[0]) * 0.5 * (a - d) / safe, 0.0)
        better = vertex > value[inner]
        value[inner] = np.where(better, vertex, value[inner])
        where[inner] += np.where(better, shift, 0.0)
    return value, where


def sampling(case: Case, v: float, t_first: float, t_last: float, per_period: int | None = None,
             frequency: float | None = None):
    """(travel step, samples) of an envelope over t_first .. t_last (``frequency`` as for
    :func:`travel_step`). The time step stays step / v (commensurate with the offsets); two
    samples past t_last serve the quartic of the last ones, and the refinement stops at t_last."""
    step = travel_step(case, v, per_period, frequency)
    return step, int(math.ceil((t_last - t_first) / (step / v) - 1e-9)) + 3


def size(samples: int, modes: int, step: float, per_period: int | None = None) -> None:
    """Refuse an envelope whose modal coordinates (samples x modes) exceed the memory budget."""
    budget.require_array((samples, modes), "envelope",
                         f"{samples} samples ({samples * step:.6g} m of travel every {step:.3g} m: the window "
                         f"and {per_period or SAMPLES_PER_PERIOD} samples a period) of {modes} modal coordinates")


def envelope(modes: modal.ModeSet, case: Case, v: float, x, t_first: float, t_last: float,
             static: bool = True, per_period: int | None = None, phi=None, cache: dict | None = None,
             rates: int = 0, frequency: float | None = None):
    """(down, up, t_down, t_up, step) of w over t_first .. t_last at the points x; with
    ``rates`` (1 or 2) a sixth item: {"velocity": (down, up, t_down, t_up)[, "acceleration":
    ...]} of w's time derivatives, positive downward like w.

    ``per_period`` samples a free-wave period (default SAMPLES_PER_PERIOD; of ``frequency``
    instead, if given: :func:`travel_step`); ``phi`` are the shapes at x, if the caller has them;
    ``cache`` as for :func:`train_series`."""
    step, samples = sampling(case, v, t_first, t_last, per_period, frequency)
    size(samples * (rates + 1), modes.count, step, per_period)
    if static:  # the rows of G (and of its rates) at every travel step along the beam, and a stretch of them
        positions, stretch = int(case.length / step) + 2, StaticRows.largest_stretch(np.size(x))
        budget.require_array((positions + stretch, np.size(x), rates + 1), "points",
                             f"the static correction's rows at {positions} load positions (every {step:.3g} m) "
                             f"and a stretch of {stretch} samples for {np.size(x)} points")
    dt = step / v
    series = train_series(modes, case, v, x, t_first, dt, samples, static, cache, rates)
    phi = modes.shapes(x) if phi is None else phi
    found = [[np.full(x.size, -np.inf), np.full(x.size, -np.inf), np.zeros(x.size), np.zeros(x.size)]
             for _ in range(rates + 1)]
    # the samples the envelope takes are those up to t_last, a prefix of the grid; the blocks
    # cover just them (a block made only of the quartic's extra samples past t_last has no
    # sample of its own, and has no extreme to give)
    owned = int(np.count_nonzero(t_first + dt * np.arange(samples) <= t_last * (1 + 1e-12)))
    statics = [StaticRows(series, x.size, samples, rate) for rate in range(rates + 1)] if static else []
    for k0 in range(0, owned, TIME_BLOCK):
        k1 = min(owned, k0 + TIME_BLOCK)
        a, b = max(0, k0 - 2), min(samples, k1 + 2)  # two neighbours each side for the quartic
        own = np.zeros(b - a, bool)
        own[k0 - a:k1 - a] = True
        window = (-a, (t_last - t_first) / dt - a)  # in rows of this block
        for rate, (down, up, t_down, t_up) in enumerate(found):
            w = series.q[rate][a:b] @ phi
            if static:
                w += statics[rate].block(a, b)
            for sign, best, when in ((1.0, down, t_down), (-1.0, up, t_up)):
                value, row = refined_extremes(w, own, window, sign)
                better = value > best
                best[better] = value[better]
                when[better] = t_first + (a + row[better]) * dt
    (down, up, t_down, t_up), rest = found[0], found[1:]
    if not rates:
        return down, up, t_down, t_up, step
    return down, up, t_down, t_up, step, {RATES[i + 1]: tuple(extremes) for i, extremes in enumerate(rest)}


# The static envelope's leading axle advances at most this fraction of the shortest segment a
# step: the grid's best sample lies within (h / 2) of the peak, whose curvature scale is the
# segment (a span's influence line), so the sampled peak is short by about (pi h / L)^2 / 8,
# 3e-7 here (and the span's kink-free influence line needs no refinement to reach it).
STATIC_STEPS_PER_SEGMENT = 2000


def static_envelope(case: Case, x, step: float | None = None):
    """(down, up): the largest static deflection w and -w at x (from the left end) under the
    case's load standing anywhere along its passage, every axle at its offset with its P.

    The leading axle travels u_k = k h, h = ``step`` (default the shortest segment over
    STATIC_STEPS_PER_SEGMENT, made commensurate with the offsets). Axle j stands at travel
    u_k - d_j = (k + n_j) h + phi_j, so the axles of one phase phi (:func:`phases`) share one
    block of the exact Green's function (:func:`analytic.statics.green`) on the grid
    phi + m h along the beam, and each adds a shifted slice of it:
    w(x, u_k) = sum_j P_j G_phi_j(x, k + n_j).

    Parameters
    ----------
    case : cases.Case
        The beam and its load (a force or a train of forces).
    x : array_like
        Points, m from the left end.
    step : float, optional
        m of the leading axle's travel between two positions.

    Returns
    -------
    down, up : ndarray
        m, at each x.

    Examples
    --------
    >>> from cases import load
    >>> case = load("homogeneous_pinned")
    >>> down, up = static_envelope(case, np.array([0.5 * case.length]))
    >>> beta = (case.foundation[0].k / (4 * case.beam.EI)) ** 0.25
    >>> round(float(down[0] / (case.load.P * beta / (2 * case.foundation[0].k))), 5)   # Hetenyi's
    1.0
    """
    x = np.atleast_1d(np.asarray(x, float))
    axles = case.load.axle_set
    offsets = [a.offset for a in axles]
    if step is None:
        step = commensurate_step(offsets, min(s.length for s in case.foundation) / STATIC_STEPS_PER_SEGMENT)
    path = case.load_exit_time * case.load.v  # m of travel from the entry to the exit
    on_beam = int(math.floor(path / step + PHASE_TOLERANCE)) + 1  # grid positions per phase
    found = phases(offsets, 1.0, 0.0, step)  # at unit speed, time is travel
    span = max(-min(ph.shifts) for ph in found) + on_beam  # leading-axle samples to the last exit
    budget.require_array((span, x.size), "points", f"the static envelope's {span} leading-axle positions "
                         f"(every {step:.3g} m) at {x.size} points")
    w = np.zeros((span, x.size))
    for ph in found:
        travel = ph.phi + step * np.arange(on_beam)
        travel = travel[travel <= path * (1 + 1e-12)]
        G = np.ascontiguousarray(statics.green(case, case.load_start + case.load.direction * travel, x))
        add_comb(w, G, ph.shifts, [axles[j].P for j in ph.axles])  # w[k] += sum_j P_j G[k + n_j]
    return w.max(axis=0), (-w).max(axis=0)
