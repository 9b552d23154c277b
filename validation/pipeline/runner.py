"""Run a scene's models through ``models.simulate``, reusing results from the store.

Data flows one way: scene -> ``models.simulate`` -> ``SimulationResult`` -> store. The
models know nothing of scenes; this module turns a scene into their arguments.
"""

from __future__ import annotations

import functools
import os
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

import models
from models import LINEAR_MODELS, rsm_linear
from models.result import SimulationResult
from validation.pipeline import accuracy, cost, verification
from validation.pipeline.configuration import Configuration, resolved, scene_configuration, simulate_arguments
from validation.pipeline.execution import Execution, Lost, run_tasks
from validation.pipeline.scene import Scene, load_scene, parse_models
from validation.pipeline.store import MemoryStore, ResultStore, Store, code_versions, content_key, default_store_folder
from validation.support.progress import Progress


#: Models whose divergence is never physical: their runs at default settings are refined on trouble.
NONLINEAR_MODELS = tuple(name for name in models.MODEL_MODULES if name not in LINEAR_MODELS)
#: Refinements a nonlinear run at default settings gets when it is in numerical trouble or
#: not verified.
MAX_REFINEMENTS = 3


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
        being verified (default settings of a nonlinear model, up to ``MAX_REFINEMENTS``).
    lost : bool
        The run was lost with its worker after its retry (``run_scenes``): ``result`` is a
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
    lost: bool = False


def result_content(scene: Scene, config: Configuration | str) -> dict[str, Any]:
    """Everything a result depends on, hashed into its store key.

    The scene's physics and run grid, the model and its resolved configuration (a model name
    means the scene's own configuration), the scene's Newton tolerance for the Exudyn
    models, and the code versions (``validation.pipeline.store.code_versions``). Not the
    scene's name, description, model list, tip outputs, tolerance or verification settings,
    so scenes that differ only in those share results (the ``shape`` output, the terms and
    the initial state are among the model's options).
    """
    if isinstance(config, str):
        config = scene_configuration(config, scene)
    config = resolved(config, scene)
    beam, options = simulate_arguments(scene, config)
    return {
        "beam": asdict(beam),
        "hub": asdict(scene.hub),
        "end_time": scene.run.end_time,
        "output_step": scene.run.output_step,
        "model": config.model,
        "options": options,
        "versions": code_versions(),
    }


def open_store(store: Store | str | os.PathLike | None) -> Store:
    """The store itself, a ``ResultStore`` of a folder, or of the default folder (None)."""
    if store is None or isinstance(store, (str, os.PathLike)):
        return ResultStore(default_store_folder() if store is None else store)
    return store


def prepared_store(store: ResultStore | str | os.PathLike | None) -> ResultStore:
    """``open_store``, checked to be readable and writable and cleaned of what killed
    writers left (``ResultStore.check``, ``clean``): for commands, before they compute."""
    store = open_store(store)
    store.check()
    store.clean()
    return store


def run_configuration(
    scene: Scene, config: Configuration, store: Store | str | os.PathLike | None, force: bool = False
) -> tuple[SimulationResult, bool, str]:
    """The result of ``config`` on ``scene`` from ``store`` (``open_store``), computed and
    stored if absent.

    Returns
    -------
    tuple
        (result, cached, key).
    """
    store = open_store(store)
    content = result_content(scene, config)
    key = content_key(content)
    result = None if force else store.get(key)
    if result is not None:
        return result, True, key
    beam, options = simulate_arguments(scene, resolved(config, scene))
    # models.simulate looked up at call time, so tests can replace it; the budget is no option of the key.
    result = models.simulate(
        config.model, beam, scene.hub.motion(), scene.run.end_time, scene.run.output_step, **options,
        max_steps=cost.step_budget(scene, config),
    )
    if result.solver_stats.get("max_steps_reached"):  # the run concluded nothing: never stored
        return cost.budget_failure(scene, result), False, key
    store.put(key, result, content)
    return result, False, key


def critical_speed(scene: Scene, name: str) -> float | None:
    """theta'_cr (rad/s) of model ``name`` on ``scene`` with the terms it keeps there; None for
    a model without one (the Exudyn models, rsm-stiffened; ``rsm_linear.critical_speed``)."""
    if name not in LINEAR_MODELS:
        return None
    return rsm_linear.critical_speed(scene.beam, scene.discretisation.segments,
                                     models.default_terms(name) if scene.run.terms is None else scene.run.terms)


def check_cost(scene: Scene, names: Sequence[str]) -> None:
    """Refuse, before anything runs, a scene whose default run of a model in ``names`` is
    over ``run.max_cost`` (ValueError naming the key; ``validation.pipeline.cost``)."""
    for name in names:
        cost.check(scene, scene_configuration(name, scene))


