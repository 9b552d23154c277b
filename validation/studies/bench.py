"""Work-precision benchmark: ``python -m validation bench [--json] [--quick] [--out DIR]``.

For each model, the knobs that set its cost (integrator and tolerance or step; segments n
or ANCF elements; the linear models' reduced basis) are swept on ``fig4-wf2`` and on the
tip-mass scene ``fig6-wf2``. Each point is run ``repeats`` times in this process, one after
the other (never in parallel, so runs do not compete for the 2 cores); the median solve
time (``SimulationResult.wall_time_s``) and the median build time (``build_time_s``,
model caches cleared before every run) are recorded with the steps and the error.

Error of a run: max over time of |y - y_ref| / max |y_ref| for y = eta_B
(``error_transverse``) and y = xi_B - xi_B(0) (``error_axial``), ``validation.pipeline.accuracy``.

References (not timed: computed through the results store, so a second bench run reuses
them, one scene per local process, ``validation.pipeline.execution``):

* linear physics: the full linear model at the scene's n = 20, Radau with rtol 1e-10
  (every swept point has rtol >= 1e-8). Its own error is estimated by its distance to an
  independent integrator, the paper's RK4 at its stability step (the ``rsm RK4`` row).
  rsm-stiffened's points are measured against the same reference of its own equations
  (``stiffened``), whose distance to the nonlinear reference is the first-order model's
  error as a model of the real beam (``distance_to_nonlinear``).
* nonlinear physics: ANCF, step halved from 2.5 ms and then elements doubled from 16 until
  the tip response (both outputs) changes by less than ``reference_change`` (1e-6; quick:
  1e-5) of its peak; its estimated error is the last change of each knob, added. The
  rigid segment chain at large n (``chain_check``) on the same step is the cross-check.

Verification cost: on ``fig4-wf2`` (the window in quick form), the solve time of each model's
default run and of its verification companions, side by side (``verification``).

Campbell diagram (``campbell``): the wall time of ``validation.studies.campbell.campbell``
for every model at ``campbell_rates`` rates (0 to 3 omega_1(0)) and 3 modes on ``fig4-wf2``,
from an empty results store (identification runs on every core), against
``CAMPBELL_TARGET_S`` (full form: 25 rates).

Scaling: solve time of each model's default integrator (and the linear model's 4-mode
reduced basis) against n (segments, or elements) from 10 to 1280 on a short window of
``fig4-wf2``, with the log-log slope (least squares) over the whole range, over the last
four points, and of build plus solve time; a series whose next point would exceed
``SCALING_BUDGET_S`` stops there (recorded as ``over budget``).

Throughput (``throughput``): a hub rate x tip mass sweep of rsm and chain runs on a window of
``fig4-wf2`` (40 points; quick: 8), each point a scene run through the sweep's execution
layer from an empty store, on 1 and 2 local processes and on a 2-worker local Dask cluster:
points per second (median of ``repeats`` whole sweeps), the scaling efficiency (2 processes
against 1, per process) and Dask's overhead per point against 2 local processes. The local
times include starting the worker processes, as each ``sweep`` command does; the Dask
cluster is started and warmed up before.

Outputs: ``DIR/bench.json`` (everything), ``DIR/bench.csv`` (one row per point),
``DIR/scaling.csv``; ``--json`` prints the JSON. The report draws the work-precision
diagram, the Pareto fronts and the scaling plot from ``bench.json``.
"""

from __future__ import annotations

import datetime as _dt
import functools
import math
import os
import statistics
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any

import numpy as np
import pandas as pd

from models import LINEAR_MODELS, rsm_linear, rsm_matrices, rsm_reduced, segments
from models.result import SimulationResult
from validation.pipeline.accuracy import relative_error
from validation.support.outputs import OutputFolder
from validation.pipeline import verification
from validation.pipeline.configuration import Configuration, resolved, scene_configuration, simulate_configuration
# _finite: an error that cannot be measured (a failed run) is null in JSON.
from validation.support.jsonio import finite_or_none as _finite, to_json
from validation.support.provenance import describe
from validation.pipeline.execution import Execution, Lost, local_cluster
from validation.pipeline.runner import open_store, run_configuration, run_through_store
from validation.pipeline.scene import OUTPUTS, Scene, load_scene
from validation.pipeline.store import Store
from validation.pipeline.sweep import SweepSpec, parse_sweep
from validation.studies import campbell
from validation.studies.sweep import run_sweep

