"""Run a scene's models through ``models.simulate``, reusing results from the store.

Data flows one way: scene -> ``models.simulate`` -> ``SimulationResult`` -> store. The
models know nothing of scenes; this module turns a scene into their arguments.
"""

from __future__ import annotations

import concurrent.futures
import os
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import models
from models.result import SimulationResult
from validation.pipeline import accuracy
from validation.pipeline.configuration import Configuration, scene_configuration, simulate_arguments
from validation.support.progress import Progress
from validation.pipeline.scene import Scene, load_scene, parse_models
from validation.pipeline.store import ResultStore, code_versions, content_key, default_store_folder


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
    configuration : Configuration
        How the model resolved the scene (n, elements, step, tolerance, basis).
    choice : dict or None
        With a scene tolerance: what the accuracy search chose and its estimated error
        (``validation.pipeline.accuracy.Choice.summary``); None otherwise.
    """

    model: str
    result: SimulationResult
    cached: bool
    key: str
    configuration: Configuration
    choice: dict[str, Any] | None = None


def result_content(scene: Scene, config: Configuration | str) -> dict[str, Any]:
    """Everything a result depends on, hashed into its store key.

    The scene's physics and run grid, the model and its configuration (a model name means
    the scene's own configuration), and the code versions (``validation.pipeline.store.code_versions``).
    Not the scene's name, description, model list, outputs or tolerance, so scenes that
    differ only in those share results.
    """
    if isinstance(config, str):
        config = scene_configuration(config, scene.elements)
    return {
        "beam": asdict(scene.beam),
        "hub": asdict(scene.hub),
        "end_time": scene.run.end_time,
        "output_step": scene.run.output_step,
        "model": config.model,
        "options": config.knobs(),
        "versions": code_versions(),
    }


def open_store(store: ResultStore | str | os.PathLike | None) -> ResultStore:
    """A ``ResultStore`` from a store, a folder, or None (the default folder)."""
    if isinstance(store, ResultStore):
        return store
    return ResultStore(default_store_folder() if store is None else store)


def run_configuration(
    scene: Scene, config: Configuration, store: ResultStore, force: bool = False
) -> tuple[SimulationResult, bool, str]:
    """The result of ``config`` on ``scene`` from ``store``, computed and stored if absent.

    Returns
    -------
    tuple
        (result, cached, key).
    """
    content = result_content(scene, config)
    key = content_key(content)
    result = None if force else store.get(key)
    if result is not None:
        return result, True, key
    beam, options = simulate_arguments(scene.beam, config)
    # models.simulate looked up at call time, so tests can replace it.
    result = models.simulate(
        config.model, beam, scene.hub.motion(), scene.run.end_time, scene.run.output_step, **options
    )
    store.put(key, result, content)
    return result, False, key


def run_model(scene: Scene, name: str, store: ResultStore, force: bool = False) -> ModelRun:
    """Run one model on ``scene``: as configured, or to the scene's tolerance.

    With ``scene.run.tolerance`` set, ``validation.pipeline.accuracy.choose`` searches the model's
    ladder (each configuration through the store) on the scene's outputs; the linear
    model keeps the scene's n, since its reference is the linear model of that n.
    """
    if scene.run.tolerance is None:
        config = scene_configuration(name, scene.elements)
        result, cached, key = run_configuration(scene, config, store, force)
        return ModelRun(model=name, result=result, cached=cached, key=key, configuration=config)
    cached_flags: list[bool] = []

    def run(config: Configuration) -> SimulationResult:
        result, cached, _ = run_configuration(scene, config, store, force)
        cached_flags.append(cached)
        return result

    choice = accuracy.choose(name, scene.run.tolerance, scene.outputs, run)
    return ModelRun(
        model=name,
        result=choice.result,
        cached=all(cached_flags),
        key=content_key(result_content(scene, choice.configuration)),
        configuration=choice.configuration,
        choice=choice.summary(),
    )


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
        runs[name] = run_model(scene, name, store, force)
        if progress is not None:
            progress.advance()
    return runs


def _run_model_task(task: tuple[Scene, str, str, bool]) -> ModelRun:
    scene, name, folder, force = task
    return run_model(scene, name, ResultStore(folder), force)


def _run_configuration_task(task: tuple[Scene, Configuration, str, bool]) -> SimulationResult:
    scene, config, folder, force = task
    return run_configuration(scene, config, ResultStore(folder), force)[0]


def _map(function: Callable[[Any], Any], tasks: list, workers: int | None, progress: Progress | None) -> list:
    """``[function(task) for task in tasks]`` in ``workers`` processes (default: one per core,
    at most one per task); the results in task order.

    Every worker writes to the same store (SQLite serialises the catalogue writes, array
    files are written atomically under unique names).
    """
    workers = max(1, min(workers or os.cpu_count() or 1, len(tasks)))
    if progress is not None:
        progress.start(f"{len(tasks)} model runs on {workers} processes")
    if workers == 1:
        done = []
        for task in tasks:
            done.append(function(task))
            if progress is not None:
                progress.advance()
        return done
    with concurrent.futures.ProcessPoolExecutor(max_workers=workers) as pool:
        futures = [pool.submit(function, task) for task in tasks]
        for future in concurrent.futures.as_completed(futures):
            future.result()  # raise a worker's error here, at once
            if progress is not None:
                progress.advance()
        return [future.result() for future in futures]


def run_scenes(
    scenes: Sequence[Scene],
    *,
    store: ResultStore | str | os.PathLike | None = None,
    force: bool = False,
    progress: Progress | None = None,
    workers: int | None = None,
) -> list[dict[str, ModelRun]]:
    """Run every scene's models in parallel processes (``_map``); the results are those of
    ``run_models`` per scene, in order. Each (scene, model) run is one task, so the slowest
    runs do not queue behind each other."""
    store = open_store(store)
    tasks = [(scene, name, str(store.folder), force) for scene in scenes for name in scene.run.models]
    runs = iter(_map(_run_model_task, tasks, workers, progress))
    return [{name: next(runs) for name in scene.run.models} for scene in scenes]


def run_configurations(
    pairs: Sequence[tuple[Scene, Configuration]],
    store: ResultStore | str | os.PathLike | None = None,
    *,
    force: bool = False,
    progress: Progress | None = None,
    workers: int | None = None,
) -> list[SimulationResult]:
    """The results of every (scene, configuration) pair (``run_configuration``), computed in
    parallel processes where the store lacks them; in order."""
    store = open_store(store)
    tasks = [(scene, config, str(store.folder), force) for scene, config in pairs]
    return _map(_run_configuration_task, tasks, workers, progress)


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
