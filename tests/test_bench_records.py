"""The bench's records: the committed bench.json read and written back, the shipped cost calibration."""

from __future__ import annotations

import json
import statistics
from dataclasses import replace
from pathlib import Path

import pytest

from validation.pipeline import cost
from validation.pipeline.configuration import KNOBS, Configuration
from validation.studies.bench.calibration import CALIBRATION_SIZES
from validation.studies.bench.records import BenchRecord, BenchRow, CalibrationPoint, CalibrationRecord, fit
from validation.support.jsonio import to_json

ROOT = Path(__file__).resolve().parent.parent
COMMITTED = ROOT / "reports" / "bench" / "bench.json"


@pytest.fixture(scope="module")
def committed():
    return json.loads(COMMITTED.read_text(encoding="utf-8"))


def test_the_committed_bench_json_reads_and_writes_back_unchanged(committed):
    record = BenchRecord.from_json(committed)
    assert record.to_json() == committed
    assert to_json(record.to_json()) + "\n" == COMMITTED.read_text(encoding="utf-8")  # key order too
    assert BenchRecord.from_json(record.to_json()) == record
    # the string keys are typed fields: the paper's RK4 row is a configuration, its series follows
    rk4 = next(row for row in record.rows if row.scene == "fig4-wf2" and row.configuration.method == "rk4")
    assert rk4.configuration == Configuration("rsm", method="rk4") and rk4.series == "rsm RK4 (paper)"
    assert [t.name for t in record.targets] == list(committed["targets"])
    assert record.reference_change == committed["reference_change"]
    assert record.calibration.to_json()["seconds_per_step"] == committed["calibration"]["seconds_per_step"]
    # an older bench.json has no recorded reference change and no calibration: they stay absent
    older = BenchRecord.from_json({k: v for k, v in committed.items() if k not in ("reference_change", "calibration")})
    assert older.reference_change is None and older.calibration is None


def test_a_row_whose_label_is_not_that_of_its_knobs_is_refused(committed):
    row = dict(committed["rows"][0], label="rsm rtol=0.5")
    with pytest.raises(ValueError, match="label = 'rsm rtol=0.5' is not that of its knobs"):
        BenchRow.from_json(row)
    with pytest.raises(ValueError, match="BenchRecord: unknown key 'extra'"):
        BenchRecord.from_json(committed | {"extra": 1})
    with pytest.raises(ValueError, match="is not a target of this suite"):
        chain = committed["targets"]["chain_solve_time_at_1e-3"]
        BenchRecord.from_json(committed | {"targets": {"chain_solve_time_at_1e-4": chain}})


def test_the_report_prints_the_reference_change_the_bench_recorded(committed):
    from validation.reporting.report import _reference_text

    record = BenchRecord.from_json(committed)
    assert "less than 1e-05 of its peak" in _reference_text(replace(record, reference_change=1e-5))
    assert "less than 1e-06 of its peak" in _reference_text(replace(record, reference_change=1e-6))
    older = replace(record, reference_change=None)
    assert "a fraction of its peak that this older bench.json does not record" in _reference_text(older)
    assert "Radau, rtol=1e-10" in _reference_text(record)  # the linear references' own configuration


def _point(model: str, unknowns: int, seconds_per_step: float) -> CalibrationPoint:
    return CalibrationPoint(model=model, configuration=f"{model} {unknowns}", unknowns=unknowns, steps=1000,
                            solve_times_s=(seconds_per_step * 1000 * 1.5, seconds_per_step * 1000,
                                           seconds_per_step * 1000 * 0.9))


def test_fit_recovers_a_line_and_never_goes_negative():
    fixed, per_unknown = fit((_point("chain", 30, 2e-5 + 30 * 1.5e-6), _point("chain", 120, 2e-5 + 120 * 1.5e-6)))
    assert fixed["chain"] == pytest.approx(2e-5) and per_unknown["chain"] == pytest.approx(1.5e-6)
    # noise that makes the larger model look cheaper: no negative cost per unknown, the mean per step
    fixed, per_unknown = fit((_point("rsm", 30, 6e-4), _point("rsm", 120, 5e-4)))
    assert per_unknown["rsm"] == 0.0 and fixed["rsm"] == pytest.approx(5.5e-4)


def test_the_shipped_calibration_is_a_measured_record_cost_reads():
    """calibration.json beside cost.py: a calibration record (provenance, raw timings of each
    model at two sizes, repeats >= 3) whose fit of its own timings is the seconds it carries,
    and those are cost.py's."""
    data = json.loads(cost.CALIBRATION.read_text(encoding="utf-8"))
    record = CalibrationRecord.from_json(data)  # refuses a fit that is not that of the timings
    assert set(data["seconds_per_step"]) == set(data["seconds_per_step_unknown"]) == set(KNOBS)
    assert cost.SECONDS_PER_STEP == data["seconds_per_step"]
    assert cost.SECONDS_PER_STEP_UNKNOWN == data["seconds_per_step_unknown"]
    assert record.repeats >= 3 and {"date", "machine", "python", "versions"} <= set(record.provenance)
    sizes = {(p.model, p.unknowns) for p in record.points}
    assert {model for model, _, _ in CALIBRATION_SIZES} == {model for model, _ in sizes} and len(sizes) == 2 * len(CALIBRATION_SIZES)
    for point in record.points:
        assert len(point.solve_times_s) == record.repeats and point.steps > 0
        assert point.seconds_per_step == statistics.median(point.solve_times_s) / point.steps
    fixed, per_unknown = fit(record.points)
    assert fixed == data["seconds_per_step"] and per_unknown == data["seconds_per_step_unknown"]
    for model in KNOBS:  # every model's step costs something
        assert data["seconds_per_step"][model] + 60 * data["seconds_per_step_unknown"][model] > 0
