"""The validation report: ``python -m validation report [--out reports/]``.

It asks the runner for every scene's results (the results store reuses what exists), draws
the figures, and writes ``index.html`` (self-contained, figures inline), ``README.md``
(figures as PNG files beside it) and the data behind every figure as CSV. Every file is
written atomically; the report never runs a solver itself.
"""

from __future__ import annotations

import argparse
import base64
import datetime as _dt
import html
import io
import json
import os
import platform
import subprocess
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import pandas as pd

import exudyn
import matplotlib
import scipy

from validation import figures
from validation.bench import rows_frame
from validation.atomic import atomic_write
from validation.critical import critical_table
from validation.progress import Progress, on_terminal
from validation.run_cli import add_store_argument
from validation.runner import ModelRun, run_scenes
from validation.scene import Scene, bundled_names, load_scene
from validation.summary import scene_summary, timeseries_frame

DEFAULT_OUT = "reports"
_PAIRS = (("rsm", "chain"), ("chain", "ancf"))

EXPLANATION = """\
**Why the linear model diverges and the nonlinear ones do not.** In the frame that turns with
the hub, every mass element feels the centrifugal force m θ̇² r, pointing away from the axis.
When the beam bends sideways by η, that force gets a sideways component m θ̇² η that pushes
it further out: a *negative* stiffness, the term −θ̇² M_m in the paper's eq. (28). The same
centrifugal force also pulls the beam lengthwise and puts it in tension, largest at the hub.
A taut beam resists bending the way a tightened guitar string does, and this extra
*geometric stiffness* grows with θ̇² too, faster than the softening. The linear rigid segment
model linearises the joint kinematics and so loses the tension's effect on bending: its
bending stiffness K − θ̇² M_m only ever decreases, and at θ̇_cr (Table 1, Fig. 5; the first
bending frequency of the beam at rest) it becomes singular. Past that rate the deflection
grows exponentially (scenes `fig4-wf4`, `fig6-wf2.7`, `fig7-wf2`: the red curve leaves the
plot and the run stops as *diverged*). The Exudyn chain and ANCF models keep the exact
geometry, so the tension acts along the deformed beam and stiffens it; they stay bounded and
agree with each other. Below θ̇_cr the linear model is stable but too soft: at w_f = 2 rad/s
it overestimates the peak deflection (compare the curves of `fig4-wf2`), and only for slow
spin-up (w_f ≪ θ̇_cr) do all three agree. The axial tip motion of the nonlinear models is
dominated by the shortening of the bent beam (about −∫ w′²/2 dx), which the linear model,
with only the centrifugal stretch, does not have.
"""


@dataclass(frozen=True)
class SceneResults:
    """What the report needs of one scene: the scene, its runs and its summary."""

    scene: Scene
    runs: dict[str, ModelRun]
    summary: dict


def gather(scenes: list[Scene], store=None, force: bool = False, show_progress: bool = False,
           workers: int | None = None) -> list[SceneResults]:
    """Ask the runner for every scene's results (cached ones are reused), on every core."""
    total = sum(len(s.run.models) for s in scenes)
    progress = Progress(total, enabled=show_progress)
    try:
        all_runs = run_scenes(scenes, store=store, force=force, progress=progress, workers=workers)
        return [SceneResults(scene, runs, scene_summary(scene, runs)) for scene, runs in zip(scenes, all_runs)]
    finally:
        progress.close()


def _png(fig) -> bytes:
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", dpi=110)
    figures.plt.close(fig)
    return buffer.getvalue()


def differences_frame(runs: dict[str, ModelRun]) -> pd.DataFrame:
    """eta_B differences (m) of the model pairs linear-chain and chain-ANCF over their
    common output times (s); a diverged linear model ends its column early (NaN after)."""
    times = max((run.result.time for run in runs.values()), key=len)
    frame = pd.DataFrame({"time": times})
    for a, b in _PAIRS:
        if a in runs and b in runs:
            ra, rb = runs[a].result, runs[b].result
            k = min(ra.time.size, rb.time.size)
            column = np.full(times.size, np.nan)
            column[:k] = ra.tip_transverse[:k] - rb.tip_transverse[:k]
            frame[f"{a} - {b}"] = column
    return frame


