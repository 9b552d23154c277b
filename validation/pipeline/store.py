"""Results store: a SQLite catalogue plus one array file per result.

Layout of a store folder (default ``.store/`` in the working directory, or the folder in
the environment variable ``ROTBEAM_STORE``; every command takes ``--store DIR``)::

    catalogue.sqlite        one row per result: key, model, status, diverged_at,
                            wall_time_s, steps, build_time_s, message, solver_stats
                            (JSON), the hashed content (JSON), the array file's name and
                            sha256, the time it was written, and a digest of all of these
    arrays/<key>.npz        time, tip_transverse, tip_axial, hub_angle, hub_rate, and shape when the result has
                            one (np.savez: uncompressed, the client writes every
                            result a sweep computes and zlib cost 14 times the write for
                            a quarter of the bytes; files written compressed still read)

A key is the sha256 of the canonical JSON of everything a result depends on (see
``validation.pipeline.runner.result_content``). Writes are atomic and ordered: the array file
is written to a temporary file and renamed into place, and only then is the catalogue row
inserted in a transaction (``put_many``: every row of a batch in one, a commit costing as much
as 50 rows). A process killed at any moment therefore leaves either no row (the result is
simply missing and is recomputed) or a row whose file is complete. The array files are not
fsynced one by one (7 ms each on a loaded disk, more than a linear run): a file a power loss
leaves incomplete fails its sha256 and is recomputed. A reader treats an entry as absent, with a one-line ``StoreWarning``,
when its row does not match its digest (an edited row, or one written before rows had a
digest), its file is missing, unreadable or does not match the recorded sha256, or the
result fails ``check_result`` (a field of the wrong type or range, content that does not
hash to the key, series that contradict the status or the content): what is served is
what was computed. ``put`` refuses, with a ValueError naming the field, a result that would
fail the same check, so nothing a worker sends back enters the store unchecked. ``clean``
removes array files no row points to (left by a killed writer) and temporary files of
writers that are gone. Only results a run concluded are stored (the runner stores what
``models.simulate`` returned; an interrupt or an error raises instead). What the file
system or a malformed catalogue refuses is an ``EnvironmentFault`` naming the path.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import math
import numbers
import os
import sqlite3
import time
import warnings
import zipfile
from dataclasses import dataclass, field, fields as dataclass_fields
from datetime import datetime, timezone
from pathlib import Path
from typing import Any, Iterator, Mapping, Protocol, Sequence, get_args

import numpy as np

from models.result import SimulationResult, Status
from validation.support.atomic import atomic_write
from validation.support.faults import EnvironmentFault, environment_fault
from validation.support.jsonio import to_json
# code_versions is re-exported: the runner and the tests take it from the store whose keys it is part of.
from validation.support.provenance import code_versions  # noqa: F401

#: Environment variable naming the default store folder.
STORE_ENV = "ROTBEAM_STORE"
#: Default store folder, relative to the working directory (git-ignored).
DEFAULT_STORE = ".store"

_ARRAYS = ("time", "tip_transverse", "tip_axial", "hub_angle", "hub_rate")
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
    created_at TEXT NOT NULL,
    digest TEXT
)
"""
#: The columns ``digest`` covers: every other one (a catalogue written before digests has
#: the column added on its next write, and its rows have none, so they are recomputed).
_COLUMNS = ("key", "model", "status", "diverged_at", "wall_time_s", "steps", "build_time_s", "message",
            "solver_stats", "content", "file", "file_sha256", "created_at")


#: An array file no row points to is removed by ``clean`` once it is this old (s): a writer
#: inserts its row a moment after the file is in place.
ORPHAN_AGE_S = 300.0


class StoreWarning(UserWarning):
    """A store entry that could not be used (corrupt, incomplete) and will be recomputed."""


def default_store_folder() -> Path:
    """``$ROTBEAM_STORE`` if set and not empty, else ``.store`` in the working directory."""
    return Path(os.environ.get(STORE_ENV) or DEFAULT_STORE)


def content_key(content: dict[str, Any]) -> str:
    """sha256 (hex) of the canonical JSON of ``content``."""
    return hashlib.sha256(to_json(content, canonical=True).encode("utf-8")).hexdigest()


