"""Build to a tolerance: the runner's estimated error holds against independent references.

Two scenes (windows of fig4-wf2, m_T = 0, and of the tip-mass scene fig6-wf2, m_T = 0.1 kg)
with ``[run] tolerance = 1e-3``. References: ANCF with 16 elements and h = 1.25 ms for the
nonlinear models (its own error is below 5e-6 of the peak, ``python -m validation bench``),
the full linear model of 80 segments at rtol 1e-8 for ``rsm`` and ``rsm-stiffened`` (the
estimate covers the segments too: n -> infinity is the linear beam the model discretises).
"""

from __future__ import annotations

import json
import os
from dataclasses import replace

import pandas as pd
import pytest

from validation.pipeline.accuracy import relative_error
from validation.pipeline.configuration import Configuration, resolved
from runs import run_models
from validation.pipeline.runner import open_store, stored_result
from validation.pipeline.scene import OUTPUTS, load_scene
from validation.pipeline.summary import write_scene_outputs
from validation.support.outputs import OutputFolder

TOLERANCE = 1e-3
WINDOWS = {"fig4-wf2": 10.0, "fig6-wf2": 20.0}
REFERENCES = {
    "rsm": Configuration("rsm", segments=80, rtol=1e-8),
    "rsm-stiffened": Configuration("rsm-stiffened", segments=80, rtol=1e-8),
    "chain": Configuration("ancf", elements=16, step=0.00125),
    "ancf": Configuration("ancf", elements=16, step=0.00125),
    # the formulations the chain and ANCF do not converge to (shear, linear modes): their own
    "beam2d": Configuration("beam2d", elements=16, step=0.00125),
    "ffrf": Configuration("ffrf", modes=16, step=0.00125),
    "ffrf-stiffened": Configuration("ffrf-stiffened", modes=16, step=0.00125),
}

#: Each accuracy search runs several configurations (seconds): `make test-fast` leaves them out.
pytestmark = pytest.mark.slow


def _scene(name: str, **run):
    base = load_scene(name)
    return replace(base, run=replace(base.run, end_time=WINDOWS[name], tolerance=TOLERANCE, **run))


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return open_store(tmp_path_factory.mktemp("store"))


@pytest.mark.parametrize("name", WINDOWS)
def test_estimated_error_holds_against_the_reference(name, store):
    scene = _scene(name)
    runs = run_models(scene, store=store)
    for model, run in runs.items():
        reference, _, _ = stored_result(scene, REFERENCES[model], store)
        choice = run.choice
        assert choice["met"], (model, choice)
        for out in OUTPUTS:
            actual = relative_error(run.result, reference, out)
            estimate = choice["estimated_error"][out]
            assert actual <= estimate <= TOLERANCE, (model, out, actual, estimate, choice["label"])
        # the chosen configuration is what ran (every knob resolved), and it is recorded
        assert run.configuration == resolved(Configuration(**choice["configuration"]), scene)


def test_summary_records_the_choice_and_only_the_requested_outputs(tmp_path, store, monkeypatch):
    monkeypatch.chdir(tmp_path)
    scene = replace(_scene("fig4-wf2", models=("rsm", "ancf")), outputs=("tip_transverse",))
    runs = run_models(scene, store=store)
    summary = write_scene_outputs(OutputFolder(tmp_path / "out"), scene, runs)
    written = json.loads((tmp_path / "out" / scene.name / "summary.json").read_text())
    assert written == json.loads(json.dumps(summary))
    for model in ("rsm", "ancf"):
        entry = written["models"][model]
        assert entry["accuracy"]["estimated_error"].keys() == {"tip_transverse"}
        assert entry["accuracy"]["label"].startswith(model)
        assert "max_abs_tip_transverse" in entry and "max_abs_tip_axial" not in entry
    frame = pd.read_csv(tmp_path / "out" / scene.name / "timeseries.csv")
    assert list(frame.columns) == ["model", "time", "tip_transverse"]
    # nothing else was written: no Exudyn solution or sensor files beside our outputs
    assert sorted(os.listdir(tmp_path)) == ["out"]


def test_a_diverging_run_stops_the_search(store):
    """Past theta'_cr the linear model diverges at every configuration: the search stops at
    the first, says the tolerance is not met and why, and keeps the divergence."""
    base = load_scene("fig4-wf4")
    scene = replace(base, run=replace(base.run, end_time=12.0, tolerance=TOLERANCE, models=("rsm",)))
    run = run_models(scene, store=store)["rsm"]
    assert run.result.status == "diverged" and not run.choice["met"]
    assert run.configuration.label() == "rsm n=20 method=radau rtol=1e-05 modes=4"  # the start
    assert "physical divergence" in run.choice["reason"]
