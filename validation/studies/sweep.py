"""Parameter sweeps (``python -m validation sweep SPEC``): every point's runs, sweep.csv, sweep.json, figures.

The spec (``validation.pipeline.sweep``) gives the points; each point's models run through
the runner and the results store where the execution says (``validation.pipeline.execution``:
local processes or a Dask cluster), so a point already stored is not recomputed.

``DIR/<name>/sweep.csv`` has one row per point and model. Columns:

* each swept key under its dotted name (``hub.final_rate``): its value at the point;
* ``model``; ``status``: ``ok``, ``diverged`` or ``failed``; ``diverged_at``: s, empty unless
  diverged;
* ``max_abs_tip_transverse``, ``max_abs_tip_axial``: peak |eta_B| and |xi_B - xi_B(0)| in m
  (empty for an output the scene leaves out). For a diverged run these are the peaks before
  the divergence bound was passed: its series end there;
* ``critical_speed``: theta'_cr of the linear model at the point's n, tip mass and
  ``run.terms``, rad/s (empty where those terms have none);
* ``estimated_error``: the largest over the scene's outputs of the run's estimated error
  (relative to the peak; ``ModelRun.estimated_error``); empty where the run carries none
  (``run.verify = false``) or a companion failed (then ``verified`` is false);
* ``wall_time_s``: solve wall time of the run that computed the result, s;
* ``source``: ``computed`` (by this sweep), ``store`` (from the results store) or ``lost``
  (lost with its worker after its retry: status ``failed``, nothing stored);

and beside them ``point`` (index), ``scene`` (the point's name), ``divergence``
(``physical``: the linear model past its theta'_cr; ``numerical``; empty), ``verified`` and
``message`` (the solver's message, or why the run was lost). ``sweep.json`` holds the same
rows (null for empty), the column names and the spec.

Figures: a 1-D sweep gets ``peaks.png``, the peaks against the swept value with a line per
model (crosses: diverged, the peak before the bound; failed points left out). A 2-D sweep
(first key across, second up) gets maps: ``rsm_status.png``, the linear model's status with
its theta'_cr curve (when ``hub.final_rate`` is one of the keys); ``rsm_peak_ratio.png``, its
peak |eta_B| over the nonlinear model's (the chain, else ANCF) where both are ``ok``;
``chain_ancf_difference.png``, (chain - ANCF) / ANCF of peak |eta_B| where both are ``ok``.
A map is drawn when its models ran; sweeps of three keys or more get no figures.

The folder ``DIR/`` is the suite's (``validation.support.outputs.OutputFolder``): the files
of ``sweep_files`` are claimed before anything runs, and a file there the suite did not write
is never overwritten.
"""

from __future__ import annotations

import functools
import math
import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from models import BeamParameters, rsm_linear
from validation.pipeline.execution import Execution
from validation.pipeline.runner import ModelRun, run_scenes
from validation.pipeline.store import Store, code_versions
from validation.pipeline.summary import largest_estimate, model_summary
from validation.pipeline.sweep import SweepSpec
from validation.reporting import figures
from validation.support.jsonio import to_json
from validation.support.outputs import OutputFolder
from validation.support.progress import Progress

#: Columns after the swept keys, as the issue lists them, then the ones added beside them.
COLUMNS = ("model", "status", "diverged_at", "max_abs_tip_transverse", "max_abs_tip_axial", "critical_speed",
           "estimated_error", "wall_time_s", "source")
EXTRA_COLUMNS = ("point", "scene", "divergence", "verified", "message")
#: Points of the theta'_cr curve on a 2-D map.
CURVE_POINTS = 81
RATE = "hub.final_rate"


def run_sweep(spec: SweepSpec, store: Store | str | os.PathLike | None = None, *, force: bool = False,
              execution: Execution | None = None, progress: Progress | None = None) -> list[dict[str, ModelRun]]:
    """Every point's models (``validation.pipeline.runner.run_scenes``): ``{model: ModelRun}`` per point."""
    return run_scenes([point.scene for point in spec.points], store=store, force=force, progress=progress,
                      execution=execution)


