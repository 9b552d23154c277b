"""The sweep study: runs every point of a sweep spec and returns its rows as a ``SweepRecord``.

Vocabulary: the sweep *spec* (``validation.pipeline.sweep``: a scene TOML plus ``[sweep]``,
parsed into points, each a scene) is run by this *study*, which computes the record and writes
nothing; ``validation.reporting.sweep`` draws and writes the record (sweep.csv, sweep.json, the
maps); ``python -m validation sweep SPEC`` (``validation.cli.sweep``) calls the two. Each point's
models run through the runner and the results store where the execution says
(``validation.pipeline.execution``: local processes or a Dask cluster), so a point already
stored is not recomputed.

A row (``SweepRow``) is one point and model; ``sweep.csv`` has one per line. Its columns
(``COLUMNS``, after the swept keys):

* each swept key under its dotted name (``hub.final_rate``): its value at the point;
* ``model``; ``status``: ``ok``, ``diverged`` or ``failed``; ``diverged_at_s``: s, empty unless
  diverged;
* ``max_abs_tip_transverse_m``, ``max_abs_tip_axial_m``: peak |eta_B| and |xi_B - xi_B(0)| in m
  (empty for an output the scene leaves out). For a diverged run these are the peaks before
  the divergence bound was passed: its series end there;
* ``critical_rate_rad_s``: theta'_cr of the linear model at the point's n, tip mass and
  ``run.terms``, rad/s (empty where those terms have none);
* ``estimated_error``: the largest over the scene's outputs of the run's estimated error
  (relative to the peak; ``ModelRun.estimated_error``); empty where the run carries none
  (``run.verify = false``) or a companion failed (then ``verified`` is false);
* ``wall_time_s``: solve wall time of the run that computed the result, s;
* ``source``: ``computed`` (by this sweep), ``store`` (from the results store) or ``lost``
  (lost with its worker after its retry: status ``failed``, nothing stored);
* ``point`` (index), ``scene`` (the point's name), ``divergence`` (``physical``: the linear
  model past its theta'_cr; ``numerical``; empty), ``verified`` and ``message`` (the solver's
  message, or why the run was lost).

Deprecated (``DEPRECATED_COLUMNS``): ``diverged_at``, ``max_abs_tip_transverse``,
``max_abs_tip_axial`` and ``critical_speed`` repeat the columns named with their units (as
summary.csv names its columns), which come last; the old names keep their places for the
scripts that read them for one release, then go. ``sweep.json``
(``SweepRecord.to_json``) holds the spec, the column names, the rows (by column, null for
empty) and the code versions.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from validation.pipeline.critical_rate import critical_rate
from validation.pipeline.runner import ModelRun, Runner
from validation.pipeline.store import code_versions
from validation.pipeline.summary import largest_estimate, model_summary
from validation.pipeline.sweep import SweepSpec, numeric, parse_sweep
from validation.support.jsonio import finite_or_none, to_json
from validation.support.progress import Progress

#: Deprecated column -> the unit-named column of the same values (one release beside it).
DEPRECATED_COLUMNS = {"diverged_at": "diverged_at_s", "max_abs_tip_transverse": "max_abs_tip_transverse_m",
                      "max_abs_tip_axial": "max_abs_tip_axial_m", "critical_speed": "critical_rate_rad_s"}
#: Columns after the swept keys, in order: the nine the sweep was first written with, the five
#: added beside them, then the unit-named ones (each deprecated name keeps its place).
COLUMNS = ("model", "status", "diverged_at", "max_abs_tip_transverse", "max_abs_tip_axial", "critical_speed",
           "estimated_error", "wall_time_s", "source", "point", "scene", "divergence", "verified", "message",
           *DEPRECATED_COLUMNS.values())
#: Points of the theta'_cr curve on a 2-D map.
CURVE_POINTS = 81
RATE = "hub.final_rate"


@dataclass(frozen=True)
class SweepRow:
    """One point and model of a sweep: the columns of the module docstring (None for empty),
    the swept values in ``values`` (dotted key -> value), SI units as the names say."""

    point: int
    scene: str
    values: dict[str, Any]
    model: str
    status: str
    diverged_at_s: float | None
    max_abs_tip_transverse_m: float | None
    max_abs_tip_axial_m: float | None
    critical_rate_rad_s: float | None
    estimated_error: float | None
    wall_time_s: float
    source: str
    divergence: str | None
    verified: bool | None
    message: str | None

    def by_column(self) -> dict[str, Any]:
        """The row as sweep.csv and sweep.json give it: ``{column: value}``, swept keys first."""
        return {**self.values, **{name: getattr(self, DEPRECATED_COLUMNS.get(name, name)) for name in COLUMNS}}

    @classmethod
    def from_columns(cls, row: dict[str, Any], keys: tuple[str, ...]) -> SweepRow:
        """The row of ``by_column`` (``keys``: the swept keys)."""
        named = {field.name: row[field.name] for field in dataclasses.fields(cls) if field.name != "values"}
        return cls(values={key: row[key] for key in keys}, **named)


@dataclass(frozen=True)
class SweepRecord:
    """What a sweep computed: its spec, one ``SweepRow`` per point and model (points in order,
    each point's models in the scene's order) and the code versions
    (``validation.pipeline.store.code_versions``)."""

    spec: SweepSpec
    rows: tuple[SweepRow, ...]
    versions: dict[str, Any]

    @property
    def columns(self) -> list[str]:
        """The columns of sweep.csv, in order: the swept keys, then ``COLUMNS``."""
        return [*self.spec.keys, *COLUMNS]

    def to_json(self) -> str:
        """The text of sweep.json: ``{spec, columns, rows, versions}`` (rows by column, null for empty)."""
        return to_json({"spec": self.spec.to_dict(), "columns": self.columns,
                        "rows": [row.by_column() for row in self.rows], "versions": self.versions})

    @classmethod
    def from_json(cls, text: str) -> SweepRecord:
        """The record of ``to_json``'s text; the spec is validated again (``parse_sweep``)."""
        data = json.loads(text)
        given = data["spec"]
        spec = parse_sweep({**given["scene"], "sweep": given["sweep"]}, given["source"], given.get("folder"))
        return cls(spec, tuple(SweepRow.from_columns(row, spec.keys) for row in data["rows"]), data["versions"])


