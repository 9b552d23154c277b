"""Every command bounded (issue 17): a sweep's size and its total cost are refused before anything
runs, a Dask cluster whose workers are gone ends in lost runs, the heaviest tip of Table 1."""

from __future__ import annotations

import math
import os
import signal
import socket
import subprocess
import sys
import threading
import time

import pandas as pd
import pytest
from distributed import Client

import models
from models import BeamParameters, rotating_continuum, scales
from cli_errors import one_line_error
from scene_files import chain_cost, write_sweep_spec
from validation.cli import EXIT_USAGE, main
from validation.pipeline import cost, execution, sweep, verification
from validation.pipeline.configuration import resolved, scene_configuration
from validation.pipeline.execution import TIMEOUT_FLOOR_S, Execution, Lost, local_cluster, run_tasks, timeout_for
from validation.pipeline.store import ResultStore
from validation.pipeline.sweep import MAX_POINTS, load_sweep, run_costs
from validation.studies.table1 import MAX_TIP_RATIO, critical_table


@pytest.fixture
def scenes_built(monkeypatch) -> list:
    """The names of the scenes parse_sweep validates, in order."""
    built = []
    real = sweep.parse_scene
    monkeypatch.setattr(sweep, "parse_scene",
                        lambda data, *where: built.append(data["name"]) or real(data, *where))
    return built


# --- the size of a sweep ---------------------------------------------------------------------

@pytest.mark.parametrize("values, named", [
    ({"hub.final_rate": {"start": 1.0, "stop": 2.0, "num": 10**9}},
     f"sweep.hub.final_rate.num = 1000000000: must be at most {MAX_POINTS}"),
    ({"hub.final_rate": {"start": 1.0, "stop": 2.0, "num": 1000}, "beam.tip_mass": {"start": 0.0, "stop": 1.0,
                                                                                    "num": 1000}},
     f"sweep.hub.final_rate (1000 values) x sweep.beam.tip_mass (1000 values) = 1000000 points: a sweep has at most "
     f"{MAX_POINTS}"),
    ({"beam.tip_mass": [0.001 * k for k in range(MAX_POINTS + 1)]},
     f"lists {MAX_POINTS + 1} values; a sweep has at most {MAX_POINTS} points"),
], ids=["num-1e9", "1e6-points", "long-list"])
def test_a_sweep_over_the_point_cap_is_refused_before_any_point_is_built(tmp_path, capsys, scenes_built, values,
                                                                         named):
    spec = write_sweep_spec(tmp_path, "huge", values)
    assert main(["sweep", str(spec), "--store", str(tmp_path / "store"), "--out", str(tmp_path / "out")]) == EXIT_USAGE
    assert named in one_line_error(capsys)
    assert scenes_built == ["huge"]  # the scene part alone
    assert not (tmp_path / "out").exists() and not (tmp_path / "store").exists()


def test_parsing_validates_each_point_once_and_builds_each_beam_once(tmp_path, scenes_built):
    """Linear in the points: one validation a point, and the continuum matrices of a beam (the
    scales of every point) built once for all its points, though the tip mass varies fastest
    and there are more beams than the models' cache holds."""
    tips = [0.01 * k for k in range(70)]
    spec_path = write_sweep_spec(tmp_path, "grid", {"hub.final_rate": [1.0, 1.5, 2.0], "beam.tip_mass": tips})
    scales.scales.cache_clear()
    rotating_continuum._assembled.cache_clear()
    spec = load_sweep(spec_path)
    assert len(spec.points) == 210 and [p.index for p in spec.points] == list(range(210))
    assert [p.scene.name for p in spec.points] == [f"grid-{k:03d}" for k in range(210)]
    assert spec.points[71].values == {"hub.final_rate": 1.5, "beam.tip_mass": 0.01}
    assert spec.points[71].scene.hub.final_rate == 1.5 and spec.points[71].scene.beam.tip_mass == 0.01
    assert sorted(scenes_built[1:]) == [f"grid-{k:03d}" for k in range(210)]
    assert rotating_continuum._assembled.cache_info().misses == len(tips)


# --- the total cost of a sweep -----------------------------------------------------------------

