"""Build to a tolerance: the cheapest configuration whose estimated error meets a scene's.

Error of a run (issue 5): max over time of |y - y_ref| divided by max |y_ref|, for each
output y (``tip_transverse`` eta_B, ``tip_axial`` xi_B - xi_B(0)), measured separately.

The estimate is the run's own verification (``validation.pipeline.verification``: three-level
studies of each knob, observed orders, the asymptotic range, a safety factor), so
``estimated_error`` means the same here as on every other run. The search starts coarse
(``start``) and refines the knob whose estimate is largest, or that has none, until every
requested output's estimate is within the tolerance, or the ladder (``within``), the cost of
one run (``run.max_cost``) or the search's budget (``SEARCH_BUDGET`` run.max_cost over every
run and companion) ends it; then ``met`` is False and the last configuration is returned
with its estimate and the reason. A failed run or a numerical divergence means refine the
step (the tolerance of the linear models), not stop; a physical divergence (the linear
model past theta'_cr) stops the search: refining does not remove it.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from models import FFRF_MODELS, LINEAR_MODELS, SimulationResult, ffrf_basis
from validation.pipeline import verification
from validation.pipeline.configuration import Configuration

#: The search's budget over every run and companion, in units of run.max_cost.
SEARCH_BUDGET = 4.0
#: The ladder's ends: finest step in units of the physics step h0, most segments and
#: elements, tightest Radau tolerance, and the largest reduced basis before the full one.
FINEST_STEP_FACTOR = 1.0 / 8.0
MAX_SEGMENTS = 320
MAX_ELEMENTS = 64
MIN_RTOL = 1e-9
MAX_MODES = 32


def relative_error(result: SimulationResult, reference: SimulationResult, output: str) -> float:
    """max_t |y - y_ref| / max_t |y_ref| for ``output``, over the output times both reached.

    A ``failed`` run has no error to speak of (infinite); a ``diverged`` one is compared up
    to where it stopped. Both must come from the same output grid.
    """
    if "failed" in (result.status, reference.status):
        return float("inf")
    count = min(result.time.size, reference.time.size)
    if not np.allclose(result.time[:count], reference.time[:count], rtol=0.0, atol=1e-9):
        raise ValueError("relative_error: the two results have different output times")
    y, y_ref = getattr(result, output)[:count], getattr(reference, output)[:count]
    peak = float(np.abs(y_ref).max())
    if peak == 0.0:
        return 0.0 if not np.any(y) else float("inf")
    return float(np.abs(y - y_ref).max() / peak)


def start(config: Configuration) -> Configuration:
    """Where the search starts for the resolved scene configuration ``config``: the chain at
    n = 10, ANCF at 4 and beam2d at 2 elements, the floating frame at one mode, each with twice
    the physics step; the linear models at the scene's n with Radau at 1e-5 and 4 modes."""
    if config.model == "chain":
        return replace(config, segments=10, step=2 * config.step)
    if config.model == "ancf":
        return replace(config, elements=4, step=2 * config.step)
    if config.model == "beam2d":
        return replace(config, elements=2, step=2 * config.step)
    if config.model in FFRF_MODELS:
        return replace(config, modes=1, step=2 * config.step)
    return replace(config, method="radau", rtol=1e-5, modes=4, step=None)


def within(config: Configuration, physics_step: float | None) -> bool:
    """Whether ``config`` is on the ladder (see the module constants); ``physics_step`` is h0, s."""
    if config.model in LINEAR_MODELS:
        return (config.rtol or 1.0) >= MIN_RTOL * (1 - 1e-9) and config.segments <= MAX_SEGMENTS
    if config.step < FINEST_STEP_FACTOR * physics_step * (1 - 1e-9):
        return False
    elements = ffrf_basis.MAX_ELEMENTS if config.model in FFRF_MODELS else MAX_ELEMENTS
    return ((config.segments or 0) <= MAX_SEGMENTS and (config.elements or 0) <= elements
            and (config.modes or 0) <= MAX_MODES)


@dataclass(frozen=True)
class Choice:
    """What the search chose for one model.

    Attributes
    ----------
    configuration : Configuration
        The chosen configuration (its result is ``result``).
    result : SimulationResult
    verification : Verification or None
        Its estimate (None where the run was in numerical trouble to the end).
    estimated_error : dict
        Per output (inf where there is none).
    tolerance : float
    met : bool
        True if the run ended ``ok`` and every estimate is within ``tolerance``.
    reason : str
        Why the search stopped where it did.
    tried : tuple of str
        Labels of every configuration run, companions included, in order.
    """

    configuration: Configuration
    result: SimulationResult
    verification: verification.Verification | None
    estimated_error: dict[str, float]
    tolerance: float
    met: bool
    reason: str
    tried: tuple[str, ...]

    def summary(self) -> dict[str, Any]:
        """JSON-ready record for summary.json."""
        check = self.verification
        return {
            "configuration": self.configuration.knobs() | {"model": self.configuration.model},
            "label": self.configuration.label(),
            "estimated_error": verification.finite(self.estimated_error),
            "estimate_by_knob": {k: verification.finite(v) for k, v in check.by_knob.items()} if check else {},
            "tolerance": self.tolerance,
            "met": self.met,
            "reason": self.reason,
            "tried": list(self.tried),
        }


def choose(
    config: Configuration,
    tolerance: float,
    outputs: Sequence[str],
    run: Callable[[Configuration], SimulationResult],
    trouble: Callable[[SimulationResult], bool] = lambda result: result.status == "failed",
    affordable: Callable[[Configuration], bool] = lambda config: True,
    cost: Callable[[Configuration], float] = lambda config: 0.0,
    budget: float = math.inf,
) -> Choice:
    """Search from ``start(config)`` for the cheapest configuration meeting ``tolerance``
    (``verification.refine_until`` on the ladder).

    Parameters
    ----------
    config : Configuration
        The scene's resolved configuration of the model (its physics step h0 and its n).
    tolerance : float
        Required relative error (of the peak) on every output in ``outputs``.
    outputs : sequence of str
        Outputs that count (``validation.pipeline.scene.OUTPUTS``).
    run : callable
        Runs a configuration on the scene (the runner passes one backed by the results store).
    trouble : callable
        True for a result whose failure or divergence is numerical: the search then
        refines the step (or the tolerance) instead of stopping.
    affordable : callable
        False for a configuration over the cost of one run: the search stops before it.
    cost, budget : callable, float
        Estimated seconds of a configuration, and the search's total over every run, s.
    """
    tried: list[str] = []

    def logged(candidate: Configuration) -> SimulationResult:
        tried.append(candidate.label())
        return run(candidate)

    outcome = verification.refine_until(
        start(config), logged, outputs, tolerance, refinements=math.inf, trouble=trouble, affordable=affordable,
        refiner=functools.partial(verification.refine, max_modes=MAX_MODES),
        within=lambda candidate: within(candidate, config.step), budget=budget, cost=cost, refine_divergence=False)
    check = outcome.verification
    met = outcome.result.status == "ok" and check is not None and check.verified
    return Choice(configuration=outcome.configuration, result=outcome.result, verification=check,
                  estimated_error=check.estimated_error if check else {out: math.inf for out in outputs},
                  tolerance=tolerance, met=met, reason=outcome.stopped, tried=tuple(dict.fromkeys(tried)))
