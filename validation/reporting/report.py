"""The validation report: ``python -m validation report``.

It asks the runner for every scene's results and the studies' runs (the results store
reuses what exists), draws the figures, and writes ``index.html`` (self-contained, figures
inline), ``README.md`` (figures as PNG files beside it) and the data behind every figure as
CSV, all byte-identical whenever the results are; the wall times, which are not, go to
``timings.csv`` (``validation.reporting.timings``). A file already in the folder whose numbers the
regenerated one matches within tolerance is kept as it is (``validation.reporting.baseline``: the
last digits of the linear models follow the processor's BLAS kernel); ``check`` compares only and
names what moved. Every file is written atomically; the
report never runs a solver itself, and the benchmark section shows a bench.json measured by
``python -m validation bench``.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from validation.pipeline.runner import ModelRun, Runner
from validation.pipeline.scene import Scene, bundled_names, check_unique_names, load_scene
from validation.pipeline.summary import NO_ESTIMATE, SceneResults, timeseries_frame
from validation.reporting import figures
from validation.reporting.baseline import Move, Tolerances, settle
from validation.reporting.parting import PARTING_FILE, parting_section
from validation.reporting.bench import (
    SCALING_FIGURE, bench_figures, figure_files, read_bench, rows_frame, verdict, work_precision_figure,
)
from validation.reporting.render import Section, file_link, html_page, markdown, significant
from validation.reporting.timings import TIMINGS_FILE, timings_frame
from validation.reporting.runs_table import differences_frame, printed, summary_rows
from validation.reporting.trust import reading_sections, trust_sections
from validation.studies.bench.records import BenchRecord, Throughput
from validation.studies.convergence import SCENE as CONVERGENCE_SCENE, convergence_tables
from validation.studies.parting import SCENE as PARTING_SCENE, partings
from validation.studies.table1 import critical_table
from validation.support.outputs import OutputFolder
from validation.support import provenance as _provenance
from validation.support.progress import Progress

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
agree with each other. The first-order model `rsm-stiffened` adds the tension's geometric
stiffness to the linear model (its second-order joint kinematics, docs/stiffened-model.md) and
follows them. Below θ̇_cr the linear model is stable but too soft: at w_f = 2 rad/s
it overestimates the peak deflection (compare the curves of `fig4-wf2`), and only for slow
spin-up (w_f ≪ θ̇_cr) does it agree with the others. The axial tip motion of the nonlinear models is
dominated by the shortening of the bent beam (about −∫ w′²/2 dx), which the linear model,
with only the centrifugal stretch, does not have.
"""


#: The lesson's folder relative to the report's (``python -m validation lesson`` writes it there).
LESSON_LINK = "lesson/index.html"
LESSON = (
    f"A lesson teaches the same physics with the suite's own runs ([{LESSON_LINK}]({LESSON_LINK}); "
    "`python -m validation lesson`, part of `make report`): the Campbell diagram of the four models with "
    "Southwell coefficients, a spin-up past θ̇_cr where the zero-order model diverges and the first-order "
    "model `rsm-stiffened` stays with the nonlinear pair, the centrifugal axial force P(x), foreshortening, "
    "what each term of eq. (28) does, an animation of the centre line, and exercises as scene files."
)


def gather_with_progress(runner: Runner, scenes: list[Scene], show_progress: bool = False) -> list[SceneResults]:
    """``runner.gather(scenes)`` with a progress line on the terminal when ``show_progress``."""
    progress = Progress(sum(len(s.run.models) for s in scenes), enabled=show_progress)
    try:
        return runner.gather(scenes, progress)
    finally:
        progress.close()


def not_verified(runs: dict[str, ModelRun]) -> str:
    """A sentence naming the runs that are not verified, what dominates their estimate and
    what would meet the bound (``ModelRun.advice``, else ``Verification.reason``), or ''."""
    bad = [f"{name} ({run.advice or (run.verification or {}).get('reason', '').removeprefix('not verified: ')})"
           for name, run in runs.items() if run.verified is False]
    return f" **Not verified:** {'; '.join(bad)}." if bad else ""


