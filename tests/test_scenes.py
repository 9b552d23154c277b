"""Scene files: bundled scenes, defaults, and bad files that fail with a clear message."""

from __future__ import annotations

import dataclasses
import math
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

import models
from models import BeamParameters
from models.hub import ConstantRate, Phase, Phases, Slew, SpinUp
from models.hub_torque import TorqueHub
from models import continuum, scales
from models.run_options import ANCF_DEFAULT_ELEMENTS, DEFAULT_SEGMENTS
from validation import load_scene
from validation.cli import main
from validation.pipeline.configuration import KNOBS
from validation.pipeline.runner import result_content
from validation.pipeline.scene import (
    HUB_OUTPUTS, LESSON_PREFIX, RENAMED_KEYS, SHAPE_POINTS, Discretisation, HubSpec, RunSpec, Scene, bundled_file,
    bundled_names, bundled_scenes, lesson_names, parse_scene,
)
from validation.support.jsonio import to_json

BUNDLED = {
    # name: (m_T kg, w_f rad/s, t_f s, end s)
    "fig4-wf1": (0.0, 1.0, 15.0, 30.0),
    "fig4-wf2": (0.0, 2.0, 15.0, 30.0),
    "fig4-wf4": (0.0, 4.0, 15.0, 30.0),
    "fig6-wf2": (0.1, 2.0, 30.0, 60.0),
    "fig6-wf2.7": (0.1, 2.7, 30.0, 60.0),
    "fig7-wf1.8": (0.5, 1.8, 30.0, 60.0),
    "fig7-wf2": (0.5, 2.0, 30.0, 60.0),
}
#: Bundled scenes that are a paper scene built to a tolerance: name -> the paper scene.
TOLERANCE = {"fig4-wf2-tolerance": "fig4-wf2"}
#: Bundled beams far from the paper's: name -> (L m, w_f rad/s, t_f s); every time and force
#: default comes from their own scales.
NON_PAPER = {"aluminium-strip-fast": (0.2, 200.0, 0.4), "steel-strip": (2.0, 10.0, 4.0),
             "stocky-aluminium": (1.0, 727.4, 0.25)}
#: Bundled hub motions beyond the spin-up (issue 21) on the paper's beam: name -> the hub object.
HUB_MOTIONS = {
    "spin-down": SpinUp(0.0, 15.0, initial_rate=2.0),
    "slew": Slew(math.pi / 2, 10.0),
    "step-test": Phases((Phase(0.5, 10.0, 10.0), Phase(1.0, 10.0, 10.0), Phase(2.0, 10.0, 10.0))),
    "torque-spin-up": TorqueHub(20.0, (0.0, 3.0, 12.0, 15.0), (0.0, 8.2, 8.2, 0.0)),
    "torque-past-critical": TorqueHub(20.0, (0.0, 3.0, 12.0, 15.0), (0.0, 23.0, 23.0, 0.0)),
}
ALL = sorted([*BUNDLED, *TOLERANCE, *NON_PAPER, *HUB_MOTIONS])


def test_bundled_scenes_are_the_papers():
    scenes = bundled_scenes()
    assert list(scenes) == ALL
    for name, (tip_mass, final_rate, ramp_time, end_time) in BUNDLED.items():
        scene = scenes[name]
        assert scene.name == name
        assert scene.description.startswith("Paper Fig.")
        assert scene.beam == BeamParameters(tip_mass=tip_mass)
        assert scene.hub.motion() == SpinUp(final_rate, ramp_time)
        assert (scene.run.end_time, scene.run.output_step) == (end_time, 0.01)
        assert scene.run.models == ("rsm", "rsm-stiffened", "chain", "ancf", "beam2d", "ffrf", "ffrf-stiffened")
        assert scene.discretisation == Discretisation(DEFAULT_SEGMENTS, ANCF_DEFAULT_ELEMENTS, None)
        assert scene.run.tolerance is None and scene.outputs == ("tip_transverse", "tip_axial")
    for name, paper in TOLERANCE.items():
        scene, original = scenes[name], scenes[paper]
        assert (scene.beam, scene.hub, scene.run.end_time) == (original.beam, original.hub, original.run.end_time)
        assert scene.run.tolerance == 1e-3 and scene.outputs == ("tip_transverse",)
    for name, (length, final_rate, ramp_time) in NON_PAPER.items():
        scene = scenes[name]
        assert scene.description.startswith("Non-paper beam:")
        assert scene.beam.length == length and scene.hub.motion() == SpinUp(final_rate, ramp_time)
        assert scene.run.output_step == scales.output_step(scene.beam, scene.hub.motion(), scene.run.end_time)
        assert scene.hub.final_rate > continuum.critical_rate(scene.beam)  # past theta'_cr
    for name, hub in HUB_MOTIONS.items():
        scene = scenes[name]
        assert scene.description.startswith("Hub motion:") and scene.hub.motion() == hub
        assert scene.beam.length == BeamParameters().length and set(HUB_OUTPUTS) <= set(scene.outputs)


