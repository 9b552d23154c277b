"""Results store: round trip, keys, and no partial or corrupt entry after a kill."""

from __future__ import annotations

import dataclasses
import json
import shutil
import signal
import subprocess
import sys
import textwrap
import types
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

import models
from scene_files import write_scene
from validation import load_scene
from validation.support import atomic
from validation.pipeline import store as store_module
from validation.pipeline.runner import result_content, run_models
from validation.pipeline.store import ResultStore, StoreWarning, code_versions, content_key, default_store_folder


@pytest.fixture
def small(tmp_path):
    return load_scene(write_scene(tmp_path))


@pytest.fixture
def result(small):
    return models.simulate("rsm", small.beam, small.hub.motion(), small.run.end_time, small.run.output_step)


def assert_same(a, b):
    for name in ("time", "tip_transverse", "tip_axial"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    for name in ("model", "status", "diverged_at", "wall_time_s", "steps", "build_time_s", "message", "solver_stats"):
        assert getattr(a, name) == getattr(b, name), name


def test_round_trip_keeps_everything_the_summary_needs(tmp_path, small, result):
    store = ResultStore(tmp_path / "store")
    assert store.get("k") is None and store.entries() == []  # an empty folder is a cold start
    content = result_content(small, "rsm")
    store.put("k", result, content)
    assert_same(store.get("k"), result)
    assert result.solver_stats["rhs_evaluations"] > 0  # a real result, real statistics
    (row,) = store.entries()
    assert row["key"] == "k" and row["model"] == "rsm" and row["file"] == "arrays/k.npz"
    assert json.loads(row["content"]) == json.loads(json.dumps(content))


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
def test_a_row_whose_file_is_missing_or_corrupt_is_absent(tmp_path, result, damage):
    store = ResultStore(tmp_path / "store")
    store.put("k", result, {})
    damage(tmp_path / "store" / "arrays" / "k.npz")
    with pytest.warns(StoreWarning, match="results store entry k is unusable"):
        assert store.get("k") is None
    store.put("k", result, {})  # and it can be stored again
    assert_same(store.get("k"), result)


def test_a_file_without_a_row_is_absent(tmp_path, result):
    # What a kill between the file's rename and the row's insert leaves behind.
    store = ResultStore(tmp_path / "store")
    store.put("other", result, {})
    shutil.copy(tmp_path / "store" / "arrays" / "other.npz", tmp_path / "store" / "arrays" / "k.npz")
    assert store.get("k") is None


def test_interrupted_file_write_leaves_no_file_and_no_row(tmp_path, result, monkeypatch):
    store = ResultStore(tmp_path / "store")

    def killed(*args):
        raise KeyboardInterrupt  # stands for the process dying before the rename

    monkeypatch.setattr(atomic.os, "replace", killed)
    with pytest.raises(KeyboardInterrupt):
        store.put("k", result, {})
    assert store.get("k") is None and store.entries() == []
    assert list((tmp_path / "store" / "arrays").iterdir()) == []  # the temporary file is gone too


def test_key_is_the_physics_and_code_not_the_label(tmp_path):
    scene = load_scene(write_scene(tmp_path))
    key = content_key(result_content(scene, "rsm"))
    relabelled = dataclasses.replace(scene, name="other", description="another text")
    assert content_key(result_content(relabelled, "rsm")) == key
    run = dataclasses.replace(scene.run, models=("rsm", "chain"))
    assert content_key(result_content(dataclasses.replace(scene, run=run), "rsm")) == key
    # ANCF elements matter to ancf only
    assert content_key(result_content(dataclasses.replace(scene, elements=3), "rsm")) == key
    assert content_key(result_content(dataclasses.replace(scene, elements=3), "ancf")) != content_key(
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
    monkeypatch.setattr(store_module, "models", types.SimpleNamespace(__file__=str(copy / "__init__.py")))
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


# The child runs the real CLI; the models after rsm stand for a long solve by sleeping, so
# the test can kill the process while it computes the second model, after rsm was stored.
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
        [sys.executable, "-c", _CHILD, "run", str(path), "--store", str(folder), "--out", str(out)],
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
    fresh = models.simulate("rsm", scene.beam, scene.hub.motion(), 1.0, 0.01)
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