#: Targets of issue 5 (relative error of the peak; seconds of solve time).
RSM_TARGET_ERROR = 1e-4
RSM_TARGET_SPEEDUP = 100.0
NONLINEAR_TARGET_ERROR = 1e-3
NONLINEAR_TARGET_SOLVE_S = 0.5
#: Campbell diagram of the four models at 25 rates (issue 11), s of wall time.
CAMPBELL_TARGET_S = 30.0
#: Reference of each linear model's own equations in ``references`` (the others: ``nonlinear``).
LINEAR_REFERENCES = {"rsm": "linear", "rsm-stiffened": "stiffened"}


@dataclass(frozen=True)
class Study:
    """What one bench run measures.

    Attributes
    ----------
    scenes : tuple of str
        Bundled scenes swept.
    end_time : float or None
        Shortened simulated time, s (quick form); None: each scene's own.
    repeats : int
        Runs per point; the median is reported.
    sweep : dict
        Configurations per model (the scene's n and elements unless set).
    reference_change : float
        Stopping change of the nonlinear reference's refinement, relative to the peak.
    reference_start : Configuration
        Coarsest nonlinear reference tried (ANCF elements and step).
    chain_check : Configuration
        Chain at large n, cross-check of the nonlinear reference.
    scaling_counts : tuple of int
        n or elements of the scaling study.
    scaling_end_time : float
        Simulated time of the scaling runs, s.
    throughput_rates, throughput_tip_masses : tuple of float
        The throughput sweep's hub rates w_f (rad/s) and tip masses (kg) on ``fig4-wf2``.
    throughput_end_time : float
        Simulated time of its runs, s.
    campbell_rates : int
        Rates of the Campbell diagram timed.
    """

    scenes: tuple[str, ...]
    end_time: float | None
    repeats: int
    sweep: dict[str, tuple[Configuration, ...]]
    reference_change: float
    reference_start: Configuration
    chain_check: Configuration
    scaling_counts: tuple[int, ...]
    scaling_end_time: float
    throughput_rates: tuple[float, ...]
    throughput_tip_masses: tuple[float, ...]
    throughput_end_time: float
    campbell_rates: int


def _sweep(rtols, modal, counts, steps, stiffened) -> dict[str, tuple[Configuration, ...]]:
    rsm = [Configuration("rsm", rtol=r) for r in rtols]
    rsm += [Configuration("rsm", modes=m, rtol=r) for m in modal for r in rtols]
    rsm.append(Configuration("rsm", method="rk4"))
    return {
        "rsm": tuple(rsm),
        "rsm-stiffened": tuple(Configuration("rsm-stiffened", modes=m, rtol=r) for m, r in stiffened),
        "chain": tuple(Configuration("chain", segments=n, step=h) for n in counts["chain"] for h in steps),
        "ancf": tuple(Configuration("ancf", elements=e, step=h) for e in counts["ancf"] for h in steps),
    }


FULL = Study(
    scenes=("fig4-wf2", "fig6-wf2"),
    end_time=None,
    repeats=3,
    sweep=_sweep(
        (1e-3, 1e-4, 1e-5, 1e-6, 1e-7, 1e-8), (4, 8, 16),
        {"chain": (5, 10, 20, 40), "ancf": (2, 4, 8, 16)}, (0.02, 0.01, 0.005),
        ((None, 1e-4), (None, 1e-6), (None, 1e-7), (None, 1e-8), (4, 1e-6), (4, 1e-8)),
    ),
    reference_change=1e-6,
    reference_start=Configuration("ancf", elements=16, step=0.0025),
    chain_check=Configuration("chain", segments=160),
    scaling_counts=(10, 20, 40, 80, 160, 320, 640, 1280),
    scaling_end_time=5.0,
    throughput_rates=(0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0, 2.25),
    throughput_tip_masses=(0.0, 0.05, 0.1, 0.15, 0.2),
    throughput_end_time=10.0,
    campbell_rates=25,
)

