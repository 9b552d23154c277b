"""The table of a page's runs: one row per scene and model, the differences of model pairs, and the
numbers as printed, at the precision each run's estimated error supports."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from validation.pipeline.runner import ModelRun
from validation.pipeline.summary import SceneResults, largest_estimate

_PAIRS = (("rsm", "chain"), ("rsm-stiffened", "chain"), ("chain", "ancf"), ("beam2d", "ancf"), ("ffrf", "rsm"),
          ("ffrf-stiffened", "rsm-stiffened"))


def differences_frame(runs: dict[str, ModelRun]) -> pd.DataFrame:
    """eta_B differences (m) of the model pairs ``_PAIRS`` (each linear model against its nonlinear
    or its other-code twin, the continuum beams against each other) over their common output
    times (s); a diverged model ends its column early (NaN after)."""
    times = max((run.result.time for run in runs.values()), key=len)
    frame = pd.DataFrame({"time": times})
    for a, b in _PAIRS:
        if a in runs and b in runs:
            ra, rb = runs[a].result, runs[b].result
            k = min(ra.time.size, rb.time.size)
            column = np.full(times.size, np.nan)
            column[:k] = ra.tip_transverse[:k] - rb.tip_transverse[:k]
            frame[f"{a} - {b}"] = column
    return frame


def summary_rows(results: list[SceneResults]) -> pd.DataFrame:
    """One row per scene and model: status, peak eta_B (m), largest difference to the
    other models (m), the configuration run and its estimated error (the wall times are
    ``timings.timings_frame``'s)."""
    rows = []
    for item in results:
        diffs = differences_frame(item.runs)
        for name, run in item.runs.items():
            model = item.summary["models"][name]
            pair_max = {
                column: float(np.nanmax(np.abs(diffs[column])))
                for column in diffs.columns.drop("time")
                if name in column.split(" - ")
            }
            rows.append(
                {
                    "scene": item.scene.name,
                    "model": name,
                    "status": model["status"],
                    "diverged_at_s": model["diverged_at"],
                    # added to summary.json by the divergence verification; None before it
                    "diverged_at_error_s": model.get("diverged_at_error"),
                    "max_abs_tip_transverse_m": model.get("max_abs_tip_transverse"),
                    "max_abs_tip_axial_m": model.get("max_abs_tip_axial"),
                    "largest_difference_m": max(pair_max.values()) if pair_max else None,
                    "steps": model["steps"],
                    "newton_failures": model["newton_failures"],
                    "step_reductions": model["step_reductions"],
                    "configuration": run.configuration.label(),
                    "refined_to": model["refined_to"],
                    "estimated_error": _finite_or_none(largest_estimate(run)),
                    "verified": verified_text(run),
                    "divergence": run.divergence,
                }
            )
    return pd.DataFrame(rows)


def _finite_or_none(value: float | None) -> float | None:
    return None if value is None or not np.isfinite(value) else value


def verified_text(run: ModelRun) -> str:
    """'yes', 'NO' or 'not checked' for tables people read."""
    return {True: "yes", False: "NO", None: "not checked"}[run.verified]


#: Most significant digits a table of runs shows (a number without an estimate to go by).
MOST_DIGITS = 6


def digits(value: float, uncertainty: float | None) -> int:
    """Significant digits of ``value`` whose last lies at the decade of ``uncertainty`` (same unit):
    2 to ``MOST_DIGITS``, the most where there is no uncertainty."""
    if not uncertainty or not math.isfinite(uncertainty) or not value or not math.isfinite(value):
        return MOST_DIGITS
    return max(2, min(MOST_DIGITS, math.floor(math.log10(abs(value))) - math.floor(math.log10(abs(uncertainty))) + 1))


def _number(value) -> float | None:
    return float(value) if isinstance(value, (int, float)) and math.isfinite(value) else None


def printed(rows: pd.DataFrame) -> pd.DataFrame:
    """``summary_rows`` with its numbers as text at the precision each run's estimated error supports
    (e, relative to the peak): a peak v to the decade of e v, a difference of two models to that of
    their two e v, a divergence time to that of its estimated error; the errors to two digits; six
    digits where there is no estimate. Printed so, a number keeps its digits when the run is
    reproduced within its error, as the report is on another machine (``baseline``)."""
    shown = rows.astype(object)
    spread = {}  # scene -> model -> e times the peak of eta_B, m
    for row in rows.itertuples(index=False):
        e, peak = _number(row.estimated_error), _number(row.max_abs_tip_transverse_m)
        spread.setdefault(row.scene, {})[row.model] = e * peak if e is not None and peak is not None else None

    def text(value, uncertainty, most=None) -> object:
        value = _number(value)
        return "-" if value is None else f"{value:.{most or digits(value, uncertainty)}g}"

    for k, row in zip(rows.index, rows.itertuples(index=False)):
        e = _number(row.estimated_error)
        for column in ("max_abs_tip_transverse_m", "max_abs_tip_axial_m"):
            value = _number(getattr(row, column))
            shown.at[k, column] = text(value, None if e is None or value is None else e * value)
        own, others = spread[row.scene][row.model], [s for m, s in spread[row.scene].items() if m != row.model]
        pair = None if own is None or None in others else own + max(others, default=0.0)
        shown.at[k, "largest_difference_m"] = text(row.largest_difference_m, pair)
        shown.at[k, "diverged_at_s"] = text(row.diverged_at_s, _number(getattr(row, "diverged_at_error_s", None)))
        for column in ("estimated_error", "diverged_at_error_s"):
            shown.at[k, column] = text(getattr(row, column), None, most=2) if _number(getattr(row, column)) else getattr(row, column)
    # the counts (NaN-padded floats) as integers; a missing estimate stays NaN (NO_ESTIMATE)
    return shown.map(lambda v: f"{v:.{MOST_DIGITS}g}" if isinstance(v, float) and math.isfinite(v) else v)
