"""``bench``: work-precision benchmark (wall time against error per model, targets, scaling)."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING

from validation.cli.common import add_out_argument, add_store_argument, number, runner

if TYPE_CHECKING:  # the records import the models: a command line's start stays light
    from validation.studies.bench.records import BenchRecord

#: Default output folder, relative to the working directory (git-ignored).
DEFAULT_OUT = Path("results") / "bench"


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--quick", action="store_true",
                        help="small sweep on 3 s windows (CI); measures the targets but does not judge them")
    parser.add_argument("--json", action="store_true", help="print bench.json to stdout and nothing else")
    add_out_argument(parser, DEFAULT_OUT, "writes DIR/bench.json, bench.csv, scaling.csv, calibration.json")
    add_store_argument(parser)


def summary_text(bench: BenchRecord) -> str:
    """The references, targets and scaling slopes of a bench record as short tables."""
    from validation.studies.bench.records import FreeHubTarget, RatioTarget, SpeedupTarget

    lines = ["references (estimated error of eta_B / xi_B where known)"]
    for name, refs in bench.references.items():
        linear, nl = refs.linear, refs.nonlinear
        rk4 = linear.distance_to_rk4 or {}
        check = nl.chain_check_difference
        lines.append(f"  {name:10s} linear    {linear.configuration:28s} distance to the paper's RK4 "
                     f"{number(rk4.get('transverse'))} / {number(rk4.get('axial'))}")
        lines.append(f"  {name:10s} nonlinear {nl.configuration:28s} estimated error "
                     f"{number(nl.estimated_error)}; {nl.chain_check} differs by "
                     f"{number(check['tip_transverse'])} / {number(check['tip_axial'])}")
    judged = "measured on short windows, not judged" if bench.quick else "judged"
    lines += ["", f"targets on fig4-wf2 ({judged})", f"  {'target':28s} {'fastest meeting the error bound':32s} "
              f"{'solve [s]':>9} {'met':>5}"]
    for target in bench.targets:
        met = "-" if bench.quick else ("yes" if target.met else "NO")
        detail = number(target.solve_time_s)
        if isinstance(target, FreeHubTarget):
            case = f"{target.hub} {target.end_time:g} s"
            lines.append(f"  {target.name:28s} {case:32s} {detail:>9} {met:>5}  ({target.prescribed} "
                         f"{number(target.prescribed_solve_time_s)}, {target.ratio:.1f}; step's estimated error "
                         f"{number(target.step_error)})")
            continue
        if isinstance(target, SpeedupTarget):
            detail += f" ({target.ratio:.0f}x RK4)"
        elif isinstance(target, RatioTarget) and target.ratio is not None:
            detail += f" ({target.other} {number(target.other_solve_time_s)}, {target.ratio:.1f})"
        lines.append(f"  {target.name:28s} {target.fastest or 'none':32s} {detail:>9} {met:>5}")
    if bench.quick:
        lines.append("  not judged in quick mode: " + ", ".join(t.name for t in bench.targets)
                     + ", and the full report from an empty store (make bench, README)")
    stiffened = {name: refs.stiffened for name, refs in bench.references.items() if refs.stiffened is not None}
    if stiffened:
        lines += ["", "rsm-stiffened against the nonlinear reference (its model error, eta_B / xi_B)"]
        for name, ref in stiffened.items():
            distance = ref.distance_to_nonlinear
            lines.append(f"  {name:10s} {number(distance['transverse'])} / {number(distance['axial'])}")
    return "\n".join(lines + _speed_lines(bench))


def _speed_lines(bench: BenchRecord) -> list[str]:
    """Verification cost, scaling slopes, the Campbell diagram's time, throughput and the calibration."""
    from validation.studies.bench.records import fit

    lines = ["", "verification on fig4-wf2: solve time of the default run and of its companions",
             f"  {'model':6s} {'configuration':28s} {'run [s]':>8} {'companions [s]':>15} {'ratio':>6}"]
    for model, v in bench.verification.items():
        lines.append(f"  {model:6s} {v.configuration:28s} {v.solve_time_s:8.3f} "
                     f"{v.companion_solve_time_s:15.3f} {v.ratio:6.2f}")
    lines += ["", "scaling: log-log slope of solve time against n",
              f"  {'series':12s} {'all':>6} {'last 4':>7} {'build+solve':>12} {'largest n':>10}"]
    for series, s in bench.scaling.slopes.items():
        lines.append(f"  {series:12s} {s.all:6.2f} {s.last_four:7.2f} {s.build_and_solve:12.2f} "
                     f"{s.largest_count:10d}")
    c = bench.campbell
    lines += ["", f"campbell diagram: {len(c.models)} models x {c.rates} rates x {c.modes} modes in "
              f"{c.wall_time_s:.1f} s from an empty store (target < {c.target_s:g} s"
              + (", not judged in quick mode)" if bench.quick else f": {'met' if c.met else 'NOT MET'})")]
    throughput = bench.throughput
    lines += ["", f"throughput: {throughput.points}-point rsm + chain sweep, median of {throughput.repeats}",
              f"  {'execution':20s} {'wall [s]':>9} {'points/s':>9}"]
    for name, row in throughput.configurations.items():
        lines.append(f"  {name:20s} {row.wall_time_s:9.2f} {row.points_per_s:9.2f}")
    lines.append(f"  scaling efficiency (2 processes against 1) {throughput.scaling_efficiency:.2f}; "
                 f"Dask overhead against 2 local processes {throughput.dask_overhead_per_point_s * 1e3:.0f} ms per point")
    lines.append(f"  sweep scaling 2 processes {throughput.speedup:.2f} x one (target >= {throughput.speedup_target:g}"
                 + (", not judged in quick mode)" if bench.quick else f": {'met' if throughput.met else 'NOT MET'})"))
    large = bench.large_sweep
    lines.append(f"  {large.points}-point rsm sweep, verified, the whole command on {large.workers} processes: "
                 f"{large.wall_time_s:.1f} s (target <= {large.target_s:g} s"
                 + (", not judged in quick mode)" if bench.quick else f": {'met' if large.met else 'NOT MET'})"))
    fixed, per_unknown = fit(bench.calibration.points)
    lines += ["", "calibration of the cost estimate: seconds per step = fixed + per unknown x unknowns",
              f"  {'model':14s} {'fixed [s]':>10} {'per unknown [s]':>16}"]
    lines += [f"  {model:14s} {fixed[model]:10.3g} {per_unknown[model]:16.3g}" for model in fixed]
    return lines


def run(args: argparse.Namespace) -> int:
    """Run the bench, write its files; exit 1 if a target is missed (full form only)."""
    from validation.reporting.bench import BENCH_FILES, write_bench
    from validation.studies.bench import FULL, QUICK, run_bench
    from validation.support.jsonio import to_json
    from validation.support.outputs import OutputFolder

    log = (lambda text: None) if args.json else (lambda text: print(text, file=sys.stderr, flush=True))
    out = OutputFolder(args.out)
    out.claim(BENCH_FILES)
    bench = run_bench(QUICK if args.quick else FULL, runner(args), log)
    write_bench(out, bench)
    if args.json:
        print(to_json(bench.to_json()))
    else:
        print(summary_text(bench))
        print(f"wrote {args.out}/{', '.join(BENCH_FILES)}")
    missed = [t.name for t in bench.targets if not t.met] + ([] if bench.campbell.met else ["campbell"]) + (
        [] if bench.throughput.met else ["sweep scaling"]) + ([] if bench.large_sweep.met else ["large sweep"])
    return 0 if args.quick or not missed else 1
