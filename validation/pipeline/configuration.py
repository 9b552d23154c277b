"""A model configuration: the knobs that set a run's cost and accuracy, apart from physics.

A scene fixes the physics (beam, tip mass, hub motion, run grid). How finely a model
resolves it is a ``Configuration``: the number of segments n (``rsm``, ``chain``) or ANCF
elements, the time step h of the Exudyn models, the integrator, tolerance and reduced basis
of the linear model. The runner, the accuracy ladder and the benchmark all turn a
(scene, configuration) pair into the arguments of ``models.simulate`` here, so no two of
them spell that mapping differently.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any

import models
from models import BeamParameters, SimulationResult
from models._checks import require_int, require_range

#: Knobs each model takes (None in a Configuration means "the model's or scene's default").
KNOBS = {
    "rsm": ("segments", "method", "rtol", "modes"),
    "chain": ("segments", "step"),
    "ancf": ("elements", "step"),
}


@dataclass(frozen=True)
class Configuration:
    """How finely ``model`` resolves a scene.

    Parameters
    ----------
    model : {"rsm", "chain", "ancf"}
    segments : int, optional
        n of the rigid segment models; None: the scene's ``beam.segments``.
    elements : int, optional
        ANCF elements; None: the scene's ``beam.elements``.
    step : float, optional
        Generalized-alpha step h of the Exudyn models, s; None: the model's default.
    method : {"radau", "rk4"}, optional
        Integrator of the linear model; None: Radau.
    rtol : float, optional
        Radau relative tolerance; None: the model's default (1e-7).
    modes : int, optional
        Size of the linear model's reduced modal basis; None: the full 3n coordinates.
    """

    model: str
    segments: int | None = None
    elements: int | None = None
    step: float | None = None
    method: str | None = None
    rtol: float | None = None
    modes: int | None = None

    def __post_init__(self) -> None:
        if self.model not in KNOBS:
            raise ValueError(
                f"Configuration.model = {self.model!r}: must be one of {', '.join(KNOBS)}"
            )
        for knob, value in self.knobs().items():
            if knob not in KNOBS[self.model]:
                raise ValueError(
                    f"Configuration.{knob} = {value!r}: not a knob of model {self.model!r} "
                    f"(its knobs: {', '.join(KNOBS[self.model])})"
                )
        for count in ("segments", "elements", "modes"):
            if getattr(self, count) is not None:
                require_int("Configuration", count, getattr(self, count), low=1)
        for positive in ("step", "rtol"):
            if getattr(self, positive) is not None:
                require_range("Configuration", positive, getattr(self, positive), low=0.0,
                              low_inclusive=False, what="> 0")

    def knobs(self) -> dict[str, Any]:
        """The knobs set (not None), by name."""
        return {k: v for k, v in asdict(self).items() if k != "model" and v is not None}

    def label(self) -> str:
        """Short text such as ``chain n=20 h=0.01`` for tables and legends."""
        short = {"segments": "n", "elements": "elements", "step": "h", "modes": "modes"}
        parts = [f"{short.get(k, k)}={v:g}" if isinstance(v, float) else f"{short.get(k, k)}={v}"
                 for k, v in self.knobs().items()]
        return " ".join([self.model, *parts])


def scene_configuration(model: str, elements: int) -> Configuration:
    """The configuration a scene asks for by default: its own n, and ``elements`` for ANCF."""
    return Configuration(model, elements=elements) if model == "ancf" else Configuration(model)


def simulate_arguments(beam: BeamParameters, config: Configuration) -> tuple[BeamParameters, dict[str, Any]]:
    """The beam and keyword options of ``models.simulate`` for ``config`` on ``beam``."""
    knobs = config.knobs()
    if "segments" in knobs:
        beam = replace(beam, segments=knobs.pop("segments"))
    return beam, knobs


def simulate_configuration(
    beam: BeamParameters, hub: models.HubProfile, end_time: float, output_step: float,
    config: Configuration,
) -> SimulationResult:
    """Run ``config`` through ``models.simulate`` (no store; the benchmark times this)."""
    beam, options = simulate_arguments(beam, config)
    return models.simulate(config.model, beam, hub, end_time, output_step, **options)
