"""Results store: a SQLite catalogue plus one compressed array file per result.

Layout of a store folder (default ``.store/`` in the working directory, or the folder in
the environment variable ``ROTBEAM_STORE``; every command takes ``--store DIR``)::

    catalogue.sqlite        one row per result: key, model, status, diverged_at,
                            wall_time_s, steps, build_time_s, message, solver_stats
                            (JSON), the hashed content (JSON), the array file's sha256
    arrays/<key>.npz        time, tip_transverse, tip_axial, and shape when the result has
                            one (np.savez_compressed)

A key is the sha256 of the canonical JSON of everything a result depends on (see
``validation.pipeline.runner.result_content``). Writes are atomic and ordered: the array file
is written to a temporary file, fsynced and renamed into place, and only then is the
catalogue row inserted in a transaction. A process killed at any moment therefore
leaves either no row (the result is simply missing and is recomputed) or a row whose
file is complete. A reader also treats a row whose file is missing, unreadable or does
not match the recorded sha256 as absent, with a one-line ``StoreWarning``, so no corrupt
entry is ever returned; ``clean`` removes array files no row points to (left by a killed
writer) and temporary files of writers that are gone. Only results a run concluded are
stored (the runner stores what ``models.simulate`` returned; an interrupt or an error
raises instead). What the file system or a malformed catalogue refuses is an
``EnvironmentFault`` naming the path.
"""

from __future__ import annotations

import ast
import contextlib
import functools
import hashlib
import io
import json
import os
import sqlite3
import time
import warnings
import zipfile
from dataclasses import dataclass, field
from datetime import datetime, timezone
from importlib import metadata
from pathlib import Path
from typing import Any, Iterator, Protocol

import numpy as np

import models
from models.result import SimulationResult
from validation.support.atomic import atomic_write
from validation.support.faults import EnvironmentFault, environment_fault
from validation.support.jsonio import to_json

#: Environment variable naming the default store folder.
STORE_ENV = "ROTBEAM_STORE"
#: Default store folder, relative to the working directory (git-ignored).
DEFAULT_STORE = ".store"
#: Distribution whose version is part of every key.
DISTRIBUTION = "rotating-beam-validation"

_ARRAYS = ("time", "tip_transverse", "tip_axial")
#: Stored only when present; the key of such a result names ``shape_points`` among its options.
_OPTIONAL_ARRAYS = ("shape",)
_SCHEMA = """
CREATE TABLE IF NOT EXISTS results (
    key TEXT PRIMARY KEY,
    model TEXT NOT NULL,
    status TEXT NOT NULL,
    diverged_at REAL,
    wall_time_s REAL NOT NULL,
    steps INTEGER NOT NULL,
    build_time_s REAL NOT NULL,
    message TEXT NOT NULL,
    solver_stats TEXT NOT NULL,
    content TEXT NOT NULL,
    file TEXT NOT NULL,
    file_sha256 TEXT NOT NULL,
    created_at TEXT NOT NULL
)
"""


#: An array file no row points to is removed by ``clean`` once it is this old (s): a writer
#: inserts its row a moment after the file is in place.
ORPHAN_AGE_S = 300.0


class StoreWarning(UserWarning):
    """A store entry that could not be used (corrupt, incomplete) and will be recomputed."""


def default_store_folder() -> Path:
    """``$ROTBEAM_STORE`` if set and not empty, else ``.store`` in the working directory."""
    return Path(os.environ.get(STORE_ENV) or DEFAULT_STORE)


def _version(distribution: str) -> str:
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


def _code_digest(paths: list[Path]) -> str:
    """sha256 over the syntax trees of ``paths`` without docstrings: comments, docstrings and
    layout do not change it, any change to what the code does does."""
    digest = hashlib.sha256()
    for path in paths:
        tree = _without_docstrings(ast.parse(path.read_text(encoding="utf-8"), filename=str(path)))
        digest.update(path.name.encode() + b"\0" + ast.dump(tree).encode() + b"\0")
    return digest.hexdigest()


