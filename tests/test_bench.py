"""The work-precision benchmark on a tiny study: errors, references, front, files."""

from __future__ import annotations

import json
import math
import statistics
from dataclasses import replace

import pandas as pd
import pytest

from validation.reporting.bench import write_bench
from validation.studies import bench
from validation.studies.bench.precision import pareto
from validation.studies.bench.records import BenchRecord, CalibrationRecord
from validation.studies.bench.scaling import slope
from validation.pipeline.configuration import Configuration
from validation.pipeline.runner import Runner
from validation.support.outputs import OutputFolder

#: bench.csv's columns (a contract: the report's readers and people's scripts read them).
BENCH_CSV_COLUMNS = ["scene", "model", "series", "label", "segments", "elements", "step", "method", "rtol", "modes",
                     "status", "steps", "solve_time_s", "build_time_s", "error_transverse", "error_axial", "pareto"]

TINY = replace(
    bench.QUICK,
    scenes=("fig4-wf2",),
    end_time=2.0,
    repeats=1,
    sweep={
        "rsm": (Configuration("rsm", method="radau", rtol=1e-4), Configuration("rsm", method="radau", rtol=1e-7),
                Configuration("rsm", step=0.5), Configuration("rsm", step=0.25), Configuration("rsm", method="rk4")),
        "rsm-stiffened": (Configuration("rsm-stiffened", method="radau", rtol=1e-7),),
        "chain": (Configuration("chain", segments=5, step=0.01), Configuration("chain", segments=10, step=0.01)),
        "ancf": (Configuration("ancf", elements=2, step=0.01), Configuration("ancf", elements=4, step=0.01)),
        "beam2d": (Configuration("beam2d", elements=1, step=0.01), Configuration("beam2d", elements=2, step=0.01)),
        "ffrf": (Configuration("ffrf", modes=1, step=0.02), Configuration("ffrf", modes=1, step=0.01)),
        "ffrf-stiffened": (Configuration("ffrf-stiffened", modes=1, step=0.01),),
    },
    scaling_counts=(10, 20),
    scaling_end_time=0.5,
    throughput_rates=(1.0, 2.0),
    throughput_tip_masses=(0.0,),
    throughput_end_time=0.5,
    campbell_rates=2,
    short_ramp_end_time=0.2,
    large_sweep_rates=1,
    large_sweep_tip_masses=1,
)

#: The bench computes references and a sweep (seconds): `make test-fast` leaves the tests that use it out.
SLOW = pytest.mark.slow


@pytest.fixture(scope="module")
def measured(tmp_path_factory):
    out = tmp_path_factory.mktemp("bench")
    data = bench.run_bench(TINY, Runner.open(out / "store"))
    write_bench(OutputFolder(out), data)
    return out, data


def _row(data, label):
    return next(r for r in data.rows if r.label == label)


@SLOW
def test_errors_fall_with_refinement_and_rk4_checks_the_linear_reference(measured):
    _, data = measured
    assert (_row(data, "rsm method=radau rtol=1e-07").error_transverse
            < _row(data, "rsm method=radau rtol=0.0001").error_transverse)
    # the exact method: its ramp (all of this window) collocated; its error falls with the step
    assert _row(data, "rsm h=0.25").worst_error < _row(data, "rsm h=0.5").worst_error
    assert _row(data, "chain n=10 h=0.01").error_transverse < _row(data, "chain n=5 h=0.01").error_transverse
    assert _row(data, "ancf elements=4 h=0.01").error_transverse < _row(data, "ancf elements=2 h=0.01").error_transverse
    # Two independent integrators of the linear model agree far below every swept error.
    rk4 = _row(data, "rsm method=rk4")
    assert rk4.series == "rsm RK4 (paper)" and rk4.configuration.method == "rk4"
    assert rk4.error_transverse < 1e-6 and rk4.error_axial < 1e-6
    assert data.references["fig4-wf2"].linear.distance_to_rk4["transverse"] == rk4.error_transverse
    nonlinear = data.references["fig4-wf2"].nonlinear
    assert nonlinear.met and nonlinear.estimated_error < TINY.reference_change * 2
    assert data.reference_change == TINY.reference_change
    # the chain at large n lands near the ANCF reference (both approximate the continuum)
    assert nonlinear.chain_check_difference["tip_transverse"] < 1e-3


