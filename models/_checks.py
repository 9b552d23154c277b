"""Argument checks shared by the parameter dataclasses: one wording for every error."""

from __future__ import annotations

import math


def require_finite(owner: str, field: str, value: float) -> float:
    """Return ``value`` as float, or raise ValueError if it is not a finite real number."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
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
    """Check an integer count with a lower bound."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise ValueError(f"{owner}.{field} = {value!r}: must be an integer >= {low}")
    if value < low:
        raise ValueError(f"{owner}.{field} = {value!r}: must be an integer >= {low}")
    return value
