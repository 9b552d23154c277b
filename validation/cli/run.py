"""``run SCENE [SCENE ...]``: run scenes through the results store and write their outputs."""

from __future__ import annotations

import argparse
import contextlib
from pathlib import Path

from models import MODEL_MODULES
from validation.cli.common import (
    add_out_argument, add_store_argument, add_workers_argument, number, runner, stdout_to_stderr,
)


#: Default output folder of ``run``, relative to the working directory (git-ignored).
DEFAULT_OUT = Path("results")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "scenes", nargs="+", metavar="SCENE",
        help="bundled scene name (see `python -m validation scenes`) or path to a scene TOML file",
    )
    parser.add_argument(
        "--models", metavar="LIST",
        help="comma-separated models to run instead of each scene's [run] models (" + ",".join(MODEL_MODULES) + ")",
    )
    add_out_argument(parser, DEFAULT_OUT, "output folder; writes DIR/<scene>/timeseries.csv, summary.json and, with "
                     "the shape output, shape.npz")
    parser.add_argument("--json", action="store_true", help="print the summary as JSON (a list for several scenes) and nothing else")
    parser.add_argument("--force", action="store_true", help="recompute and replace stored results")
    add_workers_argument(parser)
    add_store_argument(parser)


def _format(summary: dict, folder: Path, files: tuple[str, ...]) -> str:
    """A few lines for people: theta'_cr, the crossing, one row per model and, for each run
    that is not verified, what dominates its estimate and what would meet the bound."""
    from validation.pipeline.summary import NO_ESTIMATE

    crossing, critical = summary["crosses_critical_at"], summary["critical_rate"]
    refined = {name: m.get("refined_to") or "-" for name, m in summary["models"].items()}
    wide = max(7, *map(len, refined.values()))
    lines = [
        f"{summary['scene']['name']}: "
        + ("the linear model's terms have no theta'_cr" if critical is None else
           f"theta'_cr = {critical:.5g} rad/s, hub rate exceeds it "
           + (f"at t = {crossing:.4g} s" if crossing is not None else "never"))
        + f"; wrote {folder}/{', '.join(Path(f).name for f in files)}",
        f"  {'model':<14} {'status':<9} {'est. error':>10} {'verified':>8} {'refined':<{wide}} {'t_div [s]':>9} "
        f"{'divergence':>10} {'max|eta_B| [m]':>14} {'max|xi_B| [m]':>13} {'wall [s]':>9} {'steps':>7} "
        f"{'Newton fail/red.':>16}  source",
    ]
    bad = []
    for name, m in summary["models"].items():
        errors = m["estimated_error"]
        worst = "-" if not errors else (NO_ESTIMATE if None in errors.values() else number(max(errors.values()), "10.2g"))
        verified = {True: "yes", False: "NO", None: "-"}[m["verified"]]
        if m["verified"] is False:
            bad.append(f"{name}: {m.get('advice') or (m['verification'] or {}).get('reason', '')}")
        newton = ("-" if m["newton_failures"] is None
                  else f"{m['newton_failures']} / {m['step_reductions']}")
        lines.append(
            f"  {name:<14} {m['status']:<9} {worst:>10} {verified:>8} {refined[name]:<{wide}} "
            f"{number(m['diverged_at'], '9.4g'):>9} {m['divergence'] or '-':>10} "
            f"{number(m.get('max_abs_tip_transverse'), '14.6g'):>14} {number(m.get('max_abs_tip_axial'), '13.6g'):>13} "
            f"{m['wall_time_s']:9.3g} {m['steps']:7d} {newton:>16}  "
            + ("store" if m["cached"] else "computed")
        )
    lines += [f"  NOT VERIFIED: {line}; do not trust these results" for line in bad]
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from validation.pipeline.plan import plans
    from validation.pipeline.scene import check_unique_names, load_scene, parse_models
    from validation.pipeline.summary import scene_files, write_scene_outputs
    from validation.support.jsonio import to_json
    from validation.support.outputs import OutputFolder
    from validation.support.progress import Progress, on_terminal

    models = None if args.models is None else parse_models([m.strip() for m in args.models.split(",")], "--models")
    # Every scene, its cost, the output folder and the store are checked before anything runs.
    scenes = [load_scene(name) for name in args.scenes]
    check_unique_names(scenes)
    planned = [plans(scene, models) for scene in scenes]
    out = OutputFolder(args.out)
    out.claim([name for scene in scenes for name in scene_files(scene)])
    scene_runner = runner(args)
    progress = Progress(sum(map(len, planned)), enabled=not args.json and on_terminal())
    summaries: dict[int, dict] = {}
    shown = [0]  # scenes printed: in the order given, each once it and those before it are done

    def write(index: int, runs: dict) -> None:  # as each scene's last run comes
        summaries[index] = write_scene_outputs(out, scenes[index], runs)
        out.finish()
        while not args.json and shown[0] in summaries:
            scene = scenes[shown[0]]
            progress.write(_format(summaries[shown[0]], args.out / scene.name, scene_files(scene)))
            shown[0] += 1

    try:
        with stdout_to_stderr() if args.json else contextlib.nullcontext():
            scene_runner.planned(planned, progress, write)
    finally:
        progress.close()
    if args.json:
        print(to_json(summaries[0] if len(summaries) == 1 else [summaries[k] for k in range(len(scenes))]))
    return 0
