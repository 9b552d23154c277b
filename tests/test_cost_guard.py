"""Cost guard (validation/pipeline/cost.py): an expensive scene is refused before it runs, a run is bounded while it runs."""

from __future__ import annotations

import json
import math
import time
from dataclasses import replace

import pytest

import models
from models import BeamParameters, SpinUp
from scene_files import write_scene
from validation import load_scene
from validation.cli import main
from validation.pipeline import cost
from validation.pipeline.configuration import Configuration, resolved, simulate_configuration
from validation.pipeline.runner import result_content, stored_result
from validation.pipeline.scene import Scene
from validation.pipeline.store import ResultStore, content_key


@pytest.mark.parametrize("tables, key", [
    ({"run": {"end_time": 1e9, "output_step": 1e3}}, "run.end_time"),
    ({"discretisation": {"segments": 100000}}, "discretisation.segments"),
    ({"discretisation": {"elements": 1000000}}, "discretisation.elements"),
    # 1e5 rad/s put ANCF within 1.2 times the 600 s budget: the measured cost per step decides
    # it; ten times the rate is over the budget for every model whatever the calibration
    ({"hub": {"final_rate": 1e6}}, "hub.final_rate"),
    ({"discretisation": {"step": 1e-9}}, "discretisation.step"),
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


def test_estimate_counts_the_steps_of_a_fixed_step_run(tmp_path):
    """Against a measured run: the chain's steps exactly, and its seconds are those steps at the
    cost per step (the seconds per step are the bench's to measure: no test times a run)."""
    from validation.pipeline.runner import stored_result
    from validation.pipeline.store import ResultStore

    scene = load_scene(write_scene(tmp_path, models_list=("chain",)))
    config = Configuration("chain")
    result, _, _ = stored_result(scene, config, ResultStore(tmp_path / "store"))
    estimate = cost.estimate(scene, config)
    assert estimate.steps == result.steps
    assert estimate.seconds == pytest.approx(result.steps * cost.seconds_per_step(resolved(config, scene)))


def _probe(tmp_path, name: str, **tables) -> Scene:
    """The paper's beam (n = 20) run by rsm with ``tables`` merged into its [hub] and [run]."""
    run = {"end_time": 30.0, "output_step": 0.01, "models": ["rsm"], "verify": False} | tables.get("run", {})
    return load_scene(write_scene(tmp_path, name, discretisation={"segments": 20}, hub=tables.get("hub", {}), run=run))


@pytest.mark.parametrize("name, tables", [
    # the probes, cut short (the ringing they excite goes on at the same rate)
    ("ramp-0.05", {"hub": {"ramp_time": 0.05}, "run": {"end_time": 0.4}}),
    ("turning-hub-from-rest", {"hub": {"initial_rate": 1.0}, "run": {"end_time": 0.1}}),
    # the same hub from its steady state: no sudden load, no ringing
    ("turning-hub-steady", {"hub": {"initial_rate": 1.0}, "run": {"end_time": 3.0, "initial_state": "steady"}}),
])
def test_the_estimate_follows_the_ringing_a_sudden_load_excites(tmp_path, name, tables):
    """Within a factor 3 of the steps Radau takes (measured 1.7, 1.1 and 1.6 times them;
    before: 0.015, 0.002 and 1.6 times)."""
    scene = _probe(tmp_path, name, **tables)
    config = Configuration("rsm", method="radau")
    result = simulate_configuration(scene, config)
    assert result.status == "ok"
    assert 1 / 3 < cost.estimate(scene, config).steps / result.steps < 3
    if name != "turning-hub-steady":  # the axial modes ring: thousands of steps per second
        assert result.steps > 3000


def test_a_turning_hub_on_a_beam_at_rest_is_refused_naming_the_initial_state(tmp_path, capsys):
    """The issue's second probe in full (30 s; it would take about 20 minutes)."""
    scene = _probe(tmp_path, "turning", hub={"initial_rate": 1.0})
    with pytest.raises(ValueError, match=r"run.initial_state = 'rest': the rsm run would take about .* s on this "
                                         r"machine \(1.\d+e\+06 steps x 60 unknowns\), more than run.max_cost = 600 s"):
        cost.check(scene, Configuration("rsm", method="radau"))
    steady = replace(scene, run=replace(scene.run, initial_state="steady"))
    assert cost.check(steady, Configuration("rsm")).steps < 1000


@pytest.mark.parametrize("model", ["rsm", "chain", "ancf"])
def test_a_run_past_its_step_budget_ends_failed_and_is_not_stored(tmp_path, model):
    """run.max_cost = 2 ms buys a few steps: the run stops there, says so and stays out of the
    store; with the default budget the same run concludes and is stored under the same key."""
    tight = load_scene(write_scene(tmp_path, "tight", models_list=(model,), run={"max_cost": 2e-3}))
    config = Configuration(model, method="radau") if model == "rsm" else Configuration(model)
    budget = cost.step_budget(tight, config)
    assert budget == math.ceil(cost.BUDGET_FACTOR * 2e-3 / cost.seconds_per_step(resolved(config, tight)))
    store = ResultStore(tmp_path / "store")
    result, cached, key = stored_result(tight, config, store)
    assert result.status == "failed" and not cached and result.steps <= budget
    assert result.message.startswith(f"run.max_cost = 0.002 s: stopped after max_steps = {budget} steps at t = ")
    assert "of 3 s" in result.message and result.time[-1] < 3.0
    assert store.get(key) is None
    loose = load_scene(write_scene(tmp_path, "loose", models_list=(model,)))
    concluded, cached, same = stored_result(loose, config, store)
    assert concluded.status == "ok" and not cached and same == key and store.get(key) is not None
    assert "max_steps_reached" not in concluded.solver_stats


def test_the_budget_is_no_part_of_the_store_key(tmp_path):
    """Results are keyed by what they depend on: not by run.max_cost nor the step budget."""
    tight = load_scene(write_scene(tmp_path, "tight", run={"max_cost": 2e-3}))
    loose = load_scene(write_scene(tmp_path, "loose", run={"max_cost": 1e4}))
    assert cost.step_budget(tight, Configuration("rsm")) < cost.step_budget(loose, Configuration("rsm"))
    for model in ("rsm", "chain", "ancf"):
        content = result_content(tight, model)
        assert content == result_content(loose, model) and "max_steps" not in content["options"]
        assert content_key(content) == content_key(result_content(loose, model))


def test_a_run_the_estimate_misjudges_ends_failed_through_the_command(tmp_path, capsys, monkeypatch):
    """A budget of a tenth of the steps the guard admitted: the run stops, `run` reports it
    (status failed, the message in summary.json) and stores nothing."""
    path = write_scene(tmp_path, models_list=("rsm",))
    scene = load_scene(path)
    estimated = cost.estimate(scene, Configuration("rsm"))
    path = write_scene(tmp_path, models_list=("rsm",), run={"max_cost": estimated.seconds})
    monkeypatch.setattr(cost, "BUDGET_FACTOR", 0.1)
    out, store = tmp_path / "out", tmp_path / "store"
    assert main(["run", str(path), "--store", str(store), "--out", str(out)]) == 0
    summary = json.loads((out / "small" / "summary.json").read_text())["models"]["rsm"]
    assert summary["status"] == "failed" and summary["message"].startswith(
        f"run.max_cost = {estimated.seconds:g} s: stopped after max_steps = ")
    assert ResultStore(store).get(content_key(result_content(scene, "rsm"))) is None


@pytest.mark.parametrize("model", ["rsm", "chain"])
def test_max_steps_is_an_integer_of_at_least_one(model):
    for bad in (0, 2.5, True):
        with pytest.raises(ValueError, match=rf"^simulate.max_steps = {bad!r}: must be an integer >= 1$"):
            models.simulate(model, BeamParameters(), SpinUp(2.0, 1.0), 0.1, segments=4, max_steps=bad)
