"""Solution verification (validation/pipeline/verification.py): companions, estimates, statuses."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from generality_design import beams
from models import SimulationResult, SpinUp, continuum
from validation import load_scene
from validation.pipeline import accuracy, verification
from validation.pipeline.accuracy import relative_error
from validation.pipeline.configuration import Configuration
from runs import run_model
from validation.pipeline.runner import open_store, stored_result
from validation.pipeline.scene import OUTPUTS, HubSpec, RunSpec, Scene


def _labels(configs):
    return [c.label() for c in configs]


def test_companions_are_three_levels_of_one_knob_at_a_time():
    chain = verification.planned_companions(Configuration("chain", segments=20, step=0.01))
    assert _labels(chain) == ["chain n=20 h=0.02", "chain n=20 h=0.04", "chain n=10 h=0.04", "chain n=5 h=0.04"]
    ancf = verification.planned_companions(Configuration("ancf", elements=8, step=0.01))
    assert [(c.elements, c.step) for c in ancf] == [(8, 0.02), (8, 0.04), (4, 0.04), (2, 0.04)]
    rsm = verification.planned_companions(Configuration("rsm", segments=20, method="radau", rtol=1e-7))
    assert [(c.segments, c.rtol) for c in rsm] == [(10, 1e-7), (5, 1e-7), (20, pytest.approx(1e-6)),
                                                   (20, pytest.approx(1e-5))]


def test_where_a_knob_cannot_be_coarsened_it_is_refined():
    """One segment, or a count that does not halve twice: the study goes finer, never skips."""
    one = verification.planned_companions(Configuration("chain", segments=1, step=0.01))
    assert _labels(one) == ["chain n=1 h=0.02", "chain n=1 h=0.04", "chain n=4 h=0.04", "chain n=2 h=0.04"]
    six = verification.planned_companions(Configuration("rsm", segments=6, method="radau", rtol=1e-7))
    assert [c.segments for c in six][:2] == [12, 3]  # 6 halves once: the run sits in the middle
    element = verification.planned_companions(Configuration("ancf", elements=1, step=0.01))
    assert [c.elements for c in element][2:] == [4, 2]


def _result(values, model="chain") -> SimulationResult:
    values = np.asarray(values, dtype=float)
    return SimulationResult(model=model, time=np.arange(values.size, dtype=float), tip_transverse=values,
                            tip_axial=values, status="ok", diverged_at=None, wall_time_s=1.0, steps=values.size)


SHAPE = np.sin(np.linspace(0.0, 6.0, 50))


def _levels(errors, exact=10.0):
    """Three results (finest first) whose deviation from ``exact`` x SHAPE is errors[k] x SHAPE."""
    return [_result((exact + e) * SHAPE) for e in errors]


def test_study_recovers_the_error_of_an_exact_power_law_with_the_safety_factor():
    knob = verification.Knob("step", 2.0, 2.0)
    levels = _levels([0.01, 0.04, 0.16])  # second order: the finest is 0.01 off
    peak = float(np.abs(levels[0].tip_transverse).max())
    error, order, reason = verification.study(knob, levels, 0, peak, "tip_transverse")
    true = 0.01 * float(np.abs(SHAPE).max()) / peak
    assert order == pytest.approx(2.0) and reason == ""
    assert error == pytest.approx(verification.SAFETY_FACTOR * true)
    # the coarsest level's error: the finest's plus the change from it (15 times the finest's error)
    error, _, _ = verification.study(knob, levels, 2, peak, "tip_transverse")
    assert error == pytest.approx((verification.SAFETY_FACTOR + 15) * true) and error >= 16 * true


@pytest.mark.parametrize("errors, why", [
    ([0.04, 0.02, 0.03], "does not converge"),
    ([0.01, 0.16, 2.56], "outside the asymptotic range"),  # order 4: the finest difference is luck
    ([0.01, 0.012, 0.0144], "too slowly"),  # order 0.26
])
def test_study_gives_no_number_outside_the_asymptotic_range(errors, why):
    knob = verification.Knob("step", 2.0, 2.0)
    levels = _levels(errors)
    error, _, reason = verification.study(knob, levels, 0, float(np.abs(levels[0].tip_transverse).max()),
                                          "tip_transverse")
    assert error == math.inf and why in reason


@pytest.mark.parametrize("errors, expected", [
    # first order where the formal one is 2: the observed order, with the larger factor
    ([0.01, 0.02, 0.04], verification.SAFETY_FACTOR_NO_ORDER * 0.01 / (2 - 1)),
    # alternating: half the range of the three (0.2) with the larger factor
    ([0.01, -0.04, 0.16], verification.SAFETY_FACTOR_NO_ORDER * 0.5 * 0.2),
])
def test_study_below_the_band_and_oscillating_is_estimated_conservatively(errors, expected):
    knob = verification.Knob("step", 2.0, 2.0)
    levels = _levels(errors)
    peak = float(np.abs(levels[0].tip_transverse).max())
    error, _, reason = verification.study(knob, levels, 0, peak, "tip_transverse")
    scale = float(np.abs(SHAPE).max()) / peak
    assert reason == "" and error == pytest.approx(expected * scale)
    assert error > abs(errors[0]) * scale  # above the true error of the finest


def test_changes_below_the_floor_are_converged_and_bounded_by_themselves():
    knob = verification.Knob("step", 2.0, 2.0)
    levels = _levels([1e-6, 3e-6, 2e-6])  # the finer change is not below the coarser: noise
    peak = float(np.abs(levels[0].tip_transverse).max())
    scale = float(np.abs(SHAPE).max()) / peak
    bound = 1e-2
    none, _, reason = verification.study(knob, levels, 0, peak, "tip_transverse")
    assert none == math.inf and "does not converge" in reason  # without a floor
    error, _, reason = verification.study(knob, levels, 0, peak, "tip_transverse",
                                          verification.FLOOR_FRACTION * bound)
    assert reason == "" and error == pytest.approx(verification.floor_error(2.0, 2e-6 * scale, 1e-6 * scale))
    assert 1e-6 * scale < error < bound
    # the same pattern a hundred times larger is above the floor: no estimate
    levels = _levels([1e-3, 3e-3, 2e-3])
    error, _, _ = verification.study(knob, levels, 0, peak, "tip_transverse", verification.FLOOR_FRACTION * bound)
    assert error == math.inf


def _synthetic_chain(a: float, b: float):
    """A chain whose error is a h^2 + b / n^2 times SHAPE (exact power laws in both knobs)."""
    def run(config: Configuration) -> SimulationResult:
        return _result((10.0 + a * config.step**2 + b / config.segments**2) * SHAPE)
    return run


def _verified_chain(a: float, b: float, segments: int):
    """The verification of a synthetic chain run (``_synthetic_chain``) at h = 0.01 s, and the
    factor that turns its errors into fractions of its peak."""
    run = _synthetic_chain(a, b)
    config = Configuration("chain", segments=segments, step=0.01)
    result = run(config)
    check = verification.verify(config, result, run, ("tip_transverse",), 1e-2)
    return check, float(np.abs(SHAPE).max()) / float(np.abs(result.tip_transverse).max())


def test_verify_sums_the_knobs_of_exact_power_laws():
    check, scale = _verified_chain(a=10.0, b=0.5, segments=20)
    assert check.by_knob["step"]["tip_transverse"] == pytest.approx(1.25 * 10.0 * 0.01**2 * scale)
    assert check.by_knob["segments"]["tip_transverse"] == pytest.approx(1.25 * 0.5 / 20**2 * scale)
    assert check.verified and check.worst_knob == "segments" and check.reason == ""
    assert len(check.companions) == 4


def test_one_segment_is_estimated_from_finer_companions():
    check, scale = _verified_chain(a=0.0, b=0.5, segments=1)
    assert check.knobs["segments"].refined and check.knobs["segments"].position == 2
    # levels n = 4, 2, 1 (errors b / n^2): the finest's estimate plus the change from it to n = 1
    finest = 1.25 * 0.5 * (1 / 2**2 - 1 / 4**2) / 3
    assert check.by_knob["segments"]["tip_transverse"] == pytest.approx((finest + 0.5 - 0.5 / 16) * scale)
    assert check.by_knob["segments"]["tip_transverse"] >= 0.5 * scale  # the true error of n = 1
    assert not check.verified and "exceeds the bound" in check.reason


def test_a_failed_coarse_companion_moves_the_study_finer():
    exact = _synthetic_chain(a=10.0, b=0.0)

    def run(config: Configuration) -> SimulationResult:
        return replace(exact(config), status="failed") if config.step > 0.03 else exact(config)

    config = Configuration("chain", segments=20, step=0.01)
    check = verification.verify(config, run(config), run, ("tip_transverse",), 1e-2)
    study = check.knobs["step"]
    assert study.refined and study.levels == ("chain n=20 h=0.005", "chain n=20 h=0.01", "chain n=20 h=0.02")
    scale = float(np.abs(SHAPE).max()) / float(np.abs(run(config).tip_transverse).max())
    change = 10.0 * (0.01**2 - 0.005**2)  # the run sits in the middle: the finest's estimate plus this change
    assert study.error["tip_transverse"] == pytest.approx((1.25 * change / 3 + change) * scale)
    # the spatial study then runs at the coarsest step that ran, 2 h
    assert check.knobs["segments"].levels[0] == "chain n=20 h=0.02"


def test_a_run_with_the_papers_rk4_says_its_step_is_not_estimated():
    config = Configuration("rsm", segments=20, method="rk4")
    check = verification.verify(config, _result(10 * SHAPE, "rsm"), lambda c: _result(10 * SHAPE, "rsm"),
                                ("tip_transverse",), 1e-2)
    assert not check.verified and "RK4" in check.reason


def test_divergence_is_physical_only_for_the_linear_model_past_its_critical_rate():
    hub = SpinUp(4.0, 15.0)
    diverged = replace(_result([0.0, 1.0]), status="diverged", diverged_at=12.0)
    assert verification.divergence(diverged, "rsm", 2.91, hub) == "physical"
    assert verification.divergence(replace(diverged, diverged_at=5.0), "rsm", 2.91, hub) == "numerical"
    assert verification.divergence(diverged, "chain", 2.91, hub) == "numerical"
    assert verification.divergence(diverged, "ffrf", 2.91, hub) == "physical"
    assert verification.divergence(diverged, "ffrf-stiffened", None, hub) == "numerical"
    assert verification.divergence(_result([0.0, 1.0]), "rsm", 2.91, hub) is None


def test_paper_scene_runs_carry_estimates_that_bound_their_error(tmp_path):
    """Fig. 4 past theta'_cr, 12 s: the nonlinear models are verified; the paper's linear
    model (n = 20) is not, since its estimate (segments converging at order 1.85, Roache's
    factor 1.25) just passes the bound, while bounding its actual distance to n = 80."""
    scene = load_scene("fig4-wf4")
    scene = replace(scene, run=replace(scene.run, end_time=12.0))
    for name in ("chain", "ancf"):
        run = run_model(scene, name, tmp_path)
        assert run.verification is not None and run.verified, (name, run.estimated_error)
        assert all(0 < e < 1e-2 for e in run.estimated_error.values())
    run = run_model(scene, "rsm", tmp_path)
    assert run.divergence == "physical"
    converged, _, _ = stored_result(scene, Configuration("rsm", segments=80, rtol=1e-8), open_store(tmp_path))
    for out in OUTPUTS:
        assert relative_error(run.result, converged, out) <= run.estimated_error[out], out
    assert run.verified is (max(run.estimated_error.values()) <= scene.run.verify_bound)
    quiet = replace(scene, run=replace(scene.run, verify=False))
    run = run_model(quiet, "chain", tmp_path)
    assert run.verified is None and run.estimated_error is None and run.verification is None


def test_an_abrupt_spin_up_of_a_slender_beam_is_flagged_then_refined(tmp_path):
    """The slender beam b02 of the generality design spun past theta'_cr in 1.5 periods (its
    tip swings to half the length): ANCF with 8 elements is about 1 % off. Its estimate is not
    smaller than that error, so the run is not verified, and the runner refines the elements
    until it is, within a bound of its error."""
    beam = dict(beams())["b02"]
    critical = continuum.critical_rate(beam)
    period = 2 * math.pi / critical
    scene = Scene(name="abrupt", beam=beam, hub=HubSpec("spin-up", 1.5 * critical, 1.5 * period),
                  run=RunSpec(end_time=3 * period, models=("ancf",)))
    run = run_model(scene, "ancf", tmp_path)
    assert run.refinements and run.refinements[0].startswith("ancf elements=8")
    assert run.verified and run.configuration.elements >= 16
    first = Configuration("ancf", elements=8, step=run.configuration.step)
    default, _, _ = stored_result(scene, first, open_store(tmp_path))
    reference, _, _ = stored_result(scene, replace(first, elements=64, step=first.step / 2), open_store(tmp_path))
    error = relative_error(default, reference, "tip_transverse")
    assert error > scene.run.verify_bound / 2  # the default really was marginal
    check = verification.verify(first, default, lambda c: stored_result(scene, c, open_store(tmp_path))[0],
                                ("tip_transverse",), scene.run.verify_bound)
    assert not check.verified and check.estimated_error["tip_transverse"] >= error
    refined, _, _ = stored_result(scene, run.configuration, open_store(tmp_path))
    assert relative_error(refined, reference, "tip_transverse") <= run.estimated_error["tip_transverse"]


def test_accuracy_search_refines_on_numerical_trouble_instead_of_stopping():
    """A step that blows up is refined, not taken for the answer (issue 9: the aluminium strip)."""
    exact = _synthetic_chain(a=1.0, b=0.01)
    calls = []

    def run(config: Configuration) -> SimulationResult:
        calls.append(config)
        if config.step > 0.011 and config.segments >= 10:
            return replace(exact(config), status="diverged", diverged_at=0.5)
        return exact(config)

    choice = accuracy.choose(Configuration("chain", segments=20, step=0.01), 1e-3, ("tip_transverse",), run,
                             trouble=lambda result: result.status != "ok")
    assert calls[0].step == pytest.approx(0.02)  # the ladder starts at twice the physics step
    assert choice.met and choice.configuration.step <= 0.01 and choice.result.status == "ok"


def test_the_accuracy_search_ends_within_its_budget():
    """A tolerance no ladder reaches (run.tolerance = 1e-9 on exact power laws): the search
    stops when the next configuration with its companions would pass its budget."""
    run = _synthetic_chain(a=1.0, b=1.0)
    choice = accuracy.choose(Configuration("chain", segments=20, step=0.01), 1e-9, ("tip_transverse",), run,
                             cost=lambda config: 1.0, budget=20.0)
    assert not choice.met and "budget of 20 s" in choice.reason
    assert len(choice.tried) <= 20  # every run and companion costs 1 s here
