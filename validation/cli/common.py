"""Pieces every subcommand shares: the ``--store`` option and keeping stdout for JSON."""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from collections.abc import Iterator
from pathlib import Path


def add_store_argument(parser: argparse.ArgumentParser) -> None:
    """``--store DIR``, shared by every command that uses the results store."""
    parser.add_argument(
        "--store", type=Path, default=None, metavar="DIR",
        help="results store folder (default: $ROTBEAM_STORE, else .store/ in the working "
        "directory; an empty folder is a cold start)",
    )


@contextlib.contextmanager
def stdout_to_stderr() -> Iterator[None]:
    """Send whatever a solver prints (Python or C++ level) to stderr, keeping stdout for JSON."""
    sys.stdout.flush()
    try:
        saved = os.dup(1)
    except OSError:
        saved = None
    try:
        if saved is not None:
            os.dup2(2, 1)
        with contextlib.redirect_stdout(sys.stderr):
            yield
    finally:
        sys.stderr.flush()
        if saved is not None:
            os.dup2(saved, 1)
            os.close(saved)
