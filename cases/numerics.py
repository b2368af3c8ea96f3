"""Per-method numerical settings: validation shared by every method.

A method declares its settings and defaults; :func:`options` rejects unknown
keys with a :class:`CaseError` naming the method, so ``[numerics.fem] dt_fator``
cannot be ignored silently.
"""
from __future__ import annotations

import math

from .model import CaseError


def options(given: dict | None, method: str, defaults: dict) -> dict:
    given = dict(given or {})
    for key in given:
        if key not in defaults:
            raise CaseError(f"numerics.{method}.{key}: unknown setting {key!r} "
                            f"(allowed: {', '.join(sorted(defaults)) or 'none'})")
    out = dict(defaults)
    out.update({k: v for k, v in given.items() if v is not None})
    return out


def positive_int(opts: dict, key: str, method: str, default=None, minimum: int = 1) -> int:
    value = opts.get(key)
    if value is None:
        value = default
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or int(value) != value or value < minimum:
        raise CaseError(f"numerics.{method}.{key}: must be an integer >= {minimum}, got {value!r}")
    return int(value)


def positive_float(opts: dict, key: str, method: str, default=None) -> float:
    value = opts.get(key)
    if value is None:
        value = default
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) \
            or value <= 0:
        raise CaseError(f"numerics.{method}.{key}: must be a positive number, got {value!r}")
    return float(value)


def choice(opts: dict, key: str, method: str, allowed: tuple[str, ...]) -> str:
    value = opts.get(key)
    if value not in allowed:
        raise CaseError(f"numerics.{method}.{key}: must be one of {', '.join(allowed)}, got {value!r}")
    return value
