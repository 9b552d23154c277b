"""The lesson: every section, figure and exercise is written, from the runner's results."""

from __future__ import annotations

import re
from dataclasses import replace

import numpy as np
import pytest

from validation.pipeline.runner import Runner
from validation.reporting import lesson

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


def test_html_is_self_contained_with_the_animation_inline(page):
    html = (page / "index.html").read_text()
    sources = re.findall(r'src="([^"]*)"', html)
    assert any(s.startswith("data:image/gif;base64,") for s in sources)
    assert all(s.startswith(("data:image/png;base64,", "data:image/gif;base64,")) for s in sources)
    assert "Lesson: geometric stiffening" in html and "python -m validation lesson" in html


def test_exercises_are_the_scene_files(page):
    text = (page / "README.md").read_text()
    for name in lesson.EXERCISES:
        assert lesson.scene_path(name).is_file()
        assert f"validation/scenes/lesson/{name}.toml" in text


def test_foreshortening_of_a_parabola():
    """-1/2 int (w')^2 for w = a x^2 on [0, L] is -2 a^2 L^3 / 3."""
    x = np.linspace(0.0, 2.0, 401)
    shape = np.stack([x, 0.1 * x**2], axis=1)[None]
    assert lesson.foreshortening(x, shape)[0] == pytest.approx(-2 * 0.01 * 8 / 3, rel=1e-4)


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
