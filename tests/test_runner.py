"""Runner, results cache, the ``run`` command's files and JSON, and the progress bar."""

from __future__ import annotations

import io
import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import models
from models import rsm_linear
from models.hub import ConstantRate, SpinUp
from scene_files import write_scene
from validation import load_scene, run_scene
from validation.support import progress as progress_module
from validation.cli import main
from validation.support.progress import Progress, on_terminal
from runs import run_models, serial
from validation.pipeline.runner import Runner
from validation.pipeline.store import ResultStore
from validation.pipeline.summary import TIMESERIES_COLUMNS, crosses_critical_at


@pytest.fixture(autouse=True)
def own_store(tmp_path, monkeypatch):
    """Every test gets an empty default store (never the working directory's .store/)."""
    monkeypatch.setenv("ROTBEAM_STORE", str(tmp_path / "default-store"))
    return tmp_path / "default-store"


def _fail(*args, **kwargs):
    raise AssertionError("models.simulate was called although the result is stored")


def test_hand_written_scene_runs_from_python_and_equals_the_model(tmp_path):
    path = write_scene(tmp_path, "mine", beam={"tip_mass": 0.2})
    results = run_scene(path)
    assert list(results) == ["rsm"]
    direct = rsm_linear.simulate(models.BeamParameters(tip_mass=0.2), SpinUp(2.0, 15.0), 3.0, segments=6)
    got = results["rsm"]
    assert got.status == "ok" and got.time[-1] == pytest.approx(3.0) and got.time.size == 301
    np.testing.assert_allclose(got.tip_transverse, direct.tip_transverse, rtol=0, atol=1e-12)
    # a real response: the spin-up bends the tip backwards by some centimetres by t = 3 s
    assert 0.01 < np.abs(got.tip_transverse).max() < 1.0


def test_second_run_takes_no_solver_time(tmp_path, monkeypatch):
    path = write_scene(tmp_path)
    first = run_scene(path)["rsm"]
    monkeypatch.setattr(models, "simulate", _fail)
    runs = run_models(load_scene(path))
    assert runs["rsm"].cached
    second = runs["rsm"].result
    np.testing.assert_array_equal(second.tip_transverse, first.tip_transverse)
    np.testing.assert_array_equal(second.tip_axial, first.tip_axial)
    assert second.wall_time_s == first.wall_time_s and second.steps == first.steps
    assert second.solver_stats == first.solver_stats
    # A scene that differs only in its name and description shares the result.
    assert run_models(load_scene(write_scene(tmp_path, "renamed")))["rsm"].cached


def test_force_and_changed_physics_recompute(tmp_path, monkeypatch):
    path = write_scene(tmp_path)
    run_scene(path)
    calls = []
    real = models.simulate
    monkeypatch.setattr(models, "simulate", lambda name, *a, **k: calls.append(name) or real(name, *a, **k))
    assert not run_models(load_scene(path), force=True)["rsm"].cached
    assert calls == ["rsm"]
    changed = write_scene(tmp_path, "heavier", beam={"tip_mass": 0.3})
    assert not run_models(load_scene(changed))["rsm"].cached
    assert calls == ["rsm", "rsm"]


def test_run_scene_takes_names_and_an_explicit_store(tmp_path):
    store = tmp_path / "explicit"
    results = run_scene("fig4-wf1", ["rsm"], store=store)
    assert results["rsm"].status == "ok" and results["rsm"].time[-1] == pytest.approx(30.0)
    assert (store / "catalogue.sqlite").exists()
    with pytest.raises(ValueError, match="models = \\['fem'\\]: unknown model 'fem'"):
        run_scene("fig4-wf1", ["fem"], store=store)