def provenance() -> dict:
    """What produced the page's results: the suite's version, the models' code digest (the
    revision of what computes: it changes only where results can), Python and package versions.

    Nothing here changes from build to build while the results do not: the date, the machine,
    the wall times and what came from the store are ``timings.timings_frame``'s (``TIMINGS_FILE``).
    """
    code = _provenance.code_versions()
    return {
        "suite version": code["suite"],
        "models' code digest": code["models_source"][:16],
        "python": _provenance.machine().python,
        **{name: _provenance.package_version(name) for name in _provenance.PACKAGES},
        "wall times, machine, runs computed or from the store": f"{TIMINGS_FILE}, beside this page",
    }


#: Column headers of the report's tables, in words with units (the CSV files keep the names).
_HEADERS = {
    "tip_mass": "tip mass m_T [kg]", "n": "segments n", "critical_rate": "θ̇_cr, suite [rad/s]",
    "paper": "θ̇_cr, paper [rad/s]", "continuum": "θ̇_cr, continuum [rad/s]",
    "suite_minus_paper": "suite − paper [rad/s]", "suite_minus_continuum": "suite − continuum [rad/s]",
    "scene": "scene", "model": "model", "status": "status", "diverged_at_s": "diverged at [s]",
    "diverged_at_error_s": "its estimated error [s]",
    "max_abs_tip_transverse_m": "max |η_B| [m]", "max_abs_tip_axial_m": "max |ξ_B − ξ_B(0)| [m]",
    "largest_difference_m": "largest |Δη_B| to another model [m]", "wall_time_s": "solve wall time [s]",
    "steps": "steps", "configuration": "configuration", "refined_to": "refined (plan->run)", "estimated_error": "estimated error (of the peak)",
    "verified": "verified", "divergence": "divergence", "newton_failures": "Newton failures",
    "step_reductions": "step reductions",
    "elements": "ANCF elements", "segments": "chain segments n", "eta_peak_m": "max |η_B| [m]",
    "rel_diff_to_finest": "relative difference to the finest", "label": "configuration",
    "solve_time_s": "solve time [s] (median)", "build_time_s": "build time [s] (median)",
    "error_transverse": "error of η_B (of the peak)", "error_axial": "error of ξ_B (of the peak)",
    "error_bound": "error bound (of the peak)", "fastest": "fastest within the bound",
    "rk4_solve_time_s": "RK4 solve time [s]", "rk4_error": "RK4 error (of the peak)", "ratio": "speed-up over RK4",
    "target": "speed-up target", "met": "met", "target_s": "solve time target [s]",
}


def _words(frame: pd.DataFrame) -> pd.DataFrame:
    return frame.rename(columns=lambda c: _HEADERS.get(c, c))


def _sections(results: list[SceneResults], convergence: dict[str, pd.DataFrame], scene_name: str
              ) -> tuple[list[Section], dict[str, bytes], dict[str, str]]:
    """Build every figure and table; return sections, PNG files and CSV files."""
    pngs: dict[str, bytes] = {}
    csvs: dict[str, str] = {}
    sections: list[Section] = []
    for made in ((reading_sections(), {}, {}), (trust_sections(results), {}, {}), _summary_section(results), _critical_sections(),
                 *(_scene_sections(item) for item in results), _convergence_sections(convergence, scene_name)):
        sections += made[0]
        pngs |= made[1]
        csvs |= made[2]
    sections.append(Section("Geometric stiffening, for a student", EXPLANATION))
    sections.append(Section("The lesson", LESSON))
    return sections, pngs, csvs