@SLOW
def test_stiffened_row_and_the_campbell_figure(measured):
    """rsm-stiffened against its own reference (the integrator's error) and, as a model of the
    real beam, its reference against the nonlinear one (the first-order model misses the
    foreshortening of xi_B); the Campbell block times every model."""
    _, data = measured
    row = _row(data, "rsm-stiffened method=radau rtol=1e-07")
    assert row.series == "rsm-stiffened Radau, full" and row.error_transverse < 1e-5
    distance = data.references["fig4-wf2"].stiffened.distance_to_nonlinear
    assert distance["transverse"] < 1e-2 and distance["axial"] > 0.5
    block = data.campbell
    assert block.models == ("rsm", "rsm-stiffened", "chain", "ancf") and block.rates == 2
    assert block.frequencies == 4 * 2 * 3 - 1  # rsm's mode 1 is unstable at the top rate
    assert block.wall_time_s > 0 and block.met == (block.wall_time_s < block.target_s)


@SLOW
def test_formulations_against_their_own_references_and_the_ratio_targets(measured):
    """beam2d and the floating frame are judged against fine runs of their own (their model form
    is not ANCF's or the chain's), their errors fall with refinement, and each ratio target is
    the other model's fastest time within the bound over the model's, both from this bench."""
    _, data = measured
    own = data.references["fig4-wf2"].own
    assert set(own) == {"beam2d", "ffrf", "ffrf-stiffened"}
    assert _row(data, "beam2d elements=2 h=0.01").worst_error < _row(data, "beam2d elements=1 h=0.01").worst_error
    assert (_row(data, "ffrf h=0.01 modes=1").worst_error
            < _row(data, "ffrf h=0.02 modes=1").worst_error)
    targets = {t.name: t for t in data.targets}
    for name, other in (("beam2d_against_chain_at_1e-3", "chain"), ("ffrf_against_ancf_at_1e-3", "ancf")):
        target = targets[name]
        assert target.other == other
        if target.ratio is not None:
            assert target.ratio == pytest.approx(target.other_solve_time_s / target.solve_time_s)
            assert target.met == (target.ratio >= target.target)


@SLOW
def test_the_free_hub_target_is_a_ratio_of_medians_side_by_side_with_its_estimate(measured):
    """Issue 37: rsm on the torque-driven hub against the same beam's prescribed spin-up, both
    run in this bench (as many times each), the ratio of their median solve times; met only
    with the torque-driven run's own step estimate within the bound; the summary prints it."""
    from validation.cli.bench import summary_text
    from validation.reporting.bench import verdict

    _, data = measured
    target = next(t for t in data.targets if t.name == "rsm_torque_within_5x_prescribed")
    assert target.hub == "TorqueHub.constant(20, 8.2, 15)" and target.end_time == TINY.end_time
    assert target.prescribed == "SpinUp(2.006, 15)"  # the rigid body's rate at the torque's end
    assert len(target.solve_times_s) == len(target.prescribed_solve_times_s) == TINY.repeats
    assert target.ratio == pytest.approx(statistics.median(target.solve_times_s)
                                         / statistics.median(target.prescribed_solve_times_s))
    assert target.steps > target.prescribed_steps > 0
    assert target.step_error is not None and 0 < target.step_error < 1e-2
    assert target.met == (target.ratio <= 5.0)
    assert verdict(target) == ("yes" if target.met else f"NO: measured {target.ratio:.3g}x, target <= 5x")
    assert "rsm_torque_within_5x_prescribed" in summary_text(data)


@SLOW
def test_pareto_front_is_not_dominated(measured):
    _, data = measured
    rows = [r for r in data.rows if r.model == "chain"]
    front = pareto(rows)
    assert front
    for point in front:
        assert not any(r.solve_time_s < point.solve_time_s and r.error_transverse < point.error_transverse
                       for r in rows)


