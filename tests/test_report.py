"""The report: every file is written, figures are inline in the HTML, data files match."""

from __future__ import annotations

import re
from dataclasses import replace

import pandas as pd
import pytest

import models
from validation import load_scene
from validation.pipeline.runner import Runner
from validation.reporting.report import write_report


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
    assert "<th>max |η_B| [m]</th>" in page and "<th>solve wall time [s]</th>" in page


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
