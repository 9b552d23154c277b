"""Hostile and mistaken scenes (issues 10, 17): each gives, within a second, a one-line error naming
the file, the dotted key, the value and what is allowed (exit 2), or runs correctly; and any
TOML document or value loads as a scene or raises that one-line error, never another exception.
The same for sweep specs and for the options of the commands (one line naming the option)."""

from __future__ import annotations

import math
import time
import warnings

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from models import BeamParameters, scales
from models.hub import SpinUp
from cli_errors import one_line_error
from scene_files import write_scene, write_sweep_spec
from validation import load_scene
from validation.cli import EXIT_USAGE, main
from validation.pipeline.cost import cheapest_step
from validation.pipeline.plan import plans
from validation.pipeline.scene import parse_scene

NAME = 'name = "hostile"\n'

#: (case id, TOML text after the name line, the key the message must name)
CASES = [
    ("nested-inline-tables", "a = " + "{b = " * 2000 + "1" + "}" * 2000 + "\n", "nested"),
    ("deep-dotted-key", ".".join(["k"] * 100_000) + " = 1\n", "nested"),
    ("nested-arrays", "a = " + "[" * 3000 + "]" * 3000 + "\n", "nested"),
    ("deep-table-header", "[" + ".".join(["t"] * 50) + "]\n", "nested"),
    ("outputs-nested-list", 'outputs = [["tip_axial"]]\n', "outputs"),
    ("outputs-number", "outputs = 3\n", "outputs"),
    ("outputs-unknown", 'outputs = ["tip_speed"]\n', "outputs"),
    ("outputs-empty", "outputs = []\n", "outputs"),
    ("outputs-twice", 'outputs = ["tip_axial"]\n[run]\noutputs = ["tip_axial"]\n', "run.outputs"),
    ("final-rate-huge", "[hub]\nfinal_rate = 1e300\n", "hub.final_rate"),
    ("final-rate-nan", "[hub]\nfinal_rate = nan\n", "hub.final_rate"),
    ("final-rate-inf", "[hub]\nfinal_rate = inf\n", "hub.final_rate"),
    ("final-rate-string", '[hub]\nfinal_rate = "fast"\n', "hub.final_rate"),
    ("final-rate-bool", "[hub]\nfinal_rate = true\n", "hub.final_rate"),
    ("final-rate-date", "[hub]\nfinal_rate = 1979-05-27\n", "hub.final_rate"),
    ("ramp-negative", "[hub]\nramp_time = -1.0\n", "hub.ramp_time"),
    ("ramp-zero", "[hub]\nramp_time = 0.0\n", "hub.ramp_time"),
    ("ramp-with-constant", '[hub]\nprofile = "constant"\nramp_time = 1.0\n', "hub.ramp_time"),
    ("profile-unknown", '[hub]\nprofile = "sawtooth"\n', "hub.profile"),
    ("length-huge", "[beam]\nlength = 1e300\n", "beam.length"),
    ("length-tiny", "[beam]\nlength = 1e-300\n", "beam.length"),
    ("length-zero", "[beam]\nlength = 0.0\n", "beam.length"),
    ("length-negative", "[beam]\nlength = -8.0\n", "beam.length"),
    ("density-huge", "[beam]\ndensity = 1e300\n", "beam.density"),
    ("tip-mass-huge", "[beam]\ntip_mass = 1e300\n", "beam.tip_mass"),
    ("tip-mass-negative", "[beam]\ntip_mass = -0.1\n", "beam.tip_mass"),
    ("modulus-tiny", "[beam]\nyoungs_modulus = 1e-40\n", "beam.youngs_modulus"),
    ("second-moment-array", "[beam]\nsecond_moment = [1.0]\n", "beam.second_moment"),
    ("hub-radius-negative", "[beam]\nhub_radius = -0.5\n", "beam.hub_radius"),
    ("segments-int64-max", "[discretisation]\nsegments = 9223372036854775807\n", "discretisation.segments"),
    ("segments-100000", "[discretisation]\nsegments = 100000\n", "discretisation.segments"),
    ("segments-zero", "[discretisation]\nsegments = 0\n", "discretisation.segments"),
    ("segments-float", "[discretisation]\nsegments = 20.0\n", "discretisation.segments"),
    ("elements-1e9", "[discretisation]\nelements = 1000000000\n", "discretisation.elements"),
    ("elements-float", "[discretisation]\nelements = 1e9\n", "discretisation.elements"),
    ("end-time-1e9", "[run]\nend_time = 1e9\noutput_step = 1e3\n", "run.end_time"),
    ("end-time-negative", "[run]\nend_time = -30.0\n", "run.end_time"),
    ("output-step-tiny", "[run]\noutput_step = 1e-12\n", "run.output_step"),
    ("output-step-longer-than-run", "[run]\nend_time = 1.0\noutput_step = 2.0\n", "run.output_step"),
    ("step-tiny", "[discretisation]\nstep = 1e-12\n", "discretisation.step"),
    ("step-negative", "[discretisation]\nstep = -0.01\n", "discretisation.step"),
    ("discretisation-as-value", "discretisation = 3\n", "discretisation"),
    ("segments-in-both-spellings", "[beam]\nsegments = 4\n[discretisation]\nsegments = 4\n",
     "beam.segments = 4: discretisation.segments is given too"),
    ("tolerance-one", "[run]\ntolerance = 1.0\n", "run.tolerance"),
    ("tolerance-below-round-off", "[run]\ntolerance = 1e-29\n", "run.tolerance"),
    ("verify-bound-below-round-off", "[run]\nverify_bound = 1e-12\n", "run.verify_bound"),
    ("verify-string", '[run]\nverify = "yes"\n', "run.verify"),
    ("verify-bound-zero", "[run]\nverify_bound = 0.0\n", "run.verify_bound"),
    ("max-cost-negative", "[run]\nmax_cost = -1.0\n", "run.max_cost"),
    ("models-empty", "[run]\nmodels = []\n", "run.models"),
    ("models-unknown", '[run]\nmodels = ["fem"]\n', "run.models"),
    ("models-twice", '[run]\nmodels = ["rsm", "rsm"]\n', "run.models"),
    ("models-nested", '[run]\nmodels = [["rsm"]]\n', "run.models"),
    ("unknown-table", "[solver]\nstep = 0.01\n", "solver"),
    ("unknown-key", "[beam]\nlenght = 8.0\n", "beam.lenght"),
    ("table-as-value", "beam = 3\n", "beam"),
    ("not-toml", "[beam\nlength = \n", "not valid TOML"),
    # issue 17
    ("length-400-digits", "[beam]\nlength = 1" + "0" * 400 + "\n", "beam.length = <an integer of 401 digits>"),
    ("segments-400-digits", "[discretisation]\nsegments = 1" + "0" * 400 + "\n",
     "discretisation.segments = <an integer of 401 digits>"),
    ("elements-huge", "[discretisation]\nelements = 10000000\n",
     "discretisation.elements = 10000000: must be an integer in 1..1000000"),
    ("integer-5000-digits", "[beam]\nlength = 1" + "0" * 5000 + "\n", "(4300 digits)"),
    ("inline-dotted-keys", "a = {" + ".".join(["k1"] * 3000) + " = 1}\n", "nested 3000 levels deep"),
    ("inline-spaced-dotted-keys", "a = {" + " . ".join(["k"] * 3000) + " = 1}\n", "nested 3000 levels deep"),
    ("inline-quoted-dotted-keys", "a = {" + ".".join(['"k"'] * 3000) + " = 1}\n", "nested 3000 levels deep"),
    ("end-time-tiny", "[run]\nend_time = 1e-29\n", "run.end_time = 1e-29: must be at least 0.01 s"),
    ("step-longer-than-run", "[run]\nend_time = 1.0\n[discretisation]\nstep = 2.0\n",
     "discretisation.step = 2.0: must be at most run.end_time"),
    ("max-cost-tiny", "[run]\nmax_cost = 1e-300\n", "run.max_cost = 1e-300: must be at least"),
]


