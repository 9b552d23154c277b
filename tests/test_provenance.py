"""Provenance: the store's code digest, git read-only, one record of what ran."""

from __future__ import annotations

import math
import os
import platform
import shutil
import subprocess
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

import models
from validation.pipeline import store
from validation.pipeline.runner import result_content
from validation.pipeline.scene import load_scene
from validation.support import provenance
from validation.support.jsonio import finite_or_none, finite_values, to_json

needs_git = pytest.mark.skipif(shutil.which("git") is None, reason="git is not installed")


def _hashed_files() -> list[Path]:
    """The files a store key hashes: models/**/*.py, then the configuration mapping."""
    root = Path(models.__file__).parent
    return sorted(root.rglob("*.py")) + [Path(store.__file__).with_name("configuration.py")]


def test_the_store_key_carries_the_digest_of_the_model_code():
    """models/ and the configuration mapping, nothing else: a key of real content carries their
    digest, and a digest of other files differs (the check can fail)."""
    paths = _hashed_files()
    assert len(paths) > 10
    digest = provenance.code_digest(paths)
    assert provenance.code_versions.__wrapped__()["models_source"] == digest
    assert result_content(load_scene("fig4-wf2"), "rsm")["versions"]["models_source"] == digest
    assert provenance.code_digest(paths[:-1]) != digest


def test_store_reexports_code_versions():
    assert store.code_versions is provenance.code_versions
    versions = store.code_versions()
    assert versions["suite"] == metadata.version("rotating-beam-validation")
    assert versions["numpy"] == np.__version__
    assert set(versions) == {"suite", "models_source", "exudyn", "numpy", "scipy"}


def test_package_version():
    assert provenance.package_version("numpy") == np.__version__
    assert provenance.package_version("no-such-distribution-rotbeam") == "not installed"


def _git(root: Path, *args: str) -> str:
    return subprocess.run(["git", "-C", str(root), "-c", "user.name=t", "-c", "user.email=t@t", *args],
                          capture_output=True, text=True, check=True).stdout.strip()


@pytest.fixture
def checkout(tmp_path):
    root = tmp_path / "checkout"
    (root / "code").mkdir(parents=True)
    (root / "code" / "a.py").write_text("x = 1\n")
    (root / "notes.txt").write_text("n\n")
    _git(root, "init", "-q")
    _git(root, "add", ".")
    _git(root, "commit", "-q", "-m", "first")
    return root


@needs_git
def test_git_revision_commit_and_changes_in_given_paths(checkout):
    clean = provenance.git_revision(("code",), root=checkout)
    assert clean.commit == _git(checkout, "rev-parse", "HEAD") and len(clean.commit) == 40
    assert clean.short == _git(checkout, "rev-parse", "--short", "HEAD")
    assert not clean.changed and clean.label() == clean.commit and clean.label(short=True) == clean.short
    (checkout / "notes.txt").write_text("edited\n")  # outside the paths asked about
    (checkout / "code" / "new.py").write_text("y = 2\n")  # untracked: not a change
    assert not provenance.git_revision(("code",), root=checkout).changed
    assert provenance.git_revision(("code", "notes.txt"), root=checkout).changed
    (checkout / "code" / "a.py").write_text("x = 2\n")
    changed = provenance.git_revision(("code",), root=checkout)
    assert changed.changed and changed.commit == clean.commit
    assert changed.label() == f"{clean.commit} (with uncommitted changes)"
    assert changed.label(short=True) == f"{clean.short} (with uncommitted changes)"


@needs_git
def test_git_revision_does_not_write_the_index(checkout):
    """A stale index (a tracked file touched, not changed) is left as it is: git only reads."""
    index = checkout / ".git" / "index"
    source = checkout / "code" / "a.py"
    later = source.stat().st_mtime + 10.0
    os.utime(source, (later, later))
    before = index.read_bytes()
    assert not provenance.git_revision(("code",), root=checkout).changed
    assert index.read_bytes() == before
    subprocess.run(["git", "-C", str(checkout), "status", "--porcelain"], capture_output=True, check=True,
                   env={k: v for k, v in os.environ.items() if k != "GIT_OPTIONAL_LOCKS"})
    assert index.read_bytes() != before  # what plain git status would have done


@needs_git
def test_git_revision_outside_a_checkout(tmp_path, monkeypatch):
    monkeypatch.setenv("GIT_CEILING_DIRECTORIES", str(tmp_path))
    (tmp_path / "plain").mkdir()
    revision = provenance.git_revision(root=tmp_path / "plain")
    assert revision == provenance.Revision(provenance.NOT_A_CHECKOUT, provenance.NOT_A_CHECKOUT, False)
    assert revision.label() == "unknown (not a git checkout)"


def test_git_revision_without_git(monkeypatch, tmp_path):
    monkeypatch.setenv("PATH", str(tmp_path))  # no git executable there
    assert provenance.git_revision().label() == "unknown (not a git checkout)"


@needs_git
def test_describe_this_checkout():
    described = provenance.describe()
    assert described.code == provenance.code_versions()
    assert described.packages == {name: metadata.version(name) for name in provenance.PACKAGES}
    assert described.revision.commit == _git(provenance.ROOT, "rev-parse", "HEAD")
    assert described.machine == provenance.Machine(
        node=platform.node(), machine=platform.machine(), processor=platform.processor(),
        platform=platform.platform(), cpu_count=os.cpu_count(), python=platform.python_version())


def test_finite_or_none_writes_what_json_can_hold():
    assert finite_or_none(None) is None
    assert finite_or_none(math.inf) is None and finite_or_none(-math.inf) is None
    assert finite_or_none(math.nan) is None and finite_or_none(np.float64("nan")) is None
    value = finite_or_none(np.float64(2.5e-7))
    assert value == 2.5e-7 and type(value) is float
    assert finite_values({"tip_transverse": 1e-3, "tip_axial": math.inf}) == {"tip_transverse": 1e-3, "tip_axial": None}
    assert to_json(finite_values({"a": np.inf, "b": 0.125}), canonical=True) == '{"a":null,"b":0.125}'