def summary_rows(results: list[SceneResults]) -> pd.DataFrame:
    """One row per scene and model: status, peak eta_B (m), largest difference to the
    other models (m), wall time (s)."""
    rows = []
    for item in results:
        diffs = differences_frame(item.runs)
        for name, run in item.runs.items():
            model = item.summary["models"][name]
            pair_max = {
                column: float(np.nanmax(np.abs(diffs[column])))
                for column in diffs.columns.drop("time")
                if name in column.split(" - ")
            }
            rows.append(
                {
                    "scene": item.scene.name,
                    "model": name,
                    "status": model["status"],
                    "diverged_at_s": model["diverged_at"],
                    "max_abs_tip_transverse_m": model.get("max_abs_tip_transverse"),
                    "max_abs_tip_axial_m": model.get("max_abs_tip_axial"),
                    "largest_difference_m": max(pair_max.values()) if pair_max else None,
                    "wall_time_s": model["wall_time_s"],
                    "steps": model["steps"],
                    "configuration": run.configuration.label(),
                    "estimated_error": (
                        max(run.choice["estimated_error"].values()) if run.choice else None
                    ),
                }
            )
    return pd.DataFrame(rows)


def provenance(results: list[SceneResults], report_time_s: float) -> dict:
    """Suite commit, versions, machine, date, and the report's own wall time."""
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"], capture_output=True, text=True, check=True,
            cwd=Path(__file__).resolve().parent,
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"], capture_output=True,
            text=True, check=True, cwd=Path(__file__).resolve().parent,
        ).stdout.strip()
        commit += " (with uncommitted changes)" if dirty else ""
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown (not a git checkout)"
    computed = sum(1 for item in results for run in item.runs.values() if not run.cached)
    return {
        "suite commit": commit,
        "date (UTC)": _dt.datetime.now(_dt.timezone.utc).strftime("%Y-%m-%d %H:%M:%S"),
        "python": platform.python_version(),
        "exudyn": exudyn.__version__,
        "numpy": np.__version__,
        "scipy": scipy.__version__,
        "pandas": pd.__version__,
        "matplotlib": matplotlib.__version__,
        "machine": f"{platform.platform()}, {os.cpu_count()} cores",
        "model runs computed / taken from the store": f"{computed} / "
        f"{sum(len(item.runs) for item in results) - computed}",
        "report wall time [s]": f"{report_time_s:.1f}",
    }


@dataclass(frozen=True)
class _Section:
    title: str
    text: str = ""
    table: pd.DataFrame | None = None
    image: str | None = None  # PNG file name


