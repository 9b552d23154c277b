"""Work-precision sub-study: the references of a scene, every swept point against them, Pareto fronts and targets."""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

from models.result import SimulationResult
from validation.pipeline.accuracy import relative_error
from validation.pipeline.configuration import Configuration
from validation.pipeline.runner import Runner
from validation.pipeline.scene import OUTPUTS, Scene
from validation.pipeline.configuration import resolved, scene_configuration
from validation.studies.bench.records import (
    BenchRow, LinearReference, NonlinearReference, RatioTarget, SceneReferences, SolveTimeTarget, SpeedupTarget,
    StiffenedReference, Target,
)
from validation.studies.bench.study import Study, timed
from validation.support.jsonio import finite_or_none as finite

#: Targets of issues 5 and 19 (relative error of the peak; seconds of solve time).
RSM_TARGET_ERROR = 1e-6
RSM_TARGET_SPEEDUP = 1000.0
NONLINEAR_TARGET_ERROR = 1e-3
NONLINEAR_TARGET_SOLVE_S = 0.5
#: Issue 20, on fig4-wf2 within NONLINEAR_TARGET_ERROR: (model, other, least ratio of other's
#: solve time to the model's): beam2d within the chain's budget, the floating frame 5 times ANCF.
RATIO_TARGETS = (("beam2d", "chain", 1.0), ("ffrf", "ancf", 5.0), ("ffrf-stiffened", "ancf", 5.0))
#: The formulations judged against a fine run of their own (their model form differs from the
#: references above): the default configuration refined by these factors (the step divided).
OWN_REFINEMENT = {"beam2d": {"elements": 8, "step": 8}, "ffrf": {"modes": 4, "elements": 4, "step": 8},
                  "ffrf-stiffened": {"modes": 4, "elements": 4, "step": 8}}
#: Radau's relative tolerance of the linear references (every swept point has rtol >= 1e-8).
LINEAR_REFERENCE_RTOL = 1e-10


def _changes(a: SimulationResult, b: SimulationResult) -> float:
    return max(relative_error(a, b, out) for out in OUTPUTS)


def linear_reference(scene: Scene, runner: Runner, model: str = "rsm") -> tuple[SimulationResult, LinearReference]:
    """The full linear model ``model`` by Radau on every phase at rtol ``LINEAR_REFERENCE_RTOL``
    (independent of the exact propagation it judges), and how it was made."""
    config = Configuration(model, method="radau", rtol=LINEAR_REFERENCE_RTOL)
    result = runner.result(scene, config)
    return result, LinearReference(configuration=config.label(), status=result.status)


def nonlinear_reference(scene: Scene, runner: Runner, study: Study) -> tuple[SimulationResult, NonlinearReference]:
    """ANCF refined in step, then elements, until the change is below ``reference_change``."""
    config = study.reference_start
    current = runner.result(scene, config)
    history = [config.label()]
    estimate = {}
    for knob, refine in (("step", lambda c: replace(c, step=c.step / 2)),
                         ("elements", lambda c: replace(c, elements=c.elements * 2))):
        for _ in range(4):
            finer_config = refine(config)
            finer = runner.result(scene, finer_config)
            history.append(finer_config.label())
            change = _changes(current, finer)
            config, current = finer_config, finer
            estimate[knob] = change
            if change < study.reference_change:
                break
    check_config = replace(study.chain_check, step=config.step)
    check = runner.result(scene, check_config)
    return current, NonlinearReference(
        configuration=config.label(), status=current.status, refinements=tuple(history),
        last_change_by_knob={k: finite(v) for k, v in estimate.items()},
        estimated_error=finite(sum(estimate.values())),
        met=all(v < study.reference_change for v in estimate.values()),
        chain_check=check_config.label(),
        chain_check_difference={out: finite(relative_error(check, current, out)) for out in OUTPUTS},
    )


#: The references of a scene: kind (linear, nonlinear, stiffened) -> (result, its record).
References = dict[str, tuple[SimulationResult, Any]]
#: Reference of each linear model's own equations in ``References`` (the others: ``nonlinear``).
LINEAR_REFERENCES = {"rsm": "linear", "rsm-stiffened": "stiffened"}


def own_reference(scene: Scene, runner: Runner, model: str) -> tuple[SimulationResult, str]:
    """``model``'s default configuration on ``scene`` refined by ``OWN_REFINEMENT``: its result and label."""
    config = resolved(scene_configuration(model, scene), scene)
    factors = OWN_REFINEMENT[model]
    config = replace(config, **{knob: (getattr(config, knob) / factor if knob == "step" else getattr(config, knob) * factor)
                                for knob, factor in factors.items()})
    return runner.result(scene, config), config.label()


def references(scene: Scene, runner: Runner, study: Study) -> References:
    """The linear and the nonlinear reference of ``scene`` (each result and its record),
    the first-order model's own reference when the study sweeps it, and the own references of
    the formulations of ``OWN_REFINEMENT`` it sweeps."""
    refs: References = {"linear": linear_reference(scene, runner), "nonlinear": nonlinear_reference(scene, runner, study)}
    for model in OWN_REFINEMENT:
        if model in study.sweep:
            refs[model] = own_reference(scene, runner, model)
    if "rsm-stiffened" in study.sweep:
        stiffened, info = linear_reference(scene, runner, "rsm-stiffened")
        distance = {out.removeprefix("tip_"): finite(relative_error(stiffened, refs["nonlinear"][0], out))
                    for out in OUTPUTS}
        refs["stiffened"] = (stiffened, StiffenedReference(configuration=info.configuration, status=info.status,
                                                           distance_to_nonlinear=distance))
    return refs