def _critical_sections() -> tuple[list[Section], dict[str, bytes], dict[str, str]]:
    """Table 1 and the critical rate against tip mass (Fig. 5)."""
    table = pd.DataFrame([asdict(row) for row in critical_table()])
    table["suite_minus_paper"] = table["critical_rate"] - table["paper"]
    table["suite_minus_continuum"] = table["critical_rate"] - table["continuum"]
    curve = pd.DataFrame([asdict(row) for row in critical_table(list(np.linspace(0.0, 1.0, 41)))])
    sections = [
        Section(
            "Table 1: critical hub rate",
            "The linear model's θ̇_cr at n = 20 beside the paper's Table 1 and the closed-form "
            "continuum value (clamped-free Euler-Bernoulli beam with a tip mass, `models/continuum.py`). "
            f"Data: {file_link('table1.csv')}.",
            _words(table.round(4)),
        ),
        Section("Critical rate against tip mass (paper Fig. 5)", f"Data: {file_link('fig5_critical_rate.csv')}.",
                image="fig5_critical_rate.png"),
    ]
    pngs = {"fig5_critical_rate.png": figures.png(figures.critical_rate_curve(curve, table))}
    # as sweep.csv: the former name critical_speed keeps its place for the scripts that read it,
    # critical_rate (the same values) comes last
    return sections, pngs, {
        name: frame.rename(columns={"critical_rate": "critical_speed"}).assign(critical_rate=frame["critical_rate"])
        .to_csv(index=False) for name, frame in (("table1.csv", table), ("fig5_critical_rate.csv", curve))}


def _scene_sections(item: SceneResults) -> tuple[list[Section], dict[str, bytes], dict[str, str]]:
    """One scene: its response figure, series, differences and their figure."""
    scene, summary = item.scene, item.summary
    name = scene.name
    series = {m: run.result for m, run in item.runs.items()}
    files = _scene_files(name)
    pngs = {files["response"]: figures.png(figures.tip_response(
        f"{name}: {scene.description}", series, scene.hub.motion(),
        summary["critical_rate"], summary["crosses_critical_at"], scene.tip_outputs,
    ))}
    diffs = differences_frame(item.runs)
    csvs = {files["timeseries"]: timeseries_frame(item.runs, scene.series_outputs).to_csv(index=False),
            files["differences"]: diffs.to_csv(index=False)}
    crossing = summary["crosses_critical_at"]
    crossing_text = (
        f"the hub rate passes θ̇_cr = {summary['critical_rate']:.4g} rad/s at t = {crossing:.2f} s"
        if crossing is not None else
        f"the hub rate stays below θ̇_cr = {summary['critical_rate']:.4g} rad/s"
    )
    sections = [Section(
        f"Scene `{name}`",
        f"{scene.description}; m_T = {scene.beam.tip_mass:g} kg, n = {scene.discretisation.segment_count}, "
        f"{scene.discretisation.elements} ANCF elements, {scene.discretisation.beam2d_elements} beam2d elements; "
        f"{crossing_text}.{not_verified(item.runs)} "
        f"Data: {file_link(files['timeseries'])}, {file_link(files['differences'])}.",
        image=files["response"],
    )]
    if diffs.shape[1] > 1:  # at least one pair of models ran
        pngs[files["differences_figure"]] = figures.png(figures.model_differences(
            f"{name}: differences of the tip deflection between models", diffs))
        sections.append(Section("", image=files["differences_figure"]))
    return sections, pngs, csvs


#: The summary table's columns as shown: what says how far to trust a run beside the scene and
#: the model, so a page of common width shows them without scrolling; summary.csv keeps its order.
SUMMARY_COLUMNS = ("scene", "model", "status", "verified", "estimated_error", "largest_difference_m", "refined_to",
                   "divergence", "diverged_at_s", "diverged_at_error_s", "max_abs_tip_transverse_m", "max_abs_tip_axial_m", "configuration",
                   "steps", "newton_failures", "step_reductions")


def _no_estimate(frame: pd.DataFrame) -> pd.DataFrame:
    """``NO_ESTIMATE`` where a run was checked but has no estimate; "-" where it was not checked."""
    shown = frame.copy()
    missing = shown["estimated_error"].isna() & (shown["verified"] != "not checked")
    shown["estimated_error"] = shown["estimated_error"].astype(object).where(~missing, NO_ESTIMATE)
    shown["refined_to"] = shown["refined_to"].replace("", "-")
    return shown