QUICK = Study(
    scenes=("fig4-wf2", "fig6-wf2"),
    end_time=3.0,
    repeats=3,
    sweep=_sweep((1e-4, 1e-6), (8,), {"chain": (5, 10), "ancf": (2, 4)}, (0.02, 0.01), ((None, 1e-7),)),
    reference_change=1e-5,
    reference_start=Configuration("ancf", elements=8, step=0.0025),
    chain_check=Configuration("chain", segments=40),
    scaling_counts=(10, 20, 40, 80),
    scaling_end_time=1.0,
    throughput_rates=(1.0, 1.5, 2.0, 2.5),
    throughput_tip_masses=(0.0, 0.1),
    throughput_end_time=2.0,
    campbell_rates=4,
)


def _clear_model_caches() -> None:
    """Forget assembled models so every timed run pays its own build."""
    rsm_matrices.assemble.cache_clear()
    rsm_linear.highest_frequency.cache_clear()
    rsm_reduced.reduce.cache_clear()
    segments.segment_data.cache_clear()


def timed(scene: Scene, config: Configuration, repeats: int) -> tuple[SimulationResult, dict[str, Any]]:
    """Run ``config`` on ``scene`` ``repeats`` times; the last result and median times (s)."""
    runs = []
    for _ in range(repeats):
        _clear_model_caches()
        runs.append(simulate_configuration(scene, config))
    timing = {
        "solve_time_s": statistics.median(r.wall_time_s for r in runs),
        "build_time_s": statistics.median(r.build_time_s for r in runs),
        "solve_times_s": [r.wall_time_s for r in runs],
    }
    return runs[-1], timing


def _changes(a: SimulationResult, b: SimulationResult) -> float:
    return max(relative_error(a, b, out) for out in OUTPUTS)


def linear_reference(scene: Scene, store: Store, model: str = "rsm") -> tuple[SimulationResult, dict[str, Any]]:
    """The full linear model ``model`` at rtol 1e-10, and how it was made."""
    config = Configuration(model, rtol=1e-10)
    result, _, _ = run_configuration(scene, config, store)
    return result, {"configuration": config.label(), "status": result.status}


def nonlinear_reference(
    scene: Scene, store: Store, study: Study
) -> tuple[SimulationResult, dict[str, Any]]:
    """ANCF refined in step, then elements, until the change is below ``reference_change``."""
    config = study.reference_start
    current, _, _ = run_configuration(scene, config, store)
    history = [config.label()]
    estimate = {}
    for knob, refine in (("step", lambda c: replace(c, step=c.step / 2)),
                         ("elements", lambda c: replace(c, elements=c.elements * 2))):
        for _ in range(4):
            finer_config = refine(config)
            finer, _, _ = run_configuration(scene, finer_config, store)
            history.append(finer_config.label())
            change = _changes(current, finer)
            config, current = finer_config, finer
            estimate[knob] = change
            if change < study.reference_change:
                break
    check, _, _ = run_configuration(scene, replace(study.chain_check, step=config.step), store)
    return current, {
        "configuration": config.label(),
        "status": current.status,
        "refinements": history,
        "last_change_by_knob": {k: _finite(v) for k, v in estimate.items()},
        "estimated_error": _finite(sum(estimate.values())),
        "met": all(v < study.reference_change for v in estimate.values()),
        "chain_check": replace(study.chain_check, step=config.step).label(),
        "chain_check_difference": {out: _finite(relative_error(check, current, out)) for out in OUTPUTS},
    }


def _series(config: Configuration) -> str:
    """The line a point belongs to in the work-precision diagram (one per model and method)."""
    if config.model in LINEAR_MODELS:
        if config.method == "rk4":
            return f"{config.model} RK4 (paper)"
        return f"{config.model} Radau, {config.modes} modes" if config.modes else f"{config.model} Radau, full"
    if config.model == "chain":
        return f"chain n={config.segments}"
    return f"ancf {config.elements} elements"