@SLOW
def test_files_are_written_and_hold_no_nan(measured):
    out, data = measured
    text = (out / "bench.json").read_text()
    assert BenchRecord.from_json(json.loads(text)) == data
    frame = pd.read_csv(out / "bench.csv")
    assert len(frame) == len(data.rows) and frame["pareto"].any()
    assert list(frame.columns) == BENCH_CSV_COLUMNS
    scaling = pd.read_csv(out / "scaling.csv")
    assert set(scaling["series"]) == {"rsm", "rsm 4 modes", "chain", "ancf"}
    for model, slopes in data.scaling.slopes.items():
        assert math.isfinite(slopes.all), model
    assert [t.name for t in data.targets] == ["rsm_speedup_over_rk4", "chain_solve_time_at_1e-3",
                                              "ancf_solve_time_at_1e-3", "beam2d_against_chain_at_1e-3",
                                              "ffrf_against_ancf_at_1e-3", "ffrf-stiffened_against_ancf_at_1e-3",
                                              "rsm_torque_within_5x_prescribed"]
    calibration = json.loads((out / "calibration.json").read_text())
    assert CalibrationRecord.from_json(calibration) == data.calibration
    assert set(calibration["seconds_per_step"]) == {"rsm", "rsm-stiffened", "chain", "ancf", "beam2d", "ffrf",
                                                    "ffrf-stiffened"}


@SLOW
def test_throughput_on_local_processes_and_a_dask_cluster(measured):
    out, data = measured
    throughput = data.throughput
    assert throughput.points == 2 and throughput.sweep == {"hub.final_rate": (1.0, 2.0), "beam.tip_mass": (0.0,)}
    configurations = throughput.configurations
    assert list(configurations) == ["local, 1 process", "local, 2 processes", "Dask, 2 workers"]
    for row in configurations.values():
        assert row.wall_time_s > 0 and row.points_per_s == pytest.approx(2 / row.wall_time_s)
    one, two, dask = (configurations[k].wall_time_s for k in configurations)
    assert throughput.scaling_efficiency == pytest.approx(one / two / 2)
    assert throughput.dask_overhead_per_point_s == pytest.approx((dask - two) / 2)
    assert json.loads((out / "bench.json").read_text())["throughput"] == throughput.to_json()


def test_slope_of_a_power_law():
    assert slope([10, 20, 40], [1.0, 4.0, 16.0]) == pytest.approx(2.0)


@SLOW
def test_report_draws_the_bench(measured, tmp_path):
    from validation import load_scene
    from validation.reporting.report import write_report

    out, _ = measured
    base = load_scene("fig4-wf2")
    scene = replace(base, run=replace(base.run, end_time=1.0, models=("rsm",)))
    window = replace(scene, name="window", run=replace(scene.run, end_time=0.5))
    report = write_report(tmp_path / "report", scenes=[scene],
                          runner=Runner.open(tmp_path / "store"), bench=out / "bench.json",
                          convergence_scene=window)
    text = (report / "README.md").read_text()
    assert "Pareto front per model on `fig4-wf2`" in text and "rsm_speedup_over_rk4" in text
    assert "rsm_torque_within_5x_prescribed" in text
    assert "The paper's RK4 against the adaptive Radau integrator" in text and "rsm method=rk4" in text
    assert "Throughput of a sweep" in text and "Dask, 2 workers" in text
    # the thresholds the bench recorded (the quick form's), not the full form's
    assert "changes by less than 1e-05 of its peak" in text and "1e-06 of its peak" not in text
    for png in ("bench_fig4-wf2_work_precision.png", "bench_scaling.png"):
        assert (report / png).stat().st_size > 0 and f"]({png})" in text
    with pytest.raises(ValueError, match="no such file"):
        write_report(tmp_path / "again", scenes=[scene],
                     runner=Runner.open(tmp_path / "store"), bench=tmp_path / "missing.json")