def test_bundled_scenes_are_package_data():
    # The scene files travel with the package (pyproject package-data), not the checkout.
    from importlib import resources

    folder = resources.files("validation").joinpath("scenes")
    assert sorted(p.name for p in folder.iterdir() if p.name.endswith(".toml")) == sorted(
        f"{name}.toml" for name in ALL
    )
    tables = {scene.hub.torque_table for scene in bundled_scenes().values() if scene.hub.torque_table}
    assert {Path(path).name for path in tables} <= {p.name for p in folder.iterdir() if p.name.endswith(".csv")}
    assert bundled_names() == ALL


def test_minimal_scene_takes_paper_defaults(tmp_path):
    path = tmp_path / "minimal.toml"
    path.write_text('name = "minimal"\n')
    scene = load_scene(path)
    assert scene.beam == BeamParameters()  # defaults come from the dataclass itself
    assert scene.hub == HubSpec("spin-up", 2.0, 15.0)
    assert scene.run == RunSpec(30.0, 0.01, ("rsm", "rsm-stiffened", "chain", "ancf", "beam2d", "ffrf",
                                             "ffrf-stiffened"))
    assert scene.description == "" and scene.source == str(path)


def test_to_dict_round_trips_and_ints_are_accepted_for_floats(tmp_path):
    path = tmp_path / "mine.toml"
    path.write_text(
        'name = "mine"\n[beam]\nlength = 6\n[discretisation]\nsegments = 8\nelements = 4\n'
        '[hub]\nprofile = "constant"\nfinal_rate = 1\n[run]\nend_time = 2\nmodels = ["rsm"]\n'
    )
    scene = load_scene(path)
    assert scene.beam.length == 6.0 and isinstance(scene.beam.length, float)
    assert scene.hub.motion() == ConstantRate(1.0) and scene.hub.ramp_time is None
    data = scene.to_dict()
    assert set(data) == {"name", "description", "beam", "hub", "run", "discretisation", "outputs"}
    assert set(data["beam"]) == {f.name for f in dataclasses.fields(BeamParameters)}
    assert data["discretisation"] == {"segments": 8, "elements": 4, "step": None, "beam2d_elements": 4,
                                      "ffrf_modes": None}
    assert parse_scene(data, "again") == scene


def test_outputs_and_tolerance_are_read_at_either_place(tmp_path):
    top = tmp_path / "top.toml"
    top.write_text('name = "top"\noutputs = ["tip_transverse"]\n[run]\ntolerance = 1e-3\n')
    inner = tmp_path / "inner.toml"
    inner.write_text('name = "inner"\n[run]\noutputs = ["tip_transverse"]\ntolerance = 1e-3\n')
    for path in (top, inner):
        scene = load_scene(path)
        assert scene.outputs == ("tip_transverse",) and scene.run.tolerance == 1e-3
        assert parse_scene(scene.to_dict(), "again") == scene
    assert load_scene("fig4-wf2").outputs == ("tip_transverse", "tip_axial")
    assert load_scene("fig4-wf2").run.tolerance is None


def test_terms_initial_state_and_shape_are_read(tmp_path):
    path = tmp_path / "teach.toml"
    path.write_text('name = "teach"\noutputs = ["tip_transverse", "shape"]\n[hub]\ninitial_rate = 1.5\n'
                    '[run]\nterms = ["stiffening", "softening"]\ninitial_state = "steady"\n')
    scene = load_scene(path)
    assert scene.run.terms == ("softening", "stiffening") and scene.run.initial_state == "steady"
    assert scene.tip_outputs == ("tip_transverse",) and scene.shape_points == SHAPE_POINTS
    assert scene.hub.motion() == SpinUp(2.0, 15.0, initial_rate=1.5)
    assert parse_scene(scene.to_dict(), "again") == scene
    default = load_scene("fig4-wf2")
    assert default.run.terms is None and default.run.initial_state == "rest" and default.shape_points is None


