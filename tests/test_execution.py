"""The execution layer: lost local workers, a real Dask cluster on 127.0.0.1, interrupts."""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import threading
import time

import pandas as pd
import pytest
from distributed import Client

import execution_tasks as tasks
from processes import interrupt_when_busy
from scene_files import write_sweep_spec
from validation.cli import main
from validation.pipeline.execution import Execution, Lost, local_cluster, run_tasks
from validation.pipeline.store import ResultStore

#: The small sweep of the cluster tests: 4 points x (rsm, chain), a tenth of a second or so each.
SWEEP = {"hub.final_rate": [0.5, 1.5, 2.5, 3.5]}
TABLES = {"discretisation": {"segments": 4}, "run": {"end_time": 5.0, "models": ["rsm", "chain"]}}
#: What may differ between two computations of the same rows: the measured time and where they came from.
MEASURED = ["wall_time_s", "source"]


def _physics(frame: pd.DataFrame) -> pd.DataFrame:
    return frame.drop(columns=MEASURED)


@pytest.fixture(scope="module")
def cluster():
    """A scheduler and two single-threaded worker processes on 127.0.0.1 (ephemeral ports), closed
    whatever the tests do; a run lost with its worker is retried once."""
    local = local_cluster(2)
    try:
        yield local
    finally:
        local.close()


@pytest.fixture(scope="module")
def local_rows(tmp_path_factory):
    """The small sweep on two local processes."""
    folder = tmp_path_factory.mktemp("local")
    spec = write_sweep_spec(folder, "small", SWEEP, **TABLES)
    assert main(["sweep", str(spec), "--workers", "2", "--store", str(folder / "store"), "--out", str(folder)]) == 0
    return spec, pd.read_csv(folder / "small" / "sweep.csv")


def test_a_local_run_lost_with_its_worker_is_retried_once_then_failed(tmp_path):
    log = tmp_path / "attempts"
    values = run_tasks(tasks.call, [(tasks.die_every_time, str(log)), (tasks.square, 7)], Execution(workers=2))
    assert values[1] == 49  # the other worker's run is not disturbed
    assert isinstance(values[0], Lost) and "died while running it, 2 times (retried 1)" in values[0].reason
    attempts = log.read_text().split()
    assert len(attempts) == 2 and attempts[0] != attempts[1]  # two attempts, in two processes


def test_a_dask_cluster_gives_the_rows_of_local_processes(tmp_path, cluster, local_rows):
    spec, local = local_rows
    assert main(["sweep", str(spec), "--scheduler", cluster.scheduler_address, "--store", str(tmp_path / "store"),
                 "--out", str(tmp_path)]) == 0
    remote = pd.read_csv(tmp_path / "small" / "sweep.csv")
    assert set(remote["source"]) == set(local["source"]) == {"computed"}
    pd.testing.assert_frame_equal(_physics(remote), _physics(local))
    assert (local["status"] == "ok").all() and (local["max_abs_tip_transverse"] > 1e-3).all()
    assert len(ResultStore(tmp_path / "store").entries()) == len(local)  # stored by the client, one per run


def test_a_worker_killed_mid_sweep_loses_no_point(tmp_path, cluster):
    # long enough that the kill lands after a batch was stored (results are stored in batches
    # held up to execution.HOLD_S) and before the last point returns
    spec = write_sweep_spec(tmp_path, "small", {"hub.final_rate": [0.5, 1.0, 1.5, 2.0, 2.5, 3.0]},
                            discretisation={"segments": 40}, run={"end_time": 10.0, "models": ["rsm", "chain"]})
    assert main(["sweep", str(spec), "--workers", "2", "--store", str(tmp_path / "local-store"),
                 "--out", str(tmp_path / "local")]) == 0
    local = pd.read_csv(tmp_path / "local" / "small" / "sweep.csv")
    store = ResultStore(tmp_path / "store")
    with Client(cluster.scheduler_address) as client:
        pids = client.run(os.getpid)  # {worker address: pid}
        done = {}
        sweep = threading.Thread(target=lambda: done.update(code=main([
            "sweep", str(spec), "--scheduler", cluster.scheduler_address, "--store", str(store.folder),
            "--out", str(tmp_path)])))
        sweep.start()
        deadline, victim = time.monotonic() + 120, None
        while victim is None and time.monotonic() < deadline and sweep.is_alive():
            busy = [address for address, keys in client.processing().items() if keys]
            if busy and store.entries():  # mid-sweep: something stored, something running
                victim = busy[0]
            time.sleep(0.02)
        assert victim is not None, "the sweep ended before a worker could be killed"
        os.kill(pids[victim], signal.SIGKILL)
        sweep.join(timeout=300)
    assert done == {"code": 0}
    remote = pd.read_csv(tmp_path / "small" / "sweep.csv")
    assert set(remote["source"]) == {"computed"} and "failed" not in set(remote["status"])
    pd.testing.assert_frame_equal(_physics(remote), _physics(local))


