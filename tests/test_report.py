"""The report: every file is written, figures are inline in the HTML, data files match."""

from __future__ import annotations

import re
from dataclasses import replace
from pathlib import Path

import pandas as pd
import pytest

import models
from validation import load_scene
from validation.pipeline.runner import Runner
from validation.reporting.bench import verdict
from validation.reporting.report import write_report
from validation.reporting.timings import TIMINGS_FILE
from validation.studies.bench.records import LargeSweep, RatioTarget, SolveTimeTarget
from validation.support.outputs import MANIFEST, VOLATILE


@pytest.fixture(scope="module")
def report(tmp_path_factory):
    base = load_scene("fig4-wf4")
    scene = replace(base, run=replace(base.run, models=("rsm",)))
    window = load_scene("fig4-wf2")
    window = replace(window, name="fig4-wf2-window", run=replace(window.run, end_time=1.0))
    out = tmp_path_factory.mktemp("report")
    write_report(out, scenes=[scene], runner=Runner.open(tmp_path_factory.mktemp("store")), convergence_scene=window)
    return out


def test_report_files(report):
    for name in ("index.html", "README.md", "table1.csv", "fig5_critical_rate.png", "fig5_critical_rate.csv",
                 "fig4-wf4_response.png", "fig4-wf4_timeseries.csv", "fig4-wf4_differences.csv", "summary.csv"):
        assert (report / name).stat().st_size > 0, name
    assert not list(report.glob(".*.tmp"))


def test_html_is_self_contained(report):
    page = (report / "index.html").read_text()
    sources = re.findall(r'src="([^"]*)"', page)
    assert sources and all(s.startswith("data:image/png;base64,") for s in sources)
    text = re.sub(r'src="data:[^"]*"', "", page)
    assert not re.search(r"\bnan\b", text.lower())
    assert not re.search(r"<td>(None|nan|NaN)</td>", text)


def test_html_renders_emphasis_links_and_boxes_its_tables(report):
    page = (report / "index.html").read_text()
    assert "<i>geometric stiffness</i>" in page and "<b>Why the linear model diverges" in page
    assert "*geometric" not in page and "**" not in page
    for name in ("table1.csv", "summary.csv", "fig4-wf4_timeseries.csv", "convergence_ancf.csv"):
        assert f'<a href="{name}"><code>{name}</code></a>' in page, name
        assert (report / name).is_file()
    assert page.count('<div class="table"><table>') == page.count("<table>")
    assert "<th>max |η_B| [m]</th>" in page and "<th>estimated error (of the peak)</th>" in page


def test_report_links_the_lesson(report):
    for page in ("README.md", "index.html"):
        assert "lesson/index.html" in (report / page).read_text()


def test_markdown_links_every_png(report):
    text = (report / "README.md").read_text()
    for png in report.glob("*.png"):
        assert f"]({png.name})" in text


def test_report_data_are_the_runs(report):
    table = pd.read_csv(report / "table1.csv")
    assert (abs(table["critical_rate"] - table["paper"]) < 0.005).all()
    series = pd.read_csv(report / "fig4-wf4_timeseries.csv")
    assert list(series.columns) == ["model", "time", "tip_transverse", "tip_axial"]
    direct = models.simulate("rsm", models.BeamParameters(), models.hub.SpinUp(4.0, 15.0), 30.0, 0.01)
    assert series["tip_transverse"].to_numpy() == pytest.approx(direct.tip_transverse, abs=1e-12)
    summary = pd.read_csv(report / "summary.csv")
    assert summary.loc[0, "status"] == "diverged"


