"""Cost guard (validation/pipeline/cost.py): an expensive scene is refused before it runs."""

from __future__ import annotations

import time

import pytest

from scene_files import write_scene
from validation import load_scene
from validation.cli import main
from validation.pipeline import cost
from validation.pipeline.configuration import Configuration


@pytest.mark.parametrize("tables, key", [
    ({"run": {"end_time": 1e9, "output_step": 1e3}}, "run.end_time"),
    ({"beam": {"segments": 100000}}, "beam.segments"),
    ({"beam": {"elements": 1000000}}, "beam.elements"),
    ({"hub": {"final_rate": 1e5}}, "hub.final_rate"),
    ({"run": {"step": 1e-9}}, "run.step"),
])
def test_expensive_scene_is_refused_within_a_second_naming_its_key(tmp_path, capsys, tables, key):
    path = write_scene(tmp_path, models_list=("rsm", "chain", "ancf"), **tables)
    start = time.perf_counter()
    assert main(["run", str(path), "--store", str(tmp_path / "store"), "--out", str(tmp_path / "out")]) == 2
    assert time.perf_counter() - start < 1.0
    message = capsys.readouterr().err
    assert message.startswith(f"error: {path}: {key} = ") and "run.max_cost" in message and message.count("\n") == 1
    assert not (tmp_path / "out").exists() and not (tmp_path / "store").exists()


def test_max_cost_raises_the_budget(tmp_path):
    path = write_scene(tmp_path, run={"end_time": 3000.0, "output_step": 1.0})
    scene = load_scene(path)
    estimate = cost.estimate(scene, Configuration("chain"))
    with pytest.raises(ValueError, match="run.end_time"):
        cost.check(load_scene(write_scene(tmp_path, "tight", run={"end_time": 3000.0, "output_step": 1.0,
                                                                  "max_cost": estimate.seconds / 2})),
                   Configuration("chain"))
    assert cost.check(load_scene(write_scene(tmp_path, "loose", run={"end_time": 3000.0, "output_step": 1.0,
                                                                     "max_cost": estimate.seconds * 2})),
                      Configuration("chain")).seconds == pytest.approx(estimate.seconds)


def test_estimate_is_of_the_right_size(tmp_path):
    """Against a measured run: within a factor 4 either way (a guide, not a promise)."""
    from validation.pipeline.runner import run_configuration
    from validation.pipeline.store import ResultStore

    scene = load_scene(write_scene(tmp_path, models_list=("chain",)))
    config = Configuration("chain")
    result, _, _ = run_configuration(scene, config, ResultStore(tmp_path / "store"))
    assert 0.25 < cost.estimate(scene, config).seconds / result.wall_time_s < 4
