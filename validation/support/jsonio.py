"""JSON text of results and keys: NumPy scalars and arrays become plain numbers and lists, infinity null."""

from __future__ import annotations

import json
import math
from collections.abc import Mapping
from typing import Any

import numpy as np


def _plain(value: Any) -> Any:
    # Solver statistics come from NumPy and Exudyn and may hold NumPy scalars or arrays.
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, (tuple, set, frozenset)):
        return list(value)
    raise TypeError(f"{type(value).__name__} is not JSON serialisable: {value!r}")


def to_json(value: Any, *, canonical: bool = False) -> str:
    """JSON text of ``value``.

    ``canonical=True``: sorted keys, no whitespace, the one spelling hashed for store keys
    (floats are written as their shortest round-trip repr, so equal floats hash equally).
    Otherwise indented for people. NaN and infinity are refused in both.
    """
    if canonical:
        return json.dumps(value, default=_plain, sort_keys=True, separators=(",", ":"), allow_nan=False)
    return json.dumps(value, default=_plain, indent=2, allow_nan=False)


def finite_or_none(value: float | None) -> float | None:
    """``value`` as a float, or None where it is None, infinite or NaN: JSON has neither, and
    an error that could not be measured or estimated (a failed run) is written as null."""
    if value is None or not math.isfinite(value):
        return None
    return float(value)


def finite_values(values: Mapping[str, float]) -> dict[str, float | None]:
    """``values`` with each value through ``finite_or_none``."""
    return {key: finite_or_none(value) for key, value in values.items()}
