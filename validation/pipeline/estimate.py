"""The three-level estimate of one knob: observed order, asymptotic range, safety factors, floor.

The rules of ``validation.pipeline.verification`` (its module docstring and docs/design.md
section 7) for one knob's three solutions f1 (finest), f2, f3: monotone convergence within the
order band, an order below it, oscillatory convergence, the solver's floor, or no estimate.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from models import SimulationResult

#: Roache's safety factor for three-level studies with an observed order near the formal one,
#: and the factor for knobs without a formal order (their order is only observed).
SAFETY_FACTOR = 1.25
SAFETY_FACTOR_NO_ORDER = 3.0
#: Range of the observed order, in units of the formal one, taken as the asymptotic range.
ORDER_BAND = (0.75, 1.5)
#: Smallest observed order accepted for a knob without a formal order (it must converge).
MIN_ORDER_NO_FORMAL = 0.5
#: Differences below this fraction of the peak are round-off: the knob is converged there.
ROUNDOFF = 1e-10
#: Changes below this fraction of the bound that do not converge are the solver's floor, not
#: the knob's (``floor_error``; docs/design.md §7): the knob is converged there.
FLOOR_FRACTION = 1e-2

@dataclass(frozen=True)
class Knob:
    """A discretisation knob: the ``Configuration`` field, the ratio between levels and the
    formal order of convergence (None: none is known). For a knob without one:
    ``highest_order``, an order the method cannot exceed (an observed order above
    ``ORDER_BAND``[1] times it is no asymptotic range), and ``estimate_order``, the most
    order its estimate uses."""

    name: str
    ratio: float
    order: float | None
    highest_order: float | None = None
    estimate_order: float | None = None


def _series(result: SimulationResult, output: str, count: int) -> np.ndarray:
    return np.asarray(getattr(result, output)[:count], dtype=float)


def study(
    knob: Knob, results: Sequence[SimulationResult], position: int, peak: float, output: str, floor: float = 0.0
) -> tuple[float, float | None, str]:
    """(error, observed order, reason) of the level at ``position`` from three ``results``
    (finest first) of ``knob`` for ``output`` (see the module docstring); ``peak`` is the
    run's max |output|, ``floor`` as ``grid_convergence``'s. The error is inf, with the
    reason, where there is no estimate."""
    if any(r.status == "failed" for r in results):
        return math.inf, None, "a level failed"
    count = min(r.time.size for r in results)
    if count < 2:
        return math.inf, None, "a level has no samples"
    f1, f2, f3 = (_series(r, output, count) for r in results)
    if peak == 0.0:
        return (0.0, None, "") if not (np.any(f1) or np.any(f2) or np.any(f3)) else (math.inf, None, "zero peak")
    return grid_convergence(knob, f2 - f1, f3 - f2, peak, position, floor=floor)


def grid_convergence(knob: Knob, d21: np.ndarray, d32: np.ndarray, peak: float, position: int = 0,
                     roundoff: float = ROUNDOFF, floor: float = 0.0) -> tuple[float, float | None, str]:
    """(error, observed order, reason) of the level at ``position`` (0: the finest) of a
    three-level study of ``knob`` from the changes d21 = f2 - f1 and d32 = f3 - f2 (arrays,
    finest first) relative to ``peak`` > 0 (the module docstring's rules; changes below
    ``roundoff`` of the peak are noise, changes below ``floor`` of it that do not converge
    are the solver's floor: ``floor_error``); the error is inf, with the reason, where
    there is no estimate."""
    d21, d32 = np.atleast_1d(np.asarray(d21, dtype=float)), np.atleast_1d(np.asarray(d32, dtype=float))
    e21, e32 = float(np.abs(d21).max()) / peak, float(np.abs(d32).max()) / peak
    r = knob.ratio
    if e32 <= roundoff:
        return e21 + e32, None, ""  # converged to round-off at the coarsest level already
    # a coarser level's error: the finest's plus the change from it (the triangle inequality,
    # whichever order the changes follow)
    offset = float(np.abs((d21, d21 + d32)[position - 1]).max()) / peak if position else 0.0
    if e21 <= roundoff:  # the finer pair agrees to round-off: converged there
        return e21 + offset, None, ""
    error, order, reason = _asymptotic(knob, d21, d32, e21, e32, peak, roundoff)
    if reason and max(e21, e32) <= floor:
        return floor_error(r, e21, e32) + offset, order, ""
    return error + offset, order, reason


def floor_error(ratio: float, e21: float, e32: float) -> float:
    """Error bound of the finest level of a study whose changes e21, e32 (relative) lie below
    the floor and do not converge: F (e21 + e32), F = max(``SAFETY_FACTOR_NO_ORDER``,
    1 / (r^p_min - 1)), p_min = ``MIN_ORDER_NO_FORMAL``: a discretisation error C h^p of an
    order p >= p_min changes by C h^p (r^p - 1) >= C h^p (r^p_min - 1) between levels, so
    F e21 bounds it, and the solver's noise, which the changes measure, within e21 + e32."""
    factor = max(SAFETY_FACTOR_NO_ORDER, 1.0 / (ratio**MIN_ORDER_NO_FORMAL - 1.0))
    return factor * (e21 + e32)


def _asymptotic(knob: Knob, d21: np.ndarray, d32: np.ndarray, e21: float, e32: float, peak: float,
                roundoff: float) -> tuple[float, float | None, str]:
    """The finest level's error above the floor: monotone, oscillatory or no convergence."""
    r = knob.ratio
    if e21 >= e32:
        return math.inf, None, (f"{knob.name} does not converge (the finer change {e21:.2g} is not below the "
                                f"coarser {e32:.2g})")
    order = math.log(e32 / e21) / math.log(r)
    if knob.order is not None and e21 > roundoff and float(np.dot(d21, d32)) < 0.0:
        return oscillation_error(d21, d32, peak), order, ""
    if knob.order is not None:
        low, high = ORDER_BAND
        if order > high * knob.order:
            return math.inf, order, (f"{knob.name} is outside the asymptotic range (observed order {order:.2f}, "
                                     f"formal {knob.order:g})")
        if order >= low * knob.order:
            used, safety = min(order, knob.order), SAFETY_FACTOR
        elif order >= MIN_ORDER_NO_FORMAL:
            # below the band: the observed order (a larger estimate than the formal one's) and the larger factor
            used, safety = order, SAFETY_FACTOR_NO_ORDER
        else:
            return math.inf, order, f"{knob.name} converges too slowly to estimate (observed order {order:.2f})"
    else:
        if order < MIN_ORDER_NO_FORMAL:
            return math.inf, order, f"{knob.name} converges too slowly to estimate (observed order {order:.2f})"
        if knob.highest_order is not None and order > ORDER_BAND[1] * knob.highest_order:
            return math.inf, order, (f"{knob.name} is outside the asymptotic range (observed order {order:.2f}, "
                                     f"above the method's {knob.highest_order:g})")
        used, safety = min(order, knob.estimate_order or order), SAFETY_FACTOR_NO_ORDER
    return safety * e21 / (r**used - 1.0), order, ""


def oscillation_error(d21: np.ndarray, d32: np.ndarray, peak: float) -> float:
    """Error of the finest level of a study that converges with alternating sign (Celik et al.
    2008, oscillatory convergence): ``SAFETY_FACTOR_NO_ORDER`` times half the range of the
    three solutions, max_t (max(f1, f2, f3) - min(f1, f2, f3)) / peak."""
    levels = np.stack([np.zeros_like(d21), d21, d21 + d32])
    return SAFETY_FACTOR_NO_ORDER * 0.5 * float((levels.max(axis=0) - levels.min(axis=0)).max()) / peak
