"""Output folders a command owns: a manifest of the files it wrote, checked before it computes.

A command writes only files it owns. The folder's manifest (``MANIFEST``, JSON: file name ->
sha256 of what was written) lists them; a file that exists in the folder and is not in the
manifest was not written by this suite, and the command refuses, before computing
anything, to overwrite it. A folder is also checked to be writable up front. Every file is
written atomically, the manifest last, so an interrupted command leaves complete files that
are either listed or (new, not yet listed) still its own to overwrite: a listed name is
owned whatever its content, because a checkout may carry an older version of it.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Iterable
from pathlib import Path

from validation.support.atomic import atomic_write
from validation.support.faults import EnvironmentFault, environment_fault

#: The manifest's file name in an output folder.
MANIFEST = ".rotbeam-manifest.json"


class OutputFolder:
    """An output folder of this suite.

    Parameters
    ----------
    path : Path
        The folder (created when first written).
    option : str
        How the user named it (``--out``), for messages.
    """

    def __init__(self, path: str | os.PathLike, option: str = "--out") -> None:
        self.path = Path(path)
        self.option = option
        self.owned: dict[str, str] = self._read_manifest()
        self.written: dict[str, str] = {}

    def _read_manifest(self) -> dict[str, str]:
        manifest = self.path / MANIFEST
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
        return {str(k): str(v) for k, v in files.items()}

    def claim(self, names: Iterable[str]) -> None:
        """Check, before any computation, that every file in ``names`` (relative paths) may be
        written: the folder is writable and no such file exists unless this suite wrote it."""
        for name in names:
            target = self.path / name
            if (target.exists() or target.is_symlink()) and name not in self.owned:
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
        """Write ``name`` (a relative path) atomically and record it."""
        payload = data.encode("utf-8") if isinstance(data, str) else data
        path = atomic_write(self.path / name, payload)
        self.written[name] = hashlib.sha256(payload).hexdigest()
        return path

    def finish(self, *, remove_stale: bool = False, within: str = "") -> None:
        """Write the manifest (what was owned and what was written now). ``remove_stale``:
        delete owned files under ``within`` (a relative folder, default all) not written this
        time (a report's files of a scene it no longer has, a sweep's map of a model it no
        longer runs)."""
        files = dict(self.owned)
        if remove_stale:
            for name in {n for n in self.owned if n.startswith(within)} - set(self.written):
                (self.path / name).unlink(missing_ok=True)
                del files[name]
        files |= self.written
        text = json.dumps({"files": dict(sorted(files.items()))}, indent=1) + "\n"
        atomic_write(self.path / MANIFEST, text)
