"""Environment faults: what the file system or the results store refused, in one line with the path."""

from __future__ import annotations

import errno
import os


class EnvironmentFault(Exception):
    """The environment cannot do what a command needs (a folder that is a file, a read-only
    or full file system, a malformed catalogue); the message names the path and the cause.
    The command line exits with ``validation.cli.EXIT_ENVIRONMENT``."""


_HINTS = {
    errno.ENOSPC: "the disk is full",
    errno.EROFS: "the file system is read-only",
    errno.EACCES: "permission denied",
    errno.EPERM: "permission denied",
    errno.ENOTDIR: "a file stands where a folder is needed",
    errno.EEXIST: "a file stands where a folder is needed",
    errno.ENAMETOOLONG: "a file name is too long",
}


def environment_fault(path: str | os.PathLike, error: OSError, what: str = "") -> EnvironmentFault:
    """An ``EnvironmentFault`` for ``error`` raised at ``path`` (``what`` says what it is)."""
    cause = _HINTS.get(error.errno, error.strerror or str(error))
    where = f"{what} {path}" if what else str(path)
    culprit = f" ({error.filename})" if error.filename and str(error.filename) != str(path) else ""
    return EnvironmentFault(f"{where}: {cause}{culprit}")