def measure_scene(scene: Scene, study: Study, refs: References, log) -> tuple[list[BenchRow], SceneReferences]:
    """Every sweep point of ``scene`` against its references (``references``); rows and the
    references' records."""
    rows = []
    for model, configs in study.sweep.items():
        reference = refs[model][0] if model in OWN_REFINEMENT else refs[LINEAR_REFERENCES.get(model, "nonlinear")][0]
        for config in configs:
            result, timing = timed(scene, config, study.repeats)
            errors = {out: relative_error(result, reference, out) for out in OUTPUTS}
            rows.append(BenchRow(scene=scene.name, configuration=config, status=result.status, steps=result.steps,
                                 solve_time_s=timing.solve_time_s, build_time_s=timing.build_time_s,
                                 solve_times_s=timing.solve_times_s,
                                 error_transverse=finite(errors["tip_transverse"]),
                                 error_axial=finite(errors["tip_axial"])))
            log(f"{scene.name:10s} {config.label():32s} {result.status:8s} solve {timing.solve_time_s:8.3f} s "
                f"error {errors['tip_transverse']:.2e} / {errors['tip_axial']:.2e}")
    linear = refs["linear"][1]
    if "rsm" in study.sweep:
        # The paper's RK4 as an independent check of the linear reference.
        rk4 = next(r for r in rows if r.model == "rsm" and r.configuration.method == "rk4")
        linear = replace(linear, distance_to_rk4={"transverse": rk4.error_transverse, "axial": rk4.error_axial})
    stiffened = refs["stiffened"][1] if "stiffened" in refs else None
    own = {model: refs[model][1] for model in OWN_REFINEMENT if model in refs} or None
    return rows, SceneReferences(linear=linear, nonlinear=refs["nonlinear"][1], stiffened=stiffened, own=own)


def pareto(rows: list[BenchRow], error: str = "error_transverse") -> list[BenchRow]:
    """Points of ``rows`` not beaten in both solve time and ``error`` (status ok only)."""
    points = sorted((r for r in rows if r.status == "ok" and getattr(r, error) is not None),
                    key=lambda r: (r.solve_time_s, getattr(r, error)))
    front, best = [], math.inf
    for row in points:
        if getattr(row, error) < best:
            front.append(row)
            best = getattr(row, error)
    return front


def targets(rows: list[BenchRow]) -> tuple[Target, ...]:
    """The issue's targets on ``fig4-wf2`` from the measured rows (both outputs count)."""
    fig4 = [r for r in rows if r.scene == "fig4-wf2" and r.status == "ok"]

    def fastest(model: str, bound: float) -> BenchRow | None:
        """The fastest point of ``model`` within ``bound``, the paper's RK4 aside."""
        hits = [r for r in fig4 if r.model == model and r.configuration.method != "rk4" and r.worst_error <= bound]
        return min(hits, key=lambda r: r.solve_time_s) if hits else None

    out: list[Target] = []
    rk4 = next((r for r in fig4 if r.model == "rsm" and r.configuration.method == "rk4"), None)
    best = fastest("rsm", RSM_TARGET_ERROR)
    if rk4 is not None:
        ratio = rk4.solve_time_s / best.solve_time_s if best else None
        out.append(SpeedupTarget(
            error_bound=RSM_TARGET_ERROR, fastest=best.label if best else None,
            solve_time_s=best.solve_time_s if best else None, rk4_solve_time_s=rk4.solve_time_s,
            rk4_error=rk4.worst_error, ratio=ratio, target=RSM_TARGET_SPEEDUP,
            met=ratio is not None and ratio >= RSM_TARGET_SPEEDUP))
    for model in ("chain", "ancf"):
        hit = fastest(model, NONLINEAR_TARGET_ERROR)
        out.append(SolveTimeTarget(
            model=model, error_bound=NONLINEAR_TARGET_ERROR, target_s=NONLINEAR_TARGET_SOLVE_S,
            fastest=hit.label if hit else None, solve_time_s=hit.solve_time_s if hit else None,
            met=bool(hit) and hit.solve_time_s < NONLINEAR_TARGET_SOLVE_S))
    for model, other, least in RATIO_TARGETS:
        if not any(r.model == model for r in fig4):
            continue
        hit, rival = fastest(model, NONLINEAR_TARGET_ERROR), fastest(other, NONLINEAR_TARGET_ERROR)
        ratio = rival.solve_time_s / hit.solve_time_s if hit and rival else None
        out.append(RatioTarget(
            model=model, other=other, error_bound=NONLINEAR_TARGET_ERROR, fastest=hit.label if hit else None,
            solve_time_s=hit.solve_time_s if hit else None, other_fastest=rival.label if rival else None,
            other_solve_time_s=rival.solve_time_s if rival else None, ratio=ratio, target=least,
            met=ratio is not None and ratio >= least))
    return tuple(out)