def _write(tmp_path: Path, body: str) -> Path:
    path = tmp_path / "bad.toml"
    path.write_text('name = "bad"\n' + body)
    return path


# Each bad file: its text after the name line, then what the message must contain
# (besides the file name): the dotted key with its value, and what is allowed.
BAD = {
    "unknown top-level key": ("colour = 'red'\n", ["colour = 'red'", "unknown key", "name, description, outputs, beam, hub, run"]),
    "unknown beam key": ("[beam]\nlenght = 8.0\n", ["beam.lenght = 8.0", "unknown key", "length"]),
    "unknown run key": ("[run]\nend = 3.0\n", ["run.end = 3.0", "unknown key", "end_time"]),
    "wrong type: string for a number": ("[beam]\nlength = '8'\n", ["beam.length = '8'", "must be a number"]),
    "wrong type: bool is not a number": ("[hub]\nfinal_rate = true\n", ["hub.final_rate = True", "must be a number"]),
    "wrong type: float segments": ("[discretisation]\nsegments = 20.0\n",
                                   ["discretisation.segments = 20.0", "must be an integer"]),
    "wrong type: table": ("beam = 3\n", ["beam = 3", "must be a table"]),
    "negative length": ("[beam]\nlength = -8.0\n", ["beam.length = -8.0", "must be in [1e-30, 1e+30] m"]),
    "zero segments": ("[discretisation]\nsegments = 0\n", ["discretisation.segments = 0", "must be an integer >= 1"]),
    "zero elements": ("[discretisation]\nelements = 0\n", ["discretisation.elements = 0", "must be an integer >= 1"]),
    "zero step": ("[discretisation]\nstep = 0.0\n", ["discretisation.step = 0.0", "must be > 0 s"]),
    "unknown discretisation key": ("[discretisation]\nmodes = 4\n",
                                   ["discretisation.modes = 4", "unknown key", "segments, elements, step, beam2d_elements, ffrf_modes"]),
    "negative tip mass": ("[beam]\ntip_mass = -0.1\n", ["beam.tip_mass = -0.1", "must be 0 or in [1e-30, 1e+30] kg"]),
    "nan density": ("[beam]\ndensity = nan\n", ["beam.density = nan", "finite"]),
    "end time 0": ("[run]\nend_time = 0\n", ["run.end_time = 0.0", "must be > 0 s"]),
    "output step beyond end": ("[run]\nend_time = 1.0\noutput_step = 2.0\n", ["run.output_step = 2.0", "must be <= end_time"]),
    "unknown model": ("[run]\nmodels = ['rsm', 'fem']\n", ["run.models = ['rsm', 'fem']", "unknown model 'fem'", "rsm, rsm-stiffened, chain, ancf"]),
    "no model": ("[run]\nmodels = []\n", ["run.models = []", "at least one"]),
    "bad profile": ("[hub]\nprofile = 'linear'\n", ["hub.profile = 'linear'", "'spin-up', 'constant'"]),
    "zero ramp time": ("[hub]\nramp_time = 0.0\n", ["hub.ramp_time = 0.0", "must be in [1e-30, 1e+30] s"]),
    "ramp time with constant": ("[hub]\nprofile = 'constant'\nramp_time = 5.0\n", ["hub.ramp_time = 5.0", "not allowed with profile 'constant'", "it takes final_rate"]),
    "tolerance 0": ("[run]\ntolerance = 0.0\n", ["run.tolerance = 0.0", "must be in (0, 1)"]),
    "tolerance 1": ("[run]\ntolerance = 1.0\n", ["run.tolerance = 1.0", "must be in [1e-09, 1)"]),
    "unknown output": ("outputs = ['tip_speed']\n", ["outputs = ['tip_speed']", "tip_transverse, tip_axial"]),
    "no output": ("[run]\noutputs = []\n", ["run.outputs = []", "at least one"]),
    "outputs twice": ("outputs = ['tip_axial']\n[run]\noutputs = ['tip_axial']\n", ["run.outputs", "give it once"]),
    "shape alone": ("outputs = ['shape']\n", ["outputs = ['shape']", "at least one of tip_transverse, tip_axial"]),
    "unknown term": ("[run]\nterms = ['softening', 'gravity']\n",
                     ["run.terms = ['softening', 'gravity']", "softening, coriolis, stiffening, hub_acceleration",
                      "'gravity' is not one"]),
    "term twice": ("[run]\nterms = ['coriolis', 'coriolis']\n", ["run.terms", "at most once"]),
    "terms not a list": ("[run]\nterms = 'coriolis'\n", ["run.terms = 'coriolis'", "must be a list of term names"]),
    "bad initial state": ("[run]\ninitial_state = 'moving'\n", ["run.initial_state = 'moving'", "rest, steady"]),
    "initial rate with constant": ("[hub]\nprofile = 'constant'\ninitial_rate = 1.0\n",
                                   ["hub.initial_rate = 1.0", "not allowed with profile 'constant'"]),
    "infinite initial rate": ("[hub]\ninitial_rate = inf\n", ["hub.initial_rate = inf", "finite"]),
}


