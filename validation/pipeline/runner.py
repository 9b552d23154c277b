"""The runner: every model run and configuration of the suite, through one results store.

Data flows one way: scene -> plan (``validation.pipeline.plan``) -> ``models.simulate`` ->
``SimulationResult`` -> store. The models know nothing of scenes; a ``Runner`` turns a
scene's plans into their arguments, verifies and refines what they return, and computes
where its ``Execution`` says, the client alone writing the store.
"""

from __future__ import annotations

import functools
import math
import os
from collections.abc import Callable, Sequence
from dataclasses import asdict, dataclass, field, replace
from typing import Any

import numpy as np

import models
from models.result import SimulationResult
from validation.pipeline import accuracy, cost, verification
from validation.pipeline.advice import advise
from validation.pipeline.configuration import Configuration, resolved, scene_configuration, simulate_arguments
from validation.pipeline.execution import Execution, Lost, run_tasks, start_workers
from validation.pipeline.model_run import ModelRun
from validation.pipeline.plan import Plan, plans
from validation.pipeline.scene import Scene, load_scene
from validation.pipeline.store import MemoryStore, ResultStore, Store, code_versions, content_key, default_store_folder
from validation.pipeline.summary import SceneResults, scene_summary
from validation.support.progress import Progress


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
        # the tables' rows, not their paths: a moved scene keeps its results, an edited table does not
        "hub": {k: v for k, v in asdict(scene.hub).items() if k not in ("table", "torque_table")},
        "end_time": scene.run.end_time,
        "output_step": scene.run.output_step,
        "model": config.model,
        "options": options,
        "versions": code_versions(),
    }