@pytest.mark.parametrize("case, text, key", CASES, ids=[c[0] for c in CASES])
def test_hostile_scene_is_refused_in_one_line_naming_its_key(tmp_path, capsys, case, text, key):
    path = tmp_path / "hostile.toml"
    path.write_text(NAME + text)
    start = time.perf_counter()
    code = main(["run", str(path), "--store", str(tmp_path / "store"), "--out", str(tmp_path / "out")])
    elapsed = time.perf_counter() - start
    message = capsys.readouterr().err
    assert code == EXIT_USAGE, message
    assert elapsed < 1.0
    assert message.count("\n") == 1 and message.startswith("error: ") and "Traceback" not in message
    assert key in message and str(path) in message, message
    assert not (tmp_path / "out").exists() and not (tmp_path / "store").exists()


def test_a_run_lasts_at_least_one_time_step_of_the_models(tmp_path, capsys):
    """The shortest run is one step of the models (from the physics: on the paper's beam its
    0.01 s); one that long runs, a shorter one is refused naming run.end_time and that step."""
    step = scales.exudyn_step(BeamParameters(), SpinUp(2.0, 15.0))
    assert step == 0.01
    store, out = str(tmp_path / "store"), str(tmp_path / "out")
    short = write_scene(tmp_path, "short", models_list=("rsm", "chain"), run={"end_time": step, "output_step": None},
                        discretisation={"segments": 20})
    assert main(["run", str(short), "--store", store, "--out", out]) == 0
    shorter = write_scene(tmp_path, "shorter", run={"end_time": 0.99 * step, "output_step": None})
    assert main(["run", str(shorter), "--store", store, "--out", out]) == EXIT_USAGE
    err = one_line_error(capsys)
    assert f"run.end_time = {0.99 * step!r}: must be at least 0.01 s, one time step of the models" in err


