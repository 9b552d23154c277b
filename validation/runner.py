"""Run a scene's models through ``models.simulate``, reusing results from the store.

Data flows one way: scene -> ``models.simulate`` -> ``SimulationResult`` -> store. The
models know nothing of scenes; this module turns a scene into their arguments.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from typing import Any

import models
from models.result import SimulationResult
from validation.progress import Progress
from validation.scene import Scene, load_scene, parse_models
from validation.store import ResultStore, code_versions, content_key, default_store_folder


@dataclass(frozen=True)
class ModelRun:
    """One model's result for a scene and where it came from.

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
    """

    model: str
    result: SimulationResult
    cached: bool
    key: str


def model_options(scene: Scene, model: str) -> dict[str, Any]:
    """Keyword options of ``models.simulate`` for ``model``: ``elements`` for ``ancf`` only
    (``rsm`` and ``chain`` take n from the beam)."""
    return {"elements": scene.elements} if model == "ancf" else {}


def result_content(scene: Scene, model: str) -> dict[str, Any]:
    """Everything a model's result depends on, hashed into its store key.

    The scene's physics and run grid, the model and its options, and the code versions
    (``validation.store.code_versions``). Not the scene's name, description or model list,
    so scenes that differ only in those share results.
    """
    return {
        "beam": asdict(scene.beam),
        "hub": asdict(scene.hub),
        "end_time": scene.run.end_time,
        "output_step": scene.run.output_step,
        "model": model,
        "options": model_options(scene, model),
        "versions": code_versions(),
    }


def open_store(store: ResultStore | str | os.PathLike | None) -> ResultStore:
    """A ``ResultStore`` from a store, a folder, or None (the default folder)."""
    if isinstance(store, ResultStore):
        return store
    return ResultStore(default_store_folder() if store is None else store)


def run_models(
    scene: Scene,
    models_to_run: Sequence[str] | None = None,
    *,
    store: ResultStore | str | os.PathLike | None = None,
    force: bool = False,
    progress: Progress | None = None,
) -> dict[str, ModelRun]:
    """Run ``models_to_run`` (default the scene's ``run.models``) on ``scene``.

    Each result is looked up in ``store`` first and computed only if absent (or if
    ``force``); a computed result is stored at once, before the next model starts, so
    an interrupted run loses at most the model it was computing.

    Returns
    -------
    dict
        ``{model: ModelRun}`` in the order asked for.
    """
    names = scene.run.models if models_to_run is None else parse_models(models_to_run, "models")
    store = open_store(store)
    runs = {}
    for name in names:
        if progress is not None:
            progress.start(f"{scene.name} / {name}")
        content = result_content(scene, name)
        key = content_key(content)
        result = None if force else store.get(key)
        cached = result is not None
        if result is None:
            # models.simulate looked up at call time, so tests can replace it.
            result = models.simulate(
                name,
                scene.beam,
                scene.hub.motion(),
                scene.run.end_time,
                scene.run.output_step,
                **model_options(scene, name),
            )
            store.put(key, result, content)
        runs[name] = ModelRun(model=name, result=result, cached=cached, key=key)
        if progress is not None:
            progress.advance()
    return runs


def run_scene(
    scene: Scene | str | os.PathLike,
    models: Sequence[str] | None = None,
    *,
    store: ResultStore | str | os.PathLike | None = None,
    force: bool = False,
) -> dict[str, SimulationResult]:
    """Run a scene (a ``Scene``, a bundled name or a TOML path) with the results store.

    Parameters
    ----------
    scene : Scene, str or path
        The scene, or what ``load_scene`` takes.
    models : sequence of str, optional
        Models to run; default the scene's ``run.models``.
    store : ResultStore, folder or None
        Results store; None: ``$ROTBEAM_STORE`` or ``.store/``.
    force : bool
        Recompute and replace stored results.

    Returns
    -------
    dict
        ``{model_name: SimulationResult}``.
    """
    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    return {name: run.result for name, run in run_models(scene, models, store=store, force=force).items()}
