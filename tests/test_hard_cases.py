"""Verified means verified: on hard cases, a run that says "verified" is within its bound of the converged run.

A small seeded part of the design of validation/studies/hard_cases.py (one segment, a ramp
inside a step, an impulsive start, rates far past theta'_cr); the full design, with long runs
and heavy tips, is `docs/measurements.py hard-cases` (behind `make bench`). Each model runs at
default settings through the runner, with its own verification and refinements.
"""

from __future__ import annotations

import pytest

from runs import serial
from validation.studies import hard_cases

#: The cases of the design run here, with their models (the chain's refinements on the
#: sudden loads take a minute each: they are in the full design only).
CASES = {"h00-one-segment": hard_cases.MODELS, "h01-ramp-in-step": ("ancf",), "h02-impulsive": ("ancf",),
         "h05-far-past": ("rsm", "rsm-stiffened", "ancf")}
SCENES = {scene.name: scene for scene in hard_cases.design(6) if scene.name in CASES}

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def runner(tmp_path_factory):
    return serial(tmp_path_factory.mktemp("store"))


@pytest.mark.parametrize("case, model", [(case, model) for case, names in CASES.items() for model in names])
def test_a_verified_run_is_within_its_bound_of_the_converged_run(case, model, runner):
    scene = SCENES[case]
    outcome = hard_cases.evaluate(scene, model, runner)
    bound = scene.run.verify_bound
    if outcome.verified:
        # the converged run is converged (its distance to one twice as coarse is well inside
        # the bound), and the verified run is within the bound of it
        assert outcome.reference_change < bound / 4, outcome
        assert outcome.actual <= bound, outcome
        assert outcome.estimated is not None and outcome.reason == ""
    else:
        assert outcome.reason.startswith("not verified: "), outcome


def test_one_segment_is_never_verified_on_a_dropped_knob(runner):
    """The issue's probe: with n = 1 the spatial knob is studied from finer companions, so the
    linear models, about 10 % off the converged run, are not called verified, and the chain
    is refined from n = 1 instead."""
    scene = SCENES["h00-one-segment"]
    for model in ("rsm", "rsm-stiffened"):
        outcome = hard_cases.evaluate(scene, model, runner)
        assert outcome.actual > scene.run.verify_bound and not outcome.verified, outcome
        assert outcome.reason.startswith("not verified"), outcome
    outcome = hard_cases.evaluate(scene, "chain", runner)
    assert outcome.configuration != "chain n=1" and not outcome.configuration.startswith("chain n=1 ")


def test_a_ramp_inside_a_step_is_not_verified(runner):
    """The issue's probe: a rate jump inside one Exudyn step makes the step knob first order,
    which the old estimate took for second order and called verified; now its observed order,
    below the band, is used with the larger safety factor (Fs = 3): an estimate above both the
    bound and the actual error."""
    outcome = hard_cases.evaluate(SCENES["h01-ramp-in-step"], "ancf", runner)
    assert not outcome.verified and "exceeds the bound" in outcome.reason, outcome
    assert outcome.estimated >= outcome.actual, outcome
