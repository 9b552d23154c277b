"""The bench's files (bench.json, bench.csv, scaling.csv, calibration.json) and figures from its ``BenchRecord``."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd

from validation.reporting import figures
from validation.studies.bench.records import (
    BenchRecord, CalibrationRecord, FreeHubTarget, LargeSweep, RatioTarget, ShortRamp, SolveTimeTarget, SpeedupTarget,
)
from validation.support.jsonio import to_json
from validation.support.outputs import OutputFolder

#: The files ``write_bench`` writes.
BENCH_FILES = ("bench.json", "bench.csv", "scaling.csv", "calibration.json")


def rows_frame(bench: BenchRecord) -> pd.DataFrame:
    """The bench rows as bench.csv has them: one per point, with a ``pareto`` column (on its model's front)."""
    rows = pd.DataFrame([row.to_json() for row in bench.rows]).drop(columns=["solve_times_s"])
    front = {(scene, label) for scene, models in bench.pareto_transverse.items()
             for labels in models.values() for label in labels}
    rows["pareto"] = [(scene, label) in front for scene, label in zip(rows["scene"], rows["label"])]
    return rows


def scaling_frame(bench: BenchRecord) -> pd.DataFrame:
    """The scaling points as scaling.csv has them (a point not run has no times)."""
    return pd.DataFrame([row.to_json() for row in bench.scaling.rows])


def calibration_text(calibration: CalibrationRecord) -> str:
    """calibration.json: the fitted seconds per step, the timings and their provenance."""
    return to_json(calibration.to_json()) + "\n"


def write_bench(out: OutputFolder, bench: BenchRecord) -> None:
    """bench.json, bench.csv, scaling.csv and (when measured) calibration.json into ``out`` (atomically)."""
    out.write("bench.csv", rows_frame(bench).to_csv(index=False))
    out.write("scaling.csv", scaling_frame(bench).to_csv(index=False))
    if bench.calibration is not None:
        out.write("calibration.json", calibration_text(bench.calibration))
    out.write("bench.json", to_json(bench.to_json()) + "\n")
    out.finish()


#: Keys a bench.json of ``python -m validation bench`` has.
_BENCH_KEYS = ("quick", "repeats", "scenes", "references", "rows", "pareto_transverse", "targets", "scaling",
               "provenance")


def read_bench(path: Path) -> BenchRecord:
    """The bench record of the bench.json at ``path``; ValueError naming ``--bench`` if it is not one."""
    if not path.is_file():
        raise ValueError(f"report --bench = {str(path)!r}: no such file (write it with python -m validation bench)")
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
        raise ValueError(f"report --bench = {str(path)!r}: not readable JSON ({error})") from None
    missing = [key for key in _BENCH_KEYS if not isinstance(data, dict) or key not in data]
    if missing:
        raise ValueError(f"report --bench = {str(path)!r}: not a bench.json of this suite (no {missing[0]!r})")
    try:
        return BenchRecord.from_json(data)
    except (ValueError, KeyError, TypeError, AttributeError) as error:
        raise ValueError(f"report --bench = {str(path)!r}: not a bench.json of this suite ({error})") from None


def work_precision_figure(scene: str) -> str:
    """File name of the work-precision diagram of ``scene``."""
    return f"bench_{scene}_work_precision.png"


#: File name of the scaling plot.
SCALING_FIGURE = "bench_scaling.png"


def figure_files(bench: BenchRecord) -> list[str]:
    """Every figure ``bench_figures`` draws."""
    return [work_precision_figure(scene) for scene in bench.scenes] + [SCALING_FIGURE]


def bench_figures(bench: BenchRecord) -> dict[str, bytes]:
    """The work-precision diagram of each scene (thick: Pareto fronts) and the scaling plot, as PNG."""
    rows = rows_frame(bench)
    pngs = {work_precision_figure(scene): figures.png(figures.work_precision(
        f"{scene}: solve time against error of η_B (thick: Pareto front per model)", rows[rows["scene"] == scene]))
        for scene in bench.scenes}
    slopes = {series: slope.to_json() for series, slope in bench.scaling.slopes.items()}
    pngs[SCALING_FIGURE] = figures.png(figures.scaling(scaling_frame(bench), slopes))
    return pngs


def _shown(value: float, target: float) -> str:
    """``value`` with 3 significant digits, more where fewer would print it equal to ``target``
    (a time of 0.5004 s against a 0.5 s target reads 0.5004, not 0.5)."""
    for digits in range(3, 10):
        text = np.format_float_positional(value, precision=digits, unique=False, fractional=False, trim="-")
        if float(text) != target:
            return text
    return repr(value)


def verdict(record: SpeedupTarget | SolveTimeTarget | RatioTarget | FreeHubTarget | ShortRamp | LargeSweep) -> str:
    """'yes', or 'NO' with why, from the bench's record: the value measured against the target
    (``"NO: measured 3.30x, target >= 5x"``), or that no configuration met the error bound."""
    if record.met:
        return "yes"
    if isinstance(record, FreeHubTarget):
        if record.ratio > record.target:
            return f"NO: measured {_shown(record.ratio, record.target)}x, target <= {record.target:g}x"
        return "NO: the torque-driven run's step has no estimate within its bound"
    if isinstance(record, (SpeedupTarget, RatioTarget)):
        if record.ratio is None:
            return f"NO: no configuration within the error bound {record.error_bound:g}"
        return f"NO: measured {_shown(record.ratio, record.target)}x, target >= {record.target:g}x"
    if isinstance(record, SolveTimeTarget) and record.solve_time_s is None:
        return f"NO: no configuration within the error bound {record.error_bound:g}"
    measured = record.wall_time_s if isinstance(record, LargeSweep) else record.solve_time_s
    return f"NO: measured {_shown(measured, record.target_s)} s, target < {record.target_s:g} s"
