"""The Campbell diagram: eigenvalues of the linear models, identification of the Exudyn ones, the continuum, the command."""

from __future__ import annotations

import json
import re
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest
import scipy.linalg as sl

from models import BeamParameters, rotating_continuum, rsm_linear, rsm_stiffened, scales
from models.rsm_matrices import equations
from scene_files import write_scene
from validation import load_scene
from validation.cli import main
from validation.pipeline.runner import Runner
from validation.pipeline.configuration import Configuration, scene_configuration, simulate_configuration
from validation.reporting.campbell import write_campbell
from validation.studies import campbell, parting

PAPER = load_scene("fig4-wf2")


def _with_tip_mass(tip_mass: float):
    return replace(PAPER, beam=replace(PAPER.beam, tip_mass=tip_mass))


@pytest.mark.parametrize("tip_mass", [0.0, 0.5])
def test_linear_branch_reaches_zero_at_the_critical_rate(tip_mass):
    """Mode 1 of the paper's model: omega^2 falls linearly in W^2 and reaches zero at
    rsm_linear.critical_rate (eq. 33 bis); past it the mode is unstable (null), mode 2 not."""
    beam = BeamParameters(tip_mass=tip_mass)
    critical = rsm_linear.critical_rate(beam, 20)
    rates = critical * np.array([0.99, 0.995])
    squared = np.array([rsm_linear.frequencies(beam, 20, w, 1)[0] ** 2 for w in rates])
    slope, intercept = np.polyfit(rates**2, squared, 1)
    assert np.sqrt(-intercept / slope) == pytest.approx(critical, rel=1e-6)
    past = rsm_linear.frequencies(beam, 20, critical * (1 + 1e-4), 2)
    assert np.isnan(past[0]) and np.isfinite(past[1])
    assert np.all(np.isfinite(rsm_stiffened.frequencies(beam, 20, 3 * critical, 2)))


def test_continuum_reference_is_converged_for_six_modes():
    """More modes get more elements by default: six stay within 1e-5 of twice as many."""
    beam = BeamParameters(tip_mass=0.5)
    default = rotating_continuum.frequencies(beam, 5.0, 6)
    np.testing.assert_allclose(default, rotating_continuum.frequencies(beam, 5.0, 6, elements=96), rtol=1e-5)


def test_identification_is_exact_on_a_sum_of_modes():
    """The matrix pencil on a known signal: four decaying cosines give back the three above
    the signal level; the fourth, 1e-6 of the first, is left out as noise and moves the others
    by about 4e-8."""
    t = 0.01 * np.arange(600)
    signal = sum(a * np.exp(-z * w * t) * np.cos(w * t + p)
                 for a, w, z, p in ((1.0, 3.0, 1e-4, 0.3), (0.02, 19.0, 0.0, 1.0), (0.004, 52.0, 2e-4, 2.0),
                                    (1e-6, 80.0, 0.0, 0.0)))
    found = campbell.identify(signal, 0.01, 4)
    np.testing.assert_allclose(found[:3], [3.0 * np.sqrt(1 - 1e-8), 19.0, 52.0 * np.sqrt(1 - 4e-8)], rtol=1e-7)
    assert np.isnan(found[3])


@pytest.mark.parametrize("tip_mass, rate", [(0.0, 0.0), (0.5, 10.0)])
def test_identification_of_a_simulated_free_vibration_matches_its_eigenvalues(tip_mass, rate):
    """The known system: rsm-stiffened's own free vibration after the tap of ``tap_scene``
    (the chain's and ANCF's procedure), identified, against the model's eigenvalues
    (measured 9e-7 and 2.4e-6)."""
    scene = _with_tip_mass(tip_mass)
    tap = campbell.tap_scene(scene, rate, 3)
    result = simulate_configuration(tap, Configuration("rsm-stiffened"))
    free = result.time >= tap.hub.ramp_time - 1e-9
    found = campbell.identify(result.tip_transverse[free], tap.run.output_step, 3)
    expected = rsm_stiffened.frequencies(scene.beam, scene.discretisation.segment_count, rate, 3)
    np.testing.assert_allclose(found, expected, rtol=1e-5)