def _summary_section(results: list[SceneResults]) -> tuple[list[Section], dict[str, bytes], dict[str, str]]:
    """The table of every run, its trust columns first."""
    rows = summary_rows(results)
    section = Section(
        "Summary of all runs",
        "Per scene and model: status (for a divergence whether it is the linear model's physical instability "
        "or numerical, with the divergence time and its estimated error), verified, the estimated error (relative to the peak, largest over the scene's outputs), "
        "the largest |η_B| difference to another model (model-form, see above), peak |η_B| and "
        "|ξ_B − ξ_B(0)|, the configuration run and the knobs it was refined in from the plan's (`n 20->40`), steps, and the Exudyn models' Newton failures and step "
        f"reductions. Data: {file_link('summary.csv')}. The solve wall times are in {file_link(TIMINGS_FILE)}, "
        "written beside this page by each build: they change from build to build while the results do not.",
        _words(_no_estimate(printed(rows)[list(SUMMARY_COLUMNS)])),
    )
    return [section], {}, {"summary.csv": rows.to_csv(index=False)}


def _convergence_sections(convergence: dict[str, pd.DataFrame], scene_name: str
                          ) -> tuple[list[Section], dict[str, bytes], dict[str, str]]:
    """The nonlinear models' convergence in their discretisation (the wall times: ``TIMINGS_FILE``)."""
    tables = {model: frame.drop(columns="wall_time_s") for model, frame in convergence.items()}
    csvs = {f"convergence_{model}.csv": frame.to_csv(index=False) for model, frame in tables.items()}
    sections = [Section(
        "Convergence of the nonlinear models in their discretisation",
        f"Scene `{scene_name}`, default time step: peak |η_B| "
        "per ANCF element count and per chain segment count, and its relative difference to the "
        "finest (`python -m validation convergence`). Data: "
        + ", ".join(file_link(f"convergence_{m}.csv") for m in tables) + ".",
    )]
    for model, frame in tables.items():
        sections.append(Section("", f"{'ANCF' if model == 'ancf' else 'Chain'}:", _words(significant(frame, 7))))
    return sections, {}, csvs


def _integrator_section(bench: BenchRecord) -> Section:
    """The paper's RK4 against the adaptive Radau on the bench scenes (from bench.json)."""
    rows = rows_frame(bench)
    linear = rows[(rows["model"] == "rsm") & rows["modes"].isna()]  # the full basis: RK4 and Radau
    table = linear[["scene", "label", "status", "steps", "solve_time_s", "error_transverse", "error_axial"]]
    return Section(
        "The paper's RK4 against the adaptive Radau integrator",
        "The linear model (full basis, n = 20) with the paper's fixed-step RK4 at 0.9 of its "
        "stability limit and with Radau IIA at each relative tolerance, on the bench scenes: "
        f"steps, median solve time and error against the linear reference ({_linear_reference(bench)}), "
        "from the bench below. The RK4 row is also the independent check of that reference.",
        _words(significant(table.reset_index(drop=True))),
    )


def _linear_reference(bench: BenchRecord) -> str:
    """How the bench's linear references were made, as it recorded them."""
    configurations = sorted({ref.linear.configuration for ref in bench.references.values()})
    return "Radau, " + ", ".join(c.removeprefix("rsm ").replace("method=radau ", "") for c in configurations)


def _reference_text(bench: BenchRecord) -> str:
    """The references' construction with the thresholds the bench recorded."""
    if bench.reference_change is None:
        change = "a fraction of its peak that this older bench.json does not record"
    else:
        change = f"{bench.reference_change:g} of its peak"
    return (f"References: the full linear model ({_linear_reference(bench)}; linear physics) and ANCF refined in "
            f"step and elements until the tip response changes by less than {change} (nonlinear physics)")