def run_sweep(spec: SweepSpec, runner: Runner, progress: Progress | None = None) -> list[dict[str, ModelRun]]:
    """Every point's models (``Runner.scenes``): ``{model: ModelRun}`` per point."""
    return runner.scenes([point.scene for point in spec.points], progress=progress)


def sweep_record(spec: SweepSpec, runs: list[dict[str, ModelRun]]) -> SweepRecord:
    """The record of ``spec``'s runs (``run_sweep``): one row per point and model."""
    rows = []
    for point, point_runs in zip(spec.points, runs):
        critical = critical_rate(point.scene, "rsm")
        for name, run in point_runs.items():
            summary = model_summary(run, point.scene.tip_outputs)
            rows.append(SweepRow(
                point=point.index, scene=point.scene.name, values={key: point.values[key] for key in spec.keys},
                model=name, status=run.result.status, diverged_at_s=run.result.diverged_at,
                max_abs_tip_transverse_m=summary.get("max_abs_tip_transverse"),
                max_abs_tip_axial_m=summary.get("max_abs_tip_axial"), critical_rate_rad_s=critical,
                estimated_error=finite_or_none(largest_estimate(run)),
                wall_time_s=run.result.wall_time_s,
                source="lost" if run.lost else ("store" if run.cached else "computed"),
                divergence=run.divergence, verified=run.verified, message=run.result.message))
    return SweepRecord(spec, tuple(rows), code_versions())


def critical_curve(spec: SweepSpec, rates: list, others: tuple[str, list]) -> tuple[np.ndarray, np.ndarray]:
    """theta'_cr (rad/s) of the linear model against the other key of a 2-D rate sweep (its
    values, or ``CURVE_POINTS`` between its smallest and largest if numbers): (other values, theta'_cr)."""
    key, values = others
    if numeric(values) and len(values) > 1:
        values = list(np.linspace(min(values), max(values), CURVE_POINTS))
        if key in ("beam.segments", "beam.elements", "discretisation.segments", "discretisation.elements"):
            values = sorted({round(v) for v in values})
    base = {RATE: rates[0]}
    critical = [critical_rate(spec.scene_at(base | {key: value}), "rsm") for value in values]
    return np.asarray(values, dtype=float), np.asarray(critical)