@pytest.mark.parametrize("body, expected", BAD.values(), ids=BAD.keys())
def test_bad_scene_names_file_key_value_and_what_is_allowed(tmp_path, body, expected):
    path = _write(tmp_path, body)
    with pytest.raises(ValueError) as error:
        load_scene(path)
    text = str(error.value)
    assert text.startswith(f"{path}: "), text
    for part in expected:
        assert part in text, text


def test_missing_name_and_bad_name(tmp_path):
    path = tmp_path / "noname.toml"
    path.write_text("[beam]\nlength = 8.0\n")
    with pytest.raises(ValueError, match=r"noname\.toml: name: missing"):
        load_scene(path)
    path.write_text('name = "../escape"\n')
    with pytest.raises(ValueError, match=r"name = '../escape': must be"):
        load_scene(path)


def test_toml_syntax_error_names_the_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text('name = "broken"\n[beam\nlength = 8.0\n')
    with pytest.raises(ValueError, match=r"broken\.toml: not valid TOML"):
        load_scene(path)


def test_unknown_scene_lists_the_bundled_ones():
    with pytest.raises(ValueError, match=r"scene 'fig9': no such file, and not a bundled scene .*fig4-wf1"):
        load_scene("fig9")


def test_bad_scene_on_the_command_line_runs_nothing_and_writes_nothing(tmp_path, monkeypatch, capsys):
    def must_not_run(*args, **kwargs):
        raise AssertionError("a model ran although a scene was bad")

    monkeypatch.setattr(models, "simulate", must_not_run)
    bad = _write(tmp_path, "[discretisation]\nsegments = 0\n")
    store, out = tmp_path / "store", tmp_path / "out"
    # The good scene comes first: it must not run either, since every scene is checked first.
    code = main(["run", "fig4-wf1", str(bad), "--store", str(store), "--out", str(out)])
    assert code == 2
    err = capsys.readouterr().err
    assert err.startswith(f"error: {bad}: discretisation.segments = 0: must be an integer >= 1")
    assert not store.exists() and not out.exists()


def test_unknown_model_on_the_command_line(tmp_path, capsys):
    code = main(["run", "fig4-wf1", "--models", "rsm,fem", "--store", str(tmp_path / "s"), "--out", str(tmp_path / "o")])
    assert code == 2
    assert "error: --models = ['rsm', 'fem']: unknown model 'fem'; allowed: rsm, rsm-stiffened, chain, ancf" in capsys.readouterr().err
    assert not (tmp_path / "s").exists()


#: The lesson's scene files (validation/scenes/lesson/), bundled as ``lesson-<stem>``.
LESSON = ["free-hub-flexible", "free-hub-stiff", "no-coriolis", "no-hub-acceleration", "no-softening",
          "no-stiffening", "past-critical", "steady-tap", "tip-mass"]


def test_scenes_command_lists_names_and_descriptions_then_the_lessons(capsys):
    from validation.cli.scenes import LESSON_HEADING

    assert main(["scenes"]) == 0
    suite, lesson = capsys.readouterr().out.split(f"\n\n{LESSON_HEADING}\n")
    lines = suite.splitlines()
    assert [line.split()[0] for line in lines] == ALL
    assert all("Fig. " in line or "Non-paper beam" in line or "Hub motion" in line for line in lines)
    lines = lesson.splitlines()
    assert [line.split()[0] for line in lines] == [f"lesson-{stem}" for stem in LESSON]
    assert [line.split(maxsplit=1)[1] for line in lines] == [load_scene(f"lesson-{s}").description for s in LESSON]