def test_report_opens_with_what_it_compares_and_how_to_read_trust(report):
    page = (report / "index.html").read_text()
    headings = re.findall(r"<h2>(.*?)</h2>", page)
    assert headings[:3] == ["1. What is compared and how to read trust", "2. Trust, counted per model",
                            "3. Summary of all runs"]
    opening = page[page.index(headings[0]):page.index(headings[1])]
    for words in ("<b>Estimated error</b>", "<b>Verified</b>", "<b>Model-form difference</b>",
                  "<code>run.verify_bound</code>", "observed order", "asymptotic range", "safety factor F_s = 1.25"):
        assert words in opening, words
    for model in models.MODEL_MODULES:
        assert f"<td>{model}</td>" in opening, model


def _summary_headers(page: str) -> list[str]:
    table = page[page.index("3. Summary of all runs"):]
    return re.findall(r"<th>(.*?)</th>", table[:table.index("</thead>")])


def test_summary_shows_the_trust_columns_beside_scene_and_model_and_no_wall_time(report):
    headers = _summary_headers((report / "index.html").read_text())
    assert headers[:5] == ["scene", "model", "status", "verified", "estimated error (of the peak)"]
    assert not any("wall" in h for h in headers)
    assert "wall_time_s" not in pd.read_csv(report / "summary.csv").columns
    assert "wall_time_s" not in pd.read_csv(report / "convergence_ancf.csv").columns
    timings = pd.read_csv(report / TIMINGS_FILE)
    assert set(timings["part"]) == {"run", "study", "page"} and (timings["wall_time_s"] > 0).all()


def test_a_target_missed_says_why():
    slow = SolveTimeTarget(model="chain", error_bound=1e-3, target_s=0.5, fastest="chain n=20 h=0.01",
                           solve_time_s=0.5004, met=False)
    assert verdict(slow) == "NO: measured 0.5004 s, target < 0.5 s"  # not "0.5 s against 0.5 s"
    ratio = RatioTarget(model="ffrf-stiffened", other="ancf", error_bound=1e-3, fastest="ffrf-stiffened h=0.02",
                        solve_time_s=0.0847, other_fastest="ancf elements=8", other_solve_time_s=0.279,
                        ratio=3.2979, target=5.0, met=False)
    assert verdict(ratio) == "NO: measured 3.3x, target >= 5x"
    assert verdict(replace(ratio, fastest=None, ratio=None)) == "NO: no configuration within the error bound 0.001"
    assert verdict(replace(ratio, ratio=7.96, met=True)) == "yes"
    sweep = LargeSweep(scene="fig4-wf2", model="rsm", points=1000, end_time=30.0, workers=2, wall_time_s=23.27,
                       points_per_s=43.0, target_s=10.0, met=False)
    assert verdict(sweep) == "NO: measured 23.3 s, target < 10 s"