def references(scene: Scene, store: Store, study: Study) -> dict[str, tuple[SimulationResult, dict[str, Any]]]:
    """The linear and the nonlinear reference of ``scene`` (each result and how it was made),
    and the first-order model's own reference when the study sweeps it."""
    refs = {"linear": linear_reference(scene, store), "nonlinear": nonlinear_reference(scene, store, study)}
    if "rsm-stiffened" in study.sweep:
        stiffened, info = linear_reference(scene, store, "rsm-stiffened")
        info["distance_to_nonlinear"] = {out.removeprefix("tip_"): _finite(relative_error(stiffened, refs["nonlinear"][0], out))
                                         for out in OUTPUTS}
        refs["stiffened"] = (stiffened, info)
    return refs


def measure_scene(scene: Scene, study: Study, refs: dict[str, tuple[SimulationResult, dict[str, Any]]], log
                  ) -> tuple[list[dict], dict]:
    """Every sweep point of ``scene`` against its references (``references``); rows and the
    references' records."""
    rows = []
    for model, configs in study.sweep.items():
        reference = refs[LINEAR_REFERENCES.get(model, "nonlinear")][0]
        for config in configs:
            result, timing = timed(scene, config, study.repeats)
            errors = {f"error_{out.removeprefix('tip_')}": relative_error(result, reference, out) for out in OUTPUTS}
            rows.append({
                "scene": scene.name, "model": model, "series": _series(config), "label": config.label(),
                **{k: config.knobs().get(k) for k in ("segments", "elements", "step", "method", "rtol", "modes")},
                "status": result.status, "steps": result.steps, **timing,
                **{k: _finite(v) for k, v in errors.items()},
            })
            log(f"{scene.name:10s} {config.label():32s} {result.status:8s} solve {timing['solve_time_s']:8.3f} s "
                f"error {errors['error_transverse']:.2e} / {errors['error_axial']:.2e}")
    if "rsm" in study.sweep:
        # The paper's RK4 as an independent check of the linear reference.
        rk4 = next(r for r in rows if r["scene"] == scene.name and r["series"] == "rsm RK4 (paper)")
        refs["linear"][1]["distance_to_rk4"] = {"transverse": rk4["error_transverse"], "axial": rk4["error_axial"]}
    return rows, {kind: info for kind, (_, info) in refs.items()}


def pareto(rows: list[dict], error: str = "error_transverse") -> list[dict]:
    """Points of ``rows`` not beaten in both solve time and ``error`` (status ok only)."""
    points = sorted((r for r in rows if r["status"] == "ok" and r[error] is not None),
                    key=lambda r: (r["solve_time_s"], r[error]))
    front, best = [], math.inf
    for row in points:
        if row[error] < best:
            front.append(row)
            best = row[error]
    return front


def _worst_error(row: dict) -> float:
    values = [row["error_transverse"], row["error_axial"]]
    return math.inf if None in values else max(values)


def targets(rows: list[dict]) -> dict[str, Any]:
    """The issue's targets on ``fig4-wf2`` from the measured rows (both outputs count)."""
    fig4 = [r for r in rows if r["scene"] == "fig4-wf2" and r["status"] == "ok"]

    def fastest(model: str, bound: float, exclude: str | None = None) -> dict | None:
        hits = [r for r in fig4 if r["model"] == model and r["series"] != exclude and _worst_error(r) <= bound]
        return min(hits, key=lambda r: r["solve_time_s"]) if hits else None

    out: dict[str, Any] = {}
    rk4 = next((r for r in fig4 if r["series"] == "rsm RK4 (paper)"), None)
    best = fastest("rsm", RSM_TARGET_ERROR, exclude="rsm RK4 (paper)")
    if rk4 is not None and best is not None:
        ratio = rk4["solve_time_s"] / best["solve_time_s"]
        out["rsm_speedup_over_rk4"] = {
            "error_bound": RSM_TARGET_ERROR, "fastest": best["label"], "solve_time_s": best["solve_time_s"],
            "rk4_solve_time_s": rk4["solve_time_s"], "rk4_error": _worst_error(rk4), "ratio": ratio,
            "target": RSM_TARGET_SPEEDUP,
            "met": ratio >= RSM_TARGET_SPEEDUP and _worst_error(rk4) <= RSM_TARGET_ERROR,
        }
    for model in ("chain", "ancf"):
        hit = fastest(model, NONLINEAR_TARGET_ERROR)
        out[f"{model}_solve_time_at_1e-3"] = {
            "error_bound": NONLINEAR_TARGET_ERROR, "target_s": NONLINEAR_TARGET_SOLVE_S,
            "fastest": hit["label"] if hit else None,
            "solve_time_s": hit["solve_time_s"] if hit else None,
            "met": bool(hit) and hit["solve_time_s"] < NONLINEAR_TARGET_SOLVE_S,
        }
    return out


