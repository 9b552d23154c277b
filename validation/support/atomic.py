"""Atomic file writes: readers see the old file or the complete new one, never a part."""

from __future__ import annotations

import os
import secrets
from pathlib import Path


def atomic_write(path: str | os.PathLike, data: bytes | str, *, sync: bool = True) -> Path:
    """Write ``data`` to ``path`` through a temporary file in the same folder.

    The temporary file is flushed and (``sync``) fsynced before ``os.replace`` renames it over
    ``path`` (atomic on POSIX within one file system), then the folder is fsynced so the
    rename survives a crash. Without ``sync`` neither is fsynced (7 ms each on a loaded disk):
    for a caller that checks what it reads back (the results store's sha256). A process killed before the rename leaves ``path`` untouched
    and at most a stray ``.<name>.*.tmp`` file. Returns ``path`` as a ``Path``.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    payload = data.encode("utf-8") if isinstance(data, str) else data
    # A unique name (not mkstemp) so the file gets the usual permissions from the umask.
    temporary = path.with_name(f".{path.name}.{os.getpid()}.{secrets.token_hex(4)}.tmp")
    try:
        with open(temporary, "xb") as handle:
            handle.write(payload)
            handle.flush()
            if sync:
                os.fsync(handle.fileno())
        os.replace(temporary, path)
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise
    if sync:
        _fsync_folder(path.parent)
    return path


def _fsync_folder(folder: Path) -> None:
    try:
        descriptor = os.open(folder, os.O_RDONLY)
    except OSError:  # folders cannot be opened on some platforms; the rename is still atomic
        return
    try:
        os.fsync(descriptor)
    except OSError:
        pass
    finally:
        os.close(descriptor)
