"""Output folders a command owns: a manifest of its files, checked before it computes, merged under a lock.

A command writes only files it owns. The folder's manifest (``MANIFEST``, JSON: file name ->
sha256 of what was written, or ``VOLATILE`` for a file whose content changes from run to run
while the results do not, such as wall times, so the manifest changes only when results do)
lists them; a file that exists in the folder and is not in the
manifest was not written by this suite, and the command refuses, before computing
anything, to overwrite it. A folder is also checked to be writable up front. Every file is
written atomically, the manifest last, so an interrupted command leaves complete files that
are either listed or (new, not yet listed) still its own to overwrite: a listed name is
owned whatever its content, because a checkout may carry an older version of it.

Every name, listed or to be written, is a plain relative path (``_refusal``) that reaches no
symbolic link inside the folder, so nothing outside the folder is ever written or removed; a
manifest that lists any other name is refused when it is read, before anything is computed.
Commands writing into one folder at once merge their manifests under ``LOCK``.
"""

from __future__ import annotations

import contextlib
import fcntl
import hashlib
import json
import os
import tempfile
from collections.abc import Iterable, Iterator
from pathlib import Path

from validation.support.atomic import atomic_write
from validation.support.faults import EnvironmentFault, environment_fault

#: The manifest's file name in an output folder.
MANIFEST = ".rotbeam-manifest.json"
#: The lock file beside it (empty; left in place: removing a lock file races with its next holder).
LOCK = ".rotbeam-manifest.lock"
#: The manifest's entry for a volatile file in place of its digest.
VOLATILE = "volatile"


def _refusal(name: str) -> str | None:
    """Why ``name`` is not a plain relative path of a file in an output folder, or None.

    A plain path is ``/``-separated parts, none empty, ``.`` or ``..``: one spelling per file, so
    a listed name never names a file written now under another spelling (stale removal compares
    names). A ``..`` is refused even where it would stay inside the folder.
    """
    parts = name.split("/")
    if name.startswith("/"):
        return "is an absolute path"
    if ".." in parts:
        return "goes up with '..'"
    if "" in parts or "." in parts or "\0" in name:
        return "is not a plain relative path"
    if name in (MANIFEST, LOCK):
        return "is the folder's own bookkeeping"
    return None