def _bench_sections(bench: BenchRecord | None, link_folder: str) -> tuple[list[Section], dict[str, bytes]]:
    """Integrators, work-precision diagrams, Pareto fronts, targets and scaling from a bench record."""
    title = "Speed against error (`python -m validation bench`)"
    if bench is None:
        return [Section(title, "No benchmark data: run `python -m validation bench --out reports/bench` "
                               "and pass the bench.json with `--bench`.")], {}
    rows = rows_frame(bench)
    prov = bench.provenance
    files = ", ".join(file_link(f"{link_folder}/{name}") for name in ("bench.json", "bench.csv", "scaling.csv"))
    text = (
        f"Measured {prov['date']} on {prov['machine']} (suite models {prov['versions']['models_source'][:12]}, "
        f"Exudyn {prov['versions']['exudyn']}){'; QUICK form' if bench.quick else ''}. "
        f"Each point: median solve time of {bench.repeats} runs in one process, model build "
        f"timed apart. Error: max over time of |y − y_ref| / max |y_ref|. {_reference_text(bench)}; "
        f"their estimated errors are in the table below. Data: {files}."
    )
    sections = [_integrator_section(bench), Section(title, text)]
    refs = []
    for scene, ref in bench.references.items():
        nonlinear, linear = ref.nonlinear, ref.linear
        refs.append({"scene": scene, "linear reference": linear.configuration,
                     "linear: distance to the paper's RK4 (η_B)": (linear.distance_to_rk4 or {}).get("transverse"),
                     "nonlinear reference": nonlinear.configuration,
                     "nonlinear: estimated error": nonlinear.estimated_error,
                     "chain check": nonlinear.chain_check,
                     "chain check − reference (η_B)": nonlinear.chain_check_difference["tip_transverse"]})
    sections.append(Section("", "References.", significant(pd.DataFrame(refs))))
    stiffened = {scene: ref.stiffened for scene, ref in bench.references.items() if ref.stiffened is not None}
    if stiffened:
        sections.append(Section("", "rsm-stiffened is measured against the same reference of its own equations "
                                f"({_linear_reference(bench)}); that reference's distance to the nonlinear one is the "
                                "first-order model's error as a model of the real beam (the axial one is the "
                                "foreshortening it does not have).", significant(pd.DataFrame(
                                    [{"scene": scene, "reference": ref.configuration,
                                      "distance to the nonlinear reference (η_B)": ref.distance_to_nonlinear["transverse"],
                                      "distance to the nonlinear reference (ξ_B)": ref.distance_to_nonlinear["axial"]}
                                     for scene, ref in stiffened.items()]))))
    pngs = bench_figures(bench)
    for scene in bench.scenes:
        sections.append(Section("", image=work_precision_figure(scene)))
        fronts = rows[(rows["scene"] == scene) & rows["pareto"]][
            ["model", "label", "solve_time_s", "build_time_s", "steps", "error_transverse", "error_axial"]]
        sections.append(Section("", f"Pareto front per model on `{scene}`.", _words(significant(fronts))))
    targets = _words(significant(pd.DataFrame([{"target name": t.name, "met": verdict(t)} | _without_met(t)
                                               for t in bench.targets])))
    sections.append(Section("", "Targets on `fig4-wf2` (both outputs count).", targets))
    sections += _speed_sections(bench)
    return sections, pngs


def _without_met(record) -> dict:
    """A bench record's JSON without its ``met`` (the tables show ``verdict`` first instead)."""
    return {k: v for k, v in record.to_json().items() if k != "met"}


def _speed_sections(bench: BenchRecord) -> list[Section]:
    """Verification cost, the Campbell diagram's time, scaling and throughput (the blocks the bench recorded)."""
    sections = []
    if bench.verification is not None:
        cost = pd.DataFrame([{"model": m} | {k: v for k, v in row.to_json().items() if k != "companions"}
                             for m, row in bench.verification.items()])
        cost = cost.rename(columns={"companion_solve_time_s": "companions' solve time [s]",
                                    "ratio": "companions / run"})
        sections.append(Section("", "Cost of verification on `fig4-wf2`: each model's default run and its "
                                "verification companions (validation/pipeline/verification.py), medians, "
                                "side by side.", _words(significant(cost))))
    for record, caption in ((bench.short_ramp, "The short ramp: the first-order model's default run against the "
                             "paper's RK4 in the same bench (solve times, s)."),
                            (bench.large_sweep, "A large sweep of the linear model over hub rate x tip mass, from an "
                             "empty store on 2 local processes (wall time, s).")):
        if record is not None:
            table = pd.DataFrame([{"met": verdict(record)} | _without_met(record)])
            sections.append(Section("", caption, _words(significant(table))))
    if bench.campbell is not None:
        c = bench.campbell
        judged = "not judged in the quick form" if bench.quick else ("met" if c.met else "**not met**")
        sections.append(Section("", f"Campbell diagram (`python -m validation campbell`): {len(c.models)} models × "
                                f"{c.rates} rates × {c.modes} modes in {c.wall_time_s:.1f} s from an empty "
                                f"results store (target under {c.target_s:g} s: {judged})."))
    slopes = bench.scaling.slopes
    sections.append(Section("", "Scaling: log-log slope of solve time against n (all points run / "
                            "last four / build plus solve, largest n run): " + "; ".join(
                                f"{m} {v.all:.2f} / {v.last_four:.2f} / {v.build_and_solve:.2f}, "
                                f"n ≤ {v.largest_count}" for m, v in slopes.items()) + ".",
                            image=SCALING_FIGURE))
    if bench.throughput is not None:
        sections.append(_throughput_section(bench.throughput))
    return sections