@functools.cache
def code_versions() -> dict[str, str]:
    """What the code that computes results is: part of every key.

    ``suite``: version of the distribution; ``models_source``: a digest of the code of
    models/ and of the configuration mapping (``_code_digest``), so a change to what a model
    computes invalidates stored results without a version bump and a docstring edit does
    not; ``exudyn``, ``numpy``, ``scipy``: the installed versions (read from their
    metadata, without importing them).
    """
    root = Path(models.__file__).parent
    paths = sorted(root.rglob("*.py")) + [Path(__file__).with_name("configuration.py")]
    return {
        "suite": _version(DISTRIBUTION),
        "models_source": _code_digest(paths),
        "exudyn": _version("exudyn"),
        "numpy": _version("numpy"),
        "scipy": _version("scipy"),
    }


def content_key(content: dict[str, Any]) -> str:
    """sha256 (hex) of the canonical JSON of ``content``."""
    return hashlib.sha256(to_json(content, canonical=True).encode("utf-8")).hexdigest()


class Store(Protocol):
    """What the runner reads and writes results through: ``ResultStore`` or ``MemoryStore``."""

    def get(self, key: str) -> SimulationResult | None: ...

    def put(self, key: str, result: SimulationResult, content: dict[str, Any]) -> None: ...


@dataclass(frozen=True)
class ResultStore:
    """A results store in ``folder`` (created on first write).

    Parameters
    ----------
    folder : Path
        Store folder; an empty or missing folder is a cold start.
    """

    folder: Path

    def __post_init__(self) -> None:
        object.__setattr__(self, "folder", Path(self.folder))

    @property
    def catalogue(self) -> Path:
        return self.folder / "catalogue.sqlite"

    @contextlib.contextmanager
    def _connect(self) -> Iterator[sqlite3.Connection]:
        try:
            self.folder.mkdir(parents=True, exist_ok=True)
        except OSError as error:
            raise environment_fault(self.folder, error, "results store") from None
        try:
            # Long timeout: another process may be writing a row at the same time.
            connection = sqlite3.connect(self.catalogue, timeout=60.0)
        except sqlite3.Error as error:
            raise EnvironmentFault(f"results store {self.catalogue}: cannot open the catalogue ({error})") from None
        try:
            connection.row_factory = sqlite3.Row
            connection.execute(_SCHEMA)
            yield connection
        except sqlite3.DatabaseError as error:
            text = str(error)
            hint = "; it is not a results catalogue: move it away or use another --store" if (
                "not a database" in text or "malformed" in text) else ""
            raise EnvironmentFault(f"results store {self.catalogue}: {text}{hint}") from None
        finally:
            connection.close()

    def check(self) -> None:
        """Check, before any computation, that the store can be read and written (the folder,
        the catalogue, an array file): an ``EnvironmentFault`` naming the path otherwise."""
        # the folders first: SQLite would name a read-only file system only "unable to open"
        for folder in (self.folder, self.folder / "arrays"):
            probe = folder / f".probe-{os.getpid()}"
            try:
                folder.mkdir(parents=True, exist_ok=True)
                probe.write_bytes(b"")
                probe.unlink()
            except OSError as error:
                raise environment_fault(self.folder, error, "results store") from None
        with self._connect() as connection, connection:
            connection.execute("SELECT COUNT(*) FROM results").fetchone()

    def clean(self) -> list[Path]:
        """Remove array files no catalogue row points to (older than ``ORPHAN_AGE_S``) and
        temporary files whose writing process is gone; return what was removed."""
        arrays = self.folder / "arrays"
        if not arrays.is_dir() or not self.catalogue.exists():
            return []
        with self._connect() as connection:
            referenced = {row["file"] for row in connection.execute("SELECT file FROM results")}
        removed = []
        now = time.time()
        for path in arrays.iterdir():
            relative = f"arrays/{path.name}"
            if path.name.endswith(".tmp"):
                stale = not _process_alive(path.name)
            else:
                stale = relative not in referenced and now - path.stat().st_mtime > ORPHAN_AGE_S
            if stale:
                path.unlink(missing_ok=True)
                removed.append(path)
        return removed

    def get(self, key: str) -> SimulationResult | None:
        """The stored result under ``key``, or None if absent, incomplete or corrupt."""
        if not self.catalogue.exists():
            return None
        with self._connect() as connection:
            row = connection.execute("SELECT * FROM results WHERE key = ?", (key,)).fetchone()
        if row is None:
            return None
        try:
            data = (self.folder / row["file"]).read_bytes()
            if hashlib.sha256(data).hexdigest() != row["file_sha256"]:
                _warn_corrupt(key, "its array file does not match the catalogue")
                return None
            with np.load(io.BytesIO(data), allow_pickle=False) as arrays:
                series = {name: arrays[name] for name in _ARRAYS}
                series |= {name: arrays[name] for name in _OPTIONAL_ARRAYS if name in arrays.files}
            return SimulationResult(
                model=row["model"],
                status=row["status"],
                diverged_at=row["diverged_at"],
                wall_time_s=row["wall_time_s"],
                steps=row["steps"],
                build_time_s=row["build_time_s"],
                message=row["message"],
                solver_stats=json.loads(row["solver_stats"]),
                **series,
            )
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as error:
            _warn_corrupt(key, f"its array file cannot be read ({type(error).__name__})")
            return None

    def put(self, key: str, result: SimulationResult, content: dict[str, Any]) -> None:
        """Store ``result`` under ``key``; ``content`` is what the key hashes (kept for
        inspection). Replaces an existing entry (``--force``)."""
        buffer = io.BytesIO()
        arrays = {name: getattr(result, name) for name in (*_ARRAYS, *_OPTIONAL_ARRAYS)}
        np.savez_compressed(buffer, **{name: np.asarray(a, dtype=float) for name, a in arrays.items() if a is not None})
        data = buffer.getvalue()
        relative = f"arrays/{key}.npz"
        # File first, row second: a row never points at a file that is not complete.
        try:
            atomic_write(self.folder / relative, data)
        except OSError as error:
            raise environment_fault(self.folder, error, "results store") from None
        row = (
            key,
            result.model,
            result.status,
            result.diverged_at,
            float(result.wall_time_s),
            int(result.steps),
            float(result.build_time_s),
            result.message,
            to_json(result.solver_stats, canonical=True),
            to_json(content, canonical=True),
            relative,
            hashlib.sha256(data).hexdigest(),
            datetime.now(timezone.utc).isoformat(timespec="seconds"),
        )
        with self._connect() as connection, connection:  # inner: one transaction
            connection.execute(f"INSERT OR REPLACE INTO results VALUES ({', '.join('?' * len(row))})", row)

    def entries(self) -> list[dict[str, Any]]:
        """All catalogue rows (without the arrays), oldest first."""
        if not self.catalogue.exists():
            return []
        with self._connect() as connection:
            rows = connection.execute("SELECT * FROM results ORDER BY created_at, rowid").fetchall()
        return [dict(row) for row in rows]


@dataclass
class MemoryStore:
    """A store in memory: what a worker computes, handed back to the client, which alone
    writes the ``ResultStore`` (``validation.pipeline.runner.run_through_store``).

    Parameters
    ----------
    known : dict
        ``{key: result}`` the client found in its store before it sent the task.
    """

    known: dict[str, SimulationResult] = field(default_factory=dict)
    added: list[tuple[str, SimulationResult, dict[str, Any]]] = field(default_factory=list)

    def get(self, key: str) -> SimulationResult | None:
        """The result under ``key`` (known or added here), or None."""
        return self.known.get(key)

    def put(self, key: str, result: SimulationResult, content: dict[str, Any]) -> None:
        """Keep ``result``; the client stores ``added`` in this order."""
        self.known[key] = result
        self.added.append((key, result, content))


def _warn_corrupt(key: str, why: str) -> None:
    warnings.warn(f"results store entry {key[:12]} is unusable ({why}); recomputing it", StoreWarning, stacklevel=3)


def _process_alive(temporary_name: str) -> bool:
    """Whether the writer of a temporary file (``.<name>.<pid>.<hex>.tmp``) still runs."""
    try:
        pid = int(temporary_name.split(".")[-3])
    except (IndexError, ValueError):
        return False
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True