def test_a_sweep_over_its_budget_is_refused_before_anything_runs_and_stored_runs_cost_nothing(tmp_path, capsys,
                                                                                             monkeypatch):
    calls = []
    real = models.simulate
    monkeypatch.setattr(models, "simulate", lambda *a, **k: calls.append(a[0]) or real(*a, **k))
    path = write_sweep_spec(tmp_path, "budget", {"hub.final_rate": [1.0, 2.0]}, models_list=("rsm", "chain"),
                            run={"verify": True})
    spec = load_sweep(path)
    expected = 0.0
    for point in spec.points:
        for name in ("rsm", "chain"):
            config = resolved(scene_configuration(name, point.scene), point.scene)
            parts = [config, *verification.planned_companions(config)]
            expected += sum(cost.estimate(point.scene, part).seconds for part in parts)
    total = sum(seconds for point in run_costs(spec) for seconds in point.values())
    assert total == pytest.approx(expected, rel=1e-12) and total > 0

    store, out = tmp_path / "store", tmp_path / "out"
    argv = ["sweep", str(path), "--workers", "1", "--store", str(store), "--out", str(out)]
    assert main([*argv, "--max-cost", f"{total / 2}"]) == EXIT_USAGE
    err = one_line_error(capsys)
    assert f"the sweep's 4 runs would take about {total:.3g} s" in err and f"--max-cost = {total / 2:g} s" in err
    assert calls == [] and not out.exists() and not store.exists()

    assert main([*argv, "--max-cost", f"{2 * total}"]) == 0
    assert calls and len(ResultStore(store).entries()) == len(calls)
    assert sum(seconds for point in run_costs(spec, {e["key"] for e in ResultStore(store).entries()})
               for seconds in point.values()) == 0.0
    calls.clear()
    assert main([*argv, "--max-cost", f"{total / 2}"]) == 0  # everything is stored: nothing to pay for
    assert calls == []


def test_a_run_over_its_own_budget_is_refused_naming_the_point(tmp_path, capsys):
    path = write_sweep_spec(tmp_path, "costly", {"discretisation.segments": [6, 400]}, models_list=("chain",),
                            run={"max_cost": chain_cost(tmp_path, 400) / 4})
    assert main(["sweep", str(path), "--store", str(tmp_path / "store"), "--out", str(tmp_path / "out")]) == EXIT_USAGE
    err = one_line_error(capsys)
    assert ("sweep point 1 (discretisation.segments = 400): discretisation.segments = 400: the chain run would take"
            in err)


# --- a Dask cluster whose workers are gone -------------------------------------------------------

@pytest.fixture(scope="module")
def scheduler():
    """A Dask scheduler on 127.0.0.1 with the suite's rule for lost runs and no workers of its own."""
    cluster = local_cluster(0)
    try:
        yield cluster.scheduler_address
    finally:
        cluster.close()


def _worker(address: str) -> subprocess.Popen:
    """A single-threaded Dask worker without a nanny in a process of its own, registered."""
    process = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", address, "--no-nanny",
                                "--nthreads", "1", "--no-dashboard"], stdout=subprocess.DEVNULL,
                               stderr=subprocess.DEVNULL)
    with Client(address) as client:
        client.wait_for_workers(1, timeout=60)
    return process


def test_a_result_within_the_timeout_keeps_the_cluster_waiting(scheduler):
    """The timeout bounds the wait for the next result, not the whole run: five tasks of 1.5 s
    one after the other on one worker outlast a 5 s timeout and all finish."""
    worker = _worker(scheduler)
    try:
        assert run_tasks(time.sleep, [1.5] * 5, Execution(scheduler=scheduler, timeout=5.0)) == [None] * 5
    finally:
        worker.kill()
        worker.wait()