def test_a_budget_below_one_step_is_refused_naming_run_max_cost(tmp_path, capsys):
    """run.max_cost below one step of the costliest model of the scene: no key could bring the run
    under it, so the budget itself is named; a budget a cheaper model's step fits is judged
    by the cost guard."""
    budget = 0.5 * cheapest_step("rsm")
    linear = write_scene(tmp_path, "linear", run={"max_cost": budget})
    assert main(["run", str(linear), "--store", str(tmp_path / "store")]) == EXIT_USAGE
    assert (f"run.max_cost = {budget!r}: must be at least {cheapest_step('rsm'):g} s, the cost of one step of rsm"
            in one_line_error(capsys))
    assert cheapest_step("chain") < budget
    chain = write_scene(tmp_path, "chain", models_list=("chain",), run={"max_cost": budget})
    assert main(["run", str(chain), "--store", str(tmp_path / "store")]) == EXIT_USAGE
    err = one_line_error(capsys)
    assert "the chain run would take about" in err and "must be at least" not in err


#: (case id, the [sweep] table, what the message must say)
SWEEP_CASES = [
    ("stop-400-digits", '"hub.final_rate" = {start = 1.0, stop = 1' + "0" * 400 + ", num = 3}",
     "sweep.hub.final_rate.stop = <an integer of 401 digits>: must be a finite number"),
    ("num-1e9", '"hub.final_rate" = {start = 1.0, stop = 2.0, num = 1000000000}',
     "sweep.hub.final_rate.num = 1000000000: must be at most 10000"),
    ("string-in-list", '"hub.final_rate" = [1.0, "fast", true]', "sweep.hub.final_rate[1] = 'fast': must be a number"),
    ("bool-in-list", '"hub.final_rate" = [1.0, true]', "sweep.hub.final_rate[1] = True: must be a number, not bool"),
    ("segments-400-digits", '"discretisation.segments" = [4, 1' + "0" * 400 + "]",
     "sweep point 1 (discretisation.segments = <an integer of 401 digits>): discretisation.segments = <an integer of "
     "401 digits>"),
    ("same-value-twice", '"hub.final_rate" = [1, 2.0, 1.0]', "sweep.hub.final_rate = [1, 2.0, 1.0]: lists 1.0 twice"),
    ("long-list-repeat", '"beam.tip_mass" = [' + ", ".join(["0.5"] * 5000) + "]",
     "<25000 characters>: lists 0.5 twice"),
]