def test_the_lessons_scenes_load_by_the_name_in_their_file():
    from importlib import resources

    folder = resources.files("validation").joinpath("scenes", "lesson")
    assert sorted(p.name for p in folder.iterdir() if p.name.endswith(".toml")) == [f"{s}.toml" for s in LESSON]
    assert lesson_names() == [f"lesson-{stem}" for stem in LESSON]
    assert not [name for name in bundled_names() if name.startswith(LESSON_PREFIX)]  # one file for each name
    for stem in LESSON:
        path = Path(str(folder.joinpath(f"{stem}.toml")))
        by_name = load_scene(f"lesson-{stem}")
        assert by_name == load_scene(path) and by_name.name == f"lesson-{stem}"
        assert bundled_file(f"lesson-{stem}") == path
        assert by_name.source == f"scene 'lesson-{stem}' (validation/scenes/lesson/{stem}.toml)"
    # a relative torque table resolves from the lesson's folder either way
    assert Path(load_scene("lesson-free-hub-stiff").hub.torque_table).resolve() == Path(
        str(resources.files("validation").joinpath("scenes", "torque-spin-up.csv")))
    assert bundled_file("lesson-fig4-wf2") is None and bundled_file("past-critical") is None
    with pytest.raises(ValueError, match=r"scene 'past-critical': no such file, .*; the lesson's: .*lesson-past-critical"):
        load_scene("past-critical")


