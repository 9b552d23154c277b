"""``sweep SPEC``: a parameter sweep on all cores or a Dask cluster; sweep.csv, sweep.json and figures."""

from __future__ import annotations

import argparse
import contextlib
from collections import Counter
from pathlib import Path

from validation.cli.common import add_out_argument, add_store_argument, number, stdout_to_stderr

#: Default output folder, relative to the working directory (git-ignored).
DEFAULT_OUT = Path("results") / "sweeps"
#: Rows printed for people; a larger sweep prints counts only.
MAX_ROWS_SHOWN = 60


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("spec", metavar="SPEC",
                        help="a scene TOML with a [sweep] table mapping dotted scene keys (beam., hub., run.) to a "
                        "list of values or to {start, stop, num} (numpy.linspace); the points are their product")
    parser.add_argument("--scheduler", metavar="ADDRESS",
                        help="send every run to this Dask distributed scheduler (tcp://HOST:PORT; docs/cluster.md); "
                        "default: local processes")
    parser.add_argument("--workers", type=int, metavar="N", help="local worker processes (default: one per core)")
    add_out_argument(parser, DEFAULT_OUT, "writes DIR/<name>/sweep.csv, sweep.json and figures")
    add_store_argument(parser)
    parser.add_argument("--json", action="store_true", help="print sweep.json to stdout and nothing else")
    parser.add_argument("--force", action="store_true", help="recompute and replace stored results")


def summary_text(spec, rows: list[dict], where: str, folder: Path, files: list[Path]) -> str:
    """Counts per source and per model and status, and the rows of a small sweep."""
    sources = Counter(row["source"] for row in rows)
    lines = [f"{spec.name}: {len(spec.points)} points, {len(rows)} runs on {where} ("
             + ", ".join(f"{count} {source}" for source, count in sorted(sources.items()))
             + f"); wrote {folder}/" + ", ".join(path.name for path in files)]
    for model, count in Counter((row["model"], row["status"]) for row in rows).items():
        lines.append(f"  {model[0]:13s} {model[1]:9s} {count:5d}")
    if len(rows) <= MAX_ROWS_SHOWN:
        width = max(len(key) for key in spec.keys)
        lines.append("  " + "  ".join(f"{key:>{width}}" for key in spec.keys)
                     + f"  {'model':13s} {'status':9s} {'max|eta_B| [m]':>14} {'theta_cr [rad/s]':>16} {'wall [s]':>8}  source")
        for row in rows:
            lines.append("  " + "  ".join(f"{str(row[key]):>{width}}" for key in spec.keys)
                         + f"  {row['model']:13s} {row['status']:9s} {number(row['max_abs_tip_transverse'], '14.6g')}"
                         f" {number(row['critical_speed'], '16.4f'):>16} {row['wall_time_s']:8.3f}  {row['source']}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from validation.pipeline.execution import Execution
    from validation.pipeline.runner import check_cost, prepared_store
    from validation.pipeline.sweep import load_sweep
    from validation.studies.sweep import run_sweep, sweep_files, sweep_record, sweep_rows, write_sweep
    from validation.support.jsonio import to_json
    from validation.support.outputs import OutputFolder
    from validation.support.progress import Progress, on_terminal

    # The spec, every point's cost, the output folder and the store are checked before anything runs.
    spec = load_sweep(args.spec)
    execution = Execution(workers=args.workers, scheduler=args.scheduler)
    for point in spec.points:
        check_cost(point.scene, point.scene.run.models)
    out = OutputFolder(args.out)
    out.claim(sweep_files(spec))
    store = prepared_store(args.store)
    total = sum(len(point.scene.run.models) for point in spec.points)
    progress = Progress(total, enabled=not args.json and on_terminal())
    try:
        with stdout_to_stderr() if args.json else contextlib.nullcontext():
            runs = run_sweep(spec, store, force=args.force, execution=execution, progress=progress)
    finally:
        progress.close()
    rows = sweep_rows(spec, runs)
    files = write_sweep(out, spec, rows)
    if args.json:
        print(to_json(sweep_record(spec, rows)))
    else:
        where = (f"the Dask cluster at {args.scheduler}" if args.scheduler
                 else f"up to {execution.local_processes(total)} local processes")
        print(summary_text(spec, rows, where, args.out / spec.name, files))
    return 0
