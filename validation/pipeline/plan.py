"""A scene resolved once per model: the plan every later step of a run reads."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from models import LINEAR_MODELS
from models.hub import HubProfile
from models.result import SimulationResult
from validation.pipeline import accuracy, cost, verification
from validation.pipeline.configuration import Configuration, resolved, scene_configuration
from validation.pipeline.critical_rate import critical_rate
from validation.pipeline.scene import Scene, parse_models

#: Refinements a run at default settings gets when it is in numerical trouble or not verified.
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
        Refinements the runner may make (``MAX_REFINEMENTS``; ``refiner`` says in which knobs).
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

    def refiner(self, config: Configuration, knob: str) -> Configuration:
        """``config`` one level finer in ``knob`` (``verification.refine``); ValueError for the
        segments of a linear model on a scene that gives ``discretisation.segments``: that n is
        the model the scene reproduces (the paper's scenes give its n = 20), not a knob."""
        given = self.scene.discretisation.segments
        if knob == "segments" and self.model in LINEAR_MODELS and given is not None:
            raise ValueError(f"discretisation.segments = {given} is the scene's own n, which the linear models keep")
        return verification.refine(config, knob)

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
        refinements=MAX_REFINEMENTS,
        budget=accuracy.SEARCH_BUDGET * scene.run.max_cost,
    )


def plans(scene: Scene, names: Sequence[str] | None = None) -> dict[str, Plan]:
    """``{model: plan(scene, model)}`` for ``names`` (default the scene's ``run.models``)."""
    names = scene.run.models if names is None else parse_models(names, "models")
    return {name: plan(scene, name) for name in names}
