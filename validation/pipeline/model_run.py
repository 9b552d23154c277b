"""One model's run of a scene: its result, where it came from and how far to trust it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from models.result import SimulationResult
from validation.pipeline.configuration import Configuration


@dataclass(frozen=True)
class ModelRun:
    """One model's result for a scene, where it came from and how far to trust it.

    Attributes
    ----------
    model : str
        Model name.
    result : SimulationResult
        The result; a cached one carries the wall time of the run that computed it.
    cached : bool
        True if it was read from the store instead of computed.
    key : str
        Its store key.
    configuration : Configuration
        How the model resolved the scene (n, elements, step, tolerance, basis), resolved.
    choice : dict or None
        With a scene tolerance: what the accuracy search chose and its estimated error
        (``validation.pipeline.accuracy.Choice.summary``); None otherwise.
    estimated_error : dict or None
        Estimated relative error per output (from the search, or from the verification
        companion); None with ``run.verify = false`` and no tolerance.
    verified : bool or None
        Every estimate within ``run.verify_bound``; None when not estimated.
    divergence : {"physical", "numerical"} or None
        Why a ``diverged`` run diverged (``validation.pipeline.verification.divergence``).
    verification : dict or None
        The companion run (``Verification.summary``), when one was run.
    refinements : tuple of str
        Configurations run before this one and given up for numerical trouble or for not
        being verified (at default settings, up to ``plan.MAX_REFINEMENTS``).
    planned : Configuration or None
        The configuration the plan started from (None: ``configuration`` itself).
    advice : str
        For a run that is not verified: the knob that dominates its estimate and the scene
        key's value that would meet the bound (``validation.pipeline.advice.advise``); else "".
    diverged_at_error : float or None
        For a run that diverged and was verified: the estimated error of its divergence time, s
        (``Verification.diverged_at_error``; inf where a level did not diverge); else None.
    lost : bool
        The run was lost with its worker after its retry (``Runner.planned``): ``result`` is a
        ``failed`` stand-in with the reason as its message, and nothing was stored.
    """

    model: str
    result: SimulationResult
    cached: bool
    key: str
    configuration: Configuration
    choice: dict[str, Any] | None = None
    estimated_error: dict[str, float] | None = None
    verified: bool | None = None
    divergence: str | None = None
    verification: dict[str, Any] | None = None
    refinements: tuple[str, ...] = ()
    planned: Configuration | None = None
    advice: str = ""
    lost: bool = False
    diverged_at_error: float | None = None
