"""Command line of the suite: ``rotbeam <subcommand>`` or ``python -m validation <subcommand>``.

Exit codes: 0 done; 1 a check did not pass (``critical --check``, a missed ``bench`` target,
a ``convergence`` run not ok); 2 bad input (one line naming the option or the scene key);
3 an environment fault (one line naming the path and the cause: a folder that is a file, a
read-only or full file system, a malformed store catalogue); 130 interrupted (SIGINT);
143 terminated (SIGTERM). An interrupted or terminated command stores nothing for the runs
it cut and prints one line, no traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import signal
import sys
import threading
import warnings

EXIT_OK, EXIT_CHECK, EXIT_USAGE, EXIT_ENVIRONMENT = 0, 1, 2, 3
EXIT_INTERRUPTED, EXIT_TERMINATED = 128 + signal.SIGINT, 128 + signal.SIGTERM

#: Subcommand -> (module in validation.cli, one-line help).
SUBCOMMANDS = {
    "bench": ("bench", "work-precision benchmark: wall time against error per model, targets, scaling in n"),
    "campbell": ("campbell", "Campbell diagram: in-plane bending frequencies against hub rate per model and the continuum"),
    "critical": ("critical", "Table 1: critical hub rate of the linear model against tip mass"),
    "convergence": ("convergence", "convergence of peak eta_B in ANCF elements and chain segments (Fig. 4, w_f = 2)"),
    "integrators": ("integrators", "Fig. 4 scenes with the paper's RK4 and the adaptive Radau integrator"),
    "lesson": ("lesson", "the lesson on geometric stiffening: Campbell diagram, spin-up, tension, foreshortening, terms, animation, exercises"),
    "report": ("report", "the validation report: Table 1, Fig. 5, every bundled scene, studies, bench"),
    "run": ("run", "run scenes through the results store; write DIR/<scene>/timeseries.csv, summary.json (and shape.npz)"),
    "scenes": ("scenes", "list the bundled scenes and the lesson's"),
    "sweep": ("sweep", "parameter sweep of a scene (local processes or a Dask cluster): sweep.csv, sweep.json, maps"),
}


class Terminated(BaseException):
    """SIGTERM, raised in the main thread like KeyboardInterrupt for SIGINT."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str):  # one line, as every other bad input
        self.exit(EXIT_USAGE, f"error: {self.prog}: {message} (see --help)\n")


def _terminate(signum, frame):
    raise Terminated()


def _one_line_warning(message, category, filename, lineno, line=None) -> str:
    return f"warning: {message}\n"


def main(argv: list[str] | None = None, prog: str | None = None) -> int:
    """Parse ``argv`` and run the subcommand; see the module docstring for the exit codes."""
    from validation.support.faults import EnvironmentFault

    parser = _Parser(prog=prog, description="Cross-validation suite for the rotating cantilever beam.")
    sub = parser.add_subparsers(dest="command", required=True, metavar="SUBCOMMAND", parser_class=_Parser)
    modules = {}
    for name, (module, help_text) in SUBCOMMANDS.items():
        modules[name] = importlib.import_module(f"validation.cli.{module}")
        modules[name].add_arguments(sub.add_parser(name, help=help_text, description=help_text))
    try:
        args = parser.parse_args(argv)
    except SystemExit as stop:  # --help, or a bad option (one line, above)
        return int(stop.code or 0)
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate) if main_thread else None  # handlers: main thread only
    format_warning, warnings.formatwarning = warnings.formatwarning, _one_line_warning
    try:
        try:
            return modules[args.command].run(args)
        except SystemError as error:
            # An interrupt that lands inside a C function (NumPy's, on Python 3.13) surfaces
            # as a SystemError caused by it: it is still the interrupt.
            if isinstance(error.__cause__, (KeyboardInterrupt, Terminated)):
                raise error.__cause__ from None
            raise
    except ValueError as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_USAGE
    except EnvironmentFault as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_ENVIRONMENT
    except OSError as error:
        if isinstance(error, BrokenPipeError):
            return _broken_pipe()
        where = f"{error.filename}: " if error.filename else ""
        print(f"error: {where}{error.strerror or error}", file=sys.stderr)
        return EXIT_ENVIRONMENT
    except KeyboardInterrupt:
        print("interrupted: the runs in flight were not stored", file=sys.stderr)
        return EXIT_INTERRUPTED
    except Terminated:
        print("terminated: the runs in flight were not stored", file=sys.stderr)
        return EXIT_TERMINATED
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)
        warnings.formatwarning = format_warning


def _broken_pipe() -> int:
    """The reader of stdout went away (``critical --json | head -1``): end quietly, as the
    Python documentation advises (stdout to devnull so the exit does not raise again)."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    os.dup2(devnull, sys.stdout.fileno())
    return EXIT_CHECK