def test_a_run_lost_with_its_dask_worker_twice_is_failed_with_the_reason(tmp_path, cluster):
    log = tmp_path / "attempts"
    values = run_tasks(tasks.call, [(tasks.die_every_time, str(log)), (tasks.square, 3)],
                       Execution(scheduler=cluster.scheduler_address))
    assert values[1] == 9
    assert isinstance(values[0], Lost) and "on 2 different workers" in values[0].reason
    assert len(log.read_text().split()) == 2


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["ctrl-c", "kill-9"])
def test_an_interrupted_sweep_ends_at_once_keeps_what_finished_and_leaves_no_worker(tmp_path, sig):
    # Two quick runs (n = 2 and 4), then two whose Radau ramp at n = 300 and 320 takes seconds
    # (the full basis' steps collapse past n = 160): they are in flight when the signal comes.
    spec = write_sweep_spec(tmp_path, "stop", {"discretisation.segments": [2, 4, 300, 320]}, run={"end_time": 10.0})
    store = ResultStore(tmp_path / "store")
    command = [sys.executable, "-m", "validation", "sweep", str(spec), "--workers", "2", "--store",
               str(store.folder), "--out", str(tmp_path / "out")]
    process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                               env=os.environ | {"CI": ""})
    interrupt_when_busy(process, sig, lambda: len(store.entries()) >= 2)
    assert len(store.entries()) == 2
    entries = store.entries()
    assert [e["status"] for e in entries] == ["ok", "ok"]
    assert sorted(int(re.search(r'"segments":(\d+)', e["content"]).group(1)) for e in entries) == [2, 4]
    assert all(store.get(e["key"]) is not None for e in entries)
    assert not (tmp_path / "out").exists()  # the sweep's files are written only when it ends


def test_a_script_that_runs_models_unguarded_gets_one_line_saying_so(tmp_path):
    """Spawned workers import the main module: a script that runs models at its top level runs
    them again in each worker, which dies starting. One line says why, not failed results."""
    script = tmp_path / "script.py"
    script.write_text("from validation import run_scene\n"
                      f"run_scene('fig4-wf1', ['rsm', 'rsm-stiffened'], store={str(tmp_path / 'store')!r})\n")
    done = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert done.returncode != 0
    # multiprocessing's resource tracker may warn at exit about the dead workers' semaphores
    # (seen on a loaded machine): its two lines come after ours
    ours = [line for line in done.stderr.strip().splitlines() if "resource_tracker" not in line]
    last = ours[-1]
    assert "local worker processes die while starting" in last and 'if __name__ == "__main__":' in last


def test_local_workers_stay_warm_across_calls_and_one_that_died_idle_costs_no_task():
    """``start_workers`` starts the workers a call will use, and a call leaves them warm for the
    next (the same processes run it); a warm worker that died while idle is replaced, and no
    task is charged for it (it is not Lost, it is not retried)."""
    from validation.pipeline.execution import _WARM, close_workers, start_workers

    two = Execution(workers=2)
    close_workers()
    start_workers(two, 4)
    started = {worker.pid.result(timeout=60) for worker in _WARM}
    first = set(run_tasks(tasks.process_id, list(range(4)), two))
    second = set(run_tasks(tasks.process_id, list(range(4)), two))
    assert first == second == started and len(started) == 2 and os.getpid() not in started
    os.kill(_WARM[0].pid.result(), signal.SIGKILL)
    time.sleep(0.5)
    third = run_tasks(tasks.process_id, list(range(4)), two)
    assert not any(isinstance(value, Lost) for value in third) and len(set(third) - started) == 1
    close_workers()
    assert not _WARM


def test_worker_results_are_handed_on_in_batches_held_at_most_hold_s(tmp_path):
    """Results from workers reach ``on_done`` in batches (the client stores each at once), in
    the order they finished, none held for a task still running past ``HOLD_S``; in this
    process each is handed on at once, before the next task starts."""
    from validation.pipeline import execution

    slow_done = tmp_path / "slow-done"
    handed: list[tuple[bool, list[int]]] = []

    def on_done(batch):
        handed.append((slow_done.exists(), [index for index, _ in batch]))

    # a task that outlasts the hold many times over, then four quick ones on the other worker
    jobs = [(6 * execution.HOLD_S, str(slow_done))] + [(0.02, str(tmp_path / f"quick-{k}")) for k in range(4)]
    values = run_tasks(tasks.after_marking, jobs, Execution(workers=2), on_done=on_done)
    assert values == [seconds for seconds, _ in jobs]
    assert sorted(i for _, batch in handed for i in batch) == list(range(5))
    assert len(handed) < 5  # batched, not one by one
    # the quick ones first, before the slow one ended: not held for it; the slow one last
    assert all(not slow for slow, batch in handed[:-1]) and handed[-1][1][-1] == 0 and 0 not in handed[0][1]
    handed.clear()
    run_tasks(tasks.after_marking, jobs[1:], Execution(workers=1), on_done=on_done)
    assert [batch for _, batch in handed] == [[0], [1], [2], [3]]


def test_an_interrupt_hands_on_what_is_held_before_it_raises(tmp_path, monkeypatch):
    """Values back from workers but not yet handed on are handed on when the run is interrupted
    (the client stores them), not dropped with the runs in flight."""
    from validation.pipeline import execution

    monkeypatch.setattr(execution, "HOLD_S", 600.0)  # held until the interrupt
    marker = tmp_path / "quick-done"
    handed: list[int] = []

    def interrupt_once_back() -> None:
        deadline = time.monotonic() + 120
        while not marker.exists() and time.monotonic() < deadline:
            time.sleep(0.05)
        time.sleep(1.0)  # the value travels back to the client
        signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)  # wakes its wait

    interrupter = threading.Thread(target=interrupt_once_back, daemon=True)
    interrupter.start()
    with pytest.raises(KeyboardInterrupt):
        run_tasks(tasks.after_marking, [(0.0, str(marker)), (600.0, str(tmp_path / "never"))], Execution(workers=2),
                  on_done=lambda batch: handed.extend(index for index, _ in batch))
    interrupter.join(timeout=10)
    assert handed == [0]
