"""Every run priced before it starts, companions and fallbacks included (issues 32 and 36): the
impulsive scenes that hung end with a status and a reason, or are refused in one line naming the
key. Small budgets keep them to seconds; a hang is bounded by a generous timeout only."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import models
from models import BeamParameters, SpinUp, exact, rsm_linear
from models.rsm_matrices import tip_stretch
from scene_files import write_scene
from validation import load_scene
from cli_errors import one_line_error
from validation.cli import EXIT_USAGE, main
from validation.pipeline import cost
from validation.pipeline.configuration import Configuration, resolved, scene_configuration, simulate_configuration
from validation.pipeline.verification import refine_until

ROOT = Path(__file__).resolve().parents[1]
#: Seconds after which a command counts as hung (each ends in seconds at these budgets).
HANG = 300


def _command(*argv: str) -> subprocess.CompletedProcess:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.run([sys.executable, "-m", "validation", *argv], capture_output=True, text=True, env=env,
                          timeout=HANG, cwd=ROOT)


def _run(tmp_path: Path, path: Path) -> tuple[subprocess.CompletedProcess, dict]:
    """``run`` of the scene at ``path`` on one worker: the process and summary.json's models (or {})."""
    out = tmp_path / "out"
    done = _command("run", str(path), "--store", str(tmp_path / "store"), "--out", str(out), "--workers", "1")
    summaries = list(out.glob("*/summary.json"))
    return done, json.loads(summaries[0].read_text())["models"] if summaries else {}


def _impulsive(tmp_path: Path, name: str, hub: dict, **run) -> Path:
    """The paper's beam (n open: the refinement may double it) under ``hub``, rsm alone, verified;
    a hub of ``phases`` (a list of {rate, ramp, hold}) is written as the phases profile."""
    phases = hub.pop("phases", None)
    if phases is not None:
        hub = {"profile": "phases", "final_rate": None, "ramp_time": None} | hub
    path = write_scene(tmp_path, name, discretisation={"segments": None}, hub=hub,
                       run={"verify": True, "models": ["rsm"], "output_step": None} | run)
    if phases is not None:
        entries = ", ".join("{" + ", ".join(f"{k} = {v!r}" for k, v in entry.items()) + "}" for entry in phases)
        path.write_text(path.read_text().replace("[hub]\n", f"[hub]\nphases = [{entries}]\n"))
    return path


@pytest.mark.parametrize("ramp", [1e-6, 1e-14])
def test_the_impulsive_spin_up_of_issue_32_ends_with_a_status_and_its_reason(tmp_path, ramp):
    """rsm alone, a spin-up to 2 rad/s in 1e-6 (or 1e-14) s, 0.3 s: it hung in refine_until ->
    Radau (the refinement to n = 80 went silently to Radau, priced as the exact method). At a
    budget of 1 s it ends: refined to n = 40, the next level named as over run.max_cost."""
    path = _impulsive(tmp_path, "impulsive", {"final_rate": 2.0, "ramp_time": ramp}, end_time=0.3,
                      output_step=0.001, max_cost=1.0)
    done, summary = _run(tmp_path, path)
    assert done.returncode == 0, done.stderr
    rsm = summary["rsm"]
    assert rsm["status"] == "ok" and rsm["refined_to"] == "n 20->40"
    assert "rsm n=80" in rsm["advice"] and "is over run.max_cost" in rsm["advice"]


def test_the_refinements_of_an_impulsive_spin_up_stay_exact(tmp_path):
    """The decomposition in energy-like coordinates: at n = 80 cond(V) is 5e4 (8e7 in SI units,
    past exact.COND_LIMIT), so the refined run is exact: no Radau, a few steps, and priced so."""
    beam = BeamParameters()
    found = rsm_linear.decomposition(beam, 80, rsm_linear.DEFAULT_TERMS, 2.0, 0.0)
    assert found.usable and found.condition < 1e6
    scene = load_scene(_impulsive(tmp_path, "refined", {"final_rate": 2.0, "ramp_time": 1e-6}, end_time=0.3,
                                  output_step=0.001))
    config = resolved(Configuration("rsm", segments=80), scene)
    result = simulate_configuration(scene, config)
    assert result.status == "ok" and "radau_after_collocation" not in result.solver_stats and result.steps < 20
    assert cost.estimate(scene, config).steps < 20


def test_an_unusable_decomposition_is_said_and_priced_as_radau(tmp_path, monkeypatch):
    """Where the eigenvectors are too ill-conditioned the phase goes on with Radau: the result says
    so (its step is then no level of the method's, for the study) and the price is Radau's."""
    scene = load_scene(write_scene(tmp_path, "unusable", run={"end_time": 1.0}))
    config = resolved(Configuration("rsm"), scene)
    exact_price = cost.estimate(scene, config).seconds
    monkeypatch.setattr(exact, "COND_LIMIT", 1.0)
    result = simulate_configuration(scene, config)
    assert result.status == "ok"
    assert all("too ill-conditioned to propagate" in why for why in result.solver_stats["radau_after_collocation"])
    radau = cost.estimate(scene, resolved(Configuration("rsm", method="radau"), scene)).seconds
    assert cost.estimate(scene, config).seconds == pytest.approx(exact_price + radau)