def slope(counts: Sequence[int], times: Sequence[float]) -> float:
    """Least-squares slope of log(time) against log(count)."""
    return float(np.polyfit(np.log(counts), np.log(times), 1)[0])


#: Scaling series: (name, model, the knob that takes the count, other knobs, largest count).
#: The full-basis Radau stops at n = 320: beyond, its absolute tolerances sit below the
#: round-off floor of the Newton iteration and the steps collapse (docs/design.md).
SCALING_SERIES = (
    ("rsm", "rsm", "segments", {}, 320),
    ("rsm 4 modes", "rsm", "segments", {"modes": 4}, None),
    ("chain", "chain", "segments", {}, None),
    ("ancf", "ancf", "elements", {}, None),
)

#: A series stops once its next point would likely exceed this solve time (s): the last
#: time times 4 (quadratic growth) beyond it.
SCALING_BUDGET_S = 20.0


def scaling(study: Study, log) -> dict[str, Any]:
    """Solve (and build) time against n (segments or elements) per series on a window of
    fig4-wf2, with log-log slopes; points beyond ``SCALING_BUDGET_S`` are not run."""
    base = load_scene("fig4-wf2")
    scene = replace(base, run=replace(base.run, end_time=study.scaling_end_time))
    rows, slopes = [], {}
    for series, model, knob, knobs, largest in SCALING_SERIES:
        counts, solve, total = [], [], []
        for count in study.scaling_counts:
            if largest is not None and count > largest:
                rows.append({"series": series, "model": model, "count": count, "status": "not run"})
                log(f"scaling {series:12s} {knob}={count:5d} not run (beyond n = {largest}, see SCALING_SERIES)")
                continue
            if solve and solve[-1] * 4 > SCALING_BUDGET_S:
                rows.append({"series": series, "model": model, "count": count, "status": "over budget"})
                log(f"scaling {series:12s} {knob}={count:5d} skipped (over the {SCALING_BUDGET_S:g} s budget)")
                continue
            result, timing = timed(scene, Configuration(model, **{knob: count}, **knobs), study.repeats)
            counts.append(count)
            solve.append(timing["solve_time_s"])
            total.append(timing["solve_time_s"] + timing["build_time_s"])
            rows.append({"series": series, "model": model, "count": count, "status": result.status,
                         "steps": result.steps, "solve_time_s": timing["solve_time_s"],
                         "build_time_s": timing["build_time_s"]})
            log(f"scaling {series:12s} {knob}={count:5d} {result.status:8s} solve {timing['solve_time_s']:8.3f} s "
                f"build {timing['build_time_s']:.3f} s")
        slopes[series] = {
            "all": slope(counts, solve), "last_four": slope(counts[-4:], solve[-4:]),
            "build_and_solve": slope(counts, total), "largest_count": counts[-1],
        }
    return {"end_time": study.scaling_end_time, "rows": rows, "slopes": slopes}


def _study_scene(name: str, study: Study) -> Scene:
    """Bundled scene ``name``, shortened to the study's window if it has one."""
    scene = load_scene(name)
    return scene if study.end_time is None else replace(scene, run=replace(scene.run, end_time=study.end_time))


