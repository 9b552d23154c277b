"""Scaling sub-study: solve time against n (segments, or ANCF elements) per model, with log-log slopes."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from validation.pipeline.configuration import Configuration
from validation.pipeline.scene import load_scene
from validation.studies.bench.records import Scaling, ScalingRow, ScalingSlope
from validation.studies.bench.study import Study, timed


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


def scaling(study: Study, log) -> Scaling:
    """Solve (and build) time against n (segments or elements) per series on a window of
    fig4-wf2, with log-log slopes; points beyond ``SCALING_BUDGET_S`` are not run."""
    base = load_scene("fig4-wf2")
    scene = replace(base, run=replace(base.run, end_time=study.scaling_end_time))
    rows, slopes = [], {}
    for series, model, knob, knobs, largest in SCALING_SERIES:
        counts, solve, total = [], [], []
        for count in study.scaling_counts:
            if largest is not None and count > largest:
                rows.append(ScalingRow(series=series, model=model, count=count, status="not run"))
                log(f"scaling {series:12s} {knob}={count:5d} not run (beyond n = {largest}, see SCALING_SERIES)")
                continue
            if solve and solve[-1] * 4 > SCALING_BUDGET_S:
                rows.append(ScalingRow(series=series, model=model, count=count, status="over budget"))
                log(f"scaling {series:12s} {knob}={count:5d} skipped (over the {SCALING_BUDGET_S:g} s budget)")
                continue
            result, timing = timed(scene, Configuration(model, **{knob: count}, **knobs), study.repeats)
            counts.append(count)
            solve.append(timing.solve_time_s)
            total.append(timing.solve_time_s + timing.build_time_s)
            rows.append(ScalingRow(series=series, model=model, count=count, status=result.status, steps=result.steps,
                                   solve_time_s=timing.solve_time_s, build_time_s=timing.build_time_s))
            log(f"scaling {series:12s} {knob}={count:5d} {result.status:8s} solve {timing.solve_time_s:8.3f} s "
                f"build {timing.build_time_s:.3f} s")
        slopes[series] = ScalingSlope(all=slope(counts, solve), last_four=slope(counts[-4:], solve[-4:]),
                                      build_and_solve=slope(counts, total), largest_count=counts[-1])
    return Scaling(end_time=study.scaling_end_time, rows=tuple(rows), slopes=slopes)