def run_model(scene: Scene, name: str, store: Store | str | os.PathLike | None, force: bool = False) -> ModelRun:
    """Run one model on ``scene``: as configured, or to the scene's tolerance; with its error.

    With ``scene.run.tolerance`` set, ``validation.pipeline.accuracy.choose`` searches the
    model's ladder (each configuration through the store) on the scene's outputs. Without,
    the scene's configuration runs and is verified (``validation.pipeline.verification``)
    unless ``run.verify`` is false. A nonlinear model (whose reference is the continuum
    beam) is refined while it fails or diverges numerically (step halved) or is not
    verified (its knob with the largest estimate, or without one, refined), at most
    ``MAX_REFINEMENTS`` times, within the cost of one run and ``SEARCH_BUDGET`` run.max_cost
    over all (``verification.refine_until``); the linear models keep the scene's
    configuration (the paper's scenes pin its n = 20).
    """
    store = open_store(store)
    hub = scene.hub.motion()
    critical = critical_speed(scene, name)
    cached: dict[Configuration, bool] = {}

    def run(config: Configuration) -> SimulationResult:
        result, hit, _ = run_configuration(scene, config, store, force)
        cached.setdefault(config, hit)
        return result

    def trouble(result: SimulationResult) -> bool:
        return verification.numerical_trouble(result, name, critical, hub)

    def seconds(config: Configuration) -> float:
        return cost.estimate(scene, config).seconds

    def affordable(config: Configuration) -> bool:
        return seconds(config) <= scene.run.max_cost

    budget = accuracy.SEARCH_BUDGET * scene.run.max_cost
    config = resolved(scene_configuration(name, scene), scene)
    if scene.run.tolerance is not None:
        choice = accuracy.choose(config, scene.run.tolerance, scene.tip_outputs, run, trouble, affordable, seconds,
                                 budget)
        # judged against run.verify_bound, as every run is; the search met (or not) the tolerance
        checked = choice.verification.against(scene.run.verify_bound) if choice.verification else None
        return ModelRun(
            model=name, result=choice.result, cached=all(cached.values()),
            key=content_key(result_content(scene, choice.configuration)),
            configuration=choice.configuration, choice=choice.summary(),
            estimated_error=choice.estimated_error, verified=checked is not None and checked.verified,
            divergence=verification.divergence(choice.result, name, critical, hub),
            verification=checked.summary() if checked else None,
        )
    outcome = verification.refine_until(
        config, run, scene.tip_outputs, scene.run.verify_bound,
        refinements=MAX_REFINEMENTS if name in NONLINEAR_MODELS else 0, trouble=trouble, affordable=affordable,
        estimate=scene.run.verify, budget=budget, cost=seconds)
    checked = outcome.verification
    return ModelRun(
        model=name, result=outcome.result, cached=cached[outcome.configuration],
        key=content_key(result_content(scene, outcome.configuration)), configuration=outcome.configuration,
        estimated_error=checked.estimated_error if checked else None,
        verified=checked.verified if checked else None,
        divergence=verification.divergence(outcome.result, name, critical, hub),
        verification=checked.summary() if checked else None,
        refinements=outcome.given_up,
    )