@functools.lru_cache(maxsize=4096)
def _critical_speed(beam: BeamParameters, segments: int, terms: tuple[str, ...] | None) -> float | None:
    # the points of a rate sweep share their beam: one eigenproblem for all
    return rsm_linear.critical_speed(beam, segments, terms)


def sweep_rows(spec: SweepSpec, runs: list[dict[str, ModelRun]]) -> list[dict[str, Any]]:
    """One row per point and model (the columns of the module docstring; None for empty)."""
    rows = []
    for point, point_runs in zip(spec.points, runs):
        critical = _critical_speed(point.scene.beam, point.scene.discretisation.segments, point.scene.run.terms)
        for name, run in point_runs.items():
            summary = model_summary(run, point.scene.tip_outputs)
            estimate = largest_estimate(run)
            rows.append({
                **{key: point.values[key] for key in spec.keys},
                "model": name,
                "status": run.result.status,
                "diverged_at": run.result.diverged_at,
                "max_abs_tip_transverse": summary.get("max_abs_tip_transverse"),
                "max_abs_tip_axial": summary.get("max_abs_tip_axial"),
                "critical_speed": critical,
                "estimated_error": estimate if estimate is not None and math.isfinite(estimate) else None,
                "wall_time_s": run.result.wall_time_s,
                "source": "lost" if run.lost else ("store" if run.cached else "computed"),
                "point": point.index,
                "scene": point.scene.name,
                "divergence": run.divergence,
                "verified": run.verified,
                "message": run.result.message,
            })
    return rows


def columns(spec: SweepSpec) -> list[str]:
    """The columns of sweep.csv, in order."""
    return [*spec.keys, *COLUMNS, *EXTRA_COLUMNS]


def critical_curve(spec: SweepSpec, rates: list, others: tuple[str, list]) -> tuple[np.ndarray, np.ndarray]:
    """theta'_cr of the linear model against the other key of a 2-D rate sweep (its values, or
    ``CURVE_POINTS`` between its smallest and largest if numbers): (other values, theta'_cr)."""
    key, values = others
    if figures.numeric(values) and len(values) > 1:
        values = list(np.linspace(min(values), max(values), CURVE_POINTS))
        if key in ("beam.segments", "beam.elements", "discretisation.segments", "discretisation.elements"):
            values = sorted({round(v) for v in values})
    base = {RATE: rates[0]}
    speeds = [_critical_speed(scene.beam, scene.discretisation.segments, scene.run.terms)
              for scene in (spec.scene_at(base | {key: value}) for value in values)]
    return np.asarray(values, dtype=float), np.asarray(speeds)


def _sorted(values: tuple) -> list:
    return sorted(values) if figures.numeric(values) else list(values)


def _grid(frame: pd.DataFrame, x: tuple[str, list], y: tuple[str, list], model: str, column: str) -> np.ndarray:
    """``column`` of ``model`` at (x_i, y_j) as a [j, i] array (None where absent)."""
    out = np.full((len(y[1]), len(x[1])), None, dtype=object)
    place_x = {repr(v): i for i, v in enumerate(x[1])}
    place_y = {repr(v): j for j, v in enumerate(y[1])}
    for _, row in frame[frame["model"] == model].iterrows():
        out[place_y[repr(row[y[0]])], place_x[repr(row[x[0]])]] = row[column]
    return out


def _bounded_peaks(frame: pd.DataFrame, x, y, model: str) -> np.ndarray:
    status = _grid(frame, x, y, model, "status")
    peak = _grid(frame, x, y, model, "max_abs_tip_transverse")
    return np.where(status == "ok", peak, np.nan).astype(float)


def figure_names(spec: SweepSpec) -> tuple[str, ...]:
    """The figures ``sweep_figures`` draws for ``spec`` (see the module docstring)."""
    ran = {model for point in spec.points for model in point.scene.run.models}
    if len(spec.axes) == 1:
        return ("peaks.png",)
    if len(spec.axes) != 2:
        return ()
    names = []
    if "rsm" in ran:
        names.append("rsm_status.png")
        if ran & {"chain", "ancf"}:
            names.append("rsm_peak_ratio.png")
    if {"chain", "ancf"} <= ran:
        names.append("chain_ancf_difference.png")
    return tuple(names)