def test_run_command_writes_timeseries_and_summary(tmp_path, capsys):
    path = write_scene(tmp_path, "mine", hub={"final_rate": 4.0})
    out, store = tmp_path / "out", tmp_path / "store"
    assert main(["run", str(path), "--out", str(out), "--store", str(store)]) == 0
    printed = capsys.readouterr().out
    assert "mine: theta'_cr = " in printed and "computed" in printed

    frame = pd.read_csv(out / "mine" / "timeseries.csv")
    assert tuple(frame.columns) == TIMESERIES_COLUMNS == ("model", "time", "tip_transverse", "tip_axial")
    result = run_scene(path, store=store)["rsm"]  # from the store now
    np.testing.assert_allclose(frame["time"], result.time, rtol=1e-15)
    np.testing.assert_allclose(frame["tip_transverse"], result.tip_transverse, rtol=1e-15)
    np.testing.assert_allclose(frame["tip_axial"], result.tip_axial, rtol=1e-15)
    assert set(frame["model"]) == {"rsm"}

    summary = json.loads((out / "mine" / "summary.json").read_text())
    assert summary["scene"] == load_scene(path).to_dict()
    critical = rsm_linear.critical_rate(models.BeamParameters(), 6)
    assert summary["critical_rate"] == pytest.approx(critical, rel=1e-12)
    # w_f = 4 rad/s over t_f = 15 s reaches theta'_cr (about 2.9 rad/s) only after the 3 s run
    assert summary["crosses_critical_at"] is None
    rsm = summary["models"]["rsm"]
    assert rsm["status"] == "ok" and rsm["diverged_at"] is None and rsm["cached"] is False
    assert rsm["max_abs_tip_transverse"] == pytest.approx(np.abs(result.tip_transverse).max(), rel=1e-15)
    assert rsm["max_abs_tip_axial"] == pytest.approx(np.abs(result.tip_axial).max(), rel=1e-15)
    assert rsm["wall_time_s"] == result.wall_time_s and rsm["steps"] == result.steps > 0
    assert rsm["solver_stats"] == result.solver_stats
    assert not [p for p in (out / "mine").iterdir() if p.name.endswith(".tmp")]

    # a second run reads the store and says so
    assert main(["run", str(path), "--out", str(out), "--store", str(store)]) == 0
    assert "store" in capsys.readouterr().out.splitlines()[-1]
    assert json.loads((out / "mine" / "summary.json").read_text())["models"]["rsm"]["cached"] is True


def test_summary_of_a_diverging_scene(tmp_path):
    out = tmp_path / "out"
    assert main(["run", "fig4-wf4", "--models", "rsm", "--out", str(out), "--json"]) == 0
    summary = json.loads((out / "fig4-wf4" / "summary.json").read_text())
    crossing, rsm = summary["crosses_critical_at"], summary["models"]["rsm"]
    hub = SpinUp(4.0, 15.0)
    assert float(hub.angular_velocity(crossing)) == pytest.approx(summary["critical_rate"], rel=1e-10)
    assert 9.0 < crossing < 10.0  # Fig. 4, w_f = 4: theta_dot reaches 2.91 rad/s near 9.6 s
    assert rsm["status"] == "diverged" and crossing < rsm["diverged_at"] < 15.0
    assert rsm["max_abs_tip_transverse"] > 1.0  # grew to the divergence bound L = 8 m
    assert summary["scene"]["run"]["models"] == ["rsm", "rsm-stiffened", "chain", "ancf", "beam2d", "ffrf",
                                                "ffrf-stiffened"]  # the scene as loaded
    assert list(summary["models"]) == ["rsm"]  # what ran


@pytest.mark.parametrize("terms", [["softening", "coriolis", "hub_acceleration"], ["coriolis", "hub_acceleration"],
                                   ["softening", "stiffening"]])
def test_summary_critical_rate_is_that_of_the_terms_kept(tmp_path, capsys, terms):
    path = write_scene(tmp_path, "terms", models_list=("rsm-stiffened",), run={"end_time": 0.5, "terms": terms})
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out)]) == 0
    summary = json.loads((out / "terms" / "summary.json").read_text())
    beam = load_scene(path).beam
    critical = rsm_linear.critical_rate(beam, 6, terms)
    # theta'_cr exists only with the softening and without the stiffening (docs/stiffened-model.md, S10)
    assert summary["critical_rate"] == critical
    assert (critical is None) == ("softening" not in terms or "stiffening" in terms)
    assert summary["crosses_critical_at"] is None
    assert ("have no theta'_cr" in capsys.readouterr().out) == (critical is None)