def run_models(
    scene: Scene,
    models_to_run: Sequence[str] | None = None,
    *,
    store: Store | str | os.PathLike | None = None,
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
    check_cost(scene, names)
    store = open_store(store)
    runs = {}
    for name in names:
        if progress is not None:
            progress.start(f"{scene.name} / {name}")
        runs[name] = run_model(scene, name, store, force)
        if progress is not None:
            progress.advance()
    return runs


class _Missing(Exception):
    """A result the client's store does not have: the call goes to a worker."""


@dataclass
class _Probe:
    """The client's store, read-only: what a call finds, or ``_Missing`` at its first miss."""

    store: Store
    found: dict[str, SimulationResult] = field(default_factory=dict)

    def get(self, key: str) -> SimulationResult:
        result = self.store.get(key)
        if result is None:
            raise _Missing(key)
        self.found[key] = result
        return result

    def put(self, key: str, result: SimulationResult, content: dict[str, Any]) -> None:
        raise _Missing(key)


@dataclass(frozen=True)
class _StoredCall:
    call: Callable[[Any], Any]
    found: dict[str, SimulationResult]


def _on_worker(task: _StoredCall) -> tuple[Any, list, dict[str, str]]:
    """A call against an in-memory store seeded with what the client found; its value, the
    results it added (for the client to store) and the code versions that computed them."""
    memory = MemoryStore(dict(task.found))
    value = task.call(memory)
    return value, memory.added, code_versions()


def run_through_store(
    calls: Sequence[Callable[[Store], Any]],
    store: Store | str | os.PathLike | None = None,
    *,
    force: bool = False,
    execution: Execution | None = None,
    progress: Progress | None = None,
) -> list[Any]:
    """``[call(store) for call in calls]``, computed where ``execution`` says; the client
    alone writes ``store`` (``open_store``).

    Each call (picklable, such as ``functools.partial(run_model, scene, name, force=force)``)
    takes a store and reads and writes its results through it. Unless ``force``, a call is
    first made on the client against the store, read-only: if everything it asks for is
    stored it is answered there and sent nowhere. Otherwise it runs on a worker
    (``validation.pipeline.execution.run_tasks``) against a ``MemoryStore`` seeded with
    what the client found; the worker sends back its value and the results it computed,
    and the client stores them as each task finishes, so an interrupt loses only the runs
    in flight.

    Returns
    -------
    list
        The values in order; a ``validation.pipeline.execution.Lost`` where a task was lost
        with its worker after its retry (nothing of it is stored).

    Raises
    ------
    ValueError
        If a worker runs different code than the client (``code_versions``): its results
        would be stored under the client's keys.
    """
    store = open_store(store)
    values: list[Any] = [None] * len(calls)
    sent: list[tuple[int, _StoredCall]] = []
    for index, call in enumerate(calls):
        found: dict[str, SimulationResult] = {}
        if not force:
            probe = _Probe(store)
            try:
                values[index] = call(probe)
            except _Missing:
                found = probe.found
            else:
                if progress is not None:
                    progress.advance()
                continue
        sent.append((index, _StoredCall(call, found)))

    def keep(position: int, outcome: tuple[Any, list, dict[str, str]]) -> None:
        value, added, versions = outcome
        if versions != code_versions():
            changed = sorted(k for k in versions if versions[k] != code_versions().get(k))
            raise ValueError(f"a worker runs other code than this client ({', '.join(changed)}: "
                             f"{versions[changed[0]]!r} against {code_versions()[changed[0]]!r}); install the "
                             "same version of the project on every worker")
        for key, result, content in added:
            store.put(key, result, content)
        values[sent[position][0]] = value

    outcomes = run_tasks(_on_worker, [task for _, task in sent], execution, on_done=keep, progress=progress)
    for (index, _), outcome in zip(sent, outcomes):
        if isinstance(outcome, Lost):
            values[index] = outcome
    return values


def failed_result(model: str, reason: str) -> SimulationResult:
    """A ``failed`` result with no samples for a run that concluded nothing (never stored)."""
    empty = np.zeros(0)
    return SimulationResult(model=model, time=empty, tip_transverse=empty, tip_axial=empty, status="failed",
                            diverged_at=None, wall_time_s=0.0, steps=0, message=reason)


def run_scenes(
    scenes: Sequence[Scene],
    *,
    store: Store | str | os.PathLike | None = None,
    force: bool = False,
    progress: Progress | None = None,
    execution: Execution | None = None,
) -> list[dict[str, ModelRun]]:
    """Run every scene's models where ``execution`` says (``run_through_store``); the results
    are those of ``run_models`` per scene, in order. Each (scene, model) run is one task, so
    the slowest runs do not queue behind each other. A run lost with its worker is a
    ``failed`` ModelRun with the reason as its message (not stored)."""
    for scene in scenes:
        check_cost(scene, scene.run.models)
    pairs = [(scene, name) for scene in scenes for name in scene.run.models]
    calls = [functools.partial(run_model, scene, name, force=force) for scene, name in pairs]
    runs = iter(run_through_store(calls, store, force=force, execution=execution, progress=progress))
    out = []
    for scene in scenes:
        scene_runs = {}
        for name in scene.run.models:
            run = next(runs)
            if isinstance(run, Lost):
                config = resolved(scene_configuration(name, scene), scene)
                run = ModelRun(model=name, result=failed_result(name, run.reason), cached=False,
                               key=content_key(result_content(scene, config)), configuration=config, lost=True)
            scene_runs[name] = run
        out.append(scene_runs)
    return out


def _result(scene: Scene, config: Configuration, store: Store, force: bool) -> SimulationResult:
    return run_configuration(scene, config, store, force)[0]


def run_configurations(
    pairs: Sequence[tuple[Scene, Configuration]],
    store: Store | str | os.PathLike | None = None,
    *,
    force: bool = False,
    progress: Progress | None = None,
    execution: Execution | None = None,
) -> list[SimulationResult]:
    """The results of every (scene, configuration) pair (``run_configuration``), computed
    where ``execution`` says where the store lacks them; in order. A run lost with its
    worker is a ``failed`` result (not stored)."""
    calls = [functools.partial(_result, scene, config, force=force) for scene, config in pairs]
    results = run_through_store(calls, store, force=force, execution=execution, progress=progress)
    return [failed_result(config.model, r.reason) if isinstance(r, Lost) else r
            for (_, config), r in zip(pairs, results)]


def run_scene(
    scene: Scene | str | os.PathLike,
    models: Sequence[str] | None = None,
    *,
    store: Store | str | os.PathLike | None = None,
    force: bool = False,
) -> dict[str, SimulationResult]:
    """Run a scene (a ``Scene``, a bundled name or a TOML path) with the results store.

    Parameters
    ----------
    scene : Scene, str or path
        The scene, or what ``load_scene`` takes.
    models : sequence of str, optional
        Models to run; default the scene's ``run.models``.
    store : Store, folder or None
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
