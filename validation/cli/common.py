"""Pieces every subcommand shares: ``--store``, ``--out``, options the models check, keeping stdout for JSON, table cells."""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any


def model_number(option: str, check: Callable[[float], Any]) -> Callable[[str], float]:
    """An argparse ``type`` for a number the models check (``check(value)`` raises the
    models' ValueError, such as ``BeamParameters``'s): refused in one line naming ``option``
    and the range of the model's check, not the model's field."""
    def parse(text: str) -> float:
        from validation.pipeline.scene import reason

        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{option} = {text!r}: must be a number") from None
        try:
            check(value)
        except ValueError as error:
            raise argparse.ArgumentTypeError(f"{option} = {text!r}: {reason(error)}") from None
        return value

    return parse


def folder_argument(option: str):
    """An argparse ``type`` for a folder option: a path, refused when empty (``--store ""``
    would otherwise mean the working directory)."""
    def parse(text: str) -> Path:
        if not text.strip():
            raise argparse.ArgumentTypeError(f"{option} = {text!r}: must name a folder")
        return Path(text)

    return parse


def add_store_argument(parser: argparse.ArgumentParser) -> None:
    """``--store DIR``, shared by every command that uses the results store."""
    parser.add_argument(
        "--store", type=folder_argument("--store"), default=None, metavar="DIR",
        help="results store folder (default: $ROTBEAM_STORE, else .store/ in the working "
        "directory; an empty folder is a cold start)",
    )


def add_workers_argument(parser: argparse.ArgumentParser) -> None:
    """``--workers N``: local worker processes of a command that runs models."""
    parser.add_argument("--workers", type=int, metavar="N", help="local worker processes (default: one per core; "
                        "1: every run in this process)")


def runner(args: argparse.Namespace, execution=None):
    """The ``Runner`` of a command: its ``--store`` (checked and cleaned), ``--force`` if it has
    one, on ``execution`` (default: ``--workers`` local processes if it has the option, else one
    per core): the one place a command opens the store."""
    from validation.pipeline.execution import Execution
    from validation.pipeline.runner import Runner

    if execution is None:
        execution = Execution(workers=getattr(args, "workers", None))
    return Runner.open(args.store, execution=execution, force=getattr(args, "force", False))


def add_out_argument(parser: argparse.ArgumentParser, default: Path | str, what: str) -> None:
    """``--out DIR``: an output folder this suite owns (validation/support/outputs.py)."""
    parser.add_argument(
        "--out", type=folder_argument("--out"), default=Path(default), metavar="DIR",
        help=f"{what} (default {default}/); files in it that this suite did not write are never overwritten",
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


def number(value: Any, spec: str = ".3g") -> str:
    """``value`` formatted with ``spec``, or "-" for a missing one (None), as every table prints it."""
    return "-" if value is None else format(value, spec)