def _throughput_section(data: Throughput) -> Section:
    """Points per second of the bench's sweep on local processes and a local Dask cluster."""
    table = pd.DataFrame([{"execution": name, "wall time [s] (median)": row.wall_time_s,
                           "points per second": row.points_per_s}
                          for name, row in data.configurations.items()])
    rates, masses = (data.sweep[k] for k in ("hub.final_rate", "beam.tip_mass"))
    return Section(
        "Throughput of a sweep (local processes and a Dask cluster)",
        f"A {data.points}-point sweep ({len(rates)} hub rates w_f from {min(rates):g} to {max(rates):g} rad/s x "
        f"{len(masses)} tip masses from {min(masses):g} to {max(masses):g} kg) of `fig4-wf2` shortened to "
        f"{data.end_time:g} s, rsm and chain per point, no verification, from an empty store "
        f"(`python -m validation bench`, median of {data.repeats} sweeps; the machine is shared, so the "
        "times are noisy). The local times include starting the worker processes (as each `sweep` "
        "command does); the 2-worker Dask cluster on this machine was started and warmed up before. "
        f"Scaling efficiency of 2 local processes against 1: {data.scaling_efficiency:.2f}; Dask's "
        f"overhead against 2 local processes: {data.dask_overhead_per_point_s * 1e3:.0f} ms per point.",
        significant(table),
    )


@dataclass(frozen=True)
class Report:
    """A report built into ``path``: ``moves``, the files that moved beyond tolerance from the
    report already there (``baseline.Move``; with ``check``, nothing was written)."""

    path: Path
    moves: tuple[Move, ...]


def write_report(out: str | os.PathLike, **options) -> Path:
    """``make_report(out, **options).path``."""
    return make_report(out, **options).path


def make_report(out: str | os.PathLike, *, scenes: list[Scene] | None = None, runner: Runner | None = None,
                show_progress: bool = False, bench: str | os.PathLike | None = None,
                convergence_scene: Scene | None = None, check: bool = False) -> Report:
    """Make the report in ``out`` from the runner's results, keeping each file already there that
    did not move beyond tolerance (``validation.reporting.baseline``).

    Parameters
    ----------
    out : folder
        Where index.html, README.md, the PNG figures and the CSV data are written.
    scenes : list of Scene, optional
        Default: every bundled scene. With ``validation.studies.parting.SCENE`` among them the
        report has the section on where the formulations part on that beam.
    runner : Runner, optional
        Where the results come from (default ``Runner.open()``: the default store, every core).
    bench : path, optional
        bench.json of ``python -m validation bench`` to show; None: the report says there is none.
    convergence_scene : Scene, optional
        Scene of the convergence section; default the study's own (``studies.convergence``).
    check : bool
        Write nothing: only compare the regenerated report with the one in ``out``.
    """
    start = time.perf_counter()
    out = Path(out)
    bench_path = None if bench is None else Path(bench)
    bench_data = None if bench_path is None else read_bench(bench_path)
    scenes = scenes if scenes is not None else [load_scene(name) for name in bundled_names()]
    check_unique_names(scenes)
    folder = OutputFolder(out, volatile=[TIMINGS_FILE])
    folder.claim(report_files(scenes, bench_data))
    runner = Runner.open() if runner is None else runner
    results = gather_with_progress(runner, scenes, show_progress)
    convergence = convergence_tables(runner, scene=convergence_scene)
    scene_name = convergence_scene.name if convergence_scene else CONVERGENCE_SCENE
    sections, pngs, csvs = _sections(results, convergence, scene_name)
    stocky = next((scene for scene in scenes if scene.name == PARTING_SCENE), None)
    if stocky is not None:
        parting, parting_csv = parting_section(stocky, partings(stocky, runner=runner))
        sections += parting
        csvs |= parting_csv
    link_folder = os.path.relpath(bench_path.parent, out) if bench_path is not None else ""
    bench_sections, bench_pngs = _bench_sections(bench_data, Path(link_folder).as_posix())
    sections += bench_sections
    pngs |= bench_pngs
    files, moves = _settled(folder, results, sections, pngs, csvs)
    if check:
        stale = set(folder.owned) - set(files) - {TIMINGS_FILE}
        return Report(out, tuple(moves + [Move(name, "no longer written") for name in sorted(stale)]))
    for name, data in files.items():
        folder.write(name, data)
    timings = timings_frame(results, time.perf_counter() - start, convergence, scene_name)
    folder.write(TIMINGS_FILE, timings.to_csv(index=False))
    folder.finish(remove_stale=True)
    return Report(out, tuple(moves) if folder.owned else ())  # a first report has nothing to move from


