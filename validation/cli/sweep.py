"""``sweep SPEC``: a parameter sweep on all cores or a Dask cluster; sweep.csv, sweep.json and figures."""

from __future__ import annotations

import argparse
import contextlib
import math
from collections import Counter
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

from validation.cli.common import add_out_argument, add_store_argument, add_workers_argument, number, runner, stdout_to_stderr


#: Default output folder, relative to the working directory (git-ignored).
DEFAULT_OUT = Path("results") / "sweeps"
#: Rows printed for people; a larger sweep prints counts only.
MAX_ROWS_SHOWN = 60
#: Default ``--max-cost``: an hour of estimated computation on this machine, summed over the
#: runs (N workers take about 1/N of it).
DEFAULT_MAX_COST = 3600.0
#: A row's ``verified`` as the tables print it (as ``run`` does).
VERIFIED = {True: "yes", False: "NO", None: "-"}
CRITICAL = "theta'_cr [rad/s]"

if TYPE_CHECKING:  # imported when the command runs: the command line starts at once
    from validation.studies.sweep import SweepRecord, SweepRow


def _seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        value = math.nan
    if not 0 < value < math.inf:
        raise argparse.ArgumentTypeError(f"--max-cost = {text!r}: must be a finite number of seconds > 0")
    return value


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("spec", metavar="SPEC",
                        help="a scene TOML with a [sweep] table mapping dotted scene keys (beam., hub., run., discretisation.) to a "
                        "list of values or to {start, stop, num} (numpy.linspace); the points are their product")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="send every run to this Dask distributed scheduler (tcp://HOST:PORT; docs/cluster.md); "
                        "when none has returned for the timeout of the largest run (validation/pipeline/execution.py: "
                        "timeout_for), the runs not returned are lost; default: local processes")
    add_workers_argument(parser)
    parser.add_argument("--max-cost", type=_seconds, default=DEFAULT_MAX_COST, metavar="SECONDS",
                        help="budget of the whole sweep: the estimated seconds on this machine of all its runs the "
                        "store lacks (validation/pipeline/cost.py), summed; a sweep over it is refused before anything "
                        f"runs (default {DEFAULT_MAX_COST:g}: an hour)")
    add_out_argument(parser, DEFAULT_OUT, "writes DIR/<name>/sweep.csv, sweep.json and figures")
    add_store_argument(parser)
    parser.add_argument("--json", action="store_true", help="print sweep.json to stdout and nothing else")
    parser.add_argument("--force", action="store_true", help="recompute and replace stored results")


def summary_text(record: SweepRecord, where: str, folder: Path, files: list[Path]) -> str:
    """The sweep for people: what ran and what was written, the runs per model and status, a line
    counting the runs not verified, failed and diverged, and a table of the rows (one per point
    and model) when there are at most ``MAX_ROWS_SHOWN``."""
    from validation.pipeline.summary import NO_ESTIMATE

    spec, rows = record.spec, record.rows
    sources = Counter(row.source for row in rows)
    lines = [f"{spec.name}: {len(spec.points)} points, {len(rows)} runs on {where} ("
             + ", ".join(f"{count} {source}" for source, count in sorted(sources.items()))
             + f"); wrote {folder}/" + ", ".join(path.name for path in files)]
    lines.append(f"  {'model':<13} {'runs':>5} {'ok':>5} {'diverged':>8} {'failed':>6} {'not verified':>12}")
    for model in dict.fromkeys(row.model for row in rows):
        of = [row for row in rows if row.model == model]
        count = Counter(row.status for row in of)
        lines.append(f"  {model:<13} {len(of):5d} {count['ok']:5d} {count['diverged']:8d} {count['failed']:6d} "
                     f"{sum(row.verified is False for row in of):12d}")
    lines.append(trust_line(rows))
    if len(rows) > MAX_ROWS_SHOWN:
        lines.append(f"  {len(rows)} rows, more than the {MAX_ROWS_SHOWN} printed: each point and model is a row of "
                     "sweep.csv")
        return "\n".join(lines)
    values = {key: [_value(row.values[key]) for row in rows] for key in spec.keys}
    widths = {key: max(len(key), *map(len, column)) for key, column in values.items()}
    point = max(len("point"), len(str(max(row.point for row in rows))))
    lines.append(f"  {'point':>{point}} " + " ".join(f"{key:>{widths[key]}}" for key in spec.keys)
                 + f" {'model':<13} {'status':<9} {'t_div [s]':>9} {'divergence':>10} {'max|eta_B| [m]':>14} "
                 f"{'max|xi_B| [m]':>13} {CRITICAL:>17} {'est. error':>10} {'verified':>8} "
                 f"{'wall [s]':>8}  source")
    for k, row in enumerate(rows):
        estimate = (NO_ESTIMATE if row.verified is False else "-") if row.estimated_error is None else \
            number(row.estimated_error, "10.3g")
        lines.append(
            f"  {row.point:>{point}d} " + " ".join(f"{values[key][k]:>{widths[key]}}" for key in spec.keys)
            + f" {row.model:<13} {row.status:<9} {number(row.diverged_at_s, '9.3f'):>9} {row.divergence or '-':>10} "
            f"{number(row.max_abs_tip_transverse_m, '14.6g'):>14} {number(row.max_abs_tip_axial_m, '13.6g'):>13} "
            f"{number(row.critical_rate_rad_s, '17.4f'):>17} {estimate:>10} "
            f"{VERIFIED[row.verified]:>8} {row.wall_time_s:8.3f}  {row.source}")
    return "\n".join(lines)