class Store(Protocol):
    """What the runner reads and writes results through: ``ResultStore`` or ``MemoryStore``."""

    def get(self, key: str) -> SimulationResult | None: ...

    def put(self, key: str, result: SimulationResult, content: dict[str, Any]) -> None: ...

    def put_many(self, items: Sequence[tuple[str, SimulationResult, dict[str, Any]]]) -> None: ...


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
        """The stored result under ``key``, or None if absent, incomplete, corrupt or edited."""
        if not self.catalogue.exists():
            return None
        with self._connect() as connection:
            row = connection.execute("SELECT * FROM results WHERE key = ?", (key,)).fetchone()
        if row is None:
            return None
        row = dict(row)
        if row.get("digest") is None:
            _warn_corrupt(key, "its catalogue row has no digest: written by an older version")
            return None
        try:
            sealed = row["digest"] == _row_digest(row)
        except (TypeError, ValueError):  # a value no writer stores (bytes, infinity)
            sealed = False
        if not sealed:
            _warn_corrupt(key, "its catalogue row does not match its digest")
            return None
        if row["file"] != _file_name(key):  # before reading it: a row names no file but its own
            _warn_corrupt(key, f"it fails its check: file = {_shown(row['file'])}: must be arrays/<key>.npz")
            return None
        try:
            data = (self.folder / row["file"]).read_bytes()
            if hashlib.sha256(data).hexdigest() != row["file_sha256"]:
                _warn_corrupt(key, "its array file does not match the catalogue")
                return None
            with np.load(io.BytesIO(data), allow_pickle=False) as arrays:
                series = {name: arrays[name] for name in _ARRAYS}
                series |= {name: arrays[name] for name in _OPTIONAL_ARRAYS if name in arrays.files}
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile) as error:
            _warn_corrupt(key, f"its array file cannot be read ({type(error).__name__})")
            return None
        fields = {name: row[name] for name in ("model", "status", "diverged_at", "wall_time_s", "steps",
                                               "build_time_s", "message")} | {"shape": None} | series
        try:
            fields["solver_stats"] = _from_json("solver_stats", row["solver_stats"])
            check_result(key, fields, _from_json("content", row["content"]))
        except ValueError as error:
            _warn_corrupt(key, f"it fails its check: {error}")
            return None
        return SimulationResult(**fields)

    def put(self, key: str, result: SimulationResult, content: dict[str, Any]) -> None:
        """Store ``result`` under ``key``; ``content`` is what the key hashes (kept for
        inspection). Replaces an existing entry (``--force``).

        Raises
        ------
        ValueError
            If ``result`` fails ``check_result`` (the message names the field).
        """
        self.put_many([(key, result, content)])

    def put_many(self, items: Sequence[tuple[str, SimulationResult, dict[str, Any]]]) -> None:
        """``put`` every ``(key, result, content)``: their array files first, then their rows in
        one transaction (a commit costs as much as writing 50 rows). Every result is checked
        before anything is written, so a refused one stores none of the others.

        Raises
        ------
        ValueError
            If a result fails ``check_result`` (the message names the field).
        """
        if not items:
            return
        for key, result, content in items:
            _refuse_unchecked(key, result, content)
        rows = [self._write_file(item) for item in items]
        with self._connect() as connection, connection:  # inner: one transaction
            _add_digest_column(connection)
            connection.executemany(f"INSERT OR REPLACE INTO results ({', '.join(rows[0])}) "
                                   f"VALUES ({', '.join('?' * len(rows[0]))})", [tuple(row.values()) for row in rows])

    def _write_file(self, item: tuple[str, SimulationResult, dict[str, Any]]) -> dict[str, Any]:
        """Write the array file of ``item`` (atomically; not fsynced: the commit after it makes the
        file system's journal durable, and a file a power loss cuts fails its sha256 when read);
        its catalogue row, sealed."""
        key, result, content = item
        buffer = io.BytesIO()
        arrays = {name: getattr(result, name) for name in (*_ARRAYS, *_OPTIONAL_ARRAYS)}
        np.savez(buffer, **{name: np.asarray(a, dtype=float) for name, a in arrays.items() if a is not None})
        data = buffer.getvalue()
        relative = _file_name(key)
        # File first, row second: a row never points at a file that is not complete.
        try:
            atomic_write(self.folder / relative, data, sync=False)
        except OSError as error:
            raise environment_fault(self.folder, error, "results store") from None
        row = {
            "key": key,
            "model": result.model,
            "status": result.status,
            "diverged_at": None if result.diverged_at is None else float(result.diverged_at),
            "wall_time_s": float(result.wall_time_s),
            "steps": int(result.steps),
            "build_time_s": float(result.build_time_s),
            "message": result.message,
            "solver_stats": to_json(result.solver_stats, canonical=True),
            "content": to_json(content, canonical=True),
            "file": relative,
            "file_sha256": hashlib.sha256(data).hexdigest(),
            "created_at": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        }
        row["digest"] = _row_digest(row)
        return row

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
    writes the ``ResultStore`` (``validation.pipeline.runner.Runner.map``).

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
        """Keep ``result``; the client stores ``added`` in this order. A ValueError naming the
        field if ``result`` fails ``check_result``, as ``ResultStore.put``."""
        _refuse_unchecked(key, result, content)
        self.known[key] = result
        self.added.append((key, result, content))

    def put_many(self, items: Sequence[tuple[str, SimulationResult, dict[str, Any]]]) -> None:
        """``put`` every ``(key, result, content)``, in order."""
        for item in items:
            self.put(*item)