def _files(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def test_two_builds_of_the_same_results_differ_only_in_their_timings(tmp_path):
    """`make report` on a fresh clone computes what the committed report took from the store:
    computed, served and forced again, the same results give byte-identical files, manifest
    included; only timings.csv (listed as volatile) differs."""
    wf4, wf1 = load_scene("fig4-wf4"), load_scene("fig4-wf1")
    scenes = [replace(wf4, run=replace(wf4.run, models=("rsm",))),
              replace(wf1, run=replace(wf1.run, models=("rsm", "rsm-stiffened")))]
    window = load_scene("fig4-wf2")
    window = replace(window, name="fig4-wf2-window", run=replace(window.run, end_time=0.2))
    store = tmp_path / "store"
    builds = {}
    for name, force in (("computed", False), ("served", False), ("forced", True)):
        write_report(tmp_path / name, scenes=scenes, runner=Runner.open(store, force=force), convergence_scene=window)
        builds[name] = _files(tmp_path / name)
    computed, served, forced = builds.values()
    assert set(computed) == set(served) == set(forced)
    for name in computed:
        if name != TIMINGS_FILE:
            assert computed[name] == served[name] == forced[name], name
    sources = {build: set(pd.read_csv(tmp_path / build / TIMINGS_FILE)["source"].dropna()) for build in builds}
    assert sources == {"computed": {"computed"}, "served": {"store"}, "forced": {"computed"}}
    assert f'"{TIMINGS_FILE}": "{VOLATILE}"' in computed[MANIFEST].decode()


def test_check_keeps_what_did_not_move_and_names_what_did(tmp_path, monkeypatch, capsys):
    """A fresh clone's `make report` leaves git status clean: a regenerated file within tolerance
    of the folder's keeps its bytes, and `report --check` names a number that moved."""
    from validation.cli import main
    from validation.reporting import report as report_module
    from validation.reporting.baseline import ERROR_FRACTION

    wf4 = load_scene("fig4-wf4")
    scene = replace(wf4, run=replace(wf4.run, models=("rsm",)))
    window = load_scene("fig4-wf2")
    window = replace(window, name="fig4-wf2-window", run=replace(window.run, end_time=0.2))
    out, runner = tmp_path / "report", Runner.open(tmp_path / "store")
    options = {"scenes": [scene], "runner": runner, "convergence_scene": window}
    assert report_module.make_report(out, **options).moves == ()
    assert report_module.make_report(out, check=True, **options).moves == ()
    series = out / "fig4-wf4_timeseries.csv"
    frame = pd.read_csv(series)
    error = pd.read_csv(out / "summary.csv")["estimated_error"].iloc[0]
    peak = frame["tip_transverse"].abs().max()
    # as another processor's BLAS kernel leaves it: the last digits differ, the results do not
    frame.loc[10, "tip_transverse"] += 1e-3 * ERROR_FRACTION * error * peak
    frame.to_csv(series, index=False)
    kept = series.read_bytes()
    assert report_module.make_report(out, **options).moves == () and series.read_bytes() == kept
    frame.loc[10, "tip_transverse"] += 3 * ERROR_FRACTION * error * peak  # a real move
    frame.to_csv(series, index=False)
    moves = report_module.make_report(out, check=True, **options).moves
    assert [m.file for m in moves] == ["fig4-wf4_timeseries.csv"]  # the figure is what the results draw
    assert moves[0].what.startswith(f"rsm at t = {frame['time'][10]:g} s tip_transverse:")
    assert series.read_bytes() != kept  # --check writes nothing
    assert report_module.make_report(out, **options).moves == moves  # rewritten from the results
    assert report_module.make_report(out, check=True, **options).moves == ()
    # the command: the moves printed, exit 1
    monkeypatch.setattr(report_module, "make_report", lambda *a, **k: report_module.Report(out, moves))
    assert main(["report", "--check", "--out", str(out), "--store", str(tmp_path / "store"), "fig4-wf4"]) == 1
    assert "moved: fig4-wf4_timeseries.csv: rsm at t =" in capsys.readouterr().out


def test_trust_counts_per_model(report):
    text = (report / "README.md").read_text()
    section = text[text.index("Trust, counted per model"):text.index("Summary of all runs")]
    counts = pd.read_csv(report / "summary.csv")
    assert "| model | runs | verified | not verified: estimate above the bound | not verified: no estimate |" in section
    verified = int((counts["verified"] == "yes").sum())
    above = int(((counts["verified"] == "NO") & counts["estimated_error"].notna()).sum())
    none = int(((counts["verified"] == "NO") & counts["estimated_error"].isna()).sum())
    unchecked = int((counts["verified"] == "not checked").sum())
    assert f"| rsm | {len(counts)} | {verified} | {above} | {none} | {unchecked} |" in section
    assert f"Runs without an estimate: {none}" in section
    for row in counts[counts["verified"] == "NO"].itertuples():  # each run not verified is listed, with why
        assert f"| {row.scene} | {row.model} | {'above the bound' if row.estimated_error == row.estimated_error else 'no estimate'} |" in section
        if row.divergence == "physical":
            assert "diverges physically past θ̇_cr" in section
    headers = _summary_headers((report / "index.html").read_text())
    assert headers[headers.index("diverged at [s]") + 1] == "its estimated error [s]"
