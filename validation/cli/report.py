"""``report``: the validation report (Table 1, Fig. 5, every bundled scene, studies, bench)."""

from __future__ import annotations

import argparse

from validation.cli.common import add_out_argument, add_store_argument, runner

#: Default report folder, relative to the working directory.
DEFAULT_OUT = "reports"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_out_argument(parser, DEFAULT_OUT, "report folder")
    add_store_argument(parser)
    parser.add_argument("--force", action="store_true", help="recompute every result")
    parser.add_argument("--bench", default=None, metavar="FILE",
                        help="bench.json of `bench` to show (default: none; `make report` passes reports/bench/bench.json)")
    parser.add_argument("scene", nargs="*", help="scenes to include (default: all bundled scenes)")


def run(args: argparse.Namespace) -> int:
    from validation.pipeline.scene import load_scene
    from validation.reporting.report import write_report
    from validation.support.progress import on_terminal

    scenes = [load_scene(name) for name in args.scene] or None
    out = write_report(args.out, scenes=scenes, runner=runner(args), show_progress=on_terminal(), bench=args.bench)
    print(f"report written to {out}/index.html and {out}/README.md")
    return 0