def test_a_dask_worker_killed_as_a_whole_mid_run_is_lost_after_the_timeout(tmp_path, scheduler, monkeypatch):
    # the client's floor lowered from its default (TIMEOUT_FLOOR_S) so that the wait takes seconds;
    # the rule judged is the same: short runs wait the floor, then are lost with the reason
    monkeypatch.setattr(execution, "TIMEOUT_FLOOR_S", TIMEOUT_FLOOR_S / 6)
    path = write_sweep_spec(tmp_path, "orphan", {"hub.final_rate": [1.0, 2.0]})
    spec = load_sweep(path)
    timeout = timeout_for(max(s for point in run_costs(spec) for s in point.values()))
    assert execution.TIMEOUT_FLOOR_S < timeout < execution.TIMEOUT_FLOOR_S + 10  # short runs: the floor
    worker = _worker(scheduler)
    try:
        done = {}
        sweep_thread = threading.Thread(target=lambda: done.update(code=main([
            "sweep", str(path), "--scheduler", scheduler, "--store", str(tmp_path / "store"),
            "--out", str(tmp_path / "out")])))
        with Client(scheduler) as client:
            sweep_thread.start()
            deadline = time.monotonic() + 60
            while not any(client.processing().values()) and time.monotonic() < deadline and sweep_thread.is_alive():
                time.sleep(0.01)
            assert any(client.processing().values()), "no run started on the worker"
            os.kill(worker.pid, signal.SIGKILL)  # the worker itself: no nanny to restart it
            killed = time.monotonic()
            sweep_thread.join(timeout=timeout + 60)
        assert not sweep_thread.is_alive(), f"the client still waits {time.monotonic() - killed:.0f} s after the kill"
    finally:
        worker.kill()
        worker.wait()
    assert done == {"code": 0}
    rows = pd.read_csv(tmp_path / "out" / "orphan" / "sweep.csv")
    assert list(rows["source"]) == ["lost", "lost"] and set(rows["status"]) == {"failed"}
    assert all(f"no result from the Dask cluster at {scheduler} for {timeout:.3g} s" in m for m in rows["message"])
    assert not ResultStore(tmp_path / "store").entries()


def test_a_run_whose_scheduler_dies_is_lost_with_the_reason(tmp_path):
    with socket.socket() as probe:  # a free port for a scheduler in a process of its own
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    scheduler = subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                                  "--port", str(port), "--no-dashboard"], stdout=subprocess.DEVNULL,
                                 stderr=subprocess.DEVNULL)
    worker = None
    try:
        with Client(address, timeout=60):
            worker = _worker(address)
        values = []
        execution = Execution(scheduler=address)
        run = threading.Thread(target=lambda: values.extend(run_tasks(time.sleep, [60.0], execution)))
        with Client(address) as client:
            run.start()
            deadline = time.monotonic() + 60
            while not any(client.processing().values()) and time.monotonic() < deadline:
                time.sleep(0.01)
        os.kill(scheduler.pid, signal.SIGKILL)
        run.join(timeout=60)
        assert not run.is_alive(), "the client still waits"
    finally:
        for process in (scheduler, worker):
            if process is not None:
                process.kill()
                process.wait()
    assert len(values) == 1 and isinstance(values[0], Lost) and "scheduler-connection-lost" in values[0].reason
    assert "\n" not in values[0].reason


@pytest.mark.parametrize("kwargs, named", [
    ({"scheduler": "garbage://x:y"}, "scheduler = 'garbage://x:y': must be a Dask scheduler address"),
    ({"scheduler": "tcp://host:port"}, "scheduler = 'tcp://host:port': must be a Dask scheduler address"),
    ({"scheduler": "tcp://host:8786", "timeout": 0.0}, "timeout = 0.0: must be a finite number of seconds > 0"),
    ({"scheduler": "tcp://host:8786", "timeout": math.inf}, "timeout = inf"),
])
def test_execution_checks_its_address_and_timeout(kwargs, named):
    with pytest.raises(ValueError, match="^" + named.replace("(", r"\(").replace(".", r"\.")):
        Execution(**kwargs)


# --- the heaviest tip of Table 1 -----------------------------------------------------------------

def test_the_heaviest_tip_gives_the_spring_mass_rate_in_both_columns():
    """At MAX_TIP_RATIO beam masses the beam is the tip on the cantilever's static stiffness 3 EI / L^3:
    theta'_cr = sqrt(3 EI / (L^3 m_T)) for the linear model of 20 segments and the continuum."""
    beam = BeamParameters()
    heaviest = MAX_TIP_RATIO * beam.beam_mass
    (row,) = critical_table([heaviest])
    spring_mass = math.sqrt(3 * beam.bending_stiffness / (beam.length**3 * heaviest))
    assert row.critical_rate == pytest.approx(spring_mass, rel=1e-9)
    assert row.continuum == pytest.approx(spring_mass, rel=1e-9)
    with pytest.raises(ValueError, match=r"tip_mass = 1e\+29: must be 0 or in \[1e-30, 1.62e\+12\] kg"):
        critical_table([1e29])

