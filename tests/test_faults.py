"""Interrupts and environment faults (issue 10): an interrupted run is never a result, and the
file system's refusals are one line naming the path, checked before anything is computed."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from processes import interrupt_when_busy
from scene_files import write_scene
from validation.cli import EXIT_ENVIRONMENT, EXIT_INTERRUPTED, EXIT_TERMINATED, EXIT_USAGE, main
from validation.pipeline.store import ORPHAN_AGE_S, ResultStore, StoreWarning
from validation.support.outputs import MANIFEST


def _command(*args: str) -> list[str]:
    return [sys.executable, "-m", "validation", *args]


def _run(scenes: list[Path], store: Path, out: Path, signal_after: float | None = None,
         signum: int = signal.SIGINT) -> subprocess.CompletedProcess:
    """``run`` the scenes; with ``signal_after``, send ``signum`` that long after the first
    scene's result line came (so it lands while the second scene computes)."""
    child = subprocess.Popen(_command("run", *map(str, scenes), "--store", str(store), "--out", str(out)),
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if signal_after is None:
        stdout, stderr = child.communicate(timeout=300)
        return subprocess.CompletedProcess(child.args, child.returncode, stdout, stderr)
    first = child.stdout.readline()
    assert first.startswith("first:"), first + child.stderr.read()
    time.sleep(signal_after)
    child.send_signal(signum)
    # stopped, not finished: the second scene's result never comes (no wall-clock bound, which a
    # loaded machine breaks; communicate's timeout bounds the wait)
    stdout, stderr = child.communicate(timeout=30)
    assert "second:" not in stdout, "the command finished the run it was interrupted in"
    return subprocess.CompletedProcess(child.args, child.returncode, first + stdout, stderr)


def _two_scenes(tmp_path: Path, model: str) -> list[Path]:
    """A quick scene, then a long one (seconds: its run, companions and refinements) of ``model``."""
    # seconds of computing without relying on a refinement (the chain at n = 80 is verified as it
    # is): the chain's steps at n = 80, the linear model's eigen-decompositions at n = 240
    end, segments = (10.0, 80) if model == "chain" else (40.0, 240)
    return [write_scene(tmp_path, "first", models_list=(model,), hub={"ramp_time": 5.0}, run={"end_time": 1.0}),
            write_scene(tmp_path, "second", models_list=(model,), run={"end_time": end, "verify": True},
                        discretisation={"segments": segments})]


@pytest.mark.slow  # four commands, two of them computing the long scene in full
@pytest.mark.parametrize("model", ["rsm", "chain"])
def test_interrupted_run_stores_nothing_it_cut_and_the_rerun_equals_an_uninterrupted_one(tmp_path, model):
    """SIGINT at a few moments of a run: exit 130, one line, no traceback; the store holds only
    runs that ended; the re-run in that store equals a run that was never interrupted."""
    scenes = _two_scenes(tmp_path, model)
    store = tmp_path / "store"
    for k, moment in enumerate((0.2, 0.8)):
        cut = _run(scenes, store, tmp_path / f"cut-{k}", signal_after=moment)
        assert cut.returncode == EXIT_INTERRUPTED, cut.stderr
        assert cut.stderr.startswith("interrupted") and cut.stderr.count("\n") == 1, cut.stderr
        for row in ResultStore(store).entries():
            assert row["status"] == "ok"  # never a run cut short and stored as 'failed'
    again = _run(scenes, store, tmp_path / "again")
    clean = _run(scenes, tmp_path / "clean-store", tmp_path / "clean-out")
    assert again.returncode == clean.returncode == 0, again.stderr + clean.stderr
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "again" / "second" / "timeseries.csv"),
                                  pd.read_csv(tmp_path / "clean-out" / "second" / "timeseries.csv"))


def test_sigterm_ends_the_command_with_143(tmp_path):
    scenes = _two_scenes(tmp_path, "chain")
    cut = _run(scenes, tmp_path / "store", tmp_path / "out", signal_after=0.3, signum=signal.SIGTERM)
    assert cut.returncode == EXIT_TERMINATED and cut.stderr.startswith("terminated") and cut.stderr.count("\n") == 1
    # the second scene (the only one of 10 s) was cut: nothing of it is stored
    assert all('"end_time":10.0' not in row["content"] for row in ResultStore(tmp_path / "store").entries())


def _fault(tmp_path, capsys, store: Path, out: Path | None = None) -> str:
    scene = write_scene(tmp_path)
    code = main(["run", str(scene), "--store", str(store), "--out", str(out or tmp_path / "out")])
    message = capsys.readouterr().err
    assert code == EXIT_ENVIRONMENT, message
    assert message.count("\n") == 1 and "Traceback" not in message
    return message