@pytest.fixture(scope="module")
def nonlinear(tmp_path_factory):
    """chain and ANCF identified at a low and a high rate (m_T = 0) and at a high rate with a
    tip mass, through the runner and a store of their own."""
    store = tmp_path_factory.mktemp("store")
    return {tip_mass: campbell.campbell(_with_tip_mass(tip_mass), rates, ("chain", "ancf"), 3, runner=Runner.open(store))
            for tip_mass, rates in ((0.0, [0.5, 10.0]), (0.5, [10.0]))}


@pytest.mark.parametrize("tip_mass", [0.0, 0.5])
def test_chain_and_ancf_are_within_one_percent_of_the_continuum(nonlinear, tip_mass):
    points = nonlinear[tip_mass]
    reference = {(p.rate, p.mode): p.frequency for p in points if p.model == campbell.CONTINUUM}
    identified = [p for p in points if p.model in ("chain", "ancf")]
    assert len(identified) == 2 * 3 * len({p.rate for p in identified})
    for point in identified:
        assert point.method == "identified" and point.frequency is not None
        assert abs(point.frequency / reference[point.rate, point.mode] - 1) < 1e-2, point


def test_southwell_fit_gives_the_lead_lag_coefficients():
    """The fit on the continuum's points, r = 0: S = 1.1933 - 1, 6.4784 - 1, 17.8852 - 1 (the
    flapwise coefficients of Wright et al. 1982 less the in-plane softening)."""
    beam = BeamParameters(hub_radius=0.0)
    omega_1 = float(rotating_continuum.frequencies(beam, 0.0, 1)[0])
    points = [campbell.Point(campbell.CONTINUUM, w, k + 1, float(f), "eigen")
              for w in omega_1 * np.array([0.0, 0.02, 0.04]) for k, f in enumerate(rotating_continuum.frequencies(beam, w))]
    rows = campbell.southwell(points, omega_1)
    np.testing.assert_allclose([r.southwell for r in rows], [0.1933, 5.4784, 16.8852], rtol=3e-3)
    assert [(r.model, r.mode, r.rates) for r in rows] == [(campbell.CONTINUUM, k, 3) for k in (1, 2, 3)]


def test_json_is_a_list_of_model_rate_mode_frequency_method(capsys):
    assert main(["campbell", "--rates", "0:4:2", "--models", "rsm,rsm-stiffened", "--modes", "2", "--json"]) == 0
    records = json.loads(capsys.readouterr().out)
    assert {tuple(sorted(r)) for r in records} == {("error", "error_of", "frequency", "method", "mode", "model", "note",
                                                    "rate")}
    assert {r["model"] for r in records} == {"rsm", "rsm-stiffened", "continuum", "continuum-inextensible"}
    assert {r["rate"] for r in records} == {0.0, 2.0, 4.0} and {r["mode"] for r in records} == {1, 2}
    assert {r["method"] for r in records} == {"eigen"}
    unstable = [r for r in records if r["frequency"] is None]
    assert unstable == [{"model": "rsm", "rate": 4.0, "mode": 1, "frequency": None, "method": "eigen", "error": None,
                         "note": "", "error_of": campbell.ERROR_OF["eigen"]}]
    continua = [r for r in records if r["model"].startswith("continuum")]
    assert all(0.0 <= r["error"] < 1e-6 * r["frequency"] for r in continua), continua


def test_command_writes_the_figure_and_data(tmp_path, capsys):
    out = tmp_path / "campbell"
    assert main(["campbell", "--rates", "0,1,2,3,4", "--models", "rsm,rsm-stiffened", "--dimensionless",
                 "--out", str(out)]) == 0
    text = capsys.readouterr().out
    assert "/ omega_s" in text and "Southwell" in text and "theta'_cr of rsm" in text
    for name in ("campbell.png", "campbell.csv", "campbell.json", "southwell.csv", "campbell_record.json"):
        assert (out / name).stat().st_size > 0, name
    assert main(["campbell", "--modes", "x"]) == 2
    assert main(["campbell", "--rates", "4:0:1"]) == 2
    assert "--rates = '4:0:1': must be" in capsys.readouterr().err