def _sections(results: list[SceneResults]) -> tuple[list[_Section], dict[str, bytes], dict[str, str]]:
    """Build every figure and table; return sections, PNG files and CSV files."""
    pngs: dict[str, bytes] = {}
    csvs: dict[str, str] = {}
    sections: list[_Section] = []

    table = pd.DataFrame([asdict(row) for row in critical_table()])
    table["suite_minus_paper"] = table["critical_speed"] - table["paper"]
    table["suite_minus_continuum"] = table["critical_speed"] - table["continuum"]
    csvs["table1.csv"] = table.to_csv(index=False)
    sections.append(_Section(
        "1. Table 1: critical hub rate [rad/s]",
        "The linear model's θ̇_cr at n = 20 beside the paper's Table 1 and the closed-form "
        "continuum value (clamped-free Euler-Bernoulli beam with a tip mass, `models/continuum.py`). "
        "Data: `table1.csv`.",
        table.round(4),
    ))

    curve = pd.DataFrame([asdict(row) for row in critical_table(list(np.linspace(0.0, 1.0, 41)))])
    csvs["fig5_critical_rate.csv"] = curve.to_csv(index=False)
    pngs["fig5_critical_rate.png"] = _png(figures.critical_rate_curve(curve, table))
    sections.append(_Section(
        "2. Critical rate against tip mass (paper Fig. 5)",
        "Data: `fig5_critical_rate.csv`.", image="fig5_critical_rate.png",
    ))

    for k, item in enumerate(results, start=3):
        scene, summary = item.scene, item.summary
        name = scene.name
        series = {m: run.result for m, run in item.runs.items()}
        pngs[f"{name}_response.png"] = _png(figures.tip_response(
            f"{name}: {scene.description}", series, scene.hub.motion(),
            summary["critical_speed"], summary["crosses_critical_at"], scene.outputs,
        ))
        csvs[f"{name}_timeseries.csv"] = timeseries_frame(item.runs, scene.outputs).to_csv(index=False)
        diffs = differences_frame(item.runs)
        csvs[f"{name}_differences.csv"] = diffs.to_csv(index=False)
        crossing = summary["crosses_critical_at"]
        crossing_text = (
            f"the hub rate passes θ̇_cr = {summary['critical_speed']:.3f} rad/s at t = {crossing:.2f} s"
            if crossing is not None else
            f"the hub rate stays below θ̇_cr = {summary['critical_speed']:.3f} rad/s"
        )
        sections.append(_Section(
            f"{k}. Scene `{name}`",
            f"{scene.description}; m_T = {scene.beam.tip_mass:g} kg, n = {scene.beam.segments}, "
            f"{scene.elements} ANCF elements; {crossing_text}. "
            f"Data: `{name}_timeseries.csv`, `{name}_differences.csv`.",
            image=f"{name}_response.png",
        ))
        if diffs.shape[1] > 1:  # at least one pair of models ran
            pngs[f"{name}_differences.png"] = _png(figures.model_differences(
                f"{name}: differences of the tip deflection between models", diffs))
            sections.append(_Section("", image=f"{name}_differences.png"))

    rows = summary_rows(results)
    csvs["summary.csv"] = rows.to_csv(index=False)
    sections.append(_Section(
        f"{len(results) + 3}. Summary of all runs",
        "Peak |η_B| and |ξ_B − ξ_B(0)| (m), the largest |η_B| difference to another model (m), "
        "status and solve wall time of the run that computed the result (s), the configuration "
        "run and, for a scene with a tolerance, the estimated error of the configuration the "
        "runner chose (relative to the peak, largest over the scene's outputs). Data: `summary.csv`.",
        rows.round(6),
    ))
    sections.append(_Section(f"{len(results) + 4}. Geometric stiffening, for a student", EXPLANATION))
    return sections, pngs, csvs


def _significant(frame: pd.DataFrame, digits: int = 3) -> pd.DataFrame:
    """Floats as text with ``digits`` significant digits (errors span ten decades)."""
    def text(value):
        return f"{value:.{digits}g}" if isinstance(value, float) and np.isfinite(value) else value

    return frame.map(text)