def test_scenes_json_keeps_every_key_and_adds_group_and_file(capsys):
    import json

    assert main(["scenes", "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)
    assert [s["name"] for s in listed] == ALL + [f"lesson-{stem}" for stem in LESSON]
    for entry in listed:
        scene = load_scene(entry["name"])
        assert {k: v for k, v in entry.items() if k not in ("group", "file")} == json.loads(to_json(scene.to_dict()))
        assert entry["group"] == ("lesson" if entry["name"].startswith("lesson-") else "suite")
        assert load_scene(Path(entry["file"])) == scene


def test_a_lesson_scene_runs_by_name_from_any_folder(tmp_path, monkeypatch, capsys):
    import json

    monkeypatch.chdir(tmp_path)  # no checkout here: the name alone finds the file
    code = main(["run", "lesson-steady-tap", "--models", "rsm", "--json", "--out", "out", "--store", "store"])
    assert code == 0
    summary = json.loads(capsys.readouterr().out)
    assert summary["scene"]["name"] == "lesson-steady-tap" and list(summary["models"]) == ["rsm"]
    # the lesson's point: past theta'_cr the paper's model leaves its steady state
    assert summary["models"]["rsm"]["status"] == "diverged"
    assert summary["scene"]["hub"]["initial_rate"] == 2.97 > summary["critical_rate"]
    assert (tmp_path / "out" / "lesson-steady-tap" / "timeseries.csv").stat().st_size > 0


def test_scene_files_state_the_physics_they_vary():
    # Bundled files spell out what makes them that figure, nothing that repeats a default.
    from importlib import resources

    data = tomllib.loads(resources.files("validation").joinpath("scenes", "fig6-wf2.7.toml").read_text())
    assert data["beam"] == {"tip_mass": 0.1}
    assert data["hub"] == {"profile": "spin-up", "final_rate": 2.7, "ramp_time": 30.0}
    # the paper's figures are sampled at 0.01 s, coarser than the physics default at 2.7 rad/s
    assert data["run"] == {"end_time": 60.0, "output_step": 0.01}


def test_import_validation_does_not_import_exudyn():
    code = "import sys, validation; print('exudyn' in sys.modules, 'pandas' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "False"]


def test_scene_dataclass_checks_itself():
    with pytest.raises(ValueError, match=r"^discretisation.elements = 0: must be an integer >= 1$"):
        Scene(name="x", discretisation=Discretisation(elements=0))
    with pytest.raises(ValueError, match=r"^discretisation.segments = 1000001: must be an integer in 1..1000000$"):
        Discretisation(segments=1_000_001)
    with pytest.raises(ValueError, match=r"^discretisation.step = -0.01: must be > 0 s$"):
        Discretisation(step=-0.01)
    with pytest.raises(ValueError, match=r"run.end_time = -1.0: must be > 0 s"):
        RunSpec(end_time=-1.0)


# --- [discretisation] and the old spelling of its keys ----------------------------------------

#: Old key -> (its table's TOML, the new table's TOML, the Discretisation it gives).
OLD_SPELLINGS = {
    "beam.segments": ("[beam]\nsegments = 8\n", "[discretisation]\nsegments = 8\n", Discretisation(segments=8)),
    "beam.elements": ("[beam]\nelements = 4\n", "[discretisation]\nelements = 4\n", Discretisation(elements=4)),
    "run.step": ("[run]\nstep = 0.005\n", "[discretisation]\nstep = 0.005\n", Discretisation(step=0.005)),
}


def test_the_discretisation_table_is_read(tmp_path):
    scene = load_scene(_write(tmp_path, "[discretisation]\nsegments = 8\nelements = 4\nstep = 0.005\n"))
    assert scene.discretisation == Discretisation(segments=8, elements=4, step=0.005)
    assert scene.beam == BeamParameters()  # the physics untouched
    assert parse_scene(scene.to_dict(), "again") == scene


@pytest.mark.parametrize("old", OLD_SPELLINGS)
def test_an_old_key_loads_with_one_deprecation_line(tmp_path, old):
    old_text, new_text, expected = OLD_SPELLINGS[old]
    table, key = old.split(".")
    path = _write(tmp_path, old_text)
    with pytest.warns(FutureWarning) as caught:
        scene = load_scene(path)
    assert [str(w.message) for w in caught] == [f"{path}: {old} is deprecated: write [discretisation] {key}"]
    assert scene.discretisation == expected
    assert scene == load_scene(_write(tmp_path, new_text))
    assert RENAMED_KEYS[old] == f"discretisation.{key}"


@pytest.mark.parametrize("old", OLD_SPELLINGS)
def test_an_old_and_a_new_key_for_the_same_thing_is_a_one_line_error(tmp_path, old):
    old_text, new_text, _ = OLD_SPELLINGS[old]
    key = old.split(".")[1]
    path = _write(tmp_path, old_text + new_text)
    with pytest.raises(ValueError) as error:
        load_scene(path)
    value = tomllib.loads(old_text)[old.split(".")[0]][key]
    assert str(error.value) == (f"{path}: {old} = {value!r}: discretisation.{key} is given too; give it once, as "
                                f"[discretisation] {key}")


def test_errors_of_an_old_key_name_the_new_one(tmp_path):
    with pytest.warns(FutureWarning), pytest.raises(ValueError, match=r"discretisation.segments = 0: must be an"):
        load_scene(_write(tmp_path, "[beam]\nsegments = 0\n"))


def test_a_bundled_scene_has_the_same_store_key_content_in_either_spelling(tmp_path):
    """fig4-wf2 with its discretisation written out in the old keys and in [discretisation]: the
    same scene, and the same content for every model's store key, whose options name n."""
    from importlib import resources

    text = resources.files("validation").joinpath("scenes", "fig4-wf2.toml").read_text()
    assert text.count("[discretisation]\nsegments = 20 ") == 1  # the paper's n, which the scene gives
    text = text[: text.index("[discretisation]")]  # written out below in either spelling
    assert text.count("[beam]\n") == text.count("[run]\n") == 1
    new = tmp_path / "new.toml"
    new.write_text(text + "\n[discretisation]\nsegments = 20\nelements = 8\nstep = 0.01\n")
    old = tmp_path / "old.toml"
    old.write_text(text.replace("[run]\n", "[run]\nstep = 0.01\n").replace("[beam]\n", "[beam]\nsegments = 20\n"
                                                                             "elements = 8\n"))
    with pytest.warns(FutureWarning):
        old_scene = load_scene(old)
    new_scene = load_scene(new)
    assert old_scene == new_scene
    for model in models.MODEL_MODULES:
        content = result_content(new_scene, model)
        assert content == result_content(old_scene, model) == result_content(load_scene("fig4-wf2"), model)
        assert "segments" not in content["beam"]
        if "segments" in KNOBS[model]:
            assert content["options"]["segments"] == 20
