"""The first-order model rsm-stiffened and the term switches of both linear models."""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import pytest
import scipy.linalg as sl

import models
from models import BeamParameters, SpinUp, rotating_continuum, rsm_linear, rsm_matrices, rsm_stiffened

ALL = list(rsm_matrices.TERMS)
NO_CORIOLIS = ["softening", "stiffening", "hub_acceleration"]


@lru_cache(maxsize=None)
def spin_up(model: str, final_rate: float, terms: tuple[str, ...] | None = None):
    options = {} if terms is None else {"terms": list(terms)}
    return models.simulate(model, BeamParameters(), SpinUp(final_rate, 15.0), 30.0, 0.01, **options)


def _smallest_eigenvalue(beam: BeamParameters, rate: float, terms, segments: int = 20) -> float:
    eq = rsm_matrices.equations(beam, segments, frozenset(terms))
    return float(sl.eigvalsh(eq.effective_stiffness(rate).toarray(), np.diag(eq.rsm.mass), subset_by_index=[0, 0])[0])


@pytest.mark.parametrize("tip_mass", [0.0, 0.5])
def test_stiffened_model_has_no_critical_rate(tip_mass):
    """K + theta'^2 (K_G - M_m) stays positive definite up to 20 theta'_cr (n = 20) while the
    paper's K - theta'^2 M_m turns indefinite just past theta'_cr; rsm-stiffened's
    critical_rate is None."""
    beam = BeamParameters(tip_mass=tip_mass)
    critical = rsm_linear.critical_rate(beam, 20)
    assert rsm_linear.critical_rate(beam, 20, ALL) is None
    for factor in (0.5, 1.01, 2.0, 5.0, 10.0, 20.0):
        assert _smallest_eigenvalue(beam, factor * critical, ALL) > 0.0, factor
    assert _smallest_eigenvalue(beam, 1.01 * critical, rsm_linear.DEFAULT_TERMS) < 0.0 < \
        _smallest_eigenvalue(beam, 0.99 * critical, rsm_linear.DEFAULT_TERMS)


def test_the_stiffened_models_own_limit_is_a_discretisation_artefact():
    """Far beyond 20 theta'_cr the joint springs of the segment model buckle under the tension
    (S10: the tension acting through the transverse joint spring); the rate grows with n,
    about doubling with n, so the continuum limit has none."""
    def limit(n: int) -> float:
        rates = np.geomspace(10.0, 400.0, 200)
        return float(rates[np.argmax([_smallest_eigenvalue(BeamParameters(), w, ALL, n) < 0.0 for w in rates])])

    coarse, fine = limit(10), limit(20)
    assert coarse > 10 * rsm_linear.critical_rate(BeamParameters(), 10)
    assert 1.8 < fine / coarse < 2.2


@pytest.mark.parametrize("tip_mass", [0.0, 0.5])
def test_stiffened_frequencies_converge_to_the_continuum_at_second_order(tip_mass):
    """The rotating-frame bending frequencies of rsm-stiffened tend to the rotating continuum
    beam (with tension, hub radius and tip mass) as n^-2: at 2 rad/s from n = 10, at 10 rad/s
    (without the Coriolis coupling the continuum leaves out) from n = 40 on."""
    for rate, terms, counts in ((2.0, None, (10, 20, 40)), (10.0, NO_CORIOLIS, (20, 40, 80))):
        exact = rotating_continuum.frequencies(BeamParameters(tip_mass=tip_mass), rate, 3, elements=96)
        errors = np.array([rsm_stiffened.frequencies(BeamParameters(tip_mass=tip_mass), n, rate, 3,
                                                     terms=terms) / exact - 1 for n in counts])
        assert np.all(np.abs(errors[1:]) < np.abs(errors[:-1]))
        order = np.log2(np.abs(errors[-2] / errors[-1]))
        assert np.all((1.7 < order) & (order < 2.4)), order
        assert np.abs(errors[-1]).max() < 2e-3


def test_the_coriolis_coupling_the_continuum_leaves_out_is_below_a_thousandth():
    """The continuum reference neglects the axial motion and its Coriolis coupling; in
    rsm-stiffened, which has both, they lower the frequencies by less than 1e-3 up to 10 rad/s
    (2e-4 for mode 1 at 10 rad/s), far below the 1 % of the cross-checks."""
    beam = BeamParameters()
    for rate in (2.0, 10.0):
        change = (rsm_stiffened.frequencies(beam, 20, rate, 3)
                  / rsm_stiffened.frequencies(beam, 20, rate, 3, terms=NO_CORIOLIS) - 1)
        assert np.all((-1e-3 < change) & (change < 0.0)), change


