"""Work-precision benchmark: ``python -m validation bench [--json] [--quick] [--out DIR]``.

For each model, the knobs that set its cost (integrator and tolerance or step; segments n
or ANCF elements; the linear models' reduced basis) are swept on ``fig4-wf2`` and on the
tip-mass scene ``fig6-wf2``. Each point is run ``repeats`` times in this process, one after
the other (never in parallel, so runs do not compete for the 2 cores); the median solve
time (``SimulationResult.wall_time_s``) and the median build time (``build_time_s``,
model caches cleared before every run) are recorded with the steps and the error.

Error of a run: max over time of |y - y_ref| / max |y_ref| for y = eta_B
(``error_transverse``) and y = xi_B - xi_B(0) (``error_axial``), ``validation.pipeline.accuracy``.

Sub-studies, one module each, each returning a typed record (``records``):

* ``precision``: the references and the work-precision sweep. References (not timed:
  computed through the results store, so a second bench run reuses them, one scene per
  local process, ``validation.pipeline.execution``): the full linear model at the scene's
  n = 20, Radau with rtol 1e-10 (every swept point has rtol >= 1e-8), checked against the
  paper's RK4 at its stability step (the ``rsm RK4`` row; rsm-stiffened's points are measured
  against the same reference of its own equations, whose distance to the nonlinear reference
  is the first-order model's error as a model of the real beam); ANCF, step halved from
  2.5 ms and then elements doubled from 16 until the tip response (both outputs) changes by
  less than ``reference_change`` (1e-6; quick: 1e-5) of its peak, its estimated error the
  last change of each knob, added, and the chain at large n on the same step as a cross-check.
  Then the Pareto fronts and the targets on ``fig4-wf2``.
* ``speed``: on ``fig4-wf2`` (the window in quick form) the solve time of each model's
  default run and of its verification companions; the wall time of the Campbell diagram of
  every model at ``campbell_rates`` rates and 3 modes from an empty store (target
  ``CAMPBELL_TARGET_S``); the throughput of a hub rate x tip mass sweep of rsm and chain (32
  points; quick: 8) from an empty store on 1 and 2 local processes and on a 2-worker local
  Dask cluster (local times include starting the worker processes, as each ``sweep`` command
  does; the Dask cluster is started and warmed up before), 2 processes' speedup over one
  against ``SWEEP_SPEEDUP_TARGET``; the wall time of each model's run
  verified (its levels side by side on 2 processes) against unverified (full form); the
  first-order model's default run on the short-ramp scene against the paper's RK4 (target
  ``SHORT_RAMP_TARGET_S``); a 1000-point sweep of rsm over hub rate x tip mass on ``fig4-wf2``,
  verified, as the whole ``sweep`` command on 2 processes from an empty store (quick: 4 points;
  target ``LARGE_SWEEP_TARGET_S``).
* ``free_hub``: issue 37's target, rsm's default run on a torque-driven hub (30 s; quick: the
  window) within ``FREE_HUB_TARGET`` times its run on the same beam's prescribed spin-up,
  alternately in this process (ratio of medians), and verified (its own estimate).
* ``scaling``: solve time of each model's default integrator (and the linear model's 4-mode
  reduced basis) against n from 10 to 1280 on a short window of ``fig4-wf2``, with log-log
  slopes; a series whose next point would exceed ``SCALING_BUDGET_S`` stops there.
* ``calibration``: the seconds per step of ``validation.pipeline.cost``.

``run_bench`` returns the whole bench as one ``BenchRecord``; ``validation.reporting.bench``
writes its files (bench.json, bench.csv, scaling.csv, calibration.json) and draws its figures.
"""

from __future__ import annotations

import functools

from validation.pipeline.execution import Lost
from validation.pipeline.runner import Runner
from validation.studies.bench.calibration import calibrate
from validation.studies.bench.free_hub import free_hub
from validation.studies.bench.precision import measure_scene, pareto, references, targets
from validation.studies.bench.records import BenchRecord, SceneInfo
from validation.studies.bench.scaling import scaling
from validation.studies.bench.speed import campbell_speed, large_sweep, short_ramp, throughput, verification_cost
from validation.studies.bench.study import FULL, QUICK, Study, provenance, study_scene

__all__ = ["FULL", "QUICK", "BenchRecord", "Study", "run_bench"]


def run_bench(study: Study, runner: Runner, log=lambda text: None) -> BenchRecord:
    """Measure ``study``: every sub-study, one record. The references (not timed) come from
    ``runner`` (through its store, where its execution says); the timed runs are this process's."""
    studied = [study_scene(name, study) for name in study.scenes]
    log(f"references of {', '.join(study.scenes)} (through the store)")
    refs = runner.map([functools.partial(references, scene, study=study) for scene in studied])
    rows, records, scenes = [], {}, {}
    for scene, scene_refs in zip(studied, refs):
        if isinstance(scene_refs, Lost):
            raise RuntimeError(f"bench: the references of {scene.name} were lost with their worker: {scene_refs.reason}")
        scenes[scene.name] = SceneInfo(end_time=scene.run.end_time, tip_mass=scene.beam.tip_mass,
                                       final_rate=scene.hub.final_rate, ramp_time=scene.hub.ramp_time)
        scene_rows, records[scene.name] = measure_scene(scene, study, scene_refs, log)
        rows += scene_rows
    fronts = {
        scene: {model: tuple(r.label for r in pareto([x for x in rows if x.scene == scene and x.model == model]))
                for model in study.sweep}
        for scene in study.scenes
    }
    return BenchRecord(
        quick=study is QUICK,
        repeats=study.repeats,
        reference_change=study.reference_change,
        scenes=scenes,
        references=records,
        rows=tuple(rows),
        pareto_transverse=fronts,
        targets=targets(rows) + (free_hub(study, log),),
        verification=verification_cost(study_scene("fig4-wf2", study), study, log),
        campbell=campbell_speed(study, log, runner.execution),
        scaling=scaling(study, log),
        throughput=throughput(study, log),
        calibration=calibrate(study, log),
        short_ramp=short_ramp(study, log),
        large_sweep=large_sweep(study, log),
        provenance=provenance(),
    )