def trust_line(rows: Sequence[SweepRow]) -> str:
    """One line: how many of the runs are not verified (at how many points), not checked,
    failed and diverged (how many of those the linear model past its theta'_cr)."""
    bad = [row for row in rows if row.verified is False]
    unchecked = sum(row.verified is None for row in rows)
    diverged = [row for row in rows if row.status == "diverged"]
    physical = sum(row.divergence == "physical" for row in diverged)
    points = len({row.point for row in rows})
    parts = [f"not verified: {len(bad)} of {len(rows)} runs"
             + (f" at {len({row.point for row in bad})} of {points} points, do not trust them" if bad else "")]
    if unchecked:
        parts.append(f"not checked (run.verify = false): {unchecked}")
    parts.append(f"failed: {sum(row.status == 'failed' for row in rows)}")
    parts.append(f"diverged: {len(diverged)}"
                 + (f" ({physical} of them the linear model past its theta'_cr)" if physical else ""))
    return "  " + "; ".join(parts)


def _value(value: Any) -> str:
    """A swept value as the table prints it: a float to six significant digits, a list or a
    table in TOML's inline form (``[{rate = 1, ramp = 1, hold = 0}]``)."""
    if isinstance(value, float):
        return format(value, ".6g")
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_value(item) for item in value) + "]"
    if isinstance(value, dict):
        return "{" + ", ".join(f"{key} = {_value(item)}" for key, item in value.items()) + "}"
    return str(value)


def run(args: argparse.Namespace) -> int:
    from validation.pipeline.execution import Execution, start_workers, timeout_for
    from validation.pipeline.runner import stored_keys
    from validation.pipeline.sweep import load_sweep, run_costs
    from validation.reporting.sweep import sweep_files, write_sweep
    from validation.studies.sweep import run_sweep, sweep_record
    from validation.support.outputs import OutputFolder
    from validation.support.progress import Progress, on_terminal

    # The spec, the options, every run's cost and the total of those the store lacks, the
    # output folder and the store are checked before anything runs.
    spec = load_sweep(args.spec)
    try:
        execution = Execution(workers=args.workers, scheduler=args.scheduler)
    except ValueError as error:  # Execution's fields are the options
        raise ValueError(f"--{error}") from None
    # the workers' start (imports, about a second) overlaps the checks below; refused, they end with this process
    start_workers(execution, sum(len(point.scene.run.models) for point in spec.points))
    # read only (a missing store stays missing until it is prepared below)
    stored = frozenset() if args.force else stored_keys(args.store)
    costs = [seconds for point in run_costs(spec, stored) for seconds in point.values()]
    if sum(costs) > args.max_cost:
        raise ValueError(f"{spec.source}: the sweep's {len(costs)} runs would take about {sum(costs):.3g} s on this "
                         f"machine (estimated, summed over the runs not in the store), more than --max-cost = "
                         f"{args.max_cost:g} s; sweep fewer points or raise --max-cost")
    if args.scheduler is not None:
        execution = replace(execution, timeout=timeout_for(max(costs)))
    out = OutputFolder(args.out)
    out.claim(sweep_files(spec))
    sweep_runner = runner(args, execution)
    total = sum(len(point.scene.run.models) for point in spec.points)
    progress = Progress(total, enabled=not args.json and on_terminal())
    try:
        with stdout_to_stderr() if args.json else contextlib.nullcontext():
            runs = run_sweep(spec, sweep_runner, progress)
    finally:
        progress.close()
    record = sweep_record(spec, runs)
    files = write_sweep(out, record)
    if args.json:
        print(record.to_json())
    else:
        where = (f"the Dask cluster at {args.scheduler}" if args.scheduler
                 else f"up to {execution.local_processes(total)} local processes")
        print(summary_text(record, where, args.out / spec.name, files))
    return 0
