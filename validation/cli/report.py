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
    parser.add_argument("--check", action="store_true",
                        help="write nothing: compare the regenerated report with the one in --out within tolerances "
                        "from each run's estimated error, name each file that moved and exit 1 if one did")
    parser.add_argument("scene", nargs="*", help="scenes to include (default: all bundled scenes)")


def run(args: argparse.Namespace) -> int:
    from validation.pipeline.scene import load_scene
    from validation.reporting.report import make_report
    from validation.support.progress import on_terminal

    scenes = [load_scene(name) for name in args.scene] or None
    report = make_report(args.out, scenes=scenes, runner=runner(args), show_progress=on_terminal(), bench=args.bench,
                         check=args.check)
    out, moves = report.path, report.moves
    for move in moves:
        print(f"  moved: {move}")
    if args.check:
        print(f"{out}: {len(moves)} file(s) moved beyond tolerance" if moves else f"{out}: nothing moved beyond tolerance")
        return 1 if moves else 0
    print(f"report written to {out}/index.html and {out}/README.md"
          + (f" ({len(moves)} file(s) moved beyond tolerance, rewritten)" if moves else " (nothing moved beyond tolerance)"))
    return 0
