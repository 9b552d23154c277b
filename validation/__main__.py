"""Command line: ``python -m validation <subcommand> --help``."""

from __future__ import annotations

import argparse
import sys

from validation import bench, convergence, critical, integrators, report, run_cli, scenes_cli

SUBCOMMANDS = {
    "bench": (bench, "work-precision benchmark: wall time against error per model, targets, scaling in n"),
    "critical": (critical, "Table 1: critical hub rate of the linear model against tip mass"),
    "convergence": (convergence, "convergence of peak eta_B in ANCF elements and chain segments (Fig. 4, w_f = 2)"),
    "integrators": (integrators, "Fig. 4 scenes with the paper's RK4 and the adaptive Radau integrator"),
    "report": (report, "the validation report: Table 1, Fig. 5, every bundled scene, model differences"),
    "run": (run_cli, "run scenes through the results store; write DIR/<scene>/timeseries.csv and summary.json"),
    "scenes": (scenes_cli, "list the bundled scenes"),
}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m validation",
        description="Cross-validation suite for the rotating cantilever beam.",
    )
    sub = parser.add_subparsers(dest="command", required=True, metavar="SUBCOMMAND")
    for name, (module, help_text) in SUBCOMMANDS.items():
        module.add_arguments(sub.add_parser(name, help=help_text, description=help_text))
    args = parser.parse_args(argv)
    try:
        return SUBCOMMANDS[args.command][0].run(args)
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