@pytest.mark.parametrize("argv, named", [
    (["--models", ""], "--models = ['']: unknown model"),
    (["--modes", "0"], "--modes = '0'"),
    (["--rates", "0:1e9:1e-9"], "--rates = '0:1e9:1e-9'"),
    (["--rates", ",".join(["1"] * 1001)], "must be at most 1000"),
])
def test_bad_options_are_one_line_errors(argv, named, capsys):
    assert main(["campbell", *argv]) == 2
    err = capsys.readouterr().err
    assert named in err and err.count("\n") == 1


def test_an_identification_over_the_budget_is_refused_before_it_runs(tmp_path, capsys):
    scene = write_scene(tmp_path, "tight", models_list=("chain",), run={"max_cost": 0.01})
    out = tmp_path / "out"
    assert main(["campbell", str(scene), "--rates", "1", "--models", "chain", "--modes", "3", "--out", str(out),
                 "--store", str(tmp_path / "store")]) == 2
    assert "modes = 3: the chain free vibration at 1 rad/s" in capsys.readouterr().err
    assert not (tmp_path / "store" / "arrays").exists() or not any((tmp_path / "store" / "arrays").iterdir())


def test_json_with_out_writes_the_files_too(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["campbell", "--rates", "0,2", "--models", "rsm", "--json", "--out", str(out)]) == 0
    assert json.loads(capsys.readouterr().out)
    assert json.loads((out / "campbell.json").read_text()) and (out / "campbell.png").stat().st_size > 0


def test_the_record_reads_back_from_its_json_and_its_files(tmp_path):
    """A record with an unstable mode (rsm past theta'_cr), an identified model and the Southwell
    fits: through its JSON and through the files written, equal again."""
    points = campbell.campbell(PAPER, [0.0, 0.5, 4.0], ("chain", "rsm"), 2, runner=Runner.open(tmp_path / "store"))
    record = campbell.campbell_record(PAPER, points)
    assert (record.rates, record.models, record.modes) == ((0.0, 0.5, 4.0), ("rsm", "chain"), 2)
    assert record.critical_rates == {"rsm": pytest.approx(rsm_linear.critical_rate(PAPER.beam, PAPER.discretisation.segment_count), rel=1e-12)}
    assert [p for p in record.points if p.frequency is None] == [
        campbell.Point("rsm", 4.0, 1, None, "eigen", None, "", campbell.ERROR_OF["eigen"])]
    assert {p.method for p in record.points if p.model == "chain"} == {"identified"}
    assert [(fit.model, fit.mode, fit.rates) for fit in record.southwell] == [
        (model, mode, 2) for model in ("rsm", "chain", *campbell.REFERENCES) for mode in (1, 2)]
    assert campbell.CampbellRecord.from_json(record.to_json()) == record
    paths = write_campbell(tmp_path / "out", record)
    assert [p.name for p in paths] == ["campbell.png", "campbell.csv", "campbell.json", "southwell.csv",
                                       "campbell_record.json"]
    folder = tmp_path / "out"
    assert campbell.CampbellRecord.from_json((folder / "campbell_record.json").read_text()) == record
    assert json.loads((folder / "campbell.json").read_text()) == campbell.records(record.points)
    table = pd.read_csv(folder / "campbell.csv")
    assert list(table.columns) == ["model", "rate", "mode", "frequency", "method", "error", "note", "error_of"]
    assert len(table) == len(record.points)
    assert table["frequency"].isna().sum() == 1
    fits = pd.read_csv(folder / "southwell.csv")
    assert list(fits.columns) == ["model", "mode", "southwell", "rates"]
    np.testing.assert_allclose(fits["southwell"], [fit.southwell for fit in record.southwell], rtol=1e-12)


def _dense_spectrum(beam: BeamParameters, rate: float, terms=rsm_linear.DEFAULT_TERMS, segments: int = 20):
    """The 6n eigenvalues of rsm's quadratic problem at the rate ``rate`` (rad/s), by QZ on the
    pencil s [[I, 0], [0, M]] - [[0, I], [-K_W, -2 W G]] of the matrices the model exposes
    (independent of ``frequencies``' first-order form), and the negative eigenvalues of K_W."""
    eq = equations(beam, segments, terms)
    N = eq.rsm.size
    K, G, M = eq.effective_stiffness(rate).toarray(), 2.0 * rate * eq.rsm.gyroscopic.toarray(), np.diag(eq.rsm.mass)
    zero, eye = np.zeros((N, N)), np.eye(N)
    s = sl.eigvals(np.block([[zero, eye], [-K, -G]]), np.block([[eye, zero], [zero, M]]))
    return s, int(np.count_nonzero(sl.eigvalsh(K, M) < 0))