def sweep_files(spec: SweepSpec) -> tuple[str, ...]:
    """What ``write_sweep`` writes, relative to its folder: ``<name>/sweep.csv``, ``sweep.json``, the figures."""
    return tuple(f"{spec.name}/{name}" for name in ("sweep.csv", "sweep.json", *figure_names(spec)))


def sweep_figures(spec: SweepSpec, rows: list[dict[str, Any]]) -> dict[str, bytes]:
    """The sweep's figures as PNG files by name (``figure_names``; see the module docstring)."""
    frame = pd.DataFrame(rows, columns=columns(spec))
    names = figure_names(spec)
    if names == ("peaks.png",):
        key = spec.keys[0]
        critical = frame["critical_speed"].iloc[0] if key == RATE and frame["critical_speed"].nunique() == 1 else None
        return {"peaks.png": figures.png(figures.sweep_peaks(f"{spec.name}: peaks against {key}",
                                                             (key, _sorted(spec.axes[0][1])), frame, critical))}
    if not names:
        return {}
    (kx, vx), (ky, vy) = spec.axes
    x, y = (kx, _sorted(vx)), (ky, _sorted(vy))
    curve = None
    if RATE in (kx, ky) and (kx == RATE or figures.numeric(vx)) and (ky == RATE or figures.numeric(vy)):
        others, speeds = critical_curve(spec, list(vx if kx == RATE else vy), y if kx == RATE else x)
        curve = (speeds, others) if kx == RATE else (others, speeds)
    out = {}
    if "rsm_status.png" in names:
        out["rsm_status.png"] = figures.png(figures.sweep_status_map(
            f"{spec.name}: status of the linear model (rsm)", x, y, _grid(frame, x, y, "rsm", "status"), curve))
    if "rsm_peak_ratio.png" in names:
        nonlinear = next(m for m in ("chain", "ancf") if m in set(frame["model"]))
        ratio = _bounded_peaks(frame, x, y, "rsm") / _bounded_peaks(frame, x, y, nonlinear)
        out["rsm_peak_ratio.png"] = figures.png(figures.sweep_value_map(
            f"{spec.name}: peak |eta_B| of the linear model over {nonlinear}'s, where both are ok",
            x, y, ratio, f"rsm / {nonlinear} peak |eta_B|", curve))
    if "chain_ancf_difference.png" in names:
        ancf = _bounded_peaks(frame, x, y, "ancf")
        difference = (_bounded_peaks(frame, x, y, "chain") - ancf) / ancf
        out["chain_ancf_difference.png"] = figures.png(figures.sweep_value_map(
            f"{spec.name}: (chain - ANCF) / ANCF of peak |eta_B|, where both are ok", x, y, difference,
            "relative difference of peak |eta_B|", curve, centre=0.0))
    return out


def _csv_value(value: Any) -> Any:
    return to_json(value, canonical=True) if isinstance(value, (list, tuple, dict)) else value


def sweep_record(spec: SweepSpec, rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The content of sweep.json: the spec, the column names, the rows and the code versions."""
    return {"spec": spec.to_dict(), "columns": columns(spec), "rows": rows, "versions": code_versions()}


def write_sweep(out: OutputFolder | str | os.PathLike, spec: SweepSpec, rows: list[dict[str, Any]]) -> list[Path]:
    """Write ``out/<name>/sweep.csv``, ``sweep.json`` and the figures, each atomically; the paths.

    ``out``: an ``OutputFolder`` that has claimed ``sweep_files(spec)`` (the command line claims
    before it runs), or a folder, claimed here."""
    if not isinstance(out, OutputFolder):
        out = OutputFolder(out)
        out.claim(sweep_files(spec))
    names = columns(spec)
    frame = pd.DataFrame([{k: _csv_value(row[k]) for k in names} for row in rows], columns=names)
    written = [out.write(f"{spec.name}/sweep.csv", frame.to_csv(index=False)),
               out.write(f"{spec.name}/sweep.json", to_json(sweep_record(spec, rows)) + "\n")]
    for name, data in sweep_figures(spec, rows).items():
        written.append(out.write(f"{spec.name}/{name}", data))
    out.finish(remove_stale=True, within=f"{spec.name}/")
    return written
