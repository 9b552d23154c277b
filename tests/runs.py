"""Runners of the tests: in this process (monkeypatched models stay in force), on a store folder."""

from __future__ import annotations

from validation.pipeline.execution import Execution
from validation.pipeline.plan import plan
from validation.pipeline.runner import ModelRun, Runner


def serial(store=None, force: bool = False) -> Runner:
    """A runner computing in this process, on ``store`` (a Store, a folder or None: the default)."""
    return Runner.open(store, execution=Execution(workers=1), force=force)


def run_models(scene, models=None, *, store=None, force: bool = False) -> dict[str, ModelRun]:
    """``{model: ModelRun}`` of ``scene`` in this process (``Runner.scenes``)."""
    return serial(store, force).scenes([scene], models)[0]


def run_model(scene, model: str, store=None) -> ModelRun:
    """One model's run of ``scene`` in this process (``Runner.model`` of its plan)."""
    return serial(store).model(plan(scene, model))
