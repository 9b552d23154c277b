"""Generality: beams far from the paper's one, at default settings (issue 9, tests/generality_design.py).

For each of the 12 beams spun up below and past its theta'_cr: chain, ANCF and the
geometrically exact beam2d are verified (their own estimated error within 1 % of the peak),
within 1 % of the peak of a refined run of the same model (segments or elements and step both
refined by 2; its own estimate is its difference to the default run over 3, Richardson), and
within 1 % of each other (beam2d's shear and rotary inertia included: slenderness 150 and up);
the linear model's theta'_cr is within 0.5 % of the continuum value.
"""

from __future__ import annotations

from dataclasses import replace

import pytest

from generality_design import beams, scenes
from models import continuum, rsm_linear
from validation.pipeline.accuracy import relative_error
from runs import run_models
from validation.pipeline.runner import open_store, stored_result

SCENES = scenes(("chain", "ancf", "beam2d"))


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return tmp_path_factory.mktemp("generality-store")


def refined(config):
    space = "segments" if config.model == "chain" else "elements"
    return replace(config, step=config.step / 2, **{space: 2 * getattr(config, space)})


def worst(result, reference, outputs):
    return max(relative_error(result, reference, out) for out in outputs)


def test_the_design_spans_three_decades():
    design = [beam for _, beam in beams()]
    lengths = [b.length for b in design]
    frequencies = [continuum.critical_rate(b) for b in design]
    ratios = [b.tip_mass / b.beam_mass for b in design]
    for values in (lengths, frequencies, ratios):
        assert max(values) / min(values) > 100, values
    assert len(design) >= 12 and len(SCENES) == 2 * len(design)


@pytest.mark.parametrize("name, beam", beams())
def test_linear_critical_rate_is_the_continuum_one(name, beam):
    assert rsm_linear.critical_rate(beam, 20) == pytest.approx(continuum.critical_rate(beam), rel=5e-3)


@pytest.mark.slow  # 24 scenes x 3 models, verified and refined
@pytest.mark.parametrize("scene", SCENES, ids=[s.name for s in SCENES])
def test_nonlinear_models_are_verified_and_right_at_default_settings(scene, store):
    runs = run_models(scene, store=store)
    for name, run in runs.items():
        assert run.result.status == "ok", (name, run.result.message)
        assert run.verified, (name, run.estimated_error)
        reference, _, _ = stored_result(scene, refined(run.configuration), open_store(store))
        assert reference.status == "ok"
        actual = worst(run.result, reference, scene.outputs)
        assert actual < 1e-2, (name, actual)
        assert actual / 3 < 5e-3  # the reference's own estimated error (Richardson)
    assert worst(runs["chain"].result, runs["ancf"].result, scene.outputs) < 1e-2
    assert worst(runs["beam2d"].result, runs["ancf"].result, scene.outputs) < 1e-2