class OutputFolder:
    """An output folder of this suite.

    Parameters
    ----------
    path : Path
        The folder (created when first written).
    option : str
        How the user named it (``--out``), for messages.
    volatile : iterable of str
        Files listed as ``VOLATILE``, without their digest (wall times: they change while
        the results do not).
    """

    def __init__(self, path: str | os.PathLike, option: str = "--out", volatile: Iterable[str] = ()) -> None:
        self.path = Path(path)
        self.option = option
        self.volatile = frozenset(volatile)
        self.owned: dict[str, str] = self._read_manifest()
        self.written: dict[str, str] = {}

    def _read_manifest(self) -> dict[str, str]:
        """The listed files (name -> sha256); an ``EnvironmentFault`` for a manifest that is not
        readable, not this suite's, or lists a name outside the folder or through a link."""
        manifest = self.path / MANIFEST
        if manifest.is_symlink():
            raise EnvironmentFault(f"{manifest}: a symbolic link, not an output manifest of this suite; remove it "
                                   f"or use another {self.option}")
        if not manifest.is_file():
            return {}
        try:
            data = json.loads(manifest.read_text(encoding="utf-8"))
        except (OSError, UnicodeDecodeError, json.JSONDecodeError) as error:
            raise EnvironmentFault(f"{manifest}: not a readable output manifest ({error}); remove it or use "
                                   f"another {self.option}") from None
        files = data.get("files") if isinstance(data, dict) else None
        if not isinstance(files, dict):
            raise EnvironmentFault(f"{manifest}: not an output manifest of this suite; remove it or use "
                                   f"another {self.option}")
        for name in files:
            why = _refusal(name) or self._link_refusal(name)
            if why:
                raise EnvironmentFault(f"{manifest}: entry {name!r} {why}; a manifest lists only plain paths "
                                       f"inside its folder, through no link: remove that entry or use another "
                                       f"{self.option}")
        return {name: str(digest) for name, digest in files.items()}

    def _link_refusal(self, name: str) -> str | None:
        """Why ``name`` (a plain relative path) is out of bounds on disk: the first symbolic link
        on the way from the folder to it; None when there is none."""
        target = self.path
        for part in name.split("/"):
            target = target / part
            if target.is_symlink():
                return f"goes through the symbolic link {target}"
        return None

    def _check_name(self, name: str) -> None:
        """Refuse (ValueError) a file name that is not plain or that reaches a symbolic link."""
        why = _refusal(name)
        if why:
            raise ValueError(f"{self.option} {self.path}: file name {name!r} {why}; this suite writes only "
                             f"files inside the folder")
        why = self._link_refusal(name)
        if why:
            raise ValueError(f"{self.option} {self.path}: {name} {why}, which this suite did not write; choose "
                             f"another {self.option} or move the link away")

    def claim(self, names: Iterable[str]) -> None:
        """Check, before any computation, that every file in ``names`` (relative paths) may be
        written: a plain path inside the folder through no symbolic link, the folder is writable
        and no such file exists unless this suite wrote it."""
        for name in names:
            self._check_name(name)
            if (self.path / name).exists() and name not in self.owned:
                raise ValueError(
                    f"{self.option} {self.path}: {name} exists and was not written by this suite "
                    f"(it is not in {MANIFEST}); choose another {self.option} or move the file away"
                )
        self._check_writable()

    def _check_writable(self) -> None:
        """Probe the folder, or the nearest existing folder above it, with a temporary folder
        that is removed at once: nothing is left behind if the command stops later."""
        existing = self.path
        while not existing.exists() and existing != existing.parent:
            existing = existing.parent
        try:
            if not existing.is_dir():
                raise NotADirectoryError(20, "Not a directory", str(existing))
            tempfile.TemporaryDirectory(dir=existing, prefix=".rotbeam-probe-").cleanup()
        except OSError as error:
            raise environment_fault(self.path, error, f"{self.option} folder") from None

    def write(self, name: str, data: bytes | str) -> Path:
        """Write ``name`` (a relative path) atomically and record it; a file system that refuses
        (full, read-only, no permission) is an ``EnvironmentFault`` naming the file."""
        self._check_name(name)  # again: a link may have appeared since the claim
        payload = data.encode("utf-8") if isinstance(data, str) else data
        path = self._atomic_write(self.path / name, payload)
        self.written[name] = VOLATILE if name in self.volatile else hashlib.sha256(payload).hexdigest()
        return path

    def _atomic_write(self, path: Path, data: bytes | str) -> Path:
        try:
            return atomic_write(path, data)
        except OSError as error:
            raise environment_fault(path, error, f"{self.option} file") from None

    @contextlib.contextmanager
    def _locked(self) -> Iterator[None]:
        """Hold the folder's ``LOCK`` (``flock``, released when the descriptor closes, also when
        the process dies): one command at a time re-reads, merges and replaces the manifest."""
        lock = self.path / LOCK
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            descriptor = os.open(lock, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW, 0o666)
        except OSError as error:
            raise environment_fault(lock, error, f"{self.option} lock") from None
        try:
            try:
                fcntl.flock(descriptor, fcntl.LOCK_EX)
            except OSError as error:
                raise environment_fault(lock, error, f"{self.option} lock") from None
            yield
        finally:
            os.close(descriptor)

    def finish(self, *, remove_stale: bool = False, within: str = "") -> None:
        """Merge into the manifest what was written now, under the folder's lock: the manifest
        is re-read there, so the files other commands listed since this one started are kept.

        ``remove_stale``: delete owned files under ``within`` (a relative folder, default all)
        not written this time (a report's files of a scene it no longer has, a sweep's map of a
        model it no longer runs); only files the manifest listed when this command started and
        still lists with the same digest (another command may have removed or rewritten them).
        """
        manifest = self.path / MANIFEST
        with self._locked():
            files = self._read_manifest()
            if remove_stale:
                stale = {name for name, digest in self.owned.items()
                         if name.startswith(within) and files.get(name) == digest} - set(self.written)
                for name in sorted(stale):
                    try:
                        (self.path / name).unlink(missing_ok=True)
                    except OSError as error:
                        raise environment_fault(self.path / name, error, f"{self.option} file") from None
                    del files[name]
            files |= self.written
            self._atomic_write(manifest, json.dumps({"files": dict(sorted(files.items()))}, indent=1) + "\n")
