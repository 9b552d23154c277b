"""What to change when a run is not verified: the knob its estimate is dominated by, and the scene key's value that would meet the bound."""

from __future__ import annotations

import math

from models import FFRF_MODELS, LINEAR_MODELS
from validation.pipeline.configuration import Configuration
from validation.pipeline.verification import KnobEstimate, Verification, knobs, refine

_UNITS = {"step": " s"}


def symbol(knob: str) -> str:
    """``knob`` as ``Configuration.label`` writes it: n for the segments, h for the step."""
    return {"segments": "n", "step": "h"}.get(knob, knob)


def scene_key(model: str, knob: str) -> str | None:
    """The scene key that sets ``knob`` of ``model``; None where no key does (the linear models'
    integrator and reduced basis, the floating frame's mesh)."""
    if knob == "segments":
        return "discretisation.segments"
    if knob == "step" and model not in LINEAR_MODELS:
        return "discretisation.step"
    if knob == "elements":
        return {"ancf": "discretisation.elements", "beam2d": "discretisation.beam2d_elements"}.get(model)
    if knob == "modes" and model in FFRF_MODELS:
        return "discretisation.ffrf_modes"
    return None


def _order(config: Configuration, estimate: KnobEstimate, output: str) -> float | None:
    """The order the estimate of ``estimate``'s knob used (``verification.grid_convergence``)."""
    observed = estimate.observed_order[output]
    knob = next((k for k in knobs(config) if k.name == estimate.knob), None)
    if observed is None or knob is None:
        return None
    if knob.order is not None:
        return min(observed, knob.order)
    return min(observed, knob.estimate_order or observed)


def _value(config: Configuration, knob: str, factor: float) -> str:
    """``knob`` of ``config`` made ``factor`` (> 1) times finer: a count rounded up, a step
    or tolerance rounded down to two significant digits."""
    value = getattr(config, knob)
    if knob in ("segments", "elements", "modes"):
        return str(math.ceil(value * factor - 1e-9))
    finer = value / factor
    digits = 1 - math.floor(math.log10(finer))
    return f"{math.floor(finer * 10**digits) / 10**digits:.2g}"


def _key_text(model: str, knob: str, value: str, bound: float) -> str:
    key = scene_key(model, knob)
    if key is not None:
        return f"{key} = {value}"
    return (f"{symbol(knob)} = {value}{_UNITS.get(knob, '')} (no scene key sets it for {model}: "
            f"run.tolerance = {bound:g} has the accuracy search choose it)")


def advise(config: Configuration, checked: Verification | None, bound: float, stopped: str = "") -> str:
    """One sentence for a run that is not verified: its estimate against ``bound``, the knob
    that dominates it (by its study's ``by_knob`` share of the worst output) and the value of
    the scene key that would meet ``bound`` at the observed order (a count
    n (e / e_target)^(1/p) rounded up, a step h (e_target / e)^(1/p)), or, where the knob has
    no estimate, why and the next finer value; ``stopped``: why the refinement loop stopped.
    "" for a verified run or one without an estimate at all (``run.verify`` false)."""
    if checked is None or checked.verified:
        return ""
    tail = f"; refinement stopped: {stopped}" if stopped and stopped != "verified" else ""
    if not checked.knobs:
        return checked.reason.removeprefix("not verified: ") + tail
    output = max(checked.estimated_error, key=lambda out: checked.estimated_error[out])
    errors = {name: estimate.error[output] for name, estimate in checked.knobs.items()}
    dominant = max(errors, key=lambda name: errors[name])
    estimate, error = checked.knobs[dominant], errors[dominant]
    value = getattr(config, dominant, None)
    at = dominant if value is None else f"{symbol(dominant)} = {value:g}{_UNITS.get(dominant, '')}"
    if not math.isfinite(error):
        head = f"{output}: no error estimate: {estimate.reason[output]}"
        try:
            finer = getattr(refine(config, dominant), dominant)
        except ValueError:
            return head + tail
        return f"{head}; try {_key_text(config.model, dominant, f'{finer:g}', bound)}" + tail
    total = sum(errors.values())
    others = total - error
    target = bound - others if others < bound / 2 else bound * error / total
    order = _order(config, estimate, output)
    head = (f"{output}: estimated error {total:.2g} of the peak > run.verify_bound = {bound:g}; {dominant} dominates "
            f"({error:.2g} at {at}" + ("" if order is None else f", order {order:.2g}") + ")")
    if order is None:
        return head + tail
    return f"{head}: {_key_text(config.model, dominant, _value(config, dominant, (error / target)**(1 / order)), bound)} " \
        "would meet the bound at that order" + tail