def _settled(folder: OutputFolder, results: list[SceneResults], sections: list[Section], pngs: dict[str, bytes],
             csvs: dict[str, str]) -> tuple[dict[str, bytes | str], list[Move]]:
    """Every file of the report as it is to be written (``settled``) and the moves."""
    scenes, sources = {}, {"fig5_critical_rate.png": ("fig5_critical_rate.csv",)}
    for item in results:
        files = _scene_files(item.scene.name)
        scenes |= {files["timeseries"]: item.scene.name, files["differences"]: item.scene.name}
        sources |= {files["response"]: (files["timeseries"],), files["differences_figure"]: (files["differences"],)}
    prov = provenance()
    return settled(folder, results, pngs | csvs, lambda kept: {
        "README.md": markdown(sections, prov), "index.html": html_page(sections, kept, prov)},
        scenes=scenes, sources=sources)


def settled(folder: OutputFolder, results: list[SceneResults], files: dict[str, bytes | str],
            pages: Callable[[dict[str, bytes]], dict[str, str]], *, scenes: dict[str, str],
            sources: dict[str, tuple[str, ...]]) -> tuple[dict[str, bytes | str], list[Move]]:
    """A page's files as they are to be written, the folder's own where they did not move
    (``baseline.settle``, tolerances from ``results``' runs), and the moves: the data and figures
    first, then the pages (``pages(figures kept)``: name -> text) drawn with the figures kept."""
    tol = Tolerances.of(summary_rows(results), {item.scene.name: item.scene.run.verify_bound for item in results})
    data, moves = settle(folder.path, folder.owned, files, tol, scenes=scenes, sources=sources)
    kept = {name: data[name] for name in files if Path(name).suffix in (".png", ".gif")}
    texts, page_moves = settle(folder.path, folder.owned, pages(kept), tol)
    return data | texts, moves + page_moves


#: Files every report writes, besides those of its scenes (``_scene_files``) and its bench.
_FIXED_FILES = ("README.md", "index.html", "table1.csv", "fig5_critical_rate.csv", "fig5_critical_rate.png",
                "summary.csv", TIMINGS_FILE, *(f"convergence_{model}.csv" for model in ("ancf", "chain")))


def _scene_files(name: str) -> dict[str, str]:
    """The files of scene ``name``: response figure, series, differences and their figure."""
    return {"response": f"{name}_response.png", "timeseries": f"{name}_timeseries.csv",
            "differences": f"{name}_differences.csv", "differences_figure": f"{name}_differences.png"}


def report_files(scenes: list[Scene], bench: BenchRecord | None) -> list[str]:
    """Every file ``write_report`` may write for ``scenes`` and ``bench``."""
    names = list(_FIXED_FILES)
    for scene in scenes:
        names += _scene_files(scene.name).values()
    if any(scene.name == PARTING_SCENE for scene in scenes):
        names.append(PARTING_FILE)
    if bench is not None:
        names += figure_files(bench)
    return names
