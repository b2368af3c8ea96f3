"""The result every method returns (the ``run`` contract).

Every method is a :class:`cases.method.Method`; its ``solve(case, run, options)`` returns a
:class:`RunResult`. Metrics, figures and reports only read these fields, never ask which
method made them.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class RunResult:
    """Deflection snapshots of the whole beam, one per load position.

    Attributes
    ----------
    method : str
        The method's registered name.
    v : float
        The load's speed, m/s.
    x : ndarray, shape (n,)
        m, relative to the first stiffness change (left end = case.from_left(0)).
    positions : ndarray, shape (m,)
        The leading axle's positions of the snapshots, m, relative to the first change.
    w : ndarray, shape (m, n)
        Deflection, m, positive downward.
    numerics : dict
        What the method actually used (modes, h, dt, ...), for the report.
    convergence : float or None
        The method's own estimate of its error, as a fraction of the peak of abs(w).
    warnings : tuple of str
        Settings that ran but cannot resolve the problem (see :mod:`cases.resolution`).
    """

    method: str
    v: float
    x: np.ndarray
    positions: np.ndarray
    w: np.ndarray
    runtime_s: float = 0.0
    numerics: dict = field(default_factory=dict)
    convergence: float | None = None
    extra: dict = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    vehicle: object = None  # a vehicle run's cases.vehicle.Trace (x from the first change), else None

    @property
    def snapshots(self) -> list[dict]:
        """One {"position", "w"} per snapshot: the leading axle's position and w along x."""
        return [{"position": float(p), "w": row} for p, row in zip(self.positions, self.w)]

    def to_json(self) -> dict:
        """The result as plain JSON data (``beamjump run --json``).

        Returns
        -------
        dict
            method, v, x, snapshots, numerics, convergence, warnings, runtime and (a vehicle) its trace.
        """
        return {
            "method": self.method,
            "v": float(self.v),
            "x": np.asarray(self.x, float).tolist(),
            "snapshots": [{"position": float(p), "v": float(self.v), "w": np.asarray(row, float).tolist()}
                          for p, row in zip(self.positions, self.w)],
            "runtime_s": float(self.runtime_s),
            "numerics": plain(self.numerics),
            "convergence": self.convergence,
            "warnings": list(self.warnings),
            **({"vehicle": self.vehicle.to_json()} if self.vehicle is not None else {}),
        }


def plain(d: dict) -> dict:
    """numpy scalars -> Python numbers, so the dict goes straight into JSON."""
    return {k: (v.item() if isinstance(v, np.generic) else v) for k, v in d.items()}


# The quantities an envelope can follow, by time derivative of w (one name per concept).
RATES = ("deflection", "velocity", "acceleration")


@dataclass(frozen=True)
class EnvelopeResult:
    """The largest downward and upward deflection at every point over a passage.

    Attributes
    ----------
    x : ndarray, shape (n,)
        m, relative to the first stiffness change.
    down, up : ndarray, shape (n,)
        m, max w and max -w over the window (both >= 0 where reached).
    when_down, when_up : ndarray, shape (n,)
        The leading axle's position (m from the first change, possibly beyond the beam) at
        which each point's maximum occurs.
    window : tuple of float
        (first, last) leading-axle positions of the passage covered.
    velocity, acceleration : dict or None
        {down, up, when_down, when_up} like the deflection's, of w's first and second time
        derivatives (m/s, m/s^2, positive downward like w), where the method gives them.
    """

    method: str
    v: float
    x: np.ndarray
    down: np.ndarray
    up: np.ndarray
    when_down: np.ndarray
    when_up: np.ndarray
    window: tuple[float, float]
    runtime_s: float = 0.0
    numerics: dict = field(default_factory=dict)
    warnings: tuple[str, ...] = ()
    velocity: dict | None = None
    acceleration: dict | None = None

    def peak(self, which: str = "down", mask=None, quantity: str = "deflection") -> dict:
        """The largest value of ``down`` or ``up`` (within ``mask``) of the deflection, or of
        the ``velocity`` or ``acceleration``: value, x, leading axle.

        Parameters
        ----------
        which : {"down", "up"}, optional
            The envelope.
        mask : array_like of bool, optional
            The points to look at (default: all).
        quantity : {"deflection", "velocity", "acceleration"}, optional
            Of which.

        Returns
        -------
        dict
            value (m, m/s or m/s^2), x (m from the first change) and lead (the leading axle's
            position then).
        """
        if quantity == "deflection":
            values, when = getattr(self, which), getattr(self, "when_" + which)
        else:
            table = getattr(self, quantity)
            if table is None:
                raise ValueError(f"{self.method}: this envelope has no {quantity}")
            values, when = table[which], table["when_" + which]
        idx = np.flatnonzero(np.ones(values.size, bool) if mask is None else mask)
        if idx.size == 0:
            return {"value": None, "x": None, "leading_axle": None}
        i = idx[np.argmax(values[idx])]
        return {"value": float(values[i]), "x": float(self.x[i]), "leading_axle": float(when[i])}

    @classmethod
    def from_json(cls, data: dict) -> "EnvelopeResult":
        """The envelope :meth:`to_json` wrote, its grid ``data["x"]`` added (which ``to_json``
        leaves to the caller); the floats come back exactly.

        Parameters
        ----------
        data : dict
            :meth:`to_json`'s, with ``x``.

        Returns
        -------
        EnvelopeResult
            Equal to the one written.

        Examples
        --------
        >>> import numpy as np
        >>> e = EnvelopeResult("fem", 10.0, np.array([0.0, 1.0]), np.array([1e-3, 2e-3]), np.zeros(2),
        ...                    np.array([0.5, 1.5]), np.zeros(2), (0.0, 2.0))
        >>> back = EnvelopeResult.from_json({"x": e.x.tolist(), **e.to_json()})
        >>> bool(np.array_equal(back.down, e.down)) and back.peak("down") == e.peak("down")
        True
        """
        def arrays(table):
            return {k: np.asarray(table[k], float) for k in ("down", "up", "when_down", "when_up")}
        return cls(method=data["method"], v=data["v"], x=np.asarray(data["x"], float), **arrays(data),
                   window=tuple(data["window"]), runtime_s=data["runtime_s"], numerics=dict(data["numerics"]),
                   warnings=tuple(data["warnings"]),
                   **{q: arrays(data[q]) if data.get(q) is not None else None for q in ("velocity", "acceleration")})

    def to_json(self) -> dict:
        """The envelope as plain JSON data, without its grid x (the caller's to write once).

        Returns
        -------
        dict
            method, v, window, down, up, when_down, when_up, their peaks, runtime, numerics,
            warnings and the rates if any.
        """
        out = {"method": self.method, "v": float(self.v), "window": [float(w) for w in self.window],
               "down": np.asarray(self.down, float).tolist(), "up": np.asarray(self.up, float).tolist(),
               "when_down": np.asarray(self.when_down, float).tolist(),
               "when_up": np.asarray(self.when_up, float).tolist(),
               "peak_down": self.peak("down"), "peak_up": self.peak("up"),
               "runtime_s": float(self.runtime_s), "numerics": plain(self.numerics),
               "warnings": list(self.warnings)}
        for quantity in ("velocity", "acceleration"):
            table = getattr(self, quantity)
            if table is not None:
                out[quantity] = {**{k: np.asarray(v, float).tolist() for k, v in table.items()},
                                 "peak_down": self.peak("down", quantity=quantity),
                                 "peak_up": self.peak("up", quantity=quantity)}
        return out
