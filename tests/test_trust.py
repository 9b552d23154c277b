"""Trust that says what to do: the advice of a run that is not verified, refinements in the run table, plausibility warnings."""

from __future__ import annotations

import re
import warnings
from dataclasses import replace

import pytest

from tests.runs import run_model, run_models
from validation.cli.run import _format
from validation.pipeline import plausibility
from validation.pipeline.scene import bundled_scenes, load_scene, parse_scene
from validation.pipeline.store import MemoryStore
from validation.pipeline.summary import NO_ESTIMATE, scene_summary

#: Fig. 4 at w_f = 1 rad/s: rsm's estimate at n = 20 is dominated by n (order 2), a few 1e-4 of the peak.
BOUND = 1e-4


def _fig4(segments: int | None):
    scene = load_scene("fig4-wf1")
    return replace(scene, run=replace(scene.run, verify_bound=BOUND, models=("rsm",)),
                   discretisation=replace(scene.discretisation, segments=segments))


def test_not_verified_names_the_key_and_a_value_that_meets_the_bound():
    """The scene gives n = 20, so rsm stays there, not verified; its advice names
    discretisation.segments and a value, and a run at that value is verified."""
    store = MemoryStore()
    pinned = run_model(_fig4(20), "rsm", store)
    assert pinned.verified is False and pinned.configuration.segments == 20 and not pinned.refinements
    found = re.search(r"segments dominates .*: discretisation\.segments = (\d+) would meet the bound", pinned.advice)
    assert found, pinned.advice
    assert "is the scene's own n" in pinned.advice  # why it was not refined
    suggested = int(found[1])
    assert 20 < suggested < 80
    again = run_model(_fig4(suggested), "rsm", store)
    assert again.verified is True and max(again.estimated_error.values()) <= BOUND


def test_the_linear_models_are_refined_when_the_scene_leaves_n_open_and_the_table_says_so(tmp_path):
    """Without discretisation.segments the linear model is refined as the nonlinear ones are; the
    summary and the run table show from what to what, and the advice is empty once verified."""
    scene = _fig4(None)
    runs = run_models(scene, store=MemoryStore())
    run = runs["rsm"]
    assert run.verified is True and run.configuration.segments == 40 and run.advice == ""
    summary = scene_summary(scene, runs)
    record = summary["models"]["rsm"]
    assert record["refined_to"] == "n 20->40"
    assert record["planned_configuration"]["segments"] == 20 and record["configuration"]["segments"] == 40
    table = _format(summary, tmp_path, ("timeseries.csv",))
    row = next(line for line in table.splitlines() if line.strip().startswith("rsm "))
    assert "n 20->40" in row and " yes " in row
    assert "NOT VERIFIED" not in table


def test_the_millimetre_beams_divergence_is_verified_after_refinement(tmp_path):
    """The 1.5 m blade given in millimetres: warned about, theta'_cr printed with its digits; its
    linear model diverges physically at once, and that divergence is refined (the collocation is
    left, so Radau throughout; n open) until its series and divergence time are verified."""
    data = {"name": "mm", "beam": {"length": 1500.0, "density": 2700.0, "area": 1.6e-4, "youngs_modulus": 7.0e10,
                                   "second_moment": 2.1333e-10, "hub_radius": 0.1},
            "hub": {"final_rate": 60.0, "ramp_time": 2.0}, "run": {"end_time": 2.0, "models": ["rsm"]}}
    with pytest.warns(UserWarning, match=r"centrifugal strain at the root .* \(beam\.length = 1500 m"):
        scene = parse_scene(data, "mm.toml")
    runs = run_models(scene, store=MemoryStore())
    summary = scene_summary(scene, runs)
    table = _format(summary, tmp_path, ("timeseries.csv",))
    assert re.search(r"theta'_cr = 9\.19\d*e-06 rad/s", table), table
    record = summary["models"]["rsm"]
    row = next(line for line in table.splitlines() if line.strip().startswith("rsm "))
    assert record["status"] == "diverged" and record["divergence"] == "physical"
    assert record["refined_to"].endswith("method exact->radau"), record["refined_to"]
    assert record["verified"] and " yes " in row and NO_ESTIMATE not in row.split()
    assert max(record["estimated_error"].values()) <= scene.run.verify_bound
    assert 0.0 <= record["diverged_at_error"] <= scene.run.verify_bound * record["diverged_at"]


def _blade(**changes) -> dict:
    data = {"name": "blade", "beam": {"length": 1.5, "density": 2700.0, "area": 1.6e-4, "youngs_modulus": 7.0e10,
                                      "second_moment": 2.1333e-10, "hub_radius": 0.1},
            "hub": {"final_rate": 60.0, "ramp_time": 2.0}, "run": {"end_time": 4.0}}
    for key, value in changes.items():
        table, name = key.split("__")
        data[table] = data[table] | {name: value}
    return data


CONCERNS = {
    "swapped area and second moment": (dict(beam__area=2.1333e-10, beam__second_moment=1.6e-4),
                                       r"radius of gyration sqrt\(I/A\) = 866 m, not below beam\.length = 1\.5 m"),
    "swapped rate and ramp": (dict(hub__final_rate=2.0, hub__ramp_time=60.0),
                              r"run\.end_time = 4 s sees under 0\.1 of the hub's manoeuvre, which ends at 60 s \(hub\.ramp_time\)"),
    "stocky": (dict(beam__length=0.02), r"beam\.length / sqrt\(beam\.second_moment / beam\.area\) = 17\.32, below 20"),
    "millimetres": (dict(beam__length=1500.0), r"strain at the root at 60 rad/s is 156\.\d .*beam\.length = 1500 m"),
}


@pytest.mark.parametrize("case", CONCERNS, ids=list(CONCERNS))
def test_each_plausibility_concern_is_one_line_naming_its_keys(case):
    changes, expected = CONCERNS[case]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        scene = parse_scene(_blade(**changes), "blade.toml")
    lines = plausibility.concerns(scene)
    assert len(lines) == 1 and "\n" not in lines[0], lines
    assert re.search(expected, lines[0]), lines[0]
    assert lines[0].startswith("blade.toml: ")


def test_the_user_blade_and_the_bundled_scenes_raise_no_concern():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # loading warns through plausibility.warn
        scenes = [parse_scene(_blade(), "blade.toml"), *bundled_scenes().values()]
    assert all(plausibility.concerns(scene) == [] for scene in scenes)


def test_root_strain_is_the_centrifugal_load_over_ea():
    """P(0) = W^2 [rho A (r L + L^2 / 2) + m_T (r + L)]: at 10 rad/s on a 2 m steel strip with a
    1 kg tip mass, 100 (7850 1e-4 (0.2 + 2) + 2.1) / (2.1e11 1e-4)."""
    scene = parse_scene({"name": "s", "beam": {"length": 2.0, "density": 7850.0, "area": 1e-4,
                                                "youngs_modulus": 2.1e11, "hub_radius": 0.1, "tip_mass": 1.0}})
    expected = 100 * (7850 * 1e-4 * (0.1 * 2.0 + 2.0) + 1.0 * 2.1) / (2.1e11 * 1e-4)
    assert plausibility.root_strain(scene.beam, 10.0) == pytest.approx(expected, rel=1e-12)
