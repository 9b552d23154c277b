"""The ``shape`` output: the centre line of every model, its store entry and shape.npz."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest

import models
from models import BeamParameters, SpinUp
from scene_files import write_scene
from validation import load_scene
from validation.cli import main
from runs import run_models
from validation.pipeline.runner import result_content
from validation.pipeline.store import content_key

BEAM = BeamParameters(tip_mass=0.2)
HUB = SpinUp(2.0, 15.0)


def _n(model: str) -> dict:
    """n = 10 for the segment models (the continuum models keep their defaults)."""
    return {"segments": 10} if "segments" in models.model_options(model) else {}


@lru_cache(maxsize=None)
def shaped(model: str, points: int = 11):
    return models.simulate(model, BEAM, HUB, 8.0, 0.05, shape_points=points, **_n(model))


@pytest.mark.parametrize("model", list(models.MODEL_MODULES))
def test_centre_line_runs_from_the_clamp_to_the_tip(model):
    result = shaped(model)
    assert result.shape.shape == (result.time.size, 11, 2)
    np.testing.assert_allclose(result.shape[0, :, 0], BEAM.hub_radius + np.linspace(0.0, BEAM.length, 11), atol=1e-9)
    np.testing.assert_allclose(result.shape[:, 0], [[BEAM.hub_radius, 0.0]] * result.time.size, atol=1e-7)
    np.testing.assert_allclose(result.shape[:, -1, 1], result.tip_transverse, atol=1e-9)
    np.testing.assert_allclose(result.shape[:, -1, 0] - BEAM.hub_radius - BEAM.length, result.tip_axial, atol=1e-9)
    assert models.simulate(model, BEAM, HUB, 0.1, 0.05, **_n(model)).shape is None


@pytest.mark.parametrize("model", ["rsm-stiffened", "chain"])
def test_centre_lines_agree_along_the_beam(model):
    """The deflection along the beam of a model that agrees with ANCF at the tip agrees with
    it everywhere (each point within 1 % of the tip's peak)."""
    ancf = shaped("ancf")
    other = shaped(model)
    peak = np.abs(ancf.tip_transverse).max()
    assert np.abs(other.shape[:, :, 1] - ancf.shape[:, :, 1]).max() < 1e-2 * peak


def test_shape_points_are_checked():
    with pytest.raises(ValueError, match=r"simulate.shape_points = 1: must be an integer >= 2"):
        models.simulate("rsm", BEAM, HUB, 0.1, shape_points=1)


def test_a_scene_asking_for_the_shape_gets_it_stored_and_written(tmp_path, monkeypatch):
    monkeypatch.setenv("ROTBEAM_STORE", str(tmp_path / "store"))
    plain = load_scene(write_scene(tmp_path, "plain", models_list=("rsm", "chain")))
    path = write_scene(tmp_path, "shaped", models_list=("rsm", "chain"))
    path.write_text(path.read_text().replace('description = "test scene shaped"',
                                             'description = "test scene shaped"\noutputs = ["tip_transverse", "shape"]'))
    scene = load_scene(path)
    assert content_key(result_content(scene, "rsm")) != content_key(result_content(plain, "rsm"))
    runs = run_models(scene)
    assert run_models(scene)["chain"].cached and run_models(scene)["chain"].result.shape.shape == (301, 21, 2)
    assert run_models(plain)["rsm"].result.shape is None
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 0
    with np.load(out / "shaped" / "shape.npz") as archive:
        assert set(archive.files) == {"x", "time_rsm", "shape_rsm", "time_chain", "shape_chain"}
        np.testing.assert_array_equal(archive["shape_chain"], runs["chain"].result.shape)
        assert archive["x"][-1] == pytest.approx(scene.beam.length)
    assert (out / "shaped" / "timeseries.csv").read_text().splitlines()[0] == "model,time,tip_transverse"
