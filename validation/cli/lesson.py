"""``lesson [--out DIR]``: the lesson on geometric stiffening, a page built from the suite's own runs."""

from __future__ import annotations

import argparse

from validation.cli.common import add_out_argument, add_store_argument, runner

#: Default lesson folder, relative to the working directory (the report links it there).
DEFAULT_OUT = "reports/lesson"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_out_argument(parser, DEFAULT_OUT, "lesson folder")
    parser.add_argument("--force", action="store_true", help="recompute every result")
    add_store_argument(parser)


def run(args: argparse.Namespace) -> int:
    from validation.reporting.lesson import write_lesson
    from validation.support.progress import on_terminal

    out = write_lesson(args.out, runner=runner(args), show_progress=on_terminal())
    print(f"lesson written to {out}/index.html and {out}/README.md")
    return 0
