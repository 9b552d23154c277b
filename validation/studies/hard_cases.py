"""Hard cases for the error estimate: a seeded design on which a "verified" run must be within its bound.

Each case is a beam drawn from a seeded generator (length 0.2 - 20 m, Young's modulus 1 - 300
GPa, slenderness L / k 100 - 1000, hub radius 0 - 0.2 L, density 1000 - 8000 kg/m^3, square
section) on a hub motion of one of these kinds, in units of the beam's own first
period T_1 = 2 pi / theta'_cr and critical rate theta'_cr (``models.continuum``):

* ``one-segment``: n = 1 and one ANCF element, spin-up to 0.5 theta'_cr in 2 T_1, 3 T_1;
* ``ramp-in-step``: a spin-up to 0.5 theta'_cr whose ramp is a tenth of the Exudyn physics
  step, 2 T_1 (chain and ANCF only: the linear models have no fixed step, and their cost
  under a sudden load is that of their stiffest spring, the physical-limit issue's subject);
* ``impulsive``: a constant rate 0.5 theta'_cr from t = 0 (a step load), 2 T_1 (chain and
  ANCF only, as for the ramp in a step);
* ``long``: spin-up to 0.6 theta'_cr in 2 T_1, then 40 T_1 at that rate;
* ``heavy-tip``: a tip mass of twice the beam's, spin-up to 0.8 of its theta'_cr in 2 T_1, 4 T_1;
* ``far-past``: spin-up to 3 theta'_cr in 2 T_1, 4 T_1.

Every model runs at default settings through the runner (its own verification and
refinements), the linear models at the n the case gives (20, or 1: they keep a given n, so
the estimate is judged at that n, and their converged reference stays affordable); its actual error is the distance to a converged run of the same model: at
least 4 times finer in every knob (chain n >= 80, ANCF >= 16 elements, the linear models
n >= 80 and Radau at 1e-8; Exudyn steps h / 4), itself compared with one twice as coarse
(``reference_change``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from models import BeamParameters, LINEAR_MODELS, continuum, scales
from models.run_options import DEFAULT_SEGMENTS
from validation.pipeline.accuracy import relative_error
from validation.pipeline.configuration import Configuration
from validation.pipeline.plan import plan
from validation.pipeline.runner import Runner
from validation.pipeline.scene import Discretisation, HubSpec, RunSpec, Scene
from validation.support.jsonio import finite_or_none

SEED = 2026
KINDS = ("one-segment", "ramp-in-step", "impulsive", "long", "heavy-tip", "far-past")
MODELS = ("rsm", "rsm-stiffened", "chain", "ancf")


def _beam(rng: np.random.Generator, tip_ratio: float) -> BeamParameters:
    length = 10 ** rng.uniform(math.log10(0.2), math.log10(20.0))
    youngs = 10 ** rng.uniform(9.0, math.log10(3e11))
    slenderness = 10 ** rng.uniform(2.0, 3.0)
    density = rng.uniform(1000.0, 8000.0)
    side = math.sqrt(12) * length / slenderness
    area, second_moment = side**2, side**4 / 12
    return BeamParameters(length=length, density=density, area=area, youngs_modulus=youngs,
                          second_moment=second_moment, hub_radius=rng.uniform(0.0, 0.2) * length,
                          tip_mass=tip_ratio * density * area * length)


def design(count: int, seed: int = SEED, models: tuple[str, ...] = MODELS) -> list[Scene]:
    """``count`` hard-case scenes, the kinds in turn (``KINDS``), named ``h00-one-segment`` ..."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        kind = KINDS[k % len(KINDS)]
        beam = _beam(rng, 2.0 if kind == "heavy-tip" else 0.0)
        critical = continuum.critical_rate(beam)
        period = 2 * math.pi / critical
        grid = Discretisation(segments=DEFAULT_SEGMENTS)
        hub, end = HubSpec("spin-up", 0.5 * critical, 2 * period), 3 * period
        names = models
        if kind == "one-segment":
            grid = Discretisation(segments=1, elements=1)
        elif kind == "ramp-in-step":
            step = scales.exudyn_step(beam, HubSpec("constant", 0.5 * critical).motion())  # all modes excited
            hub, end = HubSpec("spin-up", 0.5 * critical, step / 10), 2 * period
            names = tuple(m for m in models if m not in LINEAR_MODELS)
        elif kind == "impulsive":
            hub, end = HubSpec("constant", 0.5 * critical), 2 * period
            names = tuple(m for m in models if m not in LINEAR_MODELS)
        elif kind == "long":
            hub, end = HubSpec("spin-up", 0.6 * critical, 2 * period), 42 * period
        elif kind == "heavy-tip":
            hub, end = HubSpec("spin-up", 0.8 * critical, 2 * period), 4 * period
        elif kind == "far-past":
            hub, end = HubSpec("spin-up", 3.0 * critical, 2 * period), 4 * period
        out.append(Scene(name=f"h{k:02d}-{kind}", beam=beam, hub=hub, discretisation=grid,
                         run=RunSpec(end_time=end, models=names)))
    return out


def reference(config: Configuration, finer: int = 4) -> Configuration:
    """A converged configuration of ``config``'s model: ``finer`` times finer in every knob,
    and at least the counts of the module docstring."""
    if config.model in LINEAR_MODELS:
        return Configuration(config.model, segments=max(finer * config.segments, 20 * finer), rtol=1e-8)
    if config.model == "chain":
        return Configuration("chain", segments=max(finer * config.segments, 20 * finer), step=config.step / finer)
    return Configuration("ancf", elements=max(finer * config.elements, 4 * finer), step=config.step / finer)


@dataclass(frozen=True)
class Outcome:
    """One model on one case: what its run said and how far it really was.

    ``actual`` and ``reference_change`` are the largest over the outputs, relative to the
    peak; ``reason`` is the verification's (empty when verified).
    """

    case: str
    model: str
    configuration: str
    status: str
    estimated: float | None
    verified: bool | None
    reason: str
    actual: float
    reference_change: float


def evaluate(scene: Scene, model: str, runner: Runner) -> Outcome:
    """Run ``model`` on ``scene`` as the runner does and measure its actual error."""
    run = runner.model(plan(scene, model))
    ref = runner.result(scene, reference(run.configuration))
    coarser = runner.result(scene, reference(run.configuration, finer=2))
    outputs = scene.tip_outputs
    estimated = max(run.estimated_error.values()) if run.estimated_error else None
    return Outcome(
        case=scene.name, model=model, configuration=run.configuration.label(), status=run.result.status,
        estimated=finite_or_none(estimated),
        verified=run.verified, reason=(run.verification or {}).get("reason", ""),
        actual=max(relative_error(run.result, ref, out) for out in outputs),
        reference_change=max(relative_error(coarser, ref, out) for out in outputs),
    )