def test_stiffened_model_stays_bounded_past_critical_and_agrees_with_the_nonlinear_pair():
    """Fig. 4's spin-up to 4 rad/s (past theta'_cr = 2.91 rad/s): the paper's model diverges,
    the first-order one stays bounded and its peak eta_B is within 2e-3 of ANCF's
    (measured 1e-3; the chain's is within 5e-4 of ANCF's)."""
    assert spin_up("rsm", 4.0).status == "diverged"
    stiffened = spin_up("rsm-stiffened", 4.0)
    ancf = models.simulate("ancf", BeamParameters(), SpinUp(4.0, 15.0), 30.0, 0.01)
    assert stiffened.status == "ok" and stiffened.model == "rsm-stiffened"
    peak = np.abs(ancf.tip_transverse).max()
    assert abs(np.abs(stiffened.tip_transverse).max() / peak - 1) < 2e-3
    assert np.abs(stiffened.tip_transverse - ancf.tip_transverse).max() < 5e-3 * peak


def test_without_stiffening_the_stiffened_model_is_the_papers():
    paper, switched = spin_up("rsm", 2.0), spin_up("rsm-stiffened", 2.0, tuple(rsm_linear.DEFAULT_TERMS))
    np.testing.assert_array_equal(paper.tip_transverse, switched.tip_transverse)
    assert sorted(switched.solver_stats["terms"]) == sorted(rsm_linear.DEFAULT_TERMS)


def test_without_softening_the_paper_model_has_no_critical_rate():
    terms = ["coriolis", "hub_acceleration"]
    beam = BeamParameters()
    assert rsm_linear.critical_rate(beam, 20, terms) is None
    frequencies = rsm_linear.frequencies(beam, 20, 3 * rsm_linear.critical_rate(beam, 20), 3, terms=terms)
    assert np.all(np.isfinite(frequencies))
    assert spin_up("rsm", 4.0, tuple(terms)).status == "ok"


def test_without_coriolis_the_eigenproblem_is_symmetric():
    """With G = 0 the quadratic eigenproblem is M s^2 + K_eff = 0: omega^2 are the eigenvalues
    of (K - W^2 M_c, M)."""
    beam, n, rate = BeamParameters(), 8, 3.0
    eq = rsm_matrices.equations(beam, n, frozenset(NO_CORIOLIS))
    symmetric = np.sqrt(sl.eigvalsh(eq.effective_stiffness(rate).toarray(), np.diag(eq.rsm.mass))[:3])
    np.testing.assert_allclose(rsm_stiffened.frequencies(beam, n, rate, 3, terms=NO_CORIOLIS), symmetric, rtol=1e-9)
    assert not np.allclose(rsm_stiffened.frequencies(beam, n, rate, 3), symmetric, rtol=1e-9)


def test_without_hub_acceleration_a_spin_up_hardly_bends_the_beam():
    """theta'' f_a is what bends the beam backwards during a spin-up; without it only the
    Coriolis force of the stretch's growth acts sideways."""
    full = np.abs(spin_up("rsm-stiffened", 2.0).tip_transverse).max()
    without = np.abs(spin_up("rsm-stiffened", 2.0, ("softening", "coriolis", "stiffening")).tip_transverse).max()
    assert without < 1e-3 * full


@pytest.mark.parametrize("model", models.LINEAR_MODELS)
def test_unknown_term_is_a_one_line_error(model):
    with pytest.raises(ValueError, match=r"simulate.terms = \['stiff'\]: must name terms out of softening, coriolis, "
                                         r"stiffening, hub_acceleration; 'stiff' is not one"):
        models.simulate(model, BeamParameters(), SpinUp(1.0, 1.0), 0.1, segments=2, terms=["stiff"])


@pytest.mark.parametrize("modes", [None, 6])
def test_steady_start_stays_at_the_relative_equilibrium(modes):
    """initial_state='steady' at a constant rate: nothing moves, the tip keeps the stretch
    of the rotating bar."""
    result = models.simulate("rsm-stiffened", BeamParameters(), models.ConstantRate(3.0), 2.0, 0.1,
                             initial_state="steady", modes=modes)
    assert np.abs(result.tip_transverse).max() < 1e-12
    u_tip = rotating_continuum.axial_stretch(BeamParameters(), 3.0, np.array([8.0]))[0][0]
    np.testing.assert_allclose(result.tip_axial, u_tip, rtol=1e-3)


def test_the_store_key_names_the_terms():
    from dataclasses import replace

    from validation import load_scene
    from validation.pipeline.runner import result_content
    from validation.pipeline.store import content_key

    scene = load_scene("fig4-wf2")
    switched = replace(scene, run=replace(scene.run, terms=("coriolis", "hub_acceleration", "softening")))
    assert result_content(scene, "rsm-stiffened")["options"]["terms"] == sorted(ALL) and \
        result_content(switched, "rsm-stiffened")["options"]["terms"] == ["coriolis", "hub_acceleration", "softening"]
    assert content_key(result_content(scene, "rsm-stiffened")) != content_key(result_content(switched, "rsm-stiffened"))
    # the same equations under either name are still two results: the model is in the key
    assert content_key(result_content(switched, "rsm")) != content_key(result_content(switched, "rsm-stiffened"))