def test_ten_thousand_phases_are_refused_naming_hub_phases(tmp_path):
    """Each phase a decomposition of its own: 10 000 phases of 0.02 s, 100 of them in the 2 s run,
    cost about 2.4 s; under a budget of 1 s the scene is refused in one line naming hub.phases."""
    entries = ", ".join(f"{{rate = {1.0 + 1e-4 * k:.4f}, ramp = 0.01, hold = 0.01}}" for k in range(10_000))
    path = tmp_path / "phases.toml"
    path.write_text(f'name = "phases"\n[hub]\nprofile = "phases"\nphases = [{entries}]\n[run]\nend_time = 2.0\n'
                    'models = ["rsm"]\nmax_cost = 1.0\n')
    done, _ = _run(tmp_path, path)
    assert done.returncode == 2
    error = done.stderr.strip().splitlines()[-1]
    assert error.startswith(f"error: {path}: hub.phases = ((1.0, 0.01, 0.01), ") and "characters>" in error
    assert "more than run.max_cost = 1 s" in error and len(error) < 400


@pytest.mark.parametrize("hub", [{"phases": [{"rate": 1.0, "ramp": ramp, "hold": 1.0}]} for ramp in (1e-30, 1e-3, 1e-2)]
                         + [{"ramp_time": 1e-3}], ids=["phase-1e-30", "phase-1e-3", "phase-1e-2", "spin-up"])
def test_the_impulsive_hubs_of_issue_36_end_within_the_budget(tmp_path, hub):
    """The issue's abrupt hubs, 2 s: each rsm run ends with a status and, unverified, says why."""
    path = _impulsive(tmp_path, "abrupt", hub, end_time=2.0, max_cost=1.0)
    done, summary = _run(tmp_path, path)
    assert done.returncode == 0, done.stderr
    rsm = summary["rsm"]
    assert rsm["status"] in ("ok", "diverged")
    assert rsm["verified"] or rsm["advice"]


def test_the_companions_are_in_the_price(tmp_path):
    """A run that fits run.max_cost alone but not with its verification's companions is refused,
    the message counting them."""
    path = write_scene(tmp_path, "verified", models_list=("chain",), run={"verify": True})
    scene = load_scene(path)
    config = scene_configuration("chain", scene)
    alone = cost.estimate(scene, config).seconds
    total, companions = cost.verified_seconds(scene, config)
    assert companions == 4 and total > 1.5 * alone
    tight = load_scene(write_scene(tmp_path, "verified", models_list=("chain",),
                                   run={"verify": True, "max_cost": (alone + total) / 2}))
    with pytest.raises(ValueError, match=r"the chain run would take about .* s on this machine with its 4 "
                                         r"verification companions"):
        cost.check(tight, config)


def test_refine_until_runs_no_companion_its_budget_cannot_buy():
    """Every configuration priced once before it runs: with a budget of 3.5 runs of 1 s, the run and
    its two step companions run, the segments' are not, and the refinement stops naming the budget."""
    beam, hub = BeamParameters(), SpinUp(2.0, 1.0)
    ran: list[Configuration] = []

    def run(config: Configuration):
        ran.append(config)
        return models.simulate("chain", beam, hub, 0.1, 0.01, segments=config.segments, step=config.step)

    outcome = refine_until(Configuration("chain", segments=4, step=0.01), run, ("tip_transverse",), 1e-9,
                           refinements=3, trouble=lambda r: r.status == "failed", affordable=lambda c: True,
                           budget=3.5, cost=lambda c: 1.0)
    assert [c.step for c in ran] == [0.01, 0.02, 0.04] and {c.segments for c in ran} == {4}
    assert not outcome.verification.verified
    assert "would pass the budget of 3.5 s" in outcome.stopped


@pytest.mark.parametrize("model", ["rsm", "chain"])
def test_tip_axial_starts_at_the_steady_stretch(tmp_path, model):
    """tip_axial is xi_B - xi_B(0) with xi_B(0) = r + L, B's place on the undeformed beam: from a
    steady state at 1.5 rad/s it starts at the steady stretch rho w^2 L (R L / 2 + L^2 / 3) / E
    (1.685e-5 m), as the README says."""
    scene = load_scene(write_scene(tmp_path, "steady", models_list=(model,), discretisation={"segments": 20},
                                   hub={"profile": "spin-down", "initial_rate": 1.5, "final_rate": 0.0},
                                   run={"end_time": 0.05, "initial_state": "steady"}))
    result = simulate_configuration(scene, scene_configuration(model, scene))
    assert result.tip_axial[0] == pytest.approx(tip_stretch(scene.beam, 1.5), rel=2e-3)
    assert np.abs(result.tip_transverse[0]) < 1e-9
    assert "from `initial_state = \"steady\"` it starts at the steady stretch" in (ROOT / "README.md").read_text()


def test_a_spatial_campbell_of_10000_beam2d_elements_is_refused_before_it_runs(tmp_path, capsys):
    """Its free vibrations at 10 000, 20 000 and 40 000 elements were admitted one by one; priced
    together (the first three step levels of each) they pass run.max_cost: one line, nothing run."""
    path = write_scene(tmp_path, "fine", models_list=("beam2d",), discretisation={"beam2d_elements": 10_000})
    store = tmp_path / "store"
    assert main(["campbell", str(path), "--models", "beam2d", "--spatial", "--rates", "0", "--store",
                 str(store)]) == EXIT_USAGE
    error = one_line_error(capsys)
    assert f"{path}: discretisation.beam2d_elements = 10000: the beam2d free vibrations at 0 rad/s, 9 runs" in error
    assert "more than run.max_cost = 600 s" in error and not store.exists()
