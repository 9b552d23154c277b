"""Build to a tolerance: the cheapest configuration whose estimated error meets a scene's.

Error of a run (issue 5): max over time of |y - y_ref| divided by max |y_ref|, for each
output y (``tip_transverse`` eta_B, ``tip_axial`` xi_B - xi_B(0)), measured separately.

The estimate is a posteriori, from the run itself and its coarser neighbours, one per knob
(Richardson): for a knob refined by a fixed ratio with convergence order p, the error of
the finer of two runs is about their difference divided by (ratio^p - 1). The knobs and
their orders:

* ``chain``: segments n doubling (order 2: theta'_cr of the segment model converges as
  n^-2, and so does peak eta_B in ``python -m validation convergence``) and the
  generalized-alpha step h halving (order 2).
* ``ancf``: elements doubling, order 4 taken although a higher one shows in
  ``python -m validation convergence``, so the estimate errs on the large side; step as chain.
* ``rsm`` and ``rsm-stiffened``: the reference is the full linear model of the scene's n solved exactly, so
  its knobs are the Radau tolerance (rtol / 10 per level) and the reduced modal basis
  (modes doubling, then the full basis). Neither has a reliable order, so the estimate is
  the plain difference to the
  coarser neighbour, and the full basis has no truncation error.

The Exudyn models' step ladder is in units of the run's physics step (``STEP_FACTORS``),
so it suits any beam. The search starts coarse and refines the knob whose estimated error
is largest until the sum of the estimates is within the tolerance on every requested
output, or the ladder or the cost budget ends (then ``met`` is False and the last
configuration is returned with its estimate). A failed run or a numerical divergence means
refine the step, not stop; a physical divergence (the linear model past theta'_cr) stops
the search (``met`` False): refining does not remove it, and its estimate is taken up to
the stop.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from models import LINEAR_MODELS, SimulationResult
from validation.pipeline.configuration import Configuration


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


@dataclass(frozen=True)
class Knob:
    """One refinement knob: its values from coarse to fine, and its Richardson divisor.

    ``divisor`` is ratio^p - 1 (see the module docstring); ``exact_last`` marks a last value
    without discretisation error of its own (the linear model's full basis, ``None``).
    """

    name: str
    values: tuple[Any, ...]
    start: int
    divisor: float
    exact_last: bool = False


#: Step ladder of the Exudyn models in units of the run's physics step h0
#: (``models.scales.exudyn_step``): 4 h0 is only the coarse neighbour of 2 h0, the start.
STEP_FACTORS = (4.0, 2.0, 1.0, 0.5, 0.25, 0.125)


def ladder(model: str, step: float | None = None) -> tuple[Knob, ...]:
    """The knobs of ``model`` from coarse to fine; ``step`` is h0 of the Exudyn models, s.
    The first value of each knob only serves as the coarse neighbour."""
    if model in LINEAR_MODELS:
        return (
            Knob("modes", (2, 4, 8, 16, 32, None), start=1, divisor=1.0, exact_last=True),
            Knob("rtol", (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9), start=2, divisor=1.0),
        )
    steps = Knob("step", tuple(f * step for f in STEP_FACTORS), start=1, divisor=3.0)
    if model == "chain":
        return (Knob("segments", (5, 10, 20, 40, 80, 160, 320), start=1, divisor=3.0), steps)
    return (Knob("elements", (2, 4, 8, 16, 32, 64), start=1, divisor=15.0), steps)


@dataclass(frozen=True)
class Choice:
    """What the search chose for one model.

    Attributes
    ----------
    configuration : Configuration
        The chosen configuration (its result is ``result``).
    result : SimulationResult
    estimated_error : dict
        Estimated relative error per requested output (sum over knobs).
    contributions : dict
        ``{knob: {output: estimate}}``.
    tolerance : float
    met : bool
        True if every estimate is within ``tolerance``.
    tried : tuple of str
        Labels of every configuration run, in order.
    """

    configuration: Configuration
    result: SimulationResult
    estimated_error: dict[str, float]
    contributions: dict[str, dict[str, float]]
    tolerance: float
    met: bool
    tried: tuple[str, ...]

    def summary(self) -> dict[str, Any]:
        """JSON-ready record for summary.json."""
        return {
            "configuration": self.configuration.knobs() | {"model": self.configuration.model},
            "label": self.configuration.label(),
            "estimated_error": self.estimated_error,
            "estimate_by_knob": self.contributions,
            "tolerance": self.tolerance,
            "met": self.met,
            "tried": list(self.tried),
        }


def _configuration(model: str, knobs: Sequence[Knob], index: Sequence[int]) -> Configuration:
    return Configuration(model, **{knob.name: knob.values[i] for knob, i in zip(knobs, index)})


def choose(
    model: str,
    tolerance: float,
    outputs: Sequence[str],
    run: Callable[[Configuration], SimulationResult],
    knobs: Sequence[Knob],
    trouble: Callable[[SimulationResult], bool] = lambda result: result.status == "failed",
    affordable: Callable[[Configuration], bool] = lambda config: True,
) -> Choice:
    """Search ``knobs`` (``ladder``) of ``model`` for the cheapest configuration meeting ``tolerance``.

    Parameters
    ----------
    model : {"rsm", "rsm-stiffened", "chain", "ancf"}
    tolerance : float
        Required relative error (of the peak) on every output in ``outputs``.
    outputs : sequence of str
        Outputs that count (``validation.pipeline.scene.OUTPUTS``).
    run : callable
        Runs a configuration on the scene (the runner passes one backed by the results
        store); knobs not in the ladder keep the scene's values (``rsm`` its n).
    knobs : sequence of Knob
        The model's ladder.
    trouble : callable
        True for a result whose failure or divergence is numerical: the search then
        refines the step (or the last knob) instead of stopping.
    affordable : callable
        False for a configuration over the cost budget: the search stops before it.
    """
    cache: dict[Configuration, SimulationResult] = {}
    tried: list[str] = []

    def result_of(index: Sequence[int]) -> SimulationResult:
        config = _configuration(model, knobs, index)
        if config not in cache:
            cache[config] = run(config)
            tried.append(config.label())
        return cache[config]

    def done(index, current, estimate, contributions, met) -> Choice:
        return Choice(configuration=_configuration(model, knobs, index), result=current,
                      estimated_error=estimate, contributions=contributions, tolerance=tolerance,
                      met=met, tried=tuple(tried))

    index = [knob.start for knob in knobs]
    while True:
        current = result_of(index)
        refinable = [k for k, knob in enumerate(knobs) if index[k] + 1 < len(knob.values)
                     and affordable(_configuration(model, knobs, _refined(index, k)))]
        if trouble(current):
            # numerical trouble: refine the time discretisation, never stop on it
            estimate = {out: float("inf") for out in outputs}
            steps = [k for k in refinable if knobs[k].name in ("step", "rtol")]
            if not steps:
                return done(index, current, estimate, {}, False)
            index = _refined(index, steps[0])
            continue
        contributions: dict[str, dict[str, float]] = {}
        for k, knob in enumerate(knobs):
            if knob.exact_last and index[k] == len(knob.values) - 1:
                contributions[knob.name] = {out: 0.0 for out in outputs}
                continue
            coarser = result_of([i - 1 if j == k else i for j, i in enumerate(index)])
            contributions[knob.name] = {
                out: relative_error(coarser, current, out) / knob.divisor for out in outputs
            }
        estimate = {out: sum(c[out] for c in contributions.values()) for out in outputs}
        met = current.status == "ok" and all(e <= tolerance for e in estimate.values())
        if met or not refinable or current.status == "diverged":
            return done(index, current, estimate, contributions, met)
        worst = max(refinable, key=lambda k: max(contributions[knobs[k].name].values()))
        index = _refined(index, worst)


def _refined(index: Sequence[int], knob: int) -> list[int]:
    return [i + 1 if j == knob else i for j, i in enumerate(index)]
