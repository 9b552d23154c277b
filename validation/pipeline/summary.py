"""What a scene's run produced, as files: DIR/<scene>/timeseries.csv, summary.json and shape.npz.

``timeseries.csv``: long format, one row per model and output time, columns
``model, time`` and the scene's outputs ``tip_transverse, tip_axial`` (time in s, eta_B and
xi_B - xi_B(0) in m), then ``hub_rate, hub_angle`` where the outputs name them (rad/s, rad: the
profile's, or each model's own on a torque-driven hub).

``summary.json``: the scene as loaded (every key, defaults filled in), ``critical_rate``
theta'_cr of the linear model at the scene's n, tip mass and ``run.terms`` (rad/s; null where those terms have none;
also under its former name ``critical_speed``),
``crosses_critical_at`` (first time the hub rate exceeds it, s, or null; on a torque-driven
hub that of its rigid-body motion, each model's own rate being in its ``hub_rate``), and per model
``status``, ``diverged_at`` (s or null), ``diverged_at_error`` (s: the estimated error of
``diverged_at``, how far it moves across the verification's levels; null where the run did
not diverge, was not verified, or a level did not diverge), ``divergence`` (``physical``: the linear model past
its theta'_cr; ``numerical``; or null), ``max_abs_tip_transverse`` and
``max_abs_tip_axial`` (m; only the scene's ``outputs``; for a diverged run the peaks before
the bound was passed), ``estimated_error`` (per output, relative to the peak; null where it
could not be estimated, or with ``run.verify = false``), ``verified`` (every estimate within
``run.verify_bound``), ``verification`` (the companion run), ``configuration`` (the resolved
knobs of ``validation.pipeline.configuration.Configuration``), ``refinements``
(configurations given up for numerical trouble or for not being verified),
``planned_configuration`` (the knobs the run started from), ``refined_to`` (the knobs that
changed, ``n 20->80``; "" for none), ``advice`` (for a run that is not verified: the knob that
dominates its estimate and the scene key's value that would meet the bound; else ""), ``accuracy`` (with a scene tolerance: the
search's choice, estimated error per output and what it tried; else null),
``newton_failures`` and ``step_reductions`` (Exudyn models), ``wall_time_s``,
``build_time_s`` (s, of the run that computed the result), ``steps``, ``solver_stats``,
``message``, ``cached`` and ``key``.

``shape.npz`` (only for a scene whose ``outputs`` name ``shape``; NumPy's compressed
archive, ``numpy.load``): ``x``, the material coordinates of the centre line's points from
the clamp A to the free end B (m), and per model ``time_<model>`` (s) and ``shape_<model>``
(len(time), len(x), 2): xi and eta of each point in the rotating frame (m).

A scene that lists only some ``outputs`` gets only those columns and peaks.
"""

from __future__ import annotations

import io
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.optimize import brentq

from models import scales
from models.hub import HubProfile, survey_times
from models.run_options import shape_coordinates
from validation.support.outputs import OutputFolder
from validation.support.jsonio import finite_or_none, finite_values, to_json
from validation.pipeline.advice import symbol
from validation.pipeline.critical_rate import critical_rate
from validation.pipeline.model_run import ModelRun
from validation.pipeline.scene import OUTPUTS, Scene
from validation.pipeline.store import code_versions

TIMESERIES_COLUMNS = ("model", "time", *OUTPUTS)


@dataclass(frozen=True)
class SceneResults:
    """A scene, its runs (``{model: ModelRun}``) and its summary (``scene_summary``)."""

    scene: Scene
    runs: dict[str, ModelRun]
    summary: dict[str, Any]


def crosses_critical_at(hub: HubProfile, critical_rate: float, end_time: float) -> float | None:
    """First time t in [0, end_time] (s) at which |theta_dot(t)| exceeds ``critical_rate``
    (rad/s), or None if it does not within the run.

    |theta_dot| is surveyed on ``hub.survey_times`` (every piece's ends, 16 points per time
    scale of a varying piece), and the first crossing refined by Brent's method between the
    last point below and the first above; 0 if it already exceeds it at t = 0.
    """
    if hub.max_rate <= critical_rate:
        return None
    times = survey_times(hub, end_time)
    above = np.flatnonzero(np.abs(hub.angular_velocity(times)) > critical_rate)
    if not above.size:
        return None
    k = int(above[0])
    if k == 0:
        return 0.0
    return float(brentq(lambda s: abs(float(hub.angular_velocity(float(s)))) - critical_rate, times[k - 1], times[k],
                        xtol=1e-12))