def verification_cost(scene: Scene, study: Study, log) -> dict[str, Any]:
    """Solve time of each model's default run on ``scene`` and of its verification companions
    (``validation.pipeline.verification``), medians of ``study.repeats`` runs, side by side."""
    out = {}
    for model in ("rsm", "chain", "ancf"):
        config = resolved(scene_configuration(model, scene), scene)
        _, run_timing = timed(scene, config, study.repeats)
        companions = verification.planned_companions(config)
        companion_times = [timed(scene, part, study.repeats)[1]["solve_time_s"] for part in companions]
        total = float(sum(companion_times))
        out[model] = {"configuration": config.label(), "solve_time_s": run_timing["solve_time_s"],
                      "companions": [part.label() for part in companions],
                      "companion_solve_time_s": total, "ratio": total / run_timing["solve_time_s"]}
        log(f"verification {scene.name:10s} {config.label():28s} run {run_timing['solve_time_s']:.3f} s, "
            f"companions {total:.3f} s ({total / run_timing['solve_time_s']:.2f} of the run)")
    return out


def campbell_speed(study: Study, log, execution: Execution | None = None) -> dict[str, Any]:
    """Wall time (s) of the Campbell diagram of every model at ``study.campbell_rates`` rates
    and 3 modes on fig4-wf2, from an empty store, run where ``execution`` says (see the module docstring)."""
    scene = load_scene("fig4-wf2")
    rates = campbell.default_rates(scene, study.campbell_rates)
    with tempfile.TemporaryDirectory() as folder:
        start = time.perf_counter()
        points = campbell.campbell(scene, rates, campbell.MODEL_NAMES, 3, store=folder, execution=execution)
        wall = time.perf_counter() - start
    found = sum(p.frequency is not None for p in points if p.model != campbell.CONTINUUM)
    log(f"campbell {len(campbell.MODEL_NAMES)} models x {rates.size} rates x 3 modes: {wall:.1f} s")
    return {"models": list(campbell.MODEL_NAMES), "rates": int(rates.size), "modes": 3, "wall_time_s": wall,
            "frequencies": found, "target_s": CAMPBELL_TARGET_S, "met": wall < CAMPBELL_TARGET_S}


def run_bench(study: Study, store: Store | str | os.PathLike | None = None, log=lambda text: None,
              execution: Execution | None = None) -> dict[str, Any]:
    """Measure ``study``; the JSON-ready record written to bench.json. The references (not
    timed) are computed where ``execution`` says (default: local processes), through the store."""
    store = open_store(store)
    studied = [_study_scene(name, study) for name in study.scenes]
    log(f"references of {', '.join(study.scenes)} (through the store)")
    refs = run_through_store([functools.partial(references, scene, study=study) for scene in studied], store,
                             execution=execution)
    rows, records, scenes = [], {}, {}
    for scene, scene_refs in zip(studied, refs):
        if isinstance(scene_refs, Lost):
            raise RuntimeError(f"bench: the references of {scene.name} were lost with their worker: {scene_refs.reason}")
        scenes[scene.name] = {"end_time": scene.run.end_time, "tip_mass": scene.beam.tip_mass,
                              "final_rate": scene.hub.final_rate, "ramp_time": scene.hub.ramp_time}
        scene_rows, records[scene.name] = measure_scene(scene, study, scene_refs, log)
        rows += scene_rows
    fronts = {
        scene: {model: [r["label"] for r in pareto([x for x in rows if x["scene"] == scene and x["model"] == model])]
                for model in study.sweep}
        for scene in study.scenes
    }
    described = describe()
    return {
        "quick": study is QUICK,
        "repeats": study.repeats,
        "scenes": scenes,
        "references": records,
        "rows": rows,
        "pareto_transverse": fronts,
        "targets": targets(rows),
        "verification": verification_cost(_study_scene("fig4-wf2", study), study, log),
        "campbell": campbell_speed(study, log, execution),
        "scaling": scaling(study, log),
        "throughput": throughput(study, log),
        "provenance": {
            "date": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "machine": f"{described.machine.node} {described.machine.machine} {described.machine.processor}".strip(),
            "python": described.machine.python,
            "versions": described.code,
            "commit": described.revision.label(),
        },
    }