def test_crosses_critical_at():
    spin = SpinUp(4.0, 15.0)
    t = crosses_critical_at(spin, 2.9, end_time=30.0)
    assert float(spin.angular_velocity(t)) == pytest.approx(2.9, abs=1e-10)
    assert float(spin.angular_velocity(t - 1e-3)) < 2.9 < float(spin.angular_velocity(t + 1e-3))
    assert crosses_critical_at(spin, 2.9, end_time=t - 0.1) is None  # not within the run
    assert crosses_critical_at(SpinUp(-4.0, 15.0), 2.9, end_time=30.0) == pytest.approx(t, abs=1e-10)
    assert crosses_critical_at(SpinUp(2.0, 15.0), 2.9, end_time=30.0) is None
    assert crosses_critical_at(SpinUp(2.9, 15.0), 2.9, end_time=30.0) is None  # reaches, never exceeds
    assert crosses_critical_at(ConstantRate(3.0), 2.9, end_time=1.0) == 0.0
    assert crosses_critical_at(ConstantRate(2.0), 2.9, end_time=1.0) is None


def test_constant_rate_scene_above_critical_crosses_at_zero(tmp_path):
    # A short run: the centrifugal step load of a constant rate rings the stiff axial
    # springs, which makes the linear model's adaptive integrator take tiny steps.
    path = write_scene(
        tmp_path, "const", hub={"profile": "constant", "ramp_time": None, "final_rate": 3.5},
        run={"end_time": 0.02},
    )
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--json"]) == 0
    summary = json.loads((out / "const" / "summary.json").read_text())
    hub = summary["scene"]["hub"]
    assert {key: hub[key] for key in ("profile", "final_rate", "ramp_time", "initial_rate", "drive")} == {
        "profile": "constant", "final_rate": 3.5, "ramp_time": None, "initial_rate": None, "drive": "prescribed"}
    assert summary["crosses_critical_at"] == 0.0 < summary["critical_rate"] < 3.5
    assert summary["models"]["rsm"]["status"] == "ok"


def _python_m_validation(*args: str, cwd, env_extra=None) -> subprocess.CompletedProcess:
    env = os.environ | {"CI": "", **(env_extra or {})}
    return subprocess.run(
        [sys.executable, "-m", "validation", *args], capture_output=True, text=True, cwd=cwd, env=env, check=False
    )


def test_json_prints_the_summary_and_nothing_else(tmp_path):
    a = write_scene(tmp_path, "a")
    b = write_scene(tmp_path, "b", hub={"final_rate": 1.0})
    one = _python_m_validation("run", str(a), "--json", "--store", "s", cwd=tmp_path)
    assert one.returncode == 0, one.stderr
    summary = json.loads(one.stdout)  # the whole of stdout is one JSON document
    assert summary["scene"]["name"] == "a" and summary["models"]["rsm"]["status"] == "ok"
    assert (tmp_path / "results" / "a" / "summary.json").exists()  # default --out results/
    both = _python_m_validation("run", str(a), str(b), "--json", "--store", "s", cwd=tmp_path)
    summaries = json.loads(both.stdout)
    assert [s["scene"]["name"] for s in summaries] == ["a", "b"]
    assert summaries[0]["models"]["rsm"]["cached"] and not summaries[1]["models"]["rsm"]["cached"]
    hub = summaries[1]["scene"]["hub"]
    assert {key: hub[key] for key in ("profile", "final_rate", "ramp_time", "initial_rate")} == {
        "profile": "spin-up", "final_rate": 1.0, "ramp_time": 15.0, "initial_rate": 0.0}
    assert "\r" not in both.stderr  # no progress bar off a terminal