def model_summary(run: ModelRun, outputs: tuple[str, ...] = OUTPUTS) -> dict[str, Any]:
    """Status, peaks of the scene's ``outputs`` (m), configuration and cost of one result."""
    result = run.result
    peaks = {f"max_abs_{out}": float(np.abs(getattr(result, out)).max(initial=0.0)) for out in outputs}
    stats = result.solver_stats
    return {
        "status": result.status,
        "diverged_at": result.diverged_at,
        "diverged_at_error": finite_or_none(run.diverged_at_error),
        "divergence": run.divergence,
        **peaks,
        "estimated_error": None if run.estimated_error is None else finite_values(run.estimated_error),
        "verified": run.verified,
        "verification": run.verification,
        "configuration": run.configuration.knobs() | {"model": run.configuration.model},
        "refinements": list(run.refinements),
        "planned_configuration": (run.planned or run.configuration).knobs() | {"model": run.configuration.model},
        "refined_to": refined_to(run),
        "advice": run.advice,
        "accuracy": run.choice,
        "newton_failures": stats.get("newton_failures"),
        "step_reductions": stats.get("step_reductions"),
        "end_time_reached": float(result.time[-1]) if result.time.size else 0.0,
        "wall_time_s": result.wall_time_s,
        "build_time_s": result.build_time_s,
        "steps": result.steps,
        "solver_stats": result.solver_stats,
        "message": result.message,
        "cached": run.cached,
        "key": run.key,
    }


def refined_to(run: ModelRun) -> str:
    """The knobs a run was refined in, from the plan's value to the one it ended with
    (``n 20->80, h 0.0025->0.00125``); "" where it ran as planned."""
    planned = (run.planned or run.configuration).knobs()
    ended = run.configuration.knobs()

    def shown(value) -> str:  # None: the model's own default (a full basis, no tolerance)
        return "none" if value is None else f"{value:g}" if isinstance(value, (int, float)) else str(value)

    return ", ".join(f"{symbol(k)} {shown(planned.get(k))}->{shown(ended.get(k))}"
                     for k in dict.fromkeys([*planned, *ended]) if planned.get(k) != ended.get(k))


#: How every table people read spells a run that was checked but has no estimate (the JSON's
#: null, an empty cell in CSV); a run not checked at all (``run.verify`` false) shows "-".
NO_ESTIMATE = "none"


def largest_estimate(run: ModelRun) -> float | None:
    """The largest estimated error over the scene's outputs (inf if one could not be made),
    or None where the run carries none."""
    return max(run.estimated_error.values()) if run.estimated_error else None


def scene_summary(scene: Scene, runs: dict[str, ModelRun]) -> dict[str, Any]:
    """The summary.json content of a scene's run (see the module docstring)."""
    critical = critical_rate(scene, "rsm")
    motion = scales.motion(scene.beam, scene.hub.motion())
    return {
        "scene": scene.to_dict(),
        "scene_source": scene.source,
        "critical_rate": critical,
        "critical_speed": critical,  # its name before the suite said "critical rate" everywhere
        "crosses_critical_at": None if critical is None else crosses_critical_at(motion, critical,
                                                                                  scene.run.end_time),
        "models": {name: model_summary(run, scene.series_outputs) for name, run in runs.items()},
        "versions": code_versions(),
    }


def timeseries_frame(runs: dict[str, ModelRun], outputs: tuple[str, ...] = OUTPUTS):
    """Long-format ``pandas.DataFrame`` of all models' series (SI units), with the columns
    ``model``, ``time`` and the requested ``outputs`` (tip series, then hub_rate, hub_angle)."""
    import pandas as pd  # only the writers need pandas

    columns = ["model", "time", *outputs]
    frames = [
        pd.DataFrame(
            {"model": run.model, "time": run.result.time}
            | {out: getattr(run.result, out) for out in outputs},
            columns=columns,
        )
        for run in runs.values()
    ]
    if not frames:
        return pd.DataFrame(columns=columns)
    return pd.concat(frames, ignore_index=True)


def shape_archive(scene: Scene, runs: dict[str, ModelRun]) -> bytes:
    """The shape.npz content of a scene's run (see the module docstring)."""
    arrays = {"x": shape_coordinates(scene.beam, scene.shape_points)}
    for name, run in runs.items():
        arrays[f"time_{name}"] = run.result.time
        arrays[f"shape_{name}"] = run.result.shape
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    return buffer.getvalue()


def scene_files(scene: Scene) -> tuple[str, ...]:
    """The files ``write_scene_outputs`` writes for ``scene``, relative to the output folder."""
    shape = (f"{scene.name}/shape.npz",) if scene.shape_points is not None else ()
    return (f"{scene.name}/timeseries.csv", *shape, f"{scene.name}/summary.json")


def write_scene_outputs(out: OutputFolder, scene: Scene, runs: dict[str, ModelRun]) -> dict[str, Any]:
    """Write ``<scene.name>/timeseries.csv``, ``summary.json`` and, when the scene asks for
    the centre line, ``shape.npz`` into ``out``, atomically.

    Returns
    -------
    dict
        The summary written.
    """
    summary = scene_summary(scene, runs)
    timeseries, *shape, summary_file = scene_files(scene)
    out.write(timeseries, timeseries_frame(runs, scene.series_outputs).to_csv(index=False))
    if shape:
        out.write(shape[0], shape_archive(scene, runs))
    out.write(summary_file, to_json(summary) + "\n")
    return summary
