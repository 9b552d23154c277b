"""Cost guard: a run's work estimated before it starts, from the same scales as its defaults.

Work = steps x unknowns. The Exudyn models take ceil(T / h) steps of a size known before the
run; the linear model's Radau adapts, and takes about ``RADAU_STEPS_PER_PERIOD`` steps per
period of its fastest resolved mode (``models.scales``) plus ``scales.RAMP_STEPS`` in a
ramp. Seconds per step and unknown were measured on this 2-core machine (``python -m
validation bench`` scales the same way); the estimate is a guide, not a promise.

A run over the scene's budget ``run.max_cost`` (s) is refused before anything runs, with
the key that makes it expensive: the key whose benign value (``_benign``: ten first periods,
n = 20, 8 elements, a rate at theta'_cr, the paper's value of a beam parameter ...) cuts the
estimate the most.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from models import LINEAR_MODELS, BeamParameters, rotating_continuum, scales
from validation.pipeline.configuration import Configuration, resolved, scene_configuration

#: Seconds per step (fixed part) and per step and unknown, by model (measured, see above;
#: the linear models share their integrator).
SECONDS_PER_STEP = {"chain": 6e-5, "ancf": 8e-5} | {name: 1.5e-3 for name in LINEAR_MODELS}
SECONDS_PER_STEP_UNKNOWN = {"chain": 3e-6, "ancf": 2.5e-6} | {name: 1e-5 for name in LINEAR_MODELS}
RADAU_STEPS_PER_PERIOD = 15
#: Beyond this n the full-basis Radau's absolute tolerances fall below the round-off floor of
#: its Newton iteration and its steps collapse (measured: 2.5 times the steps at n = 320,
#: a hundred times at 640; docs/design.md): steps grow as (n / SEGMENTS_FLOOR)^4 beyond.
SEGMENTS_FLOOR = 160


@dataclass(frozen=True)
class Cost:
    """Estimated work of one run: steps, unknowns and seconds on this machine."""

    steps: float
    unknowns: int
    seconds: float


def unknowns(config: Configuration) -> int:
    """Coordinates of the model: 3 per chain segment or linear-model segment (or the reduced
    basis), 4 per ANCF node, plus the driven hub of the Exudyn models."""
    if config.model == "chain":
        return 3 * config.segments + 3
    if config.model == "ancf":
        return 4 * (config.elements + 1) + 6
    return 2 * config.modes + 1 if config.modes else 3 * config.segments


def estimate(scene, config: Configuration) -> Cost:
    """The estimated cost of ``config`` (resolved here) on ``scene``."""
    config = resolved(config, scene)
    hub = scene.hub.motion()
    end = scene.run.end_time
    if config.model in LINEAR_MODELS:
        fastest = float(scales.scales(scene.beam, hub).resolved.max())
        ramp = scales.RAMP_STEPS if scales.ramp_time(hub) is not None else 0
        steps = ramp + RADAU_STEPS_PER_PERIOD * end * fastest / (2 * math.pi)
        if config.modes is None:
            steps *= max(1.0, config.segments / SEGMENTS_FLOOR) ** 4
        if config.method == "rk4":
            from models import rsm_linear  # the stability step needs the model's spectrum

            steps = end / rsm_linear.rk4_step(replace(scene.beam, segments=config.segments))
    else:
        steps = math.ceil(end / config.step)
    count = unknowns(config)
    seconds = steps * (SECONDS_PER_STEP[config.model] + SECONDS_PER_STEP_UNKNOWN[config.model] * count)
    return Cost(steps=steps, unknowns=count, seconds=seconds)


def _benign(scene, key: str):
    """``scene`` with ``key`` at a value that keeps a run cheap (ten first periods, n = 20, ...)."""
    hub = scene.hub.motion()
    period = 2 * math.pi / float(scales.scales(scene.beam, hub).frequencies[0])
    if key == "run.end_time":
        end = min(scene.run.end_time, 10 * period)
        return replace(scene, run=replace(scene.run, end_time=end, output_step=min(scene.run.output_step, end)))
    if key == "beam.segments":
        return replace(scene, beam=replace(scene.beam, segments=min(scene.beam.segments, 20)))
    if key == "beam.elements":
        return replace(scene, elements=min(scene.elements, 8))
    if key == "hub.final_rate":
        critical = float(rotating_continuum.frequencies(scene.beam, 0.0, 1)[0])
        rate = math.copysign(min(abs(scene.hub.final_rate), critical), scene.hub.final_rate or 1.0)
        return replace(scene, hub=replace(scene.hub, final_rate=rate))
    if key == "hub.ramp_time" and scene.hub.profile == "spin-up":
        return replace(scene, hub=replace(scene.hub, ramp_time=max(scene.hub.ramp_time, 10 * period)))
    if key == "run.step" and scene.run.step is not None:
        return replace(scene, run=replace(scene.run, step=None))
    if key.startswith("beam."):  # a physical parameter: the paper's value
        field = key.removeprefix("beam.")
        return replace(scene, beam=replace(scene.beam, **{field: getattr(BeamParameters(), field)}))
    return scene


_KEYS = ("run.end_time", "beam.segments", "beam.elements", "hub.final_rate", "hub.ramp_time", "run.step",
         *(f"beam.{f.name}" for f in fields(BeamParameters) if f.name != "segments"))


def check(scene, config: Configuration) -> Cost:
    """``estimate``, or ValueError naming the key that makes the run cost more than the
    scene's ``run.max_cost``."""
    cost = estimate(scene, config)
    budget = scene.run.max_cost
    if cost.seconds <= budget:
        return cost
    default = config == scene_configuration(config.model, scene)

    def benign_cost(key: str) -> float:
        benign = _benign(scene, key)
        again = scene_configuration(config.model, benign) if default else config
        return max(estimate(benign, again).seconds, 1e-12)

    saving = {key: cost.seconds / benign_cost(key) for key in _KEYS}
    key = max(saving, key=saving.get)
    value = _value(scene, key)
    where = f"{scene.source}: " if scene.source else ""
    raise ValueError(
        f"{where}{key} = {value!r}: the {config.model} run would take about {cost.seconds:.3g} s on this machine "
        f"({cost.steps:.3g} steps x {cost.unknowns} unknowns), more than run.max_cost = {budget:g} s; "
        "change the key or raise run.max_cost"
    )


def _value(scene, key: str):
    table, name = key.split(".")
    if key == "beam.elements":
        return scene.elements
    return getattr(getattr(scene, table), name)
