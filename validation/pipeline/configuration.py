"""A model configuration: the knobs that set a run's cost and accuracy, apart from physics.

A scene fixes the physics (beam, tip mass, hub motion, run grid, the terms the linear
models keep, the initial state, the shape output). How finely a model resolves it is a
``Configuration``: the number of segments n (``rsm``, ``rsm-stiffened``, ``chain``) or ANCF
elements, the time step h of the Exudyn models, the integrator, tolerance and reduced basis
of the linear models. The runner, the accuracy ladder and the benchmark all turn a
(scene, configuration) pair into the arguments of ``models.simulate`` here, so no two of
them spell that mapping differently.
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from typing import Any

import models
from models import FFRF_MODELS, LINEAR_MODELS, BeamParameters, SimulationResult, ffrf_basis, rsm_linear, scales
from models._checks import require_int, require_range

#: Knobs each model takes (None in a Configuration means "the model's or scene's default").
KNOBS = {
    **{name: ("segments", "method", "rtol", "modes", "step") for name in LINEAR_MODELS},
    "chain": ("segments", "step"),
    "ancf": ("elements", "step"),
    "beam2d": ("elements", "step"),
    **{name: ("modes", "elements", "step") for name in FFRF_MODELS},
}


@dataclass(frozen=True)
class Configuration:
    """How finely ``model`` resolves a scene.

    Parameters
    ----------
    model : str
        A name of ``models.MODEL_MODULES``.
    segments : int, optional
        n of the rigid segment models; None: the scene's ``discretisation.segments``.
    elements : int, optional
        Elements of ``ancf`` or ``beam2d`` (None: the scene's ``discretisation.elements`` or
        ``discretisation.beam2d_elements``), or of the floating frame's mesh (None:
        ``models.ffrf_basis.DEFAULT_ELEMENTS``).
    step : float, optional
        Generalized-alpha step h of the Exudyn models, or the exponential collocation's step in a
        linear model's ramps (``method="exact"``), s; None: the model's default.
    method : {"exact", "radau", "rk4"}, optional
        Integrator of the linear models; None: ``exact`` (constant-rate phases exact, ramps by
        Radau), or Radau with a reduced basis.
    rtol : float, optional
        Radau relative tolerance (every phase, or the ramps of ``exact``); None: the model's
        default (1e-7).
    modes : int, optional
        Size of the linear models' reduced modal basis (None: the full 3n coordinates), or the
        clamped modes of the floating frame (None: the scene's ``discretisation.ffrf_modes``,
        else from the physics, ``models.scales.ffrf_modes``).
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
        # not dataclasses.asdict (a deep copy): every Configuration made runs this, a sweep's plans thousands
        return {f.name: getattr(self, f.name) for f in fields(self)
                if f.name != "model" and getattr(self, f.name) is not None}

    def label(self) -> str:
        """Short text such as ``chain n=20 h=0.01`` for tables and legends."""
        short = {"segments": "n", "elements": "elements", "step": "h", "modes": "modes"}
        parts = [f"{short.get(k, k)}={v:g}" if isinstance(v, float) else f"{short.get(k, k)}={v}"
                 for k, v in self.knobs().items()]
        return " ".join([self.model, *parts])


def scene_configuration(model: str, scene) -> Configuration:
    """The configuration a scene asks for by default: its own n, its ANCF elements and its
    Exudyn step (``scene.discretisation``; step None: from the physics)."""
    grid = scene.discretisation
    if model == "ancf":
        return Configuration(model, elements=grid.elements, step=grid.step)
    if model == "beam2d":
        return Configuration(model, elements=grid.beam2d_elements, step=grid.step)
    if model in FFRF_MODELS:
        return Configuration(model, modes=grid.ffrf_modes, elements=ffrf_basis.DEFAULT_ELEMENTS, step=grid.step)
    if model == "chain":
        return Configuration(model, step=grid.step)
    return Configuration(model)


def resolved(config: Configuration, scene) -> Configuration:
    """``config`` with every knob of its model set to the value the run uses: the scene's n
    and elements, the physics step of the Exudyn models (``models.scales.exudyn_step``), the
    linear model's method, Radau tolerance and collocation step (``models.scales.collocation_step``). Results are keyed and refined by resolved configurations."""
    values = {knob: getattr(config, knob) for knob in KNOBS[config.model]}
    if "segments" in values and values["segments"] is None:
        values["segments"] = scene.discretisation.segment_count
    if "elements" in values and values["elements"] is None:
        values["elements"] = scene_configuration(config.model, scene).elements
    if config.model in LINEAR_MODELS:
        values["method"] = values["method"] or rsm_linear.default_method(values["modes"])
        if values["method"] != "rk4" and values["rtol"] is None:
            values["rtol"] = rsm_linear.DEFAULT_RTOL
        if values["method"] != "exact":
            values["step"] = None  # only the exact method's ramps take a step
        elif values["step"] is None:
            values["step"] = scales.collocation_step(scene.beam, scene.hub.motion(), scene.run.output_step)
    else:
        if values["step"] is None:
            values["step"] = scales.exudyn_step(scene.beam, scene.hub.motion())
        if config.model in FFRF_MODELS and values["modes"] is None:
            values["modes"] = scene.discretisation.ffrf_modes or scales.ffrf_modes(scene.beam, scene.hub.motion())
    return Configuration(config.model, **values)


def simulate_arguments(scene, config: Configuration) -> tuple[BeamParameters, dict[str, Any]]:
    """The beam and keyword options of ``models.simulate`` for ``config`` on ``scene``: the
    knobs (n the scene's where ``config`` leaves it open, so that the store key names it), the
    initial state, the terms a linear model keeps (the scene's, or the model's own, so that
    the store key names them), and ``shape_points`` when the scene asks for the centre line."""
    knobs = config.knobs()
    if "segments" in KNOBS[config.model] and "segments" not in knobs:
        knobs["segments"] = scene.discretisation.segment_count
    if config.model not in LINEAR_MODELS and scene.run.newton_tolerance is not None:
        knobs["newton_tolerance"] = scene.run.newton_tolerance
    if config.model in LINEAR_MODELS:
        knobs["terms"] = sorted(models.default_terms(config.model) if scene.run.terms is None else scene.run.terms)
    knobs["initial_state"] = scene.run.initial_state
    if scene.shape_points is not None:
        knobs["shape_points"] = scene.shape_points
    return scene.beam, knobs


def simulate_configuration(scene, config: Configuration) -> SimulationResult:
    """Run ``config`` on ``scene`` through ``models.simulate`` (no store; the benchmark times this)."""
    beam, options = simulate_arguments(scene, config)
    return models.simulate(config.model, beam, scene.hub.motion(), scene.run.end_time, scene.run.output_step,
                           **options)
