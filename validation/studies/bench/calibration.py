"""Calibration sub-study: the seconds per step of ``validation.pipeline.cost``, measured on this machine.

Each model runs its default configuration (the scene's step and tolerance; the linear models
with Radau on every phase) at two sizes
(``CALIBRATION_SIZES``) on ``fig4-wf2`` (the study's window), ``repeats`` times one after
the other in this process; the median solve time over the steps, fitted as fixed + per
unknown x unknowns (``records.fit``), gives ``cost.SECONDS_PER_STEP`` and ``cost.SECONDS_PER_STEP_UNKNOWN``.
``make bench`` copies the bench's calibration.json to ``validation/pipeline/calibration.json``.
"""

from __future__ import annotations

from models import LINEAR_MODELS
from validation.pipeline import cost
from validation.pipeline.configuration import Configuration, resolved, simulate_configuration
from validation.studies.bench.records import CalibrationPoint, CalibrationRecord
from validation.studies.bench.study import Study, clear_model_caches, provenance, study_scene

#: Scene of the calibration runs: the paper's spin-up, whose Newton iterations and Radau steps
#: follow the loads the suite's scenes see (a window at rest would under-estimate them).
CALIBRATION_SCENE = "fig4-wf2"
#: Per model: the knob that sets its size and the two sizes run (bracketing the defaults n = 20,
#: 8 ANCF and 4 beam2d elements, 2 floating-frame modes on Fig. 4).
CALIBRATION_SIZES = (
    ("rsm", "segments", (10, 40)),
    ("rsm-stiffened", "segments", (10, 40)),
    ("chain", "segments", (10, 40)),
    ("ancf", "elements", (4, 16)),
    ("beam2d", "elements", (2, 8)),
    ("ffrf", "modes", (2, 8)),
    ("ffrf-stiffened", "modes", (2, 8)),
)


def calibrate(study: Study, log=lambda text: None) -> CalibrationRecord:
    """Time every model of ``CALIBRATION_SIZES`` at its two sizes, ``study.repeats`` rounds in
    which each configuration runs once (interleaved, so a change of the machine's load falls
    on every size alike).

    Returns
    -------
    CalibrationRecord
        The solve times (s), steps and unknowns of each configuration, with their provenance;
        its JSON carries the fitted seconds per step. RuntimeError if a run does not end ``ok``.
    """
    scene = study_scene(CALIBRATION_SCENE, study)
    # the linear models' Radau step is what the per-step fit describes (``cost.exact_seconds``
    # prices their exact phases)
    method = {model: {"method": "radau"} for model in LINEAR_MODELS}
    configs = [(model, resolved(Configuration(model, **{knob: size}, **method.get(model, {})), scene))
               for model, knob, sizes in CALIBRATION_SIZES for size in sizes]
    times: list[list[float]] = [[] for _ in configs]
    steps = [0] * len(configs)
    for _ in range(study.repeats):
        for k, (_, config) in enumerate(configs):
            clear_model_caches()
            result = simulate_configuration(scene, config)
            if result.status != "ok":
                raise RuntimeError(f"bench calibration: {config.label()} ended {result.status}: {result.message}")
            times[k].append(result.wall_time_s)
            steps[k] = result.steps
    points = tuple(CalibrationPoint(model=model, configuration=config.label(), unknowns=cost.unknowns(config),
                                    steps=count, solve_times_s=tuple(runs))
                   for (model, config), count, runs in zip(configs, steps, times))
    for point in points:
        log(f"calibration {point.configuration:32s} {point.unknowns:4d} unknowns {point.steps:6d} steps "
            f"{point.seconds_per_step * 1e3:.4f} ms per step")
    return CalibrationRecord(scene=scene.name, end_time=scene.run.end_time, repeats=study.repeats,
                             points=points, provenance=provenance())
