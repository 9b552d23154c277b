"""Argument checks shared by the parameter dataclasses: one wording for every error."""

from __future__ import annotations

import math
import numbers

#: Largest magnitude of a physical parameter in SI units, and the smallest non-zero one:
#: beyond them products such as rho A L^4 W^2 or EI / L^3 leave double precision.
MAX_MAGNITUDE = 1e30
MIN_MAGNITUDE = 1e-30


def require_finite(owner: str, field: str, value: float) -> float:
    """Return ``value`` as float, or raise ValueError if it is not a finite real number."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ValueError(
            f"{owner}.{field} = {value!r}: must be a finite real number"
        )
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(f"{owner}.{field} = {value!r}: must be a finite real number")
    return value


def require_range(
    owner: str,
    field: str,
    value: float,
    *,
    low: float | None = None,
    low_inclusive: bool = True,
    what: str,
) -> float:
    """Check a finite value against a lower bound; ``what`` says the allowed range in words."""
    value = require_finite(owner, field, value)
    if low is not None and (value < low or (value == low and not low_inclusive)):
        raise ValueError(f"{owner}.{field} = {value!r}: must be {what}")
    return value


def require_int(owner: str, field: str, value: int, *, low: int) -> int:
    """Check an integer count with a lower bound (any integer type, NumPy's included)."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ValueError(f"{owner}.{field} = {value!r}: must be an integer >= {low}")
    if value < low:
        raise ValueError(f"{owner}.{field} = {value!r}: must be an integer >= {low}")
    return int(value)


def require_magnitude(owner: str, field: str, value: float, unit: str, *, zero: bool = False,
                      signed: bool = False) -> float:
    """A physical parameter: finite, with |value| in [MIN_MAGNITUDE, MAX_MAGNITUDE] (or 0 if
    ``zero``; negative if ``signed``), else ValueError saying what is allowed."""
    value = require_finite(owner, field, value)
    size = abs(value) if signed else value
    if (zero and value == 0.0) or MIN_MAGNITUDE <= size <= MAX_MAGNITUDE:
        return value
    low = "0 or " if zero else ""
    sign = "|value| " if signed else ""
    raise ValueError(f"{owner}.{field} = {value!r}: must be {low}{sign}in [{MIN_MAGNITUDE:g}, {MAX_MAGNITUDE:g}] {unit}")