def stored_result(scene: Scene, config: Configuration, store: Store, force: bool = False
                  ) -> tuple[SimulationResult, bool, str]:
    """The result of ``config`` on ``scene`` from ``store``, computed and stored if absent (or
    if ``force``); a run its step budget stopped concluded nothing and is not stored.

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
    beam, options = simulate_arguments(scene, resolved(config, scene))
    # models.simulate looked up at call time, so tests can replace it; the budget is no option of the key.
    result = models.simulate(
        config.model, beam, scene.hub.motion(), scene.run.end_time, scene.run.output_step, **options,
        max_steps=cost.step_budget(scene, config),
    )
    if result.solver_stats.get("max_steps_reached"):
        return cost.budget_failure(scene, result), False, key
    store.put(key, result, content)
    return result, False, key


def _model_run(plan: Plan, store: Store, force: bool) -> ModelRun:
    """Run one plan: as configured, or to the scene's tolerance; with its error.

    With ``run.tolerance`` set, ``accuracy.choose`` searches the model's ladder on the
    scene's outputs. Without, the plan's configuration runs and is verified unless
    ``run.verify`` is false; it is refined while it fails, diverges numerically, leaves its
    integrator or is not verified, at most ``plan.refinements`` times, in the knobs
    ``plan.refiner`` allows, within the cost of one run and ``plan.budget`` over all
    (``verification.refine_until``).
    """
    scene, name = plan.scene, plan.model
    cached: dict[Configuration, bool] = {}

    def run(config: Configuration) -> SimulationResult:
        result, hit, _ = stored_result(scene, config, store, force)
        cached.setdefault(config, hit)
        return result

    def key(config: Configuration) -> str:
        return content_key(result_content(scene, config))

    if scene.run.tolerance is not None:
        choice = accuracy.choose(plan.configuration, scene.run.tolerance, scene.tip_outputs, run, plan.trouble,
                                 plan.affordable, plan.seconds, plan.budget)
        # judged against run.verify_bound, as every run is; the search met (or not) the tolerance
        checked = choice.verification.against(scene.run.verify_bound) if choice.verification else None
        return ModelRun(
            model=name, result=choice.result, cached=all(cached.values()), key=key(choice.configuration),
            configuration=choice.configuration, choice=choice.summary(),
            estimated_error=choice.estimated_error, verified=checked is not None and checked.verified,
            divergence=plan.divergence(choice.result), verification=checked.summary() if checked else None,
            planned=plan.configuration, advice=advise(choice.configuration, checked, scene.run.verify_bound),
            diverged_at_error=checked.diverged_at_error if checked else None,
        )
    outcome = verification.refine_until(
        plan.configuration, run, scene.tip_outputs, scene.run.verify_bound, refinements=plan.refinements,
        trouble=plan.trouble, affordable=plan.affordable, refiner=plan.refiner, estimate=scene.run.verify,
        budget=plan.budget, cost=plan.seconds,
        least_peak=verification.least_peaks(scene.beam.hub_radius + scene.beam.length, scene.tip_outputs))
    checked = outcome.verification
    return ModelRun(
        model=name, result=outcome.result, cached=cached[outcome.configuration], key=key(outcome.configuration),
        configuration=outcome.configuration, estimated_error=checked.estimated_error if checked else None,
        verified=checked.verified if checked else None, divergence=plan.divergence(outcome.result),
        verification=checked.summary() if checked else None, refinements=outcome.given_up,
        planned=plan.configuration,
        advice=advise(outcome.configuration, checked, scene.run.verify_bound, outcome.stopped),
        diverged_at_error=checked.diverged_at_error if checked else None,
    )


def failed_result(model: str, reason: str) -> SimulationResult:
    """A ``failed`` result with no samples for a run that concluded nothing (never stored)."""
    empty = np.zeros(0)
    return SimulationResult(model=model, time=empty, tip_transverse=empty, tip_axial=empty, status="failed",
                            diverged_at=None, wall_time_s=0.0, steps=0, message=reason)


def open_store(store: Store | str | os.PathLike | None) -> Store:
    """The store itself, or a ``ResultStore`` of a folder (None: the default folder), checked to
    be readable and writable and cleaned of what killed writers left (``ResultStore.check``,
    ``clean``)."""
    if store is not None and not isinstance(store, (str, os.PathLike)):
        return store
    opened = ResultStore(default_store_folder() if store is None else store)
    opened.check()
    opened.clean()
    return opened


def stored_keys(folder: str | os.PathLike | None) -> frozenset[str]:
    """The keys in the store at ``folder`` (None: the default one), read only: a missing store
    stays missing (for a command's cost check before it prepares anything)."""
    return frozenset(entry["key"] for entry in ResultStore(default_store_folder() if folder is None else folder).entries())


@dataclass(frozen=True)
class Runner:
    """Runs scenes and configurations through one results store, where ``execution`` says.

    Every result is looked up in ``store`` first and computed only if absent (or if
    ``force``). Work goes to ``execution`` (default: local processes, one per core; one
    worker: this process); a call whose results are all stored is answered on the client
    and sent nowhere. Workers compute against a ``MemoryStore`` seeded with what the
    client found and send back what they computed; the client alone writes ``store``, as
    each task finishes, so an interrupt loses only the runs in flight.

    Parameters
    ----------
    store : Store
        The results store (``Runner.open`` opens a folder).
    execution : Execution, optional
        Where computations run (``validation.pipeline.execution``).
    force : bool
        Recompute and replace stored results.
    """

    store: Store
    execution: Execution | None = None
    force: bool = False

    @classmethod
    def open(cls, store: Store | str | os.PathLike | None = None, *, execution: Execution | None = None,
             force: bool = False) -> Runner:
        """A runner on ``store`` (a Store, a folder, or None: ``$ROTBEAM_STORE`` or ``.store/``; ``open_store``)."""
        return cls(open_store(store), execution, force)

    def result(self, scene: Scene, config: Configuration) -> SimulationResult:
        """The result of ``config`` on ``scene``, in this process (``stored_result``)."""
        return stored_result(scene, config, self.store, self.force)[0]

    def model(self, plan: Plan) -> ModelRun:
        """One plan's run, verified (and refined), in this process."""
        return _model_run(plan, self.store, self.force)

    def map(self, calls: Sequence[Callable[[Runner], Any]], progress: Progress | None = None,
            labels: Sequence[str] | None = None, on_value: Callable[[int, Any], None] | None = None) -> list[Any]:
        """``[call(runner) for call in calls]``, computed where ``execution`` says.

        Each call (picklable, such as ``functools.partial(f, scene)`` with ``f(scene, runner)``)
        gets a runner of this process on the store it may use. Unless ``force``, a call is
        first made on the client against the store, read-only: if everything it asks for is
        stored it is answered there. Otherwise it runs on a worker (``execution.run_tasks``;
        ``labels`` name the calls on the progress line). ``on_value(index, value)`` is called
        on the client as each value comes (in the batches ``run_tasks`` hands on), after its
        results are stored; for a task lost with its worker (a ``Lost`` value), once every
        task has ended.

        Returns
        -------
        list
            The values in order; a ``validation.pipeline.execution.Lost`` where a task was
            lost with its worker after its retry (nothing of it is stored).

        Raises
        ------
        ValueError
            If a worker runs different code than the client (``code_versions``): its results
            would be stored under the client's keys.
        """
        values: list[Any] = [None] * len(calls)
        sent: list[tuple[int, _StoredCall]] = []

        def arrived(index: int, value: Any) -> None:
            values[index] = value
            if on_value is not None:
                on_value(index, value)

        for index, call in enumerate(calls):
            found: dict[str, SimulationResult] = {}
            if not self.force:
                probe = _Probe(self.store)
                try:
                    value = call(Runner(probe, _HERE))
                except _Missing:
                    found = probe.found
                else:
                    if progress is not None:
                        progress.advance()
                    arrived(index, value)
                    continue
            if not sent:  # the first call a worker must make: its workers start while the rest are looked up
                start_workers(self.execution, len(calls) - index)
            sent.append((index, _StoredCall(call, found, self.force)))

        def keep(batch: list[tuple[int, tuple[Any, list, dict[str, str]]]]) -> None:
            # one write for what the batch added (a store commit costs as much as 50 results)
            for _, (_, _, versions) in batch:
                _check_versions(versions)
            self.store.put_many([item for _, (_, added, _) in batch for item in added])
            for position, (value, _, _) in batch:
                arrived(sent[position][0], value)

        outcomes = run_tasks(_on_worker, [task for _, task in sent], self.execution, on_done=keep,
                             progress=progress, labels=None if labels is None else [labels[i] for i, _ in sent])
        for (index, _), outcome in zip(sent, outcomes):
            if isinstance(outcome, Lost):
                arrived(index, outcome)
        return values

    def configurations(self, pairs: Sequence[tuple[Scene, Configuration]], progress: Progress | None = None,
                       labels: Sequence[str] | None = None) -> list[SimulationResult]:
        """The results of every (scene, configuration) pair, in order (``labels`` name them on the
        progress line); a run lost with its worker is a ``failed`` result (not stored)."""
        results = self.map([functools.partial(_result_call, scene, config) for scene, config in pairs], progress,
                           labels)
        return [failed_result(config.model, r.reason) if isinstance(r, Lost) else r
                for (_, config), r in zip(pairs, results)]

    def planned(self, scene_plans: Sequence[dict[str, Plan]], progress: Progress | None = None,
                on_scene: Callable[[int, dict[str, ModelRun]], None] | None = None) -> list[dict[str, ModelRun]]:
        """The runs of every plan (``{model: Plan}`` per scene, ``plan.plans``), each (scene,
        model) one task so the slowest runs do not queue behind each other; ``on_scene(index,
        runs)`` is called as each scene's last run comes. A run lost with its worker is a
        ``failed`` ModelRun with the reason as its message (not stored)."""
        flat = [(group, plan) for group, plans_of in enumerate(scene_plans) for plan in plans_of.values()]
        members: list[list[int]] = [[] for _ in scene_plans]
        for index, (group, _) in enumerate(flat):
            members[group].append(index)
        runs: dict[int, ModelRun] = {}
        left = [len(plans_of) for plans_of in scene_plans]
        out: list[dict[str, ModelRun]] = [{} for _ in scene_plans]

        def found(index: int, value: ModelRun | Lost) -> None:
            group, plan = flat[index]
            runs[index] = value if not isinstance(value, Lost) else ModelRun(
                model=plan.model, result=failed_result(plan.model, value.reason), cached=False,
                key=content_key(result_content(plan.scene, plan.configuration)), configuration=plan.configuration,
                lost=True)
            left[group] -= 1
            if left[group] == 0:
                out[group] = {flat[i][1].model: runs[i] for i in members[group]}
                if on_scene is not None:
                    on_scene(group, out[group])

        computed = self._prefetch([plan for _, plan in flat], progress)

        def arrived(index: int, value: ModelRun | Lost) -> None:
            # a run its own prefetch computed was computed by this call, though its task read it stored
            found(index, replace(value, cached=False) if isinstance(value, ModelRun) and value.key in computed
                  else value)

        self.map([functools.partial(_model_call, plan) for _, plan in flat], progress,
                 [f"{plan.scene.name} / {plan.model}" for _, plan in flat], arrived)
        return out

    def _prefetch(self, plans: Sequence[Plan], progress: Progress | None) -> frozenset[str]:
        """Where free local cores outnumber the plans (each plan's task runs its run and
        companions one by one), compute the plans' runs and planned companions the store lacks
        first, as tasks of their own, longest first, so the plans' tasks find them stored; the
        keys computed. A core is free when the load average leaves it (this process's own
        counts as free): on a loaded machine the spawned workers would only add their start.
        Not with ``force`` (they would be recomputed) nor on a Dask cluster (its workers are no
        free cores here)."""
        execution = self.execution or Execution()
        if self.force or execution.scheduler is not None:
            return frozenset()
        verified = [p for p in plans if p.scene.run.verify and p.scene.run.tolerance is None]
        pairs = [(p.scene, c, p.seconds(c), content_key(result_content(p.scene, c))) for p in verified
                 for c in (p.configuration, *(c for c in p.companions if p.affordable(c)))]
        pairs = [pair for pair in pairs if self.store.get(pair[3]) is None]
        free = 1 + max(0, (os.cpu_count() or 1) - math.ceil(os.getloadavg()[0]))
        if min(execution.local_processes(len(pairs)), free) <= len(plans):
            return frozenset()
        pairs.sort(key=lambda pair: -pair[2])
        if progress is not None:
            progress.grow(len(pairs))
        self.configurations([(scene, config) for scene, config, _, _ in pairs], progress,
                            [f"{scene.name} / {config.label()}" for scene, config, _, _ in pairs])
        return frozenset(key for _, _, _, key in pairs)

    def scenes(self, scenes: Sequence[Scene], models_to_run: Sequence[str] | None = None,
               progress: Progress | None = None) -> list[dict[str, ModelRun]]:
        """The runs of ``models_to_run`` (default each scene's ``run.models``) on every scene,
        ``{model: ModelRun}`` per scene in order; every plan is made (and its cost checked,
        ``plan.plan``) before anything runs."""
        return self.planned([plans(scene, models_to_run) for scene in scenes], progress)

    def gather(self, scenes: Sequence[Scene], progress: Progress | None = None) -> list[SceneResults]:
        """``scenes`` with their runs and summaries (``summary.scene_summary``)."""
        runs = self.scenes(scenes, progress=progress)
        return [SceneResults(scene, scene_runs, scene_summary(scene, scene_runs))
                for scene, scene_runs in zip(scenes, runs)]


#: Where a worker's own runner computes: in its process.
_HERE = Execution(workers=1)


def _check_versions(versions: dict[str, str]) -> None:
    if versions != code_versions():
        changed = sorted(k for k in versions if versions[k] != code_versions().get(k))
        raise ValueError(f"a worker runs other code than this client ({', '.join(changed)}: "
                         f"{versions[changed[0]]!r} against {code_versions()[changed[0]]!r}); install the "
                         "same version of the project on every worker")


def _result_call(scene: Scene, config: Configuration, runner: Runner) -> SimulationResult:
    return runner.result(scene, config)


def _model_call(plan: Plan, runner: Runner) -> ModelRun:
    return runner.model(plan)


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

    def put_many(self, items: Sequence[tuple[str, SimulationResult, dict[str, Any]]]) -> None:
        raise _Missing(items[0][0])


@dataclass(frozen=True)
class _StoredCall:
    call: Callable[[Runner], Any]
    found: dict[str, SimulationResult]
    force: bool


def _on_worker(task: _StoredCall) -> tuple[Any, list, dict[str, str]]:
    """A call on a runner of this process over an in-memory store seeded with what the client
    found; its value, the results it added (for the client to store) and the code versions
    that computed them."""
    memory = MemoryStore(dict(task.found))
    value = task.call(Runner(memory, _HERE, task.force))
    return value, memory.added, code_versions()


def run_scene(
    scene: Scene | str | os.PathLike,
    models: Sequence[str] | None = None,
    *,
    store: Store | str | os.PathLike | None = None,
    force: bool = False,
) -> dict[str, SimulationResult]:
    """Run a scene (a ``Scene``, a bundled name or a TOML path) through the results store, on
    every core: ``{model_name: SimulationResult}`` (``Runner.scenes``).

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
    """
    if not isinstance(scene, Scene):
        scene = load_scene(scene)
    (runs,) = Runner.open(store, force=force).scenes([scene], models)
    return {name: run.result for name, run in runs.items()}