def check_result(key: str, fields: Mapping[str, Any], content: Any) -> None:
    """Check that ``fields`` (a ``SimulationResult``'s, by name) are what a run under ``key``
    computes: a ValueError naming the first field that is not.

    ``content`` must hash to ``key`` (``content_key``) and name the result's model. Types and
    ranges: ``status`` one of ``models.result.Status``; ``diverged_at`` a finite time if and
    only if ``diverged``, else None; wall and build times finite and >= 0 s; ``steps`` an
    integer >= 0; ``message`` text; ``solver_stats`` an object whose ``newton_failures`` and
    ``step_reductions``, where given, are integers >= 0; the five series 1-D, float, finite,
    of one length, time from 0 s increasing to at most the content's ``end_time``; ``shape``
    (len(time), K, 2), float and finite, present exactly when the options ask for K
    ``shape_points``. Against the content: an ``ok`` run reaches ``end_time``; a ``diverged``
    one crossed its bound after its last sample and before the next output time.
    """
    if not isinstance(content, dict) or _json_key(content) != key:
        raise ValueError(f"content: does not hash to the key {key[:12]}")
    end_time, output_step, options = content.get("end_time"), content.get("output_step"), content.get("options")
    if not (_real(end_time) and end_time > 0 and _real(output_step) and output_step > 0 and isinstance(options, dict)):
        raise ValueError("content: must give end_time > 0 s, output_step > 0 s and the options")
    model, status = fields["model"], fields["status"]
    if not isinstance(model, str) or model != content.get("model"):
        raise ValueError(f"model = {_shown(model)}: must be the content's {_shown(content.get('model'))}")
    if status not in get_args(Status):
        raise ValueError(f"status = {_shown(status)}: must be one of {', '.join(get_args(Status))}")
    for name in ("wall_time_s", "build_time_s"):
        if not (_real(fields[name]) and fields[name] >= 0):
            raise ValueError(f"{name} = {_shown(fields[name])}: must be a finite number >= 0 s")
    if not _count(fields["steps"]):
        raise ValueError(f"steps = {_shown(fields['steps'])}: must be an integer >= 0")
    if not isinstance(fields["message"], str):
        raise ValueError(f"message = {_shown(fields['message'])}: must be text")
    stats = fields["solver_stats"]
    if not isinstance(stats, dict) or not all(isinstance(name, str) for name in stats) or _json_key(stats) is None:
        raise ValueError(f"solver_stats = {_shown(stats)}: must be an object with text keys and JSON values")
    for name in ("newton_failures", "step_reductions"):
        if name in stats and not _count(stats[name]):
            raise ValueError(f"solver_stats.{name} = {_shown(stats[name])}: must be an integer >= 0")

    series = {name: fields[name] for name in _ARRAYS}
    for name, values in series.items():
        if not (isinstance(values, np.ndarray) and values.ndim == 1 and values.dtype.kind == "f"):
            raise ValueError(f"{name}: must be a 1-D float array, not {_described(values)}")
        if values.size != series["time"].size:
            raise ValueError(f"{name}: has {values.size} samples, time has {series['time'].size}")
        if not np.all(np.isfinite(values)):
            raise ValueError(f"{name}: contains NaN or inf")
    time = series["time"]
    tolerance = 1e-9 * end_time  # the output grid's own (models.run_options.output_times)
    if time.size and (time[0] != 0.0 or np.any(np.diff(time) <= 0) or time[-1] > end_time + tolerance):
        raise ValueError(f"time: must increase from 0 s to at most end_time = {end_time!r} s")
    shape, points = fields["shape"], options.get("shape_points")
    if points is None:
        if shape is not None:
            raise ValueError("shape: present although the options ask for no shape_points")
    elif not (isinstance(shape, np.ndarray) and shape.dtype.kind == "f" and shape.shape == (time.size, points, 2)
              and np.all(np.isfinite(shape))):
        raise ValueError(f"shape: must be a finite float array ({time.size}, {points}, 2), not {_described(shape)}")

    diverged_at = fields["diverged_at"]
    if status != "diverged":
        if diverged_at is not None:
            raise ValueError(f"diverged_at = {_shown(diverged_at)}: must be None when status is {status!r}")
    elif not (_real(diverged_at) and time.size
              and time[-1] - tolerance <= diverged_at <= min(time[-1] + output_step, end_time) + tolerance):
        last = f"{float(time[-1])!r} s" if time.size else "none"
        raise ValueError(f"diverged_at = {_shown(diverged_at)}: must be a time from the last sample ({last}) "
                         f"to the next output time (output_step = {output_step!r} s)")
    if status == "ok" and not (time.size and abs(time[-1] - end_time) <= tolerance):
        last = f"{float(time[-1])!r} s" if time.size else "no sample"
        raise ValueError(f"time: ends at {last}, an ok run reaches end_time = {end_time!r} s")