def _modes(s: np.ndarray, count: int) -> np.ndarray:
    """Unstable modes (Re s > 0) first as NaN, then the lowest frequencies of the stable ones;
    the gap between round-off (1e-12 |s|) and the slowest growth (2e-4 |s|) is wide."""
    level = 1e-6 * np.abs(s).max()
    stable = np.sort(s.imag[(s.imag > level) & (np.abs(s.real) <= level)])
    unstable = int(np.count_nonzero(s.real > level))
    assert unstable + stable.size == s.size // 2
    return np.concatenate([np.full(unstable, np.nan), stable])[:count]


@pytest.mark.parametrize("rate", [5000.0, 10000.0])
def test_unstable_modes_are_counted_over_the_whole_spectrum(rate):
    """The probe: past theta'_cr the Coriolis term stabilises some of the modes K_W has lost
    (17 unstable of 23 negative eigenvalues at 5000 rad/s, 17 of 25 at 10000), and the
    unstable ones lie anywhere in the spectrum, not only at low |s|: ``frequencies`` gives as
    many unstable modes, then the same stable frequencies, as the dense spectrum."""
    beam = BeamParameters()
    s, negative = _dense_spectrum(beam, rate)
    reference = _modes(s, 30)
    assert np.count_nonzero(np.isnan(reference)) == 17 < negative
    found = rsm_linear.frequencies(beam, 20, rate, 30)
    np.testing.assert_array_equal(np.isnan(found), np.isnan(reference))
    np.testing.assert_allclose(found[17:], reference[17:], rtol=1e-8)
    assert np.all(np.isnan(rsm_linear.frequencies(beam, 20, rate, 3)))


@pytest.mark.parametrize("segments", [20, 50])
def test_below_the_critical_rate_every_mode_is_stable(segments):
    """Below theta'_cr K_W is positive definite and the lowest |s| give the frequencies: 40
    of them as the dense spectrum has them (an Arnoldi eigenvalue's real part is round-off
    there, up to 1e-9 |s| at n = 50; taken for growth it dropped modes)."""
    beam = BeamParameters()
    rate = 0.9 * rsm_linear.critical_rate(beam, segments)
    reference = _modes(_dense_spectrum(beam, rate, segments=segments)[0], 40)
    assert np.all(np.isfinite(reference))
    np.testing.assert_allclose(rsm_linear.frequencies(beam, segments, rate, 40), reference, rtol=1e-8)


def test_campbell_probe_reports_no_unstable_mode_as_stable(capsys):
    assert main(["campbell", "--rates", "5000,10000", "--models", "rsm", "--json"]) == 0
    records = [r for r in json.loads(capsys.readouterr().out) if r["model"] == "rsm"]
    assert len(records) == 6 and all(r["frequency"] is None for r in records)


def test_a_spectrum_too_large_to_count_is_refused():
    """Past theta'_cr the count takes the dense spectrum, refused past DENSE_SEGMENTS; below
    theta'_cr such a model is still solved (sparse)."""
    beam, n = BeamParameters(), rsm_linear.DENSE_SEGMENTS + 1
    with pytest.raises(ValueError, match=f"segments = {rsm_linear.DENSE_SEGMENTS + 1} at the hub rate 5000 rad/s"):
        rsm_linear.frequencies(beam, n, 5000.0)
    assert np.all(np.isfinite(rsm_linear.frequencies(beam, n, 1.0)))


STOCKY = load_scene(parting.SCENE)