@pytest.mark.parametrize("case, table, named", SWEEP_CASES, ids=[c[0] for c in SWEEP_CASES])
def test_a_hostile_sweep_is_refused_in_one_line_naming_its_key(tmp_path, capsys, case, table, named):
    path = write_scene(tmp_path, "sweep")
    path.write_text(path.read_text() + "[sweep]\n" + table + "\n")
    assert main(["sweep", str(path), "--store", str(tmp_path / "store"), "--out", str(tmp_path / "out")]) == EXIT_USAGE
    err = one_line_error(capsys)
    assert named in err and str(path) in err and len(err) < 1000, err
    assert not (tmp_path / "out").exists() and not (tmp_path / "store").exists()


#: (command line, the start of what the message must say); the sweep's SPEC is filled in
OPTION_CASES = [
    (["campbell", "--rates", "1e308"], "--rates = '1e308': the rate 1e+308 rad/s must be 0 or |value| in"),
    (["campbell", "--rates", ""], "--rates = '': must list at least one rate"),
    (["campbell", "--rates", " "], "--rates = ' ': must list at least one rate"),
    (["campbell", "--modes", "1000000"], "--modes = '1000000': must be an integer in 1..50"),
    (["critical", "--tip-mass", "1e29"], "--tip-mass = '1e29': must be 0 or in [1e-30, 1.62e+12] kg"),
    (["critical", "--tip-mass", "1e31"], "--tip-mass = '1e31': must be 0 or in [1e-30, 1.62e+12] kg"),
    (["critical", "--tip-mass", "-1"], "--tip-mass = '-1': must be 0 or in"),
    (["integrators", "--final-rate", "1e31"], "--final-rate = '1e31': must be 0 or |value| in [1e-30, 1e+30] rad/s"),
    (["integrators", "--final-rate", "fast"], "--final-rate = 'fast': must be a number"),
    (["sweep", "SPEC", "--scheduler", "garbage://x:y"], "--scheduler = 'garbage://x:y': must be a Dask scheduler"),
    (["sweep", "SPEC", "--scheduler", "tcp://host:port"], "--scheduler = 'tcp://host:port': must be a Dask"),
    (["sweep", "SPEC", "--workers", "0"], "--workers = 0: must be an integer >= 1"),
    (["sweep", "SPEC", "--max-cost", "0"], "--max-cost = '0': must be a finite number of seconds > 0"),
]


@pytest.mark.parametrize("argv, named", OPTION_CASES, ids=[" ".join(c[0]) for c in OPTION_CASES])
def test_a_bad_option_is_one_line_naming_the_option(tmp_path, capsys, argv, named):
    spec = write_sweep_spec(tmp_path, "options", {"hub.final_rate": [1.0, 2.0]})
    argv = [str(spec) if arg == "SPEC" else arg for arg in argv]
    assert main([*argv, *(["--store", str(tmp_path / "store")] if argv[0] != "critical" and argv[0] != "integrators"
                          else [])]) == EXIT_USAGE
    err = one_line_error(capsys)
    assert named in err, err
    assert "BeamParameters" not in err and "SpinUp" not in err and "ConstantRate" not in err
    assert not (tmp_path / "store").exists()


def test_a_scene_of_numpy_integers_and_sane_extremes_runs(tmp_path):
    """Values at the ends of what is allowed that make sense run: a 1e-6 kg tip mass, a hub at
    rest, a beam 1000 times the paper's stiffness."""
    path = tmp_path / "fine.toml"
    path.write_text(NAME + "[beam]\ntip_mass = 1e-6\nyoungs_modulus = 6.9e13\n[discretisation]\nsegments = 4\n"
                    "[hub]\nprofile = \"constant\"\nfinal_rate = 0.0\n[run]\nend_time = 1.0\nmodels = [\"rsm\"]\n")
    assert main(["run", str(path), "--store", str(tmp_path / "store"), "--out", str(tmp_path / "out")]) == 0