def test_same_scene_name_twice_is_an_error(tmp_path, capsys):
    a = write_scene(tmp_path, "a")
    assert main(["run", str(a), str(a), "--out", str(tmp_path / "o")]) == 2
    assert "scene name 'a' is used by both" in capsys.readouterr().err


def test_progress_only_on_a_terminal_and_never_in_ci(monkeypatch):
    monkeypatch.delenv("CI", raising=False)
    assert not on_terminal()  # pytest captures stdout: not a terminal
    monkeypatch.setattr(progress_module, "_isatty", lambda stream: True)
    assert on_terminal()
    for value in ("true", "1", "yes"):
        monkeypatch.setenv("CI", value)
        assert not on_terminal()
    monkeypatch.setenv("CI", "false")
    assert on_terminal()


def test_progress_bar_draws_steps_and_disabled_draws_nothing():
    stream = io.StringIO()
    bar = Progress(2, enabled=True, stream=stream)
    bar.start("fig4-wf2 · rsm")
    bar.advance()
    bar.close()
    text = stream.getvalue()
    assert "[" + "#" * 12 + "-" * 12 + "] 1/2  fig4-wf2 · rsm" in text
    assert text.endswith("\r\033[K")  # the line is cleared at the end
    quiet = io.StringIO()
    bar = Progress(2, enabled=False, stream=quiet)
    bar.start("x")
    bar.advance()
    bar.close()
    assert quiet.getvalue() == ""


def test_run_command_progress_on_a_terminal_but_not_with_json(tmp_path, monkeypatch, capsys):
    path = write_scene(tmp_path)
    monkeypatch.setattr("validation.support.progress.on_terminal", lambda: True)
    assert main(["run", str(path), "--out", str(tmp_path / "o")]) == 0
    err = capsys.readouterr().err
    assert "] 1/1  small / rsm" in err
    assert main(["run", str(path), "--out", str(tmp_path / "o"), "--json"]) == 0
    captured = capsys.readouterr()
    assert captured.err == "" and json.loads(captured.out)["scene"]["name"] == "small"


def test_each_scene_comes_as_its_last_run_does_and_a_lost_run_stands_in_failed(tmp_path, monkeypatch):
    """``Runner.planned`` hands each scene over once all its runs are in (a stored scene before a
    computed one), in argument order in what it returns; a run lost with its worker is a failed
    stand-in, stored nowhere."""
    from validation.pipeline import runner as runner_module
    from validation.pipeline.execution import Lost
    from validation.pipeline.plan import plans

    first, second = (load_scene(write_scene(tmp_path, name, models_list=("rsm", "rsm-stiffened"),
                                            hub={"final_rate": rate}))
                     for name, rate in (("first", 1.5), ("second", 2.0)))
    store = tmp_path / "store"
    serial(store).scenes([second])  # second is stored, first is not
    came = []
    runs = serial(store).planned([plans(first), plans(second)], on_scene=lambda index, scene_runs: came.append(
        (index, sorted(scene_runs))))
    assert came == [(1, ["rsm", "rsm-stiffened"]), (0, ["rsm", "rsm-stiffened"])]
    assert [sorted(r) for r in runs] == [["rsm", "rsm-stiffened"]] * 2 and runs[1]["rsm"].cached
    assert not runs[0]["rsm"].cached

    def lose(function, tasks, execution=None, *, on_done=None, progress=None, labels=None):
        return [Lost("its worker process died while running it, 2 times")] * len(tasks)

    monkeypatch.setattr(runner_module, "run_tasks", lose)
    third = load_scene(write_scene(tmp_path, "third"))
    (lost,) = Runner.open(tmp_path / "other").planned([plans(third)])
    assert lost["rsm"].lost and lost["rsm"].result.status == "failed"
    assert lost["rsm"].result.message == "its worker process died while running it, 2 times"
    assert ResultStore(tmp_path / "other").entries() == []