@pytest.mark.parametrize("delta", sorted(parting.CHUNG_YOO))
def test_extensible_continuum_matches_the_published_table(delta):
    """The reference with axial unknowns and the Coriolis coupling against Chung and Yoo's
    table (``parting.CHUNG_YOO``), 64 elements: within 1e-4 (measured 8.8e-5 at the veered
    mode, at most 1.7e-5 elsewhere; 96 elements: 7.4e-5 and 9.3e-6, docs/beam-formulations.md);
    the inextensible beam misses by more than 1.5 % at gamma = 10."""
    beam = replace(STOCKY.beam, hub_radius=delta * STOCKY.beam.length)
    omega_s = scales.omega_s(beam)
    for gamma, published in zip(parting.CHUNG_YOO_RATES, parting.CHUNG_YOO[delta]):
        frequency, chordwise = rotating_continuum.coupled_modes(beam, gamma * omega_s, 64)
        lowest = frequency[0] if gamma == 50 and delta == 5.0 else frequency[chordwise > 0.5][0]
        assert lowest / omega_s == pytest.approx(published, rel=1e-4), (delta, gamma)
        if gamma == 50 and delta == 5.0:
            assert chordwise[0] < 0.5  # the veered mode: most of its kinetic energy is axial
        if gamma == 10:
            inextensible = rotating_continuum.frequencies(beam, gamma * omega_s, 1, elements=64)[0]
            assert inextensible / omega_s / published - 1 > 1.5e-2


def test_extensible_continuum_at_rest_is_the_beam_and_the_rod():
    """W = 0: the bending frequencies are the inextensible ones, and the lowest axial mode is
    the clamped-free rod's pi c / (2 L), c = sqrt(E / rho)."""
    beam = STOCKY.beam
    frequency, chordwise = rotating_continuum.coupled_modes(beam, 0.0, 48)
    np.testing.assert_allclose(frequency[chordwise > 0.5][:3], rotating_continuum.frequencies(beam, 0.0, 3, elements=48),
                               rtol=1e-7)
    rod = np.pi / 2 * np.sqrt(beam.youngs_modulus / beam.density) / beam.length
    assert frequency[chordwise < 0.5][0] == pytest.approx(rod, rel=1e-7)


def test_identified_frequency_of_the_stocky_beam_carries_an_honest_step_error(tmp_path):
    """At 10 omega_s the step of ``tap_scene`` alone puts the chain's mode 1 more than 1.5 %
    low (measured 2.1 %); the step study refines until its estimate is within ``TOLERANCE``,
    and a run three halvings finer than its finest level lies within that estimate."""
    rate = 10 * scales.omega_s(STOCKY.beam)
    runner = Runner.open(tmp_path / "store")
    (point,) = [p for p in campbell.campbell(STOCKY, [rate], ("chain",), 1, runner=runner) if p.model == "chain"]
    assert point.error is not None and point.error <= campbell.TOLERANCE * point.frequency, point

    def identified(halvings: int) -> float:
        tap = campbell.tap_scene(STOCKY, rate, 1, halvings)
        result = runner.result(tap, scene_configuration("chain", tap))
        free = result.time >= tap.hub.ramp_time - 1e-9 * tap.run.end_time
        return float(campbell.identify(result.tip_transverse[free], tap.run.output_step, 1)[0])

    assert identified(0) < 0.985 * point.frequency
    finest = next(h for h in range(campbell.MAX_HALVINGS + 1)
                  if identified(h) == point.frequency)
    assert abs(identified(finest + 3) - point.frequency) <= point.error


#: A user's beam (a 1.5 m aluminium blade, 40 x 4 mm, r = 0.1 m) spun up to 60 rad/s in 2 s:
#: omega_1(0) = 9.19 rad/s, so 3 omega_1(0) = 27.6 rad/s stops far short of the scene's rate.
BLADE = {"length": 1.5, "density": 2700.0, "area": 1.6e-4, "youngs_modulus": 7.0e10, "second_moment": 2.1333e-10,
         "hub_radius": 0.1}


def _blade(folder):
    return write_scene(folder, "blade", models_list=("rsm", "rsm-stiffened"), beam=BLADE, discretisation={"segments": 20},
                       hub={"final_rate": 60.0, "ramp_time": 2.0}, run={"end_time": 4.0})


