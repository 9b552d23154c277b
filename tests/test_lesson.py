"""The lesson: every section, figure and exercise is written, from the runner's results."""

from __future__ import annotations

import re
from html import unescape
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from validation.pipeline.runner import Runner
from validation.pipeline.scene import load_scene
from validation.reporting import lesson

ROOT = Path(__file__).resolve().parents[1]
#: A quick look: every scene cut to its first second, the Campbell diagrams at two rates.
QUICK = lesson.Study(end_time=1.0, campbell_rates=2, campbell_modes=1, frame_step=0.5)


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    return Runner.open(tmp_path_factory.mktemp("store"))


@pytest.fixture(scope="module")
def page(tmp_path_factory, store):
    out = tmp_path_factory.mktemp("lesson")
    lesson.write_lesson(out, study=QUICK, runner=store)
    return out


@pytest.mark.slow
def test_every_section_and_file(page):
    text = (page / "README.md").read_text()
    for title in ("Seven models of one beam", "The Campbell diagram", "A spin-up past the critical rate",
                  "The same divergence in a second code",
                  "The centrifugal axial force, and how it stiffens", "Foreshortening", "What each term does",
                  "Animation: linear against nonlinear", "A hub driven by a torque", "Exercises"):
        assert f". {title}" in text, title
    for name in ("campbell_0.png", "campbell_1.png", "spin_up.png", "floating_frame.png", "tension.png",
                 "foreshortening.png",
                 "terms_response.png", "terms_frequencies.png", "spin_up.gif", "southwell.csv", "terms.csv",
                 "free_hub.png", "free_hub.csv"):
        assert (page / name).stat().st_size > 0, name
    assert (page / "spin_up.gif").read_bytes()[:6] == b"GIF89a"


@pytest.mark.slow
def test_html_is_self_contained_with_the_animation_inline(page):
    html = (page / "index.html").read_text()
    sources = re.findall(r'src="([^"]*)"', html)
    assert any(s.startswith("data:image/gif;base64,") for s in sources)
    assert all(s.startswith(("data:image/png;base64,", "data:image/gif;base64,")) for s in sources)
    assert "Lesson: geometric stiffening" in html and "python -m validation lesson" in html


@pytest.mark.slow
def test_exercises_are_bundled_scenes_run_by_name(page):
    text = (page / "README.md").read_text()
    for name in lesson.EXERCISES:
        assert load_scene(name).name == name
        assert f"`python -m validation run {name}`" in text
    # every command the page gives takes the scene by name, so it runs from any folder
    commands = re.findall(r"`python -m validation (?:run|campbell) ([^`]+)`", text)
    assert commands and not [c for c in commands if ".toml" in c or "/" in c]


def _outside_code(html: str) -> str:
    """The page without its inline images and without what <code> and <pre> hold."""
    html = re.sub(r'src="data:[^"]*"', 'src=""', html)
    return re.sub(r"<(code|pre)>.*?</\1>", "", html, flags=re.S)


@pytest.mark.slow
def test_html_has_no_literal_markdown(page):
    html = (page / "index.html").read_text()
    rest = _outside_code(html)
    for literal in ("`", "**", "]("):
        at = rest.find(literal)
        assert at < 0, f"literal {literal!r} in the HTML: ...{rest[max(0, at - 60):at + 60]}..."
    assert not re.search(r"(?<![\w*])\*(?=\w)", rest), "a literal *emphasis* in the HTML"
    # the table cells' Markdown became HTML: the models as code, the exercises' commands too
    assert "<td><code>rsm-stiffened</code></td>" in html
    assert "<td><code>python -m validation run lesson-past-critical</code></td>" in html


@pytest.mark.slow
def test_the_lesson_links_the_report_in_both_forms(page):
    html, text = (page / "index.html").read_text(), (page / "README.md").read_text()
    for link in lesson.REPORT_LINKS:
        assert f'href="{link}"' in html and f"]({link})" in text
        # the committed lesson sits beside the committed report
        assert (ROOT / "reports" / "lesson" / link).resolve().is_file(), link


@pytest.mark.slow
def test_every_figure_has_an_alt_text_that_describes_it(page):
    html, text = (page / "index.html").read_text(), (page / "README.md").read_text()
    images = {name: alt.replace("\\[", "[").replace("\\]", "]")
              for alt, name in re.findall(r"!\[((?:[^\]\\]|\\.)*)\]\(([^)]+)\)", text)}
    assert set(images) == {name for name in lesson.LESSON_FILES if name.endswith((".png", ".gif"))}
    # the same words in both forms, in the order of the page
    assert [unescape(alt) for alt in re.findall(r'<img alt="([^"]*)"', html)] == list(images.values())
    for name, alt in images.items():
        assert name not in alt and len(alt) > 150 and "against" in alt, (name, alt)  # what is drawn against what
    for name, word in {"campbell_0.png": "rsm-stiffened", "spin_up.png": "chain", "spin_up.gif": "ancf",
                       "free_hub.png": "rigid body", "tension.png": "P(x)"}.items():
        assert word in images[name], (name, images[name])


@pytest.mark.slow
def test_the_animation_is_drawn_to_the_width_of_the_page(page):
    from PIL import Image

    with Image.open(page / "spin_up.gif") as gif:
        width, height = gif.size
    # the page's text is about 960 px wide at 1280 px; the legend's 10 pt are then 15 px
    assert 900 <= width <= 960 and height >= 380, gif.size


def test_foreshortening_of_a_parabola():
    """-1/2 int (w')^2 for w = a x^2 on [0, L] is -2 a^2 L^3 / 3."""
    x = np.linspace(0.0, 2.0, 401)
    shape = np.stack([x, 0.1 * x**2], axis=1)[None]
    assert lesson.foreshortening(x, shape)[0] == pytest.approx(-2 * 0.01 * 8 / 3, rel=1e-4)


@pytest.mark.slow
def test_a_run_lost_with_its_worker_is_refused_in_one_line_and_nothing_is_written(page, store, tmp_path, monkeypatch):
    from validation.pipeline.runner import failed_result
    from validation.support.faults import EnvironmentFault

    real = lesson.gather_with_progress

    def losing(*args, **kwargs):
        gathered = real(*args, **kwargs)
        first = gathered[0]
        first.runs["ancf"] = replace(first.runs["ancf"], result=failed_result("ancf", "lost with its worker"), lost=True)
        return gathered

    monkeypatch.setattr(lesson, "gather_with_progress", losing)
    out = tmp_path / "lesson"
    with pytest.raises(EnvironmentFault, match=r"the ancf run of exercise .* concluded nothing \(lost with its worker\)"):
        lesson.write_lesson(out, study=QUICK, runner=store)
    assert not (out / "index.html").exists() and not (out / "campbell_0.png").exists()