# --- any TOML document, any value: a scene or the one-line error ---------------------------

_KEYS = {
    "": ["name", "description", "outputs", "beam", "hub", "run", "discretisation", "other"],
    # segments, elements (beam) and step (run): the old spellings, still read
    "beam": ["length", "density", "area", "youngs_modulus", "second_moment", "hub_radius", "tip_mass",
             "segments", "elements", "other"],
    "hub": ["profile", "final_rate", "ramp_time", "other"],
    "run": ["end_time", "output_step", "models", "tolerance", "outputs", "step", "newton_tolerance", "verify",
            "verify_bound", "max_cost", "other"],
    "discretisation": ["segments", "elements", "step", "other"],
}
_SCALARS = (st.integers(min_value=-(2**70), max_value=2**70) | st.floats(allow_nan=True, allow_infinity=True)
            | st.booleans() | st.text(max_size=12) | st.sampled_from(["rsm", "chain", "ancf", "tip_axial",
                                                                         "spin-up", "constant", "fig4"])
            | st.dates() | st.datetimes())
_VALUES = st.recursive(_SCALARS, lambda inner: st.lists(inner, max_size=3) | st.dictionaries(
    st.text(max_size=6), inner, max_size=3), max_leaves=6)


def _table(name: str):
    return st.dictionaries(st.sampled_from(_KEYS[name]), _VALUES, max_size=5)


_DOCUMENTS = st.fixed_dictionaries({}, optional={
    "name": st.text(max_size=30) | st.just("ok-name") | _VALUES,
    "description": _VALUES, "outputs": _VALUES,
    "beam": _table("beam") | _VALUES, "hub": _table("hub") | _VALUES, "run": _table("run") | _VALUES,
    "discretisation": _table("discretisation") | _VALUES,
})


def _loads_or_refuses(load) -> None:
    try:
        with warnings.catch_warnings(record=True) as caught:  # an old key's deprecation: one line each
            warnings.simplefilter("always")
            scene = load()
    except ValueError as error:
        assert "\n" not in str(error) and str(error)
        return
    assert all("\n" not in str(w.message) and issubclass(w.category, FutureWarning) for w in caught)
    # a scene that loads has finite physics and a cost the guard can judge
    assert math.isfinite(scene.run.output_step) and scene.run.output_step > 0
    try:
        plans(scene)
    except ValueError as error:
        assert "\n" not in str(error) and "run.max_cost" in str(error)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_DOCUMENTS)
def test_any_document_of_values_is_a_scene_or_a_one_line_error(document):
    _loads_or_refuses(lambda: parse_scene(document, "hypothesis.toml"))


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(st.text(max_size=300))
def test_any_text_is_a_scene_or_a_one_line_error(tmp_path, text):
    path = tmp_path / "text.toml"
    path.write_text(text, encoding="utf-8", errors="surrogatepass")
    _loads_or_refuses(lambda: load_scene(path))


_FRAGMENTS = st.lists(st.sampled_from([
    'name = "frag"\n', "[beam]\n", "[hub]\n", "[run]\n", "[sweep]\n", "[discretisation]\n", "length = ",
    "segments = ", "elements = ", "step = ",
    "final_rate = ", "ramp_time = ", "end_time = ", "output_step = ", "tip_mass = ", "models = ", "outputs = ",
    "profile = ", "verify = ", "1e300\n", "-1\n", "0\n", "3\n", "1e-300\n", "nan\n", "inf\n", "2.5\n", '"rsm"\n',
    '["rsm", "chain"]\n', '[["x"]]\n', "{ a = 1 }\n", "true\n", '"constant"\n', "1979-05-27T07:32:00Z\n",
    "a.b.c.d = 1\n", "[[run]]\n", "=\n", '"""\n', "# comment\n",
]), max_size=25).map("".join)


@settings(max_examples=400, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(_FRAGMENTS)
def test_any_toml_like_document_is_a_scene_or_a_one_line_error(tmp_path, text):
    path = tmp_path / "fragments.toml"
    path.write_text(text)
    _loads_or_refuses(lambda: load_scene(path))