def _real(value: Any) -> bool:
    """Whether ``value`` is a finite real number (not a bool)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool) and math.isfinite(value)


def _count(value: Any) -> bool:
    """Whether ``value`` is an integer >= 0 (not a bool)."""
    return isinstance(value, numbers.Integral) and not isinstance(value, bool) and value >= 0


def _json_key(value: Any) -> str | None:
    """``content_key(value)``, or None if ``value`` is not JSON (an object, NaN)."""
    try:
        return content_key(value)
    except (TypeError, ValueError):
        return None


def _shown(value: Any) -> str:
    """``repr(value)``, cut to 40 characters: a warning stays one short line."""
    text = repr(value)
    return text if len(text) <= 40 else f"{text[:37]}..."


def _described(value: Any) -> str:
    """Type (and for an array dtype and shape) of ``value``, for a message."""
    if isinstance(value, np.ndarray):
        return f"{value.dtype} {value.shape}"
    return type(value).__name__


def _refuse_unchecked(key: str, result: SimulationResult, content: dict[str, Any]) -> None:
    """``check_result`` on ``result``, its ValueError saying which result was refused."""
    try:
        check_result(key, {f.name: getattr(result, f.name) for f in dataclass_fields(result)}, content)
    except ValueError as error:
        raise ValueError(f"results store: a {_shown(result.model)} result under {key[:12]} is not stored: "
                         f"{error}") from None


def _from_json(name: str, text: Any) -> Any:
    """The value of the JSON ``text`` of column ``name``; a ValueError naming it if not JSON."""
    try:
        return json.loads(text)
    except (TypeError, ValueError):
        raise ValueError(f"{name} = {_shown(text)}: must be JSON") from None


def _file_name(key: str) -> str:
    """The array file of ``key``, relative to the store folder."""
    return f"arrays/{key}.npz"


def _row_digest(row: Mapping[str, Any]) -> str:
    """sha256 over the canonical JSON of the ``_COLUMNS`` of a catalogue row."""
    return hashlib.sha256(to_json([row[name] for name in _COLUMNS], canonical=True).encode("utf-8")).hexdigest()


def _add_digest_column(connection: sqlite3.Connection) -> None:
    """Give a catalogue written before rows had a digest its ``digest`` column."""
    if "digest" in {row["name"] for row in connection.execute("PRAGMA table_info(results)")}:
        return
    try:
        connection.execute("ALTER TABLE results ADD COLUMN digest TEXT")
    except sqlite3.OperationalError as error:
        if "duplicate column" not in str(error):  # else another writer added it first
            raise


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