def test_the_default_rates_reach_the_scenes_largest_hub_rate_and_help_states_the_rule(tmp_path, capsys):
    blade = load_scene(_blade(tmp_path))
    rates = campbell.default_rates(blade)
    assert 3 * campbell.first_frequency(blade) == pytest.approx(27.57, abs=0.01)
    assert (rates[0], rates[-1], len(rates)) == (0.0, 60.0, 25)
    paper = campbell.default_rates(PAPER)  # spun to 2 rad/s: 3 omega_1(0) = 8.73 rad/s is the larger
    assert paper[-1] == 3 * float(rotating_continuum.frequencies(PAPER.beam, 0.0, 1)[0]) and len(paper) == 25
    assert main(["campbell", "--help"]) == 0
    text = " ".join(capsys.readouterr().out.split())
    assert (f"default 25 rates from 0 to the larger of {campbell.DEFAULT_REACH:g} omega_1(0)" in text
            and "and the scene's largest hub rate" in text)
    assert f"fewer than {campbell.SOUTHWELL_POINTS} up to {campbell.SOUTHWELL_RATES:g} omega_1(0)" in text


def test_the_southwell_fit_computes_the_low_rates_a_coarse_grid_lacks_and_says_so(tmp_path, monkeypatch, capsys):
    """--rates 0,60 on the blade has one rate up to 0.5 omega_1(0) = 4.59 rad/s: the fit computes
    three more, and rsm-stiffened's coefficient is that of a fine low grid of its eigenvalues;
    the progress line counts every eigenproblem and reference rate. The reference with axial
    unknowns (a dense eigenproblem, seconds a rate) is left out: nothing here depends on it."""
    path, out = _blade(tmp_path), tmp_path / "out"
    monkeypatch.setattr("validation.support.progress.on_terminal", lambda: True)
    monkeypatch.setattr(campbell, "REFERENCES", {campbell.CONTINUUM_INEXTENSIBLE: False})
    assert main(["campbell", str(path), "--rates", "0,60", "--models", "rsm,rsm-stiffened", "--modes", "1",
                 "--out", str(out), "--store", str(tmp_path / "store")]) == 0
    printed = capsys.readouterr()
    record = campbell.CampbellRecord.from_json((out / "campbell_record.json").read_text())
    top = campbell.SOUTHWELL_RATES * record.omega_1
    added = np.linspace(0.0, top, campbell.SOUTHWELL_POINTS)[1:]
    assert record.rates == (0.0, 60.0)  # the diagram keeps the rates asked for
    assert [p.rate for p in record.southwell_points if p.model == "rsm-stiffened"] == pytest.approx(list(added))
    assert ("the diagram's rates have 1 there, fewer than 4, so the fit also computed "
            + ", ".join(f"{w:.4g}" for w in added) + " [rad/s]") in printed.out
    fits = {(fit.model, fit.mode): fit for fit in record.southwell}
    assert {fit.rates for fit in fits.values()} == {4} and all(fit.southwell is not None for fit in fits.values())
    blade = load_scene(path)
    terms = campbell.terms_of(blade, "rsm-stiffened")

    def fit(rates) -> float:  # rsm-stiffened's eigenvalues at these rates, fitted
        points = [campbell.Point("rsm-stiffened", w, 1, float(f), "eigen") for w in rates
                  for f in rsm_linear.frequencies(blade.beam, 20, w, 1, terms=terms)]
        return campbell.southwell(points, record.omega_1)[0].southwell

    assert fits["rsm-stiffened", 1].southwell == pytest.approx(fit([0.0, *added]), rel=1e-12)
    # what the fit measures: n = 20 against the continuum, and the same on a fine grid of low rates
    assert fits["rsm-stiffened", 1].southwell == pytest.approx(fits["continuum-inextensible", 1].southwell, rel=0.02)
    assert fits["rsm-stiffened", 1].southwell == pytest.approx(fit(np.linspace(0.0, top, 9)), rel=2e-3)
    steps = re.findall(r"\] (\d+)/(\d+)  ", printed.err)
    assert steps[-1] == ("15", "15")  # 2 models and the reference at 2 rates, and again at the 3 added
    assert "rsm-stiffened at 60 rad/s" in printed.err and f"continuum-inextensible at {added[0]:g} rad/s" in printed.err
