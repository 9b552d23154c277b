"""What produced a result: the code digest, package versions, git revision and machine."""

from __future__ import annotations

import ast
import functools
import hashlib
import os
import platform
import subprocess
from collections.abc import Sequence
from dataclasses import dataclass
import importlib.util
from importlib import metadata
from pathlib import Path


#: Distribution whose version is part of every store key.
DISTRIBUTION = "rotating-beam-validation"
#: The checkout this code lives in (git runs there).
ROOT = Path(__file__).resolve().parents[2]
#: Where a change is a change to the code (generated reports/ files are not).
CODE_PATHS = ("models", "validation", "pyproject.toml")
#: The models package's folder, found without importing it (support imports no model).
MODELS_FOLDER = Path(importlib.util.find_spec("models").origin).parent
#: Packages whose versions ``describe`` reports.
PACKAGES = ("exudyn", "numpy", "scipy", "pandas", "matplotlib")
#: The revision outside a git checkout (or without git).
NOT_A_CHECKOUT = "unknown (not a git checkout)"


def package_version(distribution: str) -> str:
    """The installed version of ``distribution`` (from its metadata, without importing it),
    or ``"not installed"``."""
    try:
        return metadata.version(distribution)
    except metadata.PackageNotFoundError:
        return "not installed"


def _without_docstrings(tree: ast.AST) -> ast.AST:
    """``tree`` with the docstring of every module, class and function removed."""
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant) \
                    and isinstance(body[0].value.value, str):
                node.body = body[1:] or [ast.Pass()]
    return tree


def code_digest(paths: Sequence[Path]) -> str:
    """sha256 (hex) over the syntax trees of ``paths`` without docstrings: comments,
    docstrings and layout do not change it, any change to what the code does does."""
    digest = hashlib.sha256()
    for path in paths:
        tree = _without_docstrings(ast.parse(path.read_text(encoding="utf-8"), filename=str(path)))
        digest.update(path.name.encode() + b"\0" + ast.dump(tree).encode() + b"\0")
    return digest.hexdigest()


@functools.cache
def code_versions() -> dict[str, str]:
    """What the code that computes results is: part of every store key.

    ``suite``: version of the distribution; ``models_source``: the ``code_digest`` of
    models/ and of the configuration mapping, so a change to what a model computes
    invalidates stored results without a version bump and a docstring edit does not;
    ``exudyn``, ``numpy``, ``scipy``: the installed versions (``package_version``).
    """
    # validation/pipeline/configuration.py turns a configuration into a model's arguments,
    # so it decides what is computed as much as models/ does (a path here, not an import).
    paths = sorted(MODELS_FOLDER.rglob("*.py")) + [
        Path(__file__).resolve().parents[1] / "pipeline" / "configuration.py"]
    return {
        "suite": package_version(DISTRIBUTION),
        "models_source": code_digest(paths),
        "exudyn": package_version("exudyn"),
        "numpy": package_version("numpy"),
        "scipy": package_version("scipy"),
    }


@dataclass(frozen=True)
class Revision:
    """The git commit of the checkout and whether some of its paths have uncommitted changes.

    ``commit`` and ``short`` are ``NOT_A_CHECKOUT`` outside a git checkout (``changed`` False).
    """

    commit: str
    short: str
    changed: bool

    def label(self, short: bool = False) -> str:
        """The commit (full or short), with ``" (with uncommitted changes)"`` where there are."""
        return (self.short if short else self.commit) + (" (with uncommitted changes)" if self.changed else "")


def git_revision(paths: Sequence[str] = CODE_PATHS, root: Path = ROOT) -> Revision:
    """The ``Revision`` of the checkout at ``root``, changes counted in ``paths`` (relative
    to ``root``; untracked files are not changes). Read-only: git does not refresh the index."""
    def git(*args: str) -> str:
        return subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, check=True,
                              env=os.environ | {"GIT_OPTIONAL_LOCKS": "0"}).stdout.strip()
    try:
        commit, short = git("rev-parse", "HEAD", "--short", "HEAD").split()
        changed = bool(git("status", "--porcelain", "--untracked-files=no", "--", *paths))
    except (OSError, subprocess.CalledProcessError, ValueError):
        return Revision(NOT_A_CHECKOUT, NOT_A_CHECKOUT, False)
    return Revision(commit, short, changed)


@dataclass(frozen=True)
class Machine:
    """The computer and Python a result was computed on (``platform`` module's words)."""

    node: str
    machine: str
    processor: str
    platform: str
    cpu_count: int | None
    python: str


def machine() -> Machine:
    """This computer and Python."""
    return Machine(node=platform.node(), machine=platform.machine(), processor=platform.processor(),
                   platform=platform.platform(), cpu_count=os.cpu_count(), python=platform.python_version())


@dataclass(frozen=True)
class Provenance:
    """What produced a result: ``code`` (``code_versions``, the store's key part),
    ``packages`` (the versions of ``PACKAGES``), the git ``revision`` and the ``machine``."""

    code: dict[str, str]
    packages: dict[str, str]
    revision: Revision
    machine: Machine


def describe(paths: Sequence[str] = CODE_PATHS) -> Provenance:
    """The ``Provenance`` of this run; uncommitted changes are counted in ``paths``
    (relative to the checkout)."""
    return Provenance(code=code_versions(), packages={name: package_version(name) for name in PACKAGES},
                      revision=git_revision(paths), machine=machine())