def _bench_sections(bench: dict | None, number: int) -> tuple[list[_Section], dict[str, bytes]]:
    """Work-precision diagrams, Pareto fronts, targets and scaling from a bench.json."""
    title = f"{number}. Speed against error (`python -m validation bench`)"
    if bench is None:
        return [_Section(title, "No benchmark data: run `python -m validation bench --out <report>/bench`.")], {}
    rows = rows_frame(bench)
    prov = bench["provenance"]
    text = (
        f"Measured {prov['date']} on {prov['machine']} (suite models {prov['versions']['models_source'][:12]}, "
        f"Exudyn {prov['versions']['exudyn']}){'; QUICK form' if bench['quick'] else ''}. "
        f"Each point: median solve time of {bench['repeats']} runs in one process, model build "
        "timed apart. Error: max over time of |y − y_ref| / max |y_ref|. References: the full "
        "linear model at rtol 1e-10 (linear physics) and ANCF refined in step and elements "
        "until the tip response changes by less than 1e-6 of its peak (nonlinear physics); "
        "their estimated errors are in the table below. Data: `bench.csv` and `scaling.csv` "
        "beside the bench.json shown (by default `bench/`)."
    )
    sections = [_Section(title, text)]
    refs = []
    for scene, ref in bench["references"].items():
        nonlinear, linear = ref["nonlinear"], ref["linear"]
        refs.append({"scene": scene, "linear reference": linear["configuration"],
                     "linear: distance to paper RK4 (η_B)": linear.get("distance_to_rk4", {}).get("transverse"),
                     "nonlinear reference": nonlinear["configuration"],
                     "nonlinear: estimated error": nonlinear["estimated_error"],
                     "chain check": nonlinear["chain_check"],
                     "chain check − reference (η_B)": nonlinear["chain_check_difference"]["tip_transverse"]})
    sections.append(_Section("", "References.", _significant(pd.DataFrame(refs))))
    pngs: dict[str, bytes] = {}
    for scene in bench["scenes"]:
        name = f"bench_{scene}_work_precision.png"
        pngs[name] = _png(figures.work_precision(
            f"{scene}: solve time against error of η_B (thick: Pareto front per model)",
            rows[rows["scene"] == scene]))
        sections.append(_Section("", image=name))
        fronts = rows[(rows["scene"] == scene) & rows["pareto"]][
            ["model", "label", "solve_time_s", "build_time_s", "steps", "error_transverse", "error_axial"]]
        sections.append(_Section("", f"Pareto front per model on `{scene}`.", _significant(fronts)))
    targets = _significant(pd.DataFrame([{"name": key} | value for key, value in bench["targets"].items()]))
    sections.append(_Section("", "Targets on `fig4-wf2` (both outputs count).", targets))
    slopes = bench["scaling"]["slopes"]
    pngs["bench_scaling.png"] = _png(figures.scaling(pd.DataFrame(bench["scaling"]["rows"]), slopes))
    sections.append(_Section("", "Scaling: log-log slope of solve time against n (all points run / "
                             "last four / build plus solve, largest n run): " + "; ".join(
                                 f"{m} {v['all']:.2f} / {v['last_four']:.2f} / {v['build_and_solve']:.2f}, "
                                 f"n ≤ {v['largest_count']}" for m, v in slopes.items()) + ".",
                             image="bench_scaling.png"))
    return sections, pngs


