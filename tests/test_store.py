"""Results store: round trip, keys, no partial or corrupt entry after a kill, and nothing edited served."""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import json
import shutil
import signal
import sqlite3
import subprocess
import sys
import textwrap
import warnings
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

import models
from scene_files import write_scene
from validation import load_scene
from validation.cli import main
from validation.support import atomic, provenance
from validation.pipeline import store as store_module
from validation.pipeline.execution import Execution
from runs import run_models
from validation.pipeline.runner import Runner, result_content
from validation.pipeline.store import (
    MemoryStore, ResultStore, StoreWarning, code_versions, content_key, default_store_folder,
)


@pytest.fixture
def small(tmp_path):
    return load_scene(write_scene(tmp_path))


@pytest.fixture
def result(small):
    return models.simulate("rsm", small.beam, small.hub.motion(), small.run.end_time, small.run.output_step,
                           segments=small.discretisation.segment_count)


def assert_same_series(a, b):
    for name in ("time", "tip_transverse", "tip_axial"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


def assert_same(a, b):
    assert_same_series(a, b)
    for name in ("model", "status", "diverged_at", "wall_time_s", "steps", "build_time_s", "message", "solver_stats"):
        assert getattr(a, name) == getattr(b, name), name


@pytest.fixture
def stored(tmp_path, small, result):
    """A store holding ``result`` under its real key: (store, key)."""
    store = ResultStore(tmp_path / "store")
    content = result_content(small, "rsm")
    store.put(content_key(content), result, content)
    return store, content_key(content)


def test_round_trip_keeps_everything_the_summary_needs(tmp_path, small, result):
    store = ResultStore(tmp_path / "store")
    content = result_content(small, "rsm")
    key = content_key(content)
    assert store.get(key) is None and store.entries() == []  # an empty folder is a cold start
    store.put(key, result, content)
    assert_same(store.get(key), result)
    assert result.steps > 0 and result.solver_stats["exact_condition"] > 1.0  # a real result, real statistics
    (row,) = store.entries()
    assert row["key"] == key and row["model"] == "rsm" and row["file"] == f"arrays/{key}.npz"
    assert json.loads(row["content"]) == json.loads(json.dumps(content))
    assert len(row["digest"]) == 64


def test_put_many_stores_a_batch_in_one_commit_and_a_refused_result_stores_none(tmp_path, small, result, monkeypatch):
    """A batch of results is stored with one transaction (its files first), each served back
    checked; one result that fails its check refuses the whole batch before anything is written."""
    contents = [result_content(dataclasses.replace(small, beam=dataclasses.replace(small.beam, tip_mass=m)), "rsm")
                for m in (0.0, 0.1, 0.2)]
    keys = [content_key(c) for c in contents]
    store = ResultStore(tmp_path / "store")
    bad = dataclasses.replace(result, steps=-1)
    with pytest.raises(ValueError, match="steps = -1"):
        store.put_many([(keys[0], result, contents[0]), (keys[1], bad, contents[1])])
    assert store.entries() == [] and not (tmp_path / "store" / "arrays").exists()
    connections = []
    real = ResultStore._connect

    def counted(self):
        connections.append(self)
        return real(self)

    monkeypatch.setattr(ResultStore, "_connect", counted)
    store.put_many([(key, result, content) for key, content in zip(keys, contents)])
    assert len(connections) == 1  # one connection, one transaction, for the three rows
    monkeypatch.undo()
    assert [row["key"] for row in store.entries()] == keys
    for key in keys:
        assert_same(store.get(key), result)
    assert not [p for p in (tmp_path / "store" / "arrays").iterdir() if p.suffix != ".npz"]  # no temporary files


def _flip_middle_byte(data: bytes) -> bytes:
    middle = len(data) // 2
    return data[:middle] + bytes([data[middle] ^ 0xFF]) + data[middle + 1 :]


@pytest.mark.parametrize(
    "damage",
    [
        lambda path: path.unlink(),
        lambda path: path.write_bytes(path.read_bytes()[:100]),  # truncated
        lambda path: path.write_bytes(b"not an npz file"),
        lambda path: path.write_bytes(_flip_middle_byte(path.read_bytes())),
    ],
    ids=["missing", "truncated", "garbage", "one byte"],
)
def test_a_row_whose_file_is_missing_or_corrupt_is_absent(small, result, stored, damage):
    store, key = stored
    damage(store.folder / "arrays" / f"{key}.npz")
    with pytest.warns(StoreWarning, match=f"results store entry {key[:12]} is unusable"):
        assert store.get(key) is None
    store.put(key, result, result_content(small, "rsm"))  # and it can be stored again
    assert_same(store.get(key), result)


def test_a_file_without_a_row_is_absent(small, stored):
    # What a kill between the file's rename and the row's insert leaves behind.
    store, key = stored
    other = content_key(result_content(dataclasses.replace(small, beam=dataclasses.replace(small.beam, tip_mass=0.1)),
                                       "rsm"))
    shutil.copy(store.folder / "arrays" / f"{key}.npz", store.folder / "arrays" / f"{other}.npz")
    assert store.get(other) is None


def test_interrupted_file_write_leaves_no_file_and_no_row(tmp_path, small, result, monkeypatch):
    store = ResultStore(tmp_path / "store")
    content = result_content(small, "rsm")

    def killed(*args):
        raise KeyboardInterrupt  # stands for the process dying before the rename

    monkeypatch.setattr(atomic.os, "replace", killed)
    with pytest.raises(KeyboardInterrupt):
        store.put(content_key(content), result, content)
    assert store.get(content_key(content)) is None and store.entries() == []
    assert list((tmp_path / "store" / "arrays").iterdir()) == []  # the temporary file is gone too


# --- Everything stored is what was computed (issue 17, section 2) ----------------------------

def edit_row(store: ResultStore, key: str, assignments: str, *, seal: bool = False) -> None:
    """``UPDATE results SET <assignments>`` on the row of ``key`` with sqlite3, as a person editing
    the catalogue would (``:key`` is the row's key); ``seal``: and give the row the digest of
    its new values, as one who knows how the digest is made."""
    connection = sqlite3.connect(store.catalogue)
    connection.row_factory = sqlite3.Row
    with connection:
        connection.execute(f"UPDATE results SET {assignments} WHERE key = :key", {"key": key})
        if seal:
            row = dict(connection.execute("SELECT * FROM results WHERE key = ?", (key,)).fetchone())
            connection.execute("UPDATE results SET digest = ? WHERE key = ?", (store_module._row_digest(row), key))
    connection.close()


def rewrite_arrays(store: ResultStore, key: str, change) -> None:
    """Replace the array file of ``key`` by ``change(arrays)`` (a dict of arrays), with the
    catalogue's sha256 and digest made to match: an array file only the checks can refuse."""
    path = store.folder / "arrays" / f"{key}.npz"
    with np.load(path) as stored_arrays:
        arrays = change(dict(stored_arrays))
    np.savez_compressed(path, **arrays)
    sha = hashlib.sha256(path.read_bytes()).hexdigest()
    edit_row(store, key, f"file_sha256 = '{sha}'", seal=True)


#: Edits of a catalogue row (SQL assignments): each must make the row absent.
EDITS = {
    "status diverged at 0.7": "status = 'diverged', diverged_at = 0.7",
    "steps lots": "steps = 'lots'",
    "message": "message = 'forged'",
    "solver_stats a list": "solver_stats = '[1, 2]'",
    "content end_time": "content = replace(content, '\"end_time\":2.0', '\"end_time\":20.0')",
    "file swap": "file = (SELECT file FROM results WHERE key != :key), "
                 "file_sha256 = (SELECT file_sha256 FROM results WHERE key != :key)",
}

#: Edits that also reseal the row's digest, and the check that refuses each.
SEALED_EDITS = {
    "status diverged at 0.7": r"diverged_at = 0\.7: must be a time from the last sample \(2\.0 s\)",
    "steps lots": "steps = 'lots': must be an integer >= 0",
    "solver_stats a list": r"solver_stats = \[1, 2\]: must be an object with text keys and JSON values",
    "content end_time": "content: does not hash to the key",
    "file swap": r"file = 'arrays/[0-9a-f]+\.\.\.: must be arrays/<key>\.npz",
}


@pytest.fixture
def two_rows(tmp_path):
    """A store with the rsm and rsm-stiffened rows of a 2 s scene: (store, scene, its runs)."""
    scene = load_scene(write_scene(tmp_path, models_list=("rsm", "rsm-stiffened"), run={"end_time": 2.0}))
    store = ResultStore(tmp_path / "store")
    runs = run_models(scene, store=store)
    return store, scene, runs


def assert_recomputed_not_served(store, scene, runs):
    """The edited entry is absent, and the next run computes the same result again."""
    with pytest.warns(StoreWarning, match=f"entry {runs['rsm'].key[:12]} is unusable"):
        again = run_models(scene, store=store)
    assert not again["rsm"].cached
    assert_same_series(again["rsm"].result, runs["rsm"].result)
    assert again["rsm"].result.status == "ok" and again["rsm"].result.steps == runs["rsm"].result.steps
    assert store.get(runs["rsm"].key) is not None  # stored again, sound


#: Edits to values no writer stores: the digest cannot even be computed over them.
UNWRITABLE_EDITS = {"message bytes": "message = x'00ff'", "wall time infinite": "wall_time_s = 9e999"}


@pytest.mark.parametrize("edit", [*EDITS.values(), *UNWRITABLE_EDITS.values()], ids=[*EDITS, *UNWRITABLE_EDITS])
def test_an_edited_row_is_absent_and_recomputed(two_rows, edit):
    _refused(two_rows, edit, seal=False, why="its catalogue row does not match")


def _refused(two_rows, edit: str, *, seal: bool, why: str) -> None:
    """``edit`` the rsm row (``seal``: with its digest recomputed): the store warns ``why`` and
    serves nothing, and the run is recomputed."""
    store, scene, runs = two_rows
    key = runs["rsm"].key
    edit_row(store, key, edit, seal=seal)
    with pytest.warns(StoreWarning, match=f"entry {key[:12]} is unusable \\({why}"):
        assert store.get(key) is None
    assert_recomputed_not_served(store, scene, runs)


@pytest.mark.parametrize("edit, why", [(EDITS[name], why) for name, why in SEALED_EDITS.items()], ids=SEALED_EDITS)
def test_an_edited_row_with_a_matching_digest_fails_its_check(two_rows, edit, why):
    _refused(two_rows, edit, seal=True, why=f"it fails its check: {why}")


@pytest.mark.parametrize("edit, why", [
    ("status = 'finished'", "status = 'finished': must be one of ok, diverged, failed"),
    ("diverged_at = 1.5", "diverged_at = 1.5: must be None when status is 'ok'"),
    ("status = 'diverged'", r"diverged_at = None: must be a time"),
    ("wall_time_s = -1.0", r"wall_time_s = -1.0: must be a finite number >= 0 s"),
    ("build_time_s = 'slow'", r"build_time_s = 'slow': must be a finite number"),
    ("steps = -3", "steps = -3: must be an integer >= 0"),
    ("model = 'chain'", "model = 'chain': must be the content's 'rsm'"),
    ("solver_stats = '{\"newton_failures\": \"x\"}'", "solver_stats.newton_failures = 'x': must be an integer"),
    ("solver_stats = 'not json'", "solver_stats = 'not json': must be JSON"),
    ("content = '[]'", "content: does not hash"),
], ids=["status", "diverged_at when ok", "diverged without diverged_at", "wall time", "build time", "steps",
        "model", "newton_failures", "solver_stats not json", "content a list"])
def test_every_field_is_checked_before_it_is_served(two_rows, edit, why):
    _refused(two_rows, edit, seal=True, why=f"it fails its check: {why}")


def _truncated(arrays, count=100):
    return {name: a[:count] for name, a in arrays.items()}


@pytest.mark.parametrize("change, why", [
    (lambda a: a | {"time": a["time"][::-1].copy()}, r"time: must increase from 0 s to at most end_time = 2\.0 s"),
    (lambda a: a | {"time": a["time"] + 0.5}, "time: must increase from 0 s"),
    (_truncated, r"time: ends at 0\.99 s, an ok run reaches end_time = 2\.0 s"),
    (lambda a: a | {"tip_axial": a["tip_axial"].astype(int)}, "tip_axial: must be a 1-D float array, not int64"),
    (lambda a: a | {"tip_axial": a["tip_axial"][:, None]}, "tip_axial: must be a 1-D float array"),
    (lambda a: a | {"tip_transverse": a["tip_transverse"][:-1]}, "tip_transverse: has 200 samples, time has 201"),
    (lambda a: a | {"tip_transverse": np.where(a["time"] > 1, np.nan, a["tip_transverse"])},
     "tip_transverse: contains NaN"),
    (lambda a: a | {"shape": np.zeros((a["time"].size, 3, 2))},
     "shape: present although the options ask for no shape_points"),
], ids=["time reversed", "time shifted", "ok short of end_time", "int", "2-D", "lengths", "nan", "shape not asked for"])
def test_arrays_are_checked_before_they_are_served(two_rows, change, why):
    store, scene, runs = two_rows
    key = runs["rsm"].key
    rewrite_arrays(store, key, change)
    with pytest.warns(StoreWarning, match=f"it fails its check: {why}"):
        assert store.get(key) is None
    assert_recomputed_not_served(store, scene, runs)


def test_a_diverged_run_is_served_when_its_series_end_where_it_diverged(tmp_path):
    """The consistency checks hold for a real divergence (rsm past theta'_cr) and refuse the
    same row with diverged_at moved to where the series do not end."""
    scene = load_scene(write_scene(tmp_path, hub={"final_rate": 4.0, "ramp_time": 2.0}, run={"end_time": 10.0}))
    store = ResultStore(tmp_path / "store")
    run = run_models(scene, store=store)["rsm"]
    assert run.result.status == "diverged" and run.result.time[-1] < 10.0
    served = store.get(run.key)
    assert served.status == "diverged" and served.diverged_at == run.result.diverged_at
    assert served.time[-1] <= served.diverged_at < served.time[-1] + scene.run.output_step
    edit_row(store, run.key, f"diverged_at = {float(run.result.time[-1]) - 0.5!r}", seal=True)
    with pytest.warns(StoreWarning, match="diverged_at = .*: must be a time from the last sample"):
        assert store.get(run.key) is None


def test_a_shape_result_round_trips_and_its_shape_is_checked(tmp_path):
    scene = load_scene(write_scene(tmp_path, run={"outputs": ["tip_transverse", "shape"]}))
    store = ResultStore(tmp_path / "store")
    run = run_models(scene, store=store)["rsm"]
    assert run.result.shape.shape == (run.result.time.size, 21, 2)
    np.testing.assert_array_equal(store.get(run.key).shape, run.result.shape)
    rewrite_arrays(store, run.key, lambda a: a | {"shape": a["shape"][:, :20]})
    with pytest.warns(StoreWarning, match=r"shape: must be a finite float array \(301, 21, 2\), not float64 \(301, 20"):
        assert store.get(run.key) is None


def test_an_old_catalogue_without_digests_is_recomputed_and_migrated(tmp_path, small, result):
    """A catalogue written before rows had a digest: its rows are absent (one warning each),
    the next write adds the column, and what is written then is served."""
    folder = tmp_path / "store"
    (folder / "arrays").mkdir(parents=True)
    content = result_content(small, "rsm")
    key = content_key(content)
    ResultStore(tmp_path / "new").put(key, result, content)
    shutil.copy(tmp_path / "new" / "arrays" / f"{key}.npz", folder / "arrays")
    (row,) = ResultStore(tmp_path / "new").entries()
    connection = sqlite3.connect(folder / "catalogue.sqlite")
    with connection:
        connection.execute(_OLD_SCHEMA)
        connection.execute(f"INSERT INTO results VALUES ({', '.join('?' * len(store_module._COLUMNS))})",
                           [row[name] for name in store_module._COLUMNS])
    connection.close()
    store = ResultStore(folder)
    with pytest.warns(StoreWarning, match=f"entry {key[:12]} is unusable \\(its catalogue row has no digest"):
        assert store.get(key) is None
    with pytest.warns(StoreWarning, match="no digest"):
        runs = run_models(small, store=store)
    assert not runs["rsm"].cached
    assert_same(store.get(key), runs["rsm"].result)
    assert_same_series(runs["rsm"].result, result)
    (migrated,) = store.entries()
    assert migrated["digest"] == store_module._row_digest(migrated)


_OLD_SCHEMA = """
CREATE TABLE results (
    key TEXT PRIMARY KEY, model TEXT NOT NULL, status TEXT NOT NULL, diverged_at REAL,
    wall_time_s REAL NOT NULL, steps INTEGER NOT NULL, build_time_s REAL NOT NULL,
    message TEXT NOT NULL, solver_stats TEXT NOT NULL, content TEXT NOT NULL, file TEXT NOT NULL,
    file_sha256 TEXT NOT NULL, created_at TEXT NOT NULL
)
"""


@pytest.fixture(scope="module")
def cli_baseline(tmp_path_factory):
    """The rsm and rsm-stiffened rows of a 2 s scene, stored and written by ``run``: (scene
    file, store folder, summary.json, timeseries.csv) of the untouched store."""
    folder = tmp_path_factory.mktemp("baseline")
    path = write_scene(folder, models_list=("rsm", "rsm-stiffened"), run={"end_time": 2.0})
    assert main(["run", str(path), "--store", str(folder / "store"), "--out", str(folder / "out")]) == 0
    summary = json.loads((folder / "out" / "small" / "summary.json").read_text())
    return path, folder / "store", summary, (folder / "out" / "small" / "timeseries.csv").read_text()


def run_cli(args: list[str], subprocess_: bool, capsys) -> tuple[int, str, list[str]]:
    """``python -m validation *args`` in a child process or in this one (faster: the same
    code but the interpreter); (exit code, stdout, the warning lines)."""
    if subprocess_:
        done = subprocess.run([sys.executable, "-m", "validation", *args], capture_output=True, text=True, timeout=120)
        assert "Traceback" not in done.stderr
        return done.returncode, done.stdout, done.stderr.splitlines()
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        code = main(args)
    return code, capsys.readouterr().out, [f"warning: {w.message}" for w in caught]


#: The edits ``run`` is tried on: the issue's two in a child process, the others in this one.
CLI_EDITS = [
    pytest.param(EDITS["status diverged at 0.7"], False, True, id="status diverged at 0.7"),
    pytest.param(EDITS["steps lots"], False, True, id="steps lots"),
    pytest.param(EDITS["steps lots"], True, True, id="steps lots, digest resealed"),
    *(pytest.param(EDITS[name], False, False, id=f"{name}, in process")
      for name in ("message", "solver_stats a list", "content end_time", "file swap")),
    pytest.param(EDITS["file swap"], True, False, id="file swap, digest resealed, in process"),
]


@pytest.mark.parametrize("edit, seal, subprocess_", CLI_EDITS)
def test_run_on_an_edited_store_recomputes_with_one_warning(tmp_path, cli_baseline, capsys, edit, seal, subprocess_):
    """``python -m validation run`` on a store whose rsm row was edited: exit 0, one warning
    line, the row recomputed, and summary.json and the series those of the untouched run."""
    path, baseline_store, baseline, series = cli_baseline
    shutil.copytree(baseline_store, tmp_path / "store")
    store = ResultStore(tmp_path / "store")
    key = baseline["models"]["rsm"]["key"]
    edit_row(store, key, edit, seal=seal)
    code, out, warned = run_cli(["run", str(path), "--store", str(tmp_path / "store"), "--out", str(tmp_path / "out")],
                                subprocess_, capsys)
    assert code == 0
    why = "it fails its check: " if seal else "its catalogue row does not match its digest"
    (line,) = warned
    assert line.startswith(f"warning: results store entry {key[:12]} is unusable ({why}") and \
        line.endswith("; recomputing it")
    rows = {line.split()[0]: line.split() for line in out.splitlines()[2:]}
    assert rows["rsm"][1] == "ok" and rows["rsm"][-1] == "computed" and rows["rsm-stiffened"][-1] == "store"
    summary = json.loads((tmp_path / "out" / "small" / "summary.json").read_text())
    got, expected = summary["models"]["rsm"], baseline["models"]["rsm"]
    assert got["cached"] is False
    for name in ("status", "diverged_at", "divergence", "steps", "message", "solver_stats", "max_abs_tip_transverse",
                 "max_abs_tip_axial", "end_time_reached", "key"):
        assert got[name] == expected[name], name
    assert (tmp_path / "out" / "small" / "timeseries.csv").read_text() == series
    assert store.get(key) is not None  # stored again, sound


@pytest.mark.parametrize("store_kind", ["ResultStore", "MemoryStore"])
@pytest.mark.parametrize("forge, why", [
    (lambda r, c: (dataclasses.replace(r, steps=-1), c), "steps = -1: must be an integer >= 0"),
    (lambda r, c: (dataclasses.replace(r, steps=17.5), c), "steps = 17.5: must be an integer"),
    (lambda r, c: (dataclasses.replace(r, status="diverged", diverged_at=0.7), c), "diverged_at = 0.7: must be a time"),
    (lambda r, c: (dataclasses.replace(r, status="finished"), c), "status = 'finished'"),
    (lambda r, c: (dataclasses.replace(r, wall_time_s=float("nan")), c), "wall_time_s = nan"),
    (lambda r, c: (dataclasses.replace(r, solver_stats=[1]), c), r"solver_stats = \[1\]: must be an object"),
    (lambda r, c: (dataclasses.replace(r, solver_stats={"rhs_evaluations": float("nan")}), c),
     "solver_stats = {'rhs_evaluations': nan}: must be an object with text keys and JSON values"),
    (lambda r, c: (r, c | {"options": object()}), "content: does not hash to the key"),
    (lambda r, c: (dataclasses.replace(r, model="chain"), c), "model = 'chain'"),
    (lambda r, c: (dataclasses.replace(r, time=r.time[:10], tip_transverse=r.tip_transverse[:10],
                                       tip_axial=r.tip_axial[:10], hub_angle=r.hub_angle[:10],
                                       hub_rate=r.hub_rate[:10]), c), "time: ends at 0.09 s, an ok run reaches"),
    (lambda r, c: (r, c | {"end_time": 30.0}), "content: does not hash to the key"),
], ids=["steps negative", "steps float", "diverged_at", "status", "wall time nan", "solver_stats",
        "solver_stats nan", "content not JSON", "model", "ok short of end_time", "content"])
def test_put_refuses_a_result_that_would_fail_its_check(tmp_path, small, result, store_kind, forge, why):
    """Nothing enters a store unchecked: not a worker's MemoryStore, not the client's store
    it hands its results to."""
    content = result_content(small, "rsm")
    key = content_key(content)
    store = ResultStore(tmp_path / "store") if store_kind == "ResultStore" else MemoryStore()
    bad, bad_content = forge(result, content)
    with pytest.raises(ValueError, match=f"results store: a '.*' result under {key[:12]} is not stored: {why}"):
        store.put(key, bad, bad_content)
    if store_kind == "ResultStore":
        assert store.entries() == [] and not (tmp_path / "store" / "arrays").exists()
    else:
        assert store.known == {} and store.added == []


def _forging_call(path, runner):
    """A call that stores a forged result: rsm's real series, but diverged at 0.7 s (module
    level, so a worker can import it)."""
    scene = load_scene(path)
    content = result_content(scene, "rsm")
    real = models.simulate("rsm", scene.beam, scene.hub.motion(), scene.run.end_time, scene.run.output_step,
                           segments=scene.discretisation.segment_count)
    runner.store.put(content_key(content), dataclasses.replace(real, status="diverged", diverged_at=0.7), content)


@pytest.mark.parametrize("worker_checks", [True, False], ids=["worker's store", "client's store"])
def test_a_worker_cannot_hand_the_client_a_forged_result(tmp_path, monkeypatch, worker_checks):
    """The worker's MemoryStore refuses the forged result; and were it not to (other code on
    the worker), the client's store refuses it when the worker hands it over."""
    if not worker_checks:
        monkeypatch.setattr(MemoryStore, "put", lambda self, key, result, content: (
            self.known.__setitem__(key, result), self.added.append((key, result, content))))
    call = functools.partial(_forging_call, write_scene(tmp_path, run={"end_time": 2.0}))
    with pytest.raises(ValueError, match="diverged_at = 0.7: must be a time from the last sample"):
        Runner.open(tmp_path / "store", execution=Execution(workers=1)).map([call])
    assert ResultStore(tmp_path / "store").entries() == []


# The child runs the real CLI in one process (so its models are the child's); the models after
# rsm stand for a long solve by sleeping, so the test can kill the process while it computes the
# second model, after rsm was stored.
_CHILD = textwrap.dedent(
    """
    import sys, time
    import models
    from validation.cli import main

    real = models.simulate

    def simulate(name, *args, **kwargs):
        if name != "rsm":
            print("computing", name, flush=True)
            time.sleep(600)
        return real(name, *args, **kwargs)

    models.simulate = simulate
    sys.exit(main(sys.argv[1:]))
    """
)


def test_killed_run_keeps_what_was_stored_and_the_next_run_computes_only_the_rest(tmp_path, monkeypatch):
    path = write_scene(tmp_path, "killed", models_list=("rsm", "chain", "ancf"), run={"end_time": 1.0})
    folder, out = tmp_path / "store", tmp_path / "out"
    child = subprocess.Popen(
        [sys.executable, "-c", _CHILD, "run", str(path), "--store", str(folder), "--out", str(out), "--workers", "1"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )
    try:
        assert child.stdout.readline().split() == ["computing", "chain"]  # rsm is done
    finally:
        child.send_signal(signal.SIGKILL)
        child.wait(timeout=30)
    assert child.returncode == -signal.SIGKILL

    store = ResultStore(folder)
    (row,) = store.entries()
    assert row["model"] == "rsm"
    stored = store.get(row["key"])
    scene = load_scene(path)
    fresh = models.simulate("rsm", scene.beam, scene.hub.motion(), 1.0, 0.01, segments=scene.discretisation.segment_count)
    np.testing.assert_array_equal(stored.tip_transverse, fresh.tip_transverse)
    assert not [p for p in (folder / "arrays").iterdir() if p.suffix != ".npz"]  # no temporary files
    assert not out.exists()  # outputs are written once a scene is complete, never in part

    calls = []
    real = models.simulate
    monkeypatch.setattr(models, "simulate", lambda name, *a, **k: calls.append(name) or real(name, *a, **k))
    runs = run_models(scene, store=folder)
    assert calls == ["chain", "ancf"]
    assert [runs[m].cached for m in ("rsm", "chain", "ancf")] == [True, False, False]
    assert runs["rsm"].result.wall_time_s == stored.wall_time_s  # the original run's cost
    assert {r["model"] for r in store.entries()} == {"rsm", "chain", "ancf"}
    assert all(store.get(r["key"]) is not None for r in store.entries())  # consistent


def test_key_is_the_physics_and_code_not_the_label(tmp_path):
    scene = load_scene(write_scene(tmp_path))
    key = content_key(result_content(scene, "rsm"))
    relabelled = dataclasses.replace(scene, name="other", description="another text")
    assert content_key(result_content(relabelled, "rsm")) == key
    run = dataclasses.replace(scene.run, models=("rsm", "chain"))
    assert content_key(result_content(dataclasses.replace(scene, run=run), "rsm")) == key
    # ANCF elements matter to ancf only
    three = dataclasses.replace(scene, discretisation=dataclasses.replace(scene.discretisation, elements=3))
    assert content_key(result_content(three, "rsm")) == key
    assert content_key(result_content(three, "ancf")) != content_key(
        result_content(scene, "ancf")
    )
    changed = [
        dataclasses.replace(scene, beam=dataclasses.replace(scene.beam, tip_mass=0.1)),
        dataclasses.replace(scene, hub=dataclasses.replace(scene.hub, final_rate=2.5)),
        dataclasses.replace(scene, run=dataclasses.replace(scene.run, end_time=3.5)),
    ]
    assert len({key, *(content_key(result_content(s, "rsm")) for s in changed)}) == 4
    assert content_key(result_content(scene, "chain")) != key
    versions = result_content(scene, "rsm")["versions"]
    assert set(versions) == {"suite", "models_source", "exudyn", "numpy", "scipy"}
    assert versions["suite"] == metadata.version("rotating-beam-validation")
    assert versions["exudyn"] == metadata.version("exudyn")


def test_models_source_hash_follows_the_code_not_its_docs(tmp_path, monkeypatch):
    """A docstring or comment edit keeps every stored result; a change to the code does not."""
    copy = tmp_path / "models"
    shutil.copytree(Path(models.__file__).parent, copy, ignore=shutil.ignore_patterns("__pycache__"))
    monkeypatch.setattr(provenance, "MODELS_FOLDER", copy)
    before = code_versions.__wrapped__()["models_source"]  # uncached: hashes the copy
    assert len(before) == 64 and before == code_versions.__wrapped__()["models_source"]
    source = copy / "rsm_linear.py"
    text = source.read_text()
    mended = text.replace('"""The paper\'s linear', '"""The paper\'s (mended) linear', 1) + "\n# a comment\n"
    assert mended != text
    source.write_text(mended)
    assert code_versions.__wrapped__()["models_source"] == before
    source.write_text(text.replace("DEFAULT_RTOL = 1e-7", "DEFAULT_RTOL = 1e-8", 1))
    assert code_versions.__wrapped__()["models_source"] != before


def test_default_folder(monkeypatch, tmp_path):
    monkeypatch.delenv("ROTBEAM_STORE", raising=False)
    assert default_store_folder() == Path(".store")
    monkeypatch.setenv("ROTBEAM_STORE", str(tmp_path / "elsewhere"))
    assert default_store_folder() == tmp_path / "elsewhere"
