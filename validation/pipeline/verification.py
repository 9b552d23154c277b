"""Solution verification: every run's error estimated from cheaper companion runs of its own.

Two models that share a setting can agree on the same wrong answer, so agreement between
models is not verification. Each run gets companions that are coarser in one knob at a
time, and its estimated error is the sum over knobs of Richardson's
max_t |y_coarse - y_fine| / (r^p - 1) (refinement ratio r, order p), relative to the
run's peak:

* time step, Exudyn models: A = step 4 h against the run (r = 4, p = 2: divisor 15; at the
  default 200 steps per period, 4 h is still inside second-order convergence);
* ``chain`` segments: B = n / 2 at 4 h against A (r = 2, p = 2);
* ``ancf`` elements: B = elements / 2 at 4 h against A, with the order observed from a
  third companion C = elements / 4 at 4 h (p = log2(|C - B| / |B - A|), kept in [1, 4]):
  on slender beams far from equilibrium the elements converge well below their asymptotic
  order, where a fixed p = 4 would under-estimate three times (tests/generality_design.py);
* ``rsm`` and ``rsm-stiffened``: one companion, n / 2 segments (p = 2) and Radau's
  tolerance 100 rtol at once (no reliable order: its part is bounded by the same divisor 3).

Why one knob at a time: the space and time errors of the Exudyn models often have opposite
signs, and a companion coarse in both at once then differs from the run by less than either
error. Cost, measured as steps (the Exudyn models' fixed cost per step dominates small
models): chain about 0.4 of the run, ANCF about 0.6, the linear model about 0.4.
A companion that fails leaves the estimate infinite and the run not verified. A run is
``verified`` when every estimate is within the scene's ``verify_bound``.

Numerical trouble is told apart from physics: a run that ``diverged`` is ``physical`` when
it is a linear model past its theta'_cr (the hub rate at the stop exceeds it), else
``numerical`` (the nonlinear beam cannot leave the divergence bound of L, and
rsm-stiffened has no theta'_cr: its critical speed is None).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from models import LINEAR_MODELS, SimulationResult
from validation.pipeline.configuration import Configuration

#: How much looser the linear model's companion tolerance is, and its largest value.
RTOL_FACTOR = 100.0
MAX_RTOL = 1e-3


#: Step ratio of the time companion and its divisor r^p - 1 (r = 4, p = 2).
STEP_RATIO = 4.0
STEP_DIVISOR = 15.0
#: Range of the observed order of the ANCF elements.
ORDER_RANGE = (1.0, 4.0)


@dataclass(frozen=True)
class Companion:
    """A coarser run and what it estimates.

    ``against`` is None (the difference is taken to the run itself) or the index of the
    companion it is compared with; ``divisor`` is r^p - 1 of the knob ``knob``, or None for
    the observed order of the ANCF elements (from the companion at index ``order_from``,
    one more halving coarser); a companion with ``knob`` None only serves that order.
    """

    configuration: Configuration
    knob: str | None
    divisor: float | None
    against: int | None = None
    order_from: int | None = None


def companions(config: Configuration) -> tuple[Companion, ...]:
    """The companions of a resolved configuration (see the module docstring)."""
    if config.model in LINEAR_MODELS:
        changes: dict[str, Any] = {"segments": max(1, config.segments // 2)}
        if config.rtol is not None:
            changes["rtol"] = min(MAX_RTOL, RTOL_FACTOR * config.rtol)
        return (Companion(replace(config, **changes), "segments and rtol", 3.0),)
    coarse_step = replace(config, step=STEP_RATIO * config.step)
    out = [Companion(coarse_step, "step", STEP_DIVISOR)]
    if config.model == "chain":
        if config.segments > 1:
            out.append(Companion(replace(coarse_step, segments=config.segments // 2), "segments", 3.0, against=0))
        return tuple(out)
    elements = config.elements
    if elements >= 4:
        out.append(Companion(replace(coarse_step, elements=elements // 2), "elements", None, against=0, order_from=2))
        out.append(Companion(replace(coarse_step, elements=elements // 4), None, None, against=1))
    elif elements > 1:
        out.append(Companion(replace(coarse_step, elements=elements // 2), "elements", 3.0, against=0))
    return tuple(out)


@dataclass(frozen=True)
class Verification:
    """A run's estimated error and what it came from.

    Attributes
    ----------
    estimated_error : dict
        Per output, relative to the run's peak (inf where a companion failed).
    by_knob : dict
        ``{knob: {output: estimate}}``.
    verified : bool
        Every estimate within ``bound``.
    bound : float
    companions : tuple of str
        Labels of the companion configurations.
    companion_status : tuple of str
    companion_wall_time_s : float
        Solve time of the companions together, s (of the runs that computed them).
    """

    estimated_error: dict[str, float]
    by_knob: dict[str, dict[str, float]]
    verified: bool
    bound: float
    companions: tuple[str, ...]
    companion_status: tuple[str, ...]
    companion_wall_time_s: float

    @property
    def worst_knob(self) -> str:
        """The knob with the largest estimate (over the outputs)."""
        return max(self.by_knob, key=lambda knob: max(self.by_knob[knob].values()))

    def summary(self) -> dict[str, Any]:
        """JSON-ready record (an infinite estimate is null)."""
        def finite(errors: dict[str, float]) -> dict[str, float | None]:
            return {k: (v if math.isfinite(v) else None) for k, v in errors.items()}

        return {
            "estimated_error": finite(self.estimated_error),
            "by_knob": {knob: finite(errors) for knob, errors in self.by_knob.items()},
            "verified": self.verified,
            "bound": self.bound,
            "companions": list(self.companions),
            "companion_status": list(self.companion_status),
            "companion_wall_time_s": self.companion_wall_time_s,
        }


def _difference(coarse: SimulationResult, fine: SimulationResult, run: SimulationResult, output: str) -> float:
    """max_t |coarse - fine| relative to the peak of ``run`` (over the times all reached)."""
    if "failed" in (coarse.status, fine.status):
        return math.inf
    peak = float(np.abs(getattr(run, output)).max())
    count = min(coarse.time.size, fine.time.size, run.time.size)
    change = float(np.abs(getattr(coarse, output)[:count] - getattr(fine, output)[:count]).max(initial=0.0))
    if peak == 0.0:
        return 0.0 if change == 0.0 else math.inf
    return change / peak


def _observed_divisor(finer: float, coarser: float) -> float:
    """2^p - 1 with p = log2(coarser / finer) in ``ORDER_RANGE`` (the changes of two halvings)."""
    low, high = ORDER_RANGE
    order = high if finer == 0.0 else min(max(math.log2(max(coarser, 1e-300) / finer), low), high)
    return 2.0**order - 1.0


def verify(
    result: SimulationResult, parts: Sequence[Companion], coarse: Sequence[SimulationResult],
    outputs: Sequence[str], bound: float,
) -> Verification:
    """The ``Verification`` of ``result`` from its companions ``parts`` and their results."""
    def change(k: int, out: str) -> float:
        fine = result if parts[k].against is None else coarse[parts[k].against]
        return _difference(coarse[k], fine, result, out)

    by_knob = {}
    for k, part in enumerate(parts):
        if part.knob is None:
            continue
        errors = {}
        for out in outputs:
            step = change(k, out)
            if not math.isfinite(step):
                errors[out] = math.inf
                continue
            divisor = part.divisor if part.order_from is None else _observed_divisor(step, change(part.order_from, out))
            errors[out] = step / divisor
        by_knob[part.knob] = errors
    errors = {out: sum(knob[out] for knob in by_knob.values()) for out in outputs}
    return Verification(
        estimated_error=errors,
        by_knob=by_knob,
        verified=all(e <= bound for e in errors.values()),
        bound=bound,
        companions=tuple(p.configuration.label() for p in parts),
        companion_status=tuple(r.status for r in coarse),
        companion_wall_time_s=float(sum(r.wall_time_s for r in coarse)),
    )


def refine(config: Configuration, knob: str) -> Configuration:
    """``config`` refined by 2 in ``knob`` (step halved, or segments or elements doubled)."""
    if knob == "step":
        return replace(config, step=config.step / 2)
    return replace(config, **{knob: 2 * getattr(config, knob)})


def divergence(result: SimulationResult, model: str, critical_speed: float | None, hub) -> str | None:
    """``physical``, ``numerical`` or None (the run did not diverge); see the module docstring.
    ``critical_speed`` (rad/s) is the model's theta'_cr, None where it has none."""
    if result.status != "diverged":
        return None
    if (model in LINEAR_MODELS and critical_speed is not None
            and abs(float(hub.angular_velocity(result.diverged_at))) > critical_speed):
        return "physical"
    return "numerical"


def numerical_trouble(result: SimulationResult, model: str, critical_speed: float | None, hub) -> bool:
    """True if the run failed or diverged numerically: refining its step may mend it."""
    return result.status == "failed" or divergence(result, model, critical_speed, hub) == "numerical"
