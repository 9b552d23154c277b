"""The sweep's files: sweep.csv, sweep.json and the figures of a ``SweepRecord``, drawn and written.

``DIR/<name>/sweep.csv`` has the record's rows, one per point and model, in its columns
(``validation.studies.sweep``: units and the deprecated names); ``sweep.json`` is
``SweepRecord.to_json``.

Figures (``validation.reporting.sweep_plots``: axes in words and units, points not verified
marked): a 1-D sweep gets ``peaks.png``, the peaks against the swept value with a line per
model (crosses: diverged, the peak before the bound; failed points left out). A 2-D sweep
(first key across, second up) gets maps: ``rsm_status.png``, the linear model's status with
its theta'_cr curve (when ``hub.final_rate`` is one of the keys); ``rsm_peak_ratio.png``, its
peak |eta_B| over the nonlinear model's (the chain, else ANCF) where both are ``ok``, centred
on 1; ``chain_ancf_difference.png``, (chain - ANCF) / ANCF of peak |eta_B| in per cent where
both are ``ok``. A cell is hatched where a model it shows is not verified. A map is drawn when
its models ran; sweeps of three keys or more get no figures.

The folder ``DIR/`` is the suite's (``validation.support.outputs.OutputFolder``): the files
of ``sweep_files`` are claimed before anything runs, and a file there the suite did not write
is never overwritten.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from validation.pipeline.scene_keys import key_info
from validation.pipeline.sweep import SweepSpec, numeric
from validation.reporting import figures, sweep_plots
from validation.studies.sweep import RATE, SweepRecord, critical_curve
from validation.support.jsonio import to_json
from validation.support.outputs import OutputFolder

#: The peak the maps compare.
PEAK = "max_abs_tip_transverse_m"


def sweep_frame(record: SweepRecord) -> pd.DataFrame:
    """The record's rows in the columns of sweep.csv (``SweepRecord.columns``; None for empty)."""
    return pd.DataFrame([row.by_column() for row in record.rows], columns=record.columns)


def _sorted(values: tuple) -> list:
    return sorted(values) if numeric(values) else list(values)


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
    peak = _grid(frame, x, y, model, PEAK)
    return np.where(status == "ok", peak, np.nan).astype(float)


def _unverified(frame: pd.DataFrame, x, y, *models: str) -> np.ndarray:
    """[j, i] booleans: a run of ``models`` at (x_i, y_j) is not verified (``verified`` false)."""
    # elementwise: None (not checked, or no run there) is not False
    return np.logical_or.reduce([_grid(frame, x, y, model, "verified") == False for model in models])  # noqa: E712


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


def sweep_figures(record: SweepRecord) -> dict[str, bytes]:
    """The sweep's figures as PNG files by name (``figure_names``; see the module docstring)."""
    spec, frame = record.spec, sweep_frame(record)
    names = figure_names(spec)
    if names == ("peaks.png",):
        key = spec.keys[0]
        speeds = frame["critical_rate_rad_s"]
        critical = speeds.iloc[0] if key == RATE and speeds.nunique() == 1 else None
        return {"peaks.png": figures.png(sweep_plots.sweep_peaks(
            f"{spec.name}: peaks against {key_info(key).label}", (key, _sorted(spec.axes[0][1])), frame, critical))}
    if not names:
        return {}
    (kx, vx), (ky, vy) = spec.axes
    x, y = (kx, _sorted(vx)), (ky, _sorted(vy))
    curve = None
    if RATE in (kx, ky) and (kx == RATE or numeric(vx)) and (ky == RATE or numeric(vy)):
        others, speeds = critical_curve(spec, list(vx if kx == RATE else vy), y if kx == RATE else x)
        curve = (speeds, others) if kx == RATE else (others, speeds)
    out = {}
    if "rsm_status.png" in names:
        out["rsm_status.png"] = figures.png(sweep_plots.sweep_status_map(
            f"{spec.name}: status of the linear model (rsm)", x, y, _grid(frame, x, y, "rsm", "status"), curve,
            _unverified(frame, x, y, "rsm")))
    if "rsm_peak_ratio.png" in names:
        nonlinear = next(m for m in ("chain", "ancf") if m in set(frame["model"]))
        ratio = _bounded_peaks(frame, x, y, "rsm") / _bounded_peaks(frame, x, y, nonlinear)
        out["rsm_peak_ratio.png"] = figures.png(sweep_plots.sweep_value_map(
            f"{spec.name}: peak $|\\eta_B|$ of the linear model (rsm) over {nonlinear}'s, where both are ok",
            x, y, ratio, f"rsm / {nonlinear} of peak $|\\eta_B|$ (1: equal)", curve, centre=1.0,
            unverified=_unverified(frame, x, y, "rsm", nonlinear)))
    if "chain_ancf_difference.png" in names:
        ancf = _bounded_peaks(frame, x, y, "ancf")
        difference = (_bounded_peaks(frame, x, y, "chain") - ancf) / ancf
        out["chain_ancf_difference.png"] = figures.png(sweep_plots.sweep_value_map(
            f"{spec.name}: (chain - ANCF) / ANCF of peak $|\\eta_B|$, where both are ok", x, y, difference,
            "(chain - ANCF) / ANCF of peak $|\\eta_B|$ [%]", curve, centre=0.0,
            unverified=_unverified(frame, x, y, "chain", "ancf"), percent=True))
    return out


def _csv_value(value: Any) -> Any:
    return to_json(value, canonical=True) if isinstance(value, (list, tuple, dict)) else value


def write_sweep(out: OutputFolder | str | os.PathLike, record: SweepRecord) -> list[Path]:
    """Write ``out/<name>/sweep.csv``, ``sweep.json`` and the figures, each atomically; the paths.

    ``out``: an ``OutputFolder`` that has claimed ``sweep_files(record.spec)`` (the command line
    claims before it runs), or a folder, claimed here."""
    spec = record.spec
    if not isinstance(out, OutputFolder):
        out = OutputFolder(out)
        out.claim(sweep_files(spec))
    frame = sweep_frame(record).map(_csv_value)
    written = [out.write(f"{spec.name}/sweep.csv", frame.to_csv(index=False)),
               out.write(f"{spec.name}/sweep.json", record.to_json() + "\n")]
    for name, data in sweep_figures(record).items():
        written.append(out.write(f"{spec.name}/{name}", data))
    out.finish(remove_stale=True, within=f"{spec.name}/")
    return written