def _markdown_table(frame: pd.DataFrame) -> str:
    def cell(value) -> str:
        return "-" if value is None or (isinstance(value, float) and np.isnan(value)) else str(value)

    lines = ["| " + " | ".join(frame.columns) + " |", "|" + "---|" * len(frame.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in frame.itertuples(index=False)]
    return "\n".join(lines)


def _markdown(sections: list[_Section], prov: dict) -> str:
    parts = ["# Validation report: rotating cantilever beam", "",
             "Generated by `python -m validation report`; do not edit by hand.", ""]
    for section in sections:
        if section.title:
            parts += [f"## {section.title}", ""]
        if section.text:
            parts += [section.text, ""]
        if section.table is not None:
            parts += [_markdown_table(section.table), ""]
        if section.image:
            parts += [f"![{section.image}]({section.image})", ""]
    parts += ["## Provenance", "", _markdown_table(pd.DataFrame({"item": list(prov), "value": list(prov.values())})), ""]
    return "\n".join(parts)


def _html(sections: list[_Section], pngs: dict[str, bytes], prov: dict) -> str:
    def text_to_html(text: str) -> str:
        escaped = html.escape(text)
        # the explanations use **bold** and `code` only
        parts = escaped.split("**")
        escaped = "".join(f"<b>{p}</b>" if i % 2 else p for i, p in enumerate(parts))
        parts = escaped.split("`")
        return "".join(f"<code>{p}</code>" if i % 2 else p for i, p in enumerate(parts))

    body = ["<h1>Validation report: rotating cantilever beam</h1>",
            "<p>Generated by <code>python -m validation report</code>.</p>"]
    for section in sections:
        if section.title:
            body.append(f"<h2>{text_to_html(section.title)}</h2>")
        if section.text:
            body += [f"<p>{text_to_html(p)}</p>" for p in section.text.split("\n\n")]
        if section.table is not None:
            body.append(section.table.to_html(index=False, na_rep="-", border=0))
        if section.image:
            data = base64.b64encode(pngs[section.image]).decode("ascii")
            body.append(f'<img alt="{section.image}" src="data:image/png;base64,{data}">')
    body.append("<h2>Provenance</h2>")
    body.append(pd.DataFrame({"item": list(prov), "value": list(prov.values())}).to_html(index=False, border=0))
    style = ("body{font-family:sans-serif;max-width:60em;margin:auto;padding:1em}"
             "table{border-collapse:collapse;font-size:90%}td,th{padding:2px 8px;border-bottom:1px solid #ddd}"
             "img{max-width:100%}")
    return ("<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">"
            f"<title>Validation report: rotating cantilever beam</title><style>{style}</style></head>"
            f"<body>{''.join(body)}</body></html>\n")


def write_report(out: str | os.PathLike = DEFAULT_OUT, *, scenes: list[Scene] | None = None,
                 store=None, force: bool = False, show_progress: bool = False,
                 bench: str | os.PathLike | None = None) -> Path:
    """Make the report in ``out`` from the runner's results; return the folder.

    Parameters
    ----------
    out : folder
        Where index.html, README.md, the PNG figures and the CSV data are written.
    scenes : list of Scene, optional
        Default: every bundled scene.
    store : ResultStore, folder or None
        Results store (None: the default one).
    force : bool
        Recompute every result.
    bench : path, optional
        bench.json of ``python -m validation bench``; default ``out/bench/bench.json`` if
        it exists (the report shows measured benchmarks, it does not time anything).
    """
    start = time.perf_counter()
    scenes = scenes if scenes is not None else [load_scene(name) for name in bundled_names()]
    results = gather(scenes, store=store, force=force, show_progress=show_progress)
    sections, pngs, csvs = _sections(results)
    bench_path = Path(bench) if bench is not None else Path(out) / "bench" / "bench.json"
    if bench is not None and not bench_path.is_file():
        raise ValueError(f"report --bench = {str(bench)!r}: no such file (write it with python -m validation bench)")
    bench_data = json.loads(bench_path.read_text(encoding="utf-8")) if bench_path.is_file() else None
    bench_sections, bench_pngs = _bench_sections(bench_data, len(results) + 5)
    sections += bench_sections
    pngs |= bench_pngs
    prov = provenance(results, time.perf_counter() - start)
    out = Path(out)
    for name, data in pngs.items():
        atomic_write(out / name, data)
    for name, text in csvs.items():
        atomic_write(out / name, text)
    atomic_write(out / "README.md", _markdown(sections, prov))
    atomic_write(out / "index.html", _html(sections, pngs, prov))
    return out


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--out", default=DEFAULT_OUT, help=f"report folder (default {DEFAULT_OUT}/)")
    add_store_argument(parser)
    parser.add_argument("--force", action="store_true", help="recompute every result")
    parser.add_argument("--bench", default=None, metavar="FILE",
                        help="bench.json to show (default: OUT/bench/bench.json if present)")
    parser.add_argument("scene", nargs="*", help="scenes to include (default: all bundled scenes)")


def run(args: argparse.Namespace) -> int:
    scenes = [load_scene(name) for name in args.scene] or None
    out = write_report(args.out, scenes=scenes, store=args.store, force=args.force,
                       show_progress=on_terminal(), bench=args.bench)
    print(f"report written to {out}/index.html and {out}/README.md")
    return 0
