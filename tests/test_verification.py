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
from validation.pipeline.runner import run_configuration, run_model
from validation.pipeline.scene import HubSpec, RunSpec, Scene


def test_companions_are_coarser_one_knob_at_a_time():
    chain = verification.companions(Configuration("chain", segments=20, step=0.01))
    assert [(c.configuration.segments, c.configuration.step, c.against) for c in chain] == [(20, 0.04, None), (10, 0.04, 0)]
    ancf = verification.companions(Configuration("ancf", elements=8, step=0.01))
    assert [c.configuration.elements for c in ancf] == [8, 4, 2] and ancf[1].order_from == 2
    (rsm,) = verification.companions(Configuration("rsm", segments=20, method="radau", rtol=1e-7))
    assert rsm.configuration.segments == 10 and rsm.configuration.rtol == pytest.approx(1e-5)


def _result(values) -> SimulationResult:
    values = np.asarray(values, dtype=float)
    return SimulationResult(model="chain", time=np.arange(values.size, dtype=float), tip_transverse=values,
                            tip_axial=values, status="ok", diverged_at=None, wall_time_s=1.0, steps=values.size)


def test_estimate_sums_the_knobs_with_their_richardson_divisors():
    """Exact second order in time (error 1 at h) and in space: the estimate recovers it."""
    run = _result([0.0, 10.0])
    step_coarse = _result([0.0, 10.0 + 15 * 1e-3 * 10])  # 4 h: 16 e - e = 15 e
    space_coarse = _result([0.0, 10.0 + 15 * 1e-3 * 10 + 3 * 2e-3 * 10])  # n / 2 at 4 h: 4 e_n - e_n
    parts = verification.companions(Configuration("chain", segments=20, step=0.01))
    check = verification.verify(run, parts, [step_coarse, space_coarse], ("tip_transverse",), 1e-2)
    assert check.by_knob["step"]["tip_transverse"] == pytest.approx(1e-3)
    assert check.by_knob["segments"]["tip_transverse"] == pytest.approx(2e-3)
    assert check.verified and check.worst_knob == "segments"
    failed = replace(space_coarse, status="failed")
    assert not verification.verify(run, parts, [step_coarse, failed], ("tip_transverse",), 1e-2).verified


def test_divergence_is_physical_only_for_the_linear_model_past_its_critical_rate():
    hub = SpinUp(4.0, 15.0)
    diverged = replace(_result([0.0, 1.0]), status="diverged", diverged_at=12.0)
    assert verification.divergence(diverged, "rsm", 2.91, hub) == "physical"
    assert verification.divergence(replace(diverged, diverged_at=5.0), "rsm", 2.91, hub) == "numerical"
    assert verification.divergence(diverged, "chain", 2.91, hub) == "numerical"
    assert verification.divergence(_result([0.0, 1.0]), "rsm", 2.91, hub) is None


def test_paper_scene_runs_carry_verified_estimates(tmp_path):
    scene = load_scene("fig4-wf4")
    scene = replace(scene, run=replace(scene.run, end_time=12.0))
    for name in ("rsm", "chain", "ancf"):
        run = run_model(scene, name, tmp_path)
        assert run.verification is not None and run.verified, (name, run.estimated_error)
        assert all(0 < e < 1e-2 for e in run.estimated_error.values())
    assert run_model(scene, "rsm", tmp_path).divergence == "physical"
    quiet = replace(scene, run=replace(scene.run, verify=False))
    run = run_model(quiet, "chain", tmp_path)
    assert run.verified is None and run.estimated_error is None and run.verification is None


def test_an_abrupt_spin_up_of_a_slender_beam_is_flagged_then_refined(tmp_path):
    """The slender beam b02 of the generality design spun past theta'_cr in 1.5 periods (its tip
    swings to half the length): ANCF with 8 elements is about 1 % off. Its estimate (elements converge below their asymptotic order
    here, and the observed order says so) is not smaller than that error, so the run is not
    verified, and the runner refines the elements until it is."""
    beam = dict(beams())["b02"]
    critical = continuum.critical_speed(beam)
    period = 2 * math.pi / critical
    scene = Scene(name="abrupt", beam=beam, hub=HubSpec("spin-up", 1.5 * critical, 1.5 * period),
                  run=RunSpec(end_time=3 * period, models=("ancf",)))
    run = run_model(scene, "ancf", tmp_path)
    assert run.refinements and run.refinements[0].startswith("ancf elements=8")
    assert run.verified and run.configuration.elements == 16
    first = Configuration("ancf", elements=8, step=run.configuration.step)
    default, _, _ = run_configuration(scene, first, tmp_path)
    reference, _, _ = run_configuration(scene, replace(first, elements=32, step=first.step / 2), tmp_path)
    error = relative_error(default, reference, "tip_transverse")
    assert error > scene.run.verify_bound / 2  # the default really was marginal
    parts = verification.companions(first)
    check = verification.verify(default, parts, [run_configuration(scene, p.configuration, tmp_path)[0] for p in parts],
                                ("tip_transverse",), scene.run.verify_bound)
    assert not check.verified and check.estimated_error["tip_transverse"] >= error


def test_accuracy_search_refines_on_numerical_trouble_instead_of_stopping():
    """A step that blows up is refined, not taken for the answer (issue 9: the aluminium strip)."""
    knobs = accuracy.ladder("chain", 0.01)
    calls = []

    def run(config: Configuration) -> SimulationResult:
        calls.append(config)
        if config.step > 0.011:
            return replace(_result([0.0, 1.0]), status="diverged", diverged_at=0.5)
        return _result([0.0, 1.0])

    choice = accuracy.choose("chain", 1e-3, ("tip_transverse",), run, knobs,
                             trouble=lambda result: result.status != "ok")
    assert choice.met and choice.configuration.step == pytest.approx(0.01)
    assert [c.step for c in calls][0] == pytest.approx(0.02)
