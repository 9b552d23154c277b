"""The critical rate theta'_cr of a scene: the hub rate past which a linear model (rsm, ffrf) is unstable."""

from __future__ import annotations

import functools
from collections.abc import Collection

import models
from models import LINEAR_MODELS, BeamParameters, ffrf_basis, rsm_linear
from validation.pipeline.configuration import resolved, scene_configuration
from validation.pipeline.scene import Scene


def critical_rate(scene: Scene, model: str) -> float | None:
    """theta'_cr (rad/s) of ``model`` on ``scene`` at its n, with the terms of eq. (28) the model keeps
    there (``run.terms``, else its own); None for a model without one (the Exudyn models, and
    a linear model keeping the stiffening or not the softening; ``rsm_linear.critical_rate``).
    ``ffrf``: the first frequency of its basis at the scene's modes
    (``ffrf_basis.ModalBeam.critical_rate``).
    """
    if model == "ffrf":
        config = resolved(scene_configuration(model, scene), scene)
        return ffrf_basis.modal_beam(scene.beam, config.modes, config.elements).critical_rate
    if model not in LINEAR_MODELS:
        return None
    terms = models.default_terms(model) if scene.run.terms is None else scene.run.terms
    return _critical_rate(scene.beam, scene.discretisation.segment_count, terms)


@functools.lru_cache(maxsize=4096)
def _critical_rate(beam: BeamParameters, segments: int, terms: Collection[str]) -> float | None:
    # the points of a rate sweep, and the models of a scene, share their beam: one eigenproblem
    return rsm_linear.critical_rate(beam, segments, terms)
