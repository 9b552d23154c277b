"""A scene resolved once per model: the plan every later step of a run reads."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import models
from models import LINEAR_MODELS
from models.hub import HubProfile
from models.result import SimulationResult
from validation.pipeline import accuracy, cost, verification
from validation.pipeline.configuration import Configuration, resolved, scene_configuration
from validation.pipeline.critical_rate import critical_rate
from validation.pipeline.scene import Scene, parse_models

#: Models whose divergence is never physical: their runs at default settings are refined on trouble.
NONLINEAR_MODELS = tuple(name for name in models.MODEL_MODULES if name not in LINEAR_MODELS)
#: Refinements a nonlinear run at default settings gets when it is in numerical trouble or
#: not verified.
MAX_REFINEMENTS = 3


@dataclass(frozen=True)
class Plan:
    """One model's run of a scene, resolved before anything runs.

    Attributes
    ----------
    scene : Scene
        The scene the plan resolves.
    model : str
        The model's name (``models.MODEL_MODULES``).
    configuration : Configuration
        The scene's configuration of the model, every knob resolved (``configuration.resolved``).
    hub : HubProfile
        The hub motion theta(t) of the scene.
    critical_rate : float or None
        theta'_cr of the model (rad/s; ``critical_rate.critical_rate``), None where it has none.
    cost : cost.Cost
        Estimated work of the configuration (within ``run.max_cost``: ``plan`` refuses more).
    companions : tuple of Configuration
        The coarser levels its verification runs when they all exist (``verification.planned_companions``).
    refinements : int
        Refinements the runner may make (``MAX_REFINEMENTS`` for a nonlinear model, 0 for a
        linear one: the paper's scenes pin its n = 20).
    budget : float
        Seconds the refinement loop or the accuracy search may spend over all its runs (``accuracy.SEARCH_BUDGET``).
    """

    scene: Scene
    model: str
    configuration: Configuration
    hub: HubProfile
    critical_rate: float | None
    cost: cost.Cost
    companions: tuple[Configuration, ...]
    refinements: int
    budget: float

    def seconds(self, config: Configuration) -> float:
        """Estimated seconds of ``config`` on the plan's scene (``cost.estimate``)."""
        return self.configuration_cost(config).seconds

    def configuration_cost(self, config: Configuration) -> cost.Cost:
        """Estimated work of ``config`` on the plan's scene; the plan's own without a new estimate."""
        return self.cost if config == self.configuration else cost.estimate(self.scene, config)

    def affordable(self, config: Configuration) -> bool:
        """``config`` is estimated within ``run.max_cost``."""
        return self.seconds(config) <= self.scene.run.max_cost

    def trouble(self, result: SimulationResult) -> bool:
        """``result`` failed or diverged numerically (``verification.numerical_trouble``)."""
        return verification.numerical_trouble(result, self.model, self.critical_rate, self.hub)

    def divergence(self, result: SimulationResult) -> str | None:
        """Why ``result`` diverged (``verification.divergence``), None if it did not."""
        return verification.divergence(result, self.model, self.critical_rate, self.hub)


def plan(scene: Scene, model: str) -> Plan:
    """The plan of ``model`` on ``scene``; ValueError naming the key that makes its default run
    cost more than ``run.max_cost`` (``cost.check``), before anything runs."""
    default = scene_configuration(model, scene)
    estimate = cost.check(scene, default)  # first: a refused run computes nothing more
    config = resolved(default, scene)
    return Plan(
        scene=scene, model=model, configuration=config, hub=scene.hub.motion(),
        critical_rate=critical_rate(scene, model), cost=estimate,
        companions=verification.planned_companions(config),
        refinements=MAX_REFINEMENTS if model in NONLINEAR_MODELS else 0,
        budget=accuracy.SEARCH_BUDGET * scene.run.max_cost,
    )


def plans(scene: Scene, names: Sequence[str] | None = None) -> dict[str, Plan]:
    """``{model: plan(scene, model)}`` for ``names`` (default the scene's ``run.models``)."""
    names = scene.run.models if names is None else parse_models(names, "models")
    return {name: plan(scene, name) for name in names}