def test_store_path_that_is_a_file(tmp_path, capsys):
    (tmp_path / "afile").write_text("mine")
    message = _fault(tmp_path, capsys, tmp_path / "afile")
    assert f"results store {tmp_path / 'afile'}" in message and "a file stands where a folder is needed" in message
    assert (tmp_path / "afile").read_text() == "mine" and not (tmp_path / "out").exists()


def test_malformed_catalogue(tmp_path, capsys):
    store = tmp_path / "store"
    store.mkdir()
    (store / "catalogue.sqlite").write_bytes(b"not sqlite at all" * 10)
    message = _fault(tmp_path, capsys, store)
    assert str(store / "catalogue.sqlite") in message and "not a results catalogue" in message
    assert (store / "catalogue.sqlite").read_bytes() == b"not sqlite at all" * 10


@pytest.fixture
def mount_point(tmp_path):
    """A small tmpfs (CI runs as root); skipped where mounting is not allowed."""
    point = tmp_path / "mount"
    point.mkdir()

    def mount(options: str) -> Path:
        done = subprocess.run(["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(point)], capture_output=True)
        if done.returncode != 0:
            pytest.skip(f"cannot mount a tmpfs here: {done.stderr.decode().strip()}")
        return point

    yield mount
    subprocess.run(["umount", str(point)], capture_output=True)


@pytest.mark.parametrize("existing", [False, True], ids=["new-folder", "existing-folder"])
def test_read_only_store(tmp_path, capsys, mount_point, existing):
    point = mount_point("size=1m")
    if existing:
        (point / "store").mkdir()
    subprocess.run(["mount", "-o", "remount,ro", str(point)], check=True, capture_output=True)
    message = _fault(tmp_path, capsys, point / "store")
    assert "the file system is read-only" in message and str(point / "store") in message


def test_full_disk_keeps_what_was_stored(tmp_path, capsys, mount_point):
    """A store on a small file system: runs fill it; the run that no longer fits ends the
    command with one line, and every result stored before is intact."""
    point = mount_point("size=160k")
    store = point / "store"
    done = []
    for k in range(40):
        scene = write_scene(tmp_path, f"s{k}", run={"end_time": 3.0 + k})
        code = main(["run", str(scene), "--store", str(store), "--out", str(tmp_path / "out")])
        message = capsys.readouterr().err
        if code != 0:
            assert code == EXIT_ENVIRONMENT and "disk is full" in message and message.count("\n") == 1, message
            break
        done.append(scene)
    else:
        pytest.fail("the small file system never filled")
    assert done
    entries = ResultStore(store).entries()
    assert len(entries) == len(done)
    for row in entries:
        assert ResultStore(store).get(row["key"]) is not None
    assert not list((store / "arrays").glob("*.tmp"))


def test_corrupt_entry_is_recomputed_with_one_warning(tmp_path):
    from runs import run_models
    from validation import load_scene

    scene = load_scene(write_scene(tmp_path))
    first = run_models(scene, store=tmp_path / "store")["rsm"]
    (array,) = (tmp_path / "store" / "arrays").glob("*.npz")
    array.write_bytes(array.read_bytes()[:-10])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        second = run_models(scene, store=tmp_path / "store")["rsm"]
    assert [w.category for w in caught] == [StoreWarning] and "recomputing" in str(caught[0].message)
    assert not second.cached
    np.testing.assert_array_equal(second.result.tip_transverse, first.result.tip_transverse)


def test_orphans_are_cleaned_and_live_writers_left_alone(tmp_path):
    from runs import run_models
    from validation import load_scene
    from validation.pipeline.runner import open_store

    run_models(load_scene(write_scene(tmp_path)), store=tmp_path / "store")
    arrays = tmp_path / "store" / "arrays"
    old_orphan, new_orphan = arrays / "0000.npz", arrays / "1111.npz"
    for path in (old_orphan, new_orphan):
        path.write_bytes(b"left by a killed writer")
    past = time.time() - 2 * ORPHAN_AGE_S
    os.utime(old_orphan, (past, past))
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    dead_tmp, live_tmp = arrays / f".x.npz.{dead.pid}.abcd.tmp", arrays / f".y.npz.{os.getpid()}.abcd.tmp"
    dead_tmp.write_bytes(b"")
    live_tmp.write_bytes(b"")
    open_store(tmp_path / "store")
    assert not old_orphan.exists() and not dead_tmp.exists()
    assert new_orphan.exists() and live_tmp.exists()  # maybe a writer about to insert its row
    assert len(list(arrays.glob("*.npz"))) == 2


def test_outputs_are_owned_never_foreign(tmp_path, capsys):
    """A command overwrites only files it wrote (its manifest), and refuses before computing."""
    scene = write_scene(tmp_path)
    out = tmp_path / "out"
    assert main(["run", str(scene), "--store", str(tmp_path / "store"), "--out", str(out)]) == 0
    assert "small/timeseries.csv" in (out / MANIFEST).read_text()
    assert main(["run", str(scene), "--store", str(tmp_path / "store"), "--out", str(out)]) == 0  # its own
    foreign = tmp_path / "foreign"
    (foreign / "small").mkdir(parents=True)
    (foreign / "small" / "summary.json").write_text("mine")
    capsys.readouterr()
    assert main(["run", str(scene), "--store", str(tmp_path / "other-store"), "--out", str(foreign)]) == EXIT_USAGE
    message = capsys.readouterr().err
    assert "small/summary.json exists and was not written by this suite" in message
    assert (foreign / "small" / "summary.json").read_text() == "mine"
    assert not (tmp_path / "other-store").exists()  # refused before anything ran


def test_report_refuses_the_checkout_and_duplicate_names(tmp_path, capsys):
    (tmp_path / "README.md").write_text("the project's own")
    assert main(["report", "--out", str(tmp_path), "--store", str(tmp_path / "store"), "fig4-wf1"]) == EXIT_USAGE
    assert "README.md exists and was not written by this suite" in capsys.readouterr().err
    assert (tmp_path / "README.md").read_text() == "the project's own"
    a, b = write_scene(tmp_path / "a" if (tmp_path / "a").mkdir() is None else None), None
    (tmp_path / "b").mkdir()
    b = write_scene(tmp_path / "b")
    assert main(["report", "--out", str(tmp_path / "rep"), "--store", str(tmp_path / "store"), str(a), str(b)]) == EXIT_USAGE
    assert "is used by both" in capsys.readouterr().err


def test_report_reads_no_stray_bench_file(tmp_path, capsys):
    """A bench.json left in --out is not read: the report shows a bench only when given one,
    and a file that is not a bench.json is refused by name."""
    stray = tmp_path / "rep" / "bench"
    stray.mkdir(parents=True)
    (stray / "bench.json").write_text("{}")
    assert main(["report", "--out", str(tmp_path / "rep"), "--store", str(tmp_path / "store"),
                 "--bench", str(stray / "bench.json"), "fig4-wf1"]) == EXIT_USAGE
    assert "not a bench.json of this suite" in capsys.readouterr().err


def test_small_cli_mistakes(tmp_path, capsys):
    scene = write_scene(tmp_path)
    for argv, text in ((["run", str(scene), "--models", ""], "--models"),
                       (["run", str(scene), "--store", ""], "--store"),
                       (["critical", "--n", "0"], "--n = '0'"),
                       (["critical", "--tip-mass", "-1"], "--tip-mass")):
        assert main(argv) == EXIT_USAGE, argv
        message = capsys.readouterr().err
        assert text in message and message.count("\n") == 1, message
    assert not Path(".store").exists() or Path(".store").is_dir()


def test_critical_json_into_a_closed_pipe_ends_quietly():
    done = subprocess.run(" ".join(_command("critical", "--json", *sum((["--tip-mass", str(m / 10)] for m in range(200)), [])))
                          + " | head -c 10", shell=True, capture_output=True, text=True, timeout=60)
    assert "Traceback" not in done.stderr and "BrokenPipe" not in done.stderr


def test_critical_check_guards_table_1(capsys):
    assert main(["critical", "--check"]) == 0
    assert main(["critical", "--check", "--n", "5"]) == 1  # n = 5 is far from the paper's n = 20
    assert "check: m_T = 0 kg" in capsys.readouterr().err


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc")
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGKILL], ids=["ctrl-c", "kill-9"])
def test_an_interrupted_report_ends_at_once_and_leaves_no_worker(tmp_path, sig):
    """The report's runs are on every core; SIGINT ends it at once with one line, kill -9
    takes its worker processes with it (they die with their parent), nothing half-written."""
    quick = write_scene(tmp_path, "quick", hub={"ramp_time": 5.0}, run={"end_time": 1.0})
    # a constant rate from t = 0 rings the linear model's axial springs: a long Radau run
    slow = [write_scene(tmp_path, f"slow{k}", hub={"profile": "constant", "ramp_time": None, "final_rate": 1.0 + k},
                        run={"end_time": 10.0}) for k in range(2)]
    store = ResultStore(tmp_path / "store")
    process = subprocess.Popen(_command("report", "--out", str(tmp_path / "report"), "--store", str(store.folder),
                                        str(quick), *map(str, slow)),
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=os.environ | {"CI": ""})
    stderr = interrupt_when_busy(process, sig, lambda: bool(store.entries()))
    if sig == signal.SIGINT:
        assert process.returncode == EXIT_INTERRUPTED and stderr.count("\n") == 1 and "Traceback" not in stderr
    assert all(row["status"] == "ok" for row in store.entries())
    assert not (tmp_path / "report" / "index.html").exists()