def throughput_spec(study: Study) -> SweepSpec:
    """The throughput sweep: hub rate x tip mass on a window of ``fig4-wf2``, rsm and chain, no
    verification (the runs themselves are measured)."""
    data = load_scene("fig4-wf2").to_dict() | {"name": "throughput"}
    data["run"] = data["run"] | {"end_time": study.throughput_end_time, "output_step": None,
                                 "models": ["rsm", "chain"], "verify": False}
    data["sweep"] = {"hub.final_rate": list(study.throughput_rates), "beam.tip_mass": list(study.throughput_tip_masses)}
    return parse_sweep(data, "bench throughput sweep")


#: How the throughput sweep is run: local processes (1 is this process) and a local 2-worker Dask cluster.
THROUGHPUT_LOCAL = (("local, 1 process", 1), ("local, 2 processes", 2))
THROUGHPUT_DASK = ("Dask, 2 workers", 2)


def throughput(study: Study, log) -> dict[str, Any]:
    """Points per second of ``throughput_spec`` on 1 and 2 local processes and on a local
    2-worker Dask cluster: median wall time of ``study.repeats`` whole sweeps, each from an
    empty store (client checks, runs, results sent back and stored). A local run starts its
    worker processes (spawn, imports) inside the time, as the ``sweep`` command does; the Dask
    cluster is started and its workers warmed up (one untimed sweep) before.

    Returns
    -------
    dict
        Per configuration the wall times (s), their median and points per second; the scaling
        efficiency (2 processes against 1, per process) and the Dask overhead per point (s).
    """
    spec = throughput_spec(study)
    points = len(spec.points)

    def measure(name: str, execution: Execution) -> dict[str, Any]:
        times = []
        for _ in range(study.repeats):
            _clear_model_caches()  # the in-process runs pay their builds like fresh workers do
            with tempfile.TemporaryDirectory() as folder:
                start = time.perf_counter()
                runs = run_sweep(spec, folder, execution=execution)
                times.append(time.perf_counter() - start)
            failed = [run.result.message for point in runs for run in point.values() if run.result.status == "failed"]
            if failed:
                raise RuntimeError(f"bench throughput: {name}: {len(failed)} runs failed ({failed[0]})")
        wall = statistics.median(times)
        log(f"throughput {name:20s} {points} points in {wall:7.2f} s: {points / wall:6.2f} points/s")
        return {"wall_times_s": times, "wall_time_s": wall, "points_per_s": points / wall}

    out = {name: measure(name, Execution(workers=workers)) for name, workers in THROUGHPUT_LOCAL}
    name, workers = THROUGHPUT_DASK
    with local_cluster(workers) as cluster:
        dask = Execution(scheduler=cluster.scheduler_address)
        with tempfile.TemporaryDirectory() as folder:
            run_sweep(spec, folder, execution=dask)  # warm-up: the workers import the project
        out[name] = measure(name, dask)
    one, two, remote = (out[n]["wall_time_s"] for n in ("local, 1 process", "local, 2 processes", name))
    return {
        "points": points,
        "runs_per_point": 2,
        "end_time": study.throughput_end_time,
        "sweep": spec.to_dict()["sweep"],
        "repeats": study.repeats,
        "configurations": out,
        "scaling_efficiency": (one / two) / 2,
        "dask_overhead_per_point_s": (remote - two) / points,
    }


def rows_frame(bench: dict[str, Any]) -> pd.DataFrame:
    """The bench rows as a DataFrame with a ``pareto`` column (on its model's front)."""
    rows = pd.DataFrame(bench["rows"]).drop(columns=["solve_times_s"])
    front = {(scene, label) for scene, models in bench["pareto_transverse"].items()
             for labels in models.values() for label in labels}
    rows["pareto"] = [(scene, label) in front for scene, label in zip(rows["scene"], rows["label"])]
    return rows


#: The files ``write_bench`` writes.
BENCH_FILES = ("bench.json", "bench.csv", "scaling.csv")


def write_bench(out: OutputFolder, bench: dict[str, Any]) -> None:
    """bench.json, bench.csv and scaling.csv into ``out`` (atomically)."""
    out.write("bench.csv", rows_frame(bench).to_csv(index=False))
    out.write("scaling.csv", pd.DataFrame(bench["scaling"]["rows"]).to_csv(index=False))
    out.write("bench.json", to_json(bench) + "\n")
    out.finish()
