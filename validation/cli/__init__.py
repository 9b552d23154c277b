"""Command line of the suite: ``rotbeam <subcommand>`` or ``python -m validation <subcommand>``."""

from __future__ import annotations

import argparse
import importlib
import sys

#: Subcommand -> (module in validation.cli, one-line help).
SUBCOMMANDS = {
    "bench": ("bench", "work-precision benchmark: wall time against error per model, targets, scaling in n"),
    "campbell": ("campbell", "Campbell diagram: in-plane bending frequencies against hub rate per model and the continuum"),
    "critical": ("critical", "Table 1: critical hub rate of the linear model against tip mass"),
    "convergence": ("convergence", "convergence of peak eta_B in ANCF elements and chain segments (Fig. 4, w_f = 2)"),
    "integrators": ("integrators", "Fig. 4 scenes with the paper's RK4 and the adaptive Radau integrator"),
    "lesson": ("lesson", "the lesson on geometric stiffening: Campbell diagram, spin-up, tension, foreshortening, terms, animation, exercises"),
    "report": ("report", "the validation report: Table 1, Fig. 5, every bundled scene, studies, bench"),
    "run": ("run", "run scenes through the results store; write DIR/<scene>/timeseries.csv and summary.json"),
    "scenes": ("scenes", "list the bundled scenes"),
}


def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    """Parse ``argv`` and run the subcommand; bad input prints one line and returns 2."""
    parser = argparse.ArgumentParser(prog=prog, description="Cross-validation suite for the rotating cantilever beam.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="SUBCOMMAND")
    modules = {}
    for name, (module, help_text) in SUBCOMMANDS.items():
        modules[name] = importlib.import_module(f"validation.cli.{module}")
        modules[name].add_arguments(sub.add_parser(name, help=help_text, description=help_text))
    args = parser.parse_args(argv)
    try:
        return modules[args.command].run(args)
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
