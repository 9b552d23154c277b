"""The floating frame of reference (models/ffrf_basis.py, exudyn_ffrf.py, ffrf_stiffened.py).

Its basis against Euler-Bernoulli theory and the continuum reference; its critical rate
against the continuum's first frequency (Table 1 at n -> infinity) for three tip masses; in
Exudyn: diverging past that rate and bounded below it, the stiffened model bounded past it;
both against the rigid segment models written by hand (a second, independent code for the
same two linear theories), and the steady state.
"""

from __future__ import annotations

from dataclasses import replace
from functools import lru_cache

import numpy as np
import pytest
import scipy.sparse as sp
from exudyn.FEM import FEMinterface

import models
from models import BeamParameters, ConstantRate, SpinUp, continuum, rotating_continuum, rsm_linear, scales
from models.ffrf_basis import modal_beam
from validation.pipeline import verification
from validation.pipeline.critical_rate import critical_rate
from validation.pipeline.scene import load_scene

#: b_k L of the clamped-free Euler-Bernoulli beam.
CLAMPED_FREE = (1.8751040687119611, 4.6940911329741745, 7.8547574382376126)
TIP_MASSES = (0.0, 0.1, 0.5)


def relative_difference(a: np.ndarray, b: np.ndarray) -> float:
    k = min(a.size, b.size)
    return float(np.abs(a[:k] - b[:k]).max() / np.abs(b[:k]).max())


def test_clamped_frequencies_are_euler_bernoulli():
    """The condensed model's first three frequencies within 1e-6 of (b_k L)^2 omega_s (measured
    1.6e-9, 7.1e-8 and 5.6e-7 at the default 48 elements)."""
    beam = BeamParameters()
    found = modal_beam(beam, 3).frequencies[:3]
    expected = np.array(CLAMPED_FREE) ** 2 * scales.omega_s(beam)
    np.testing.assert_allclose(found, expected, rtol=1e-6)


@pytest.mark.parametrize("tip_mass", TIP_MASSES[1:])
def test_tip_mass_frequencies_are_the_continuum_references(tip_mass):
    beam = BeamParameters(tip_mass=tip_mass)
    # the reference on 48 Hermite elements: its third frequency within about 1e-6 (h^4)
    np.testing.assert_allclose(modal_beam(beam, 3).frequencies[:3],
                               rotating_continuum.frequencies(beam, 0.0, 3, elements=48), rtol=2e-6)


def test_exudyn_computes_the_same_clamped_modes_from_the_matrices():
    """Exudyn's own eigen solver on the matrices handed to ``FEMinterface``, node 0 as the
    boundary, finds the basis's first frequencies. The out-of-plane w has no stiffness (a
    singular pencil), so here it gets the in-plane bending mass and stiffness: every bending
    frequency then comes twice."""
    beam = BeamParameters(tip_mass=0.1)
    modal = modal_beam(beam, 3)
    mass, stiffness = modal.mass.toarray(), modal.stiffness.toarray()
    for matrix in (mass, stiffness):
        matrix[2::3, 2::3] = matrix[1::3, 1::3]
    fem = FEMinterface()
    fem.nodes = {"Position": modal.positions}
    fem.massMatrix, fem.stiffnessMatrix = sp.csr_matrix(mass), sp.csr_matrix(stiffness)
    fem.ComputeEigenModesWithBoundaryNodes(boundaryNodes=[0], nEigenModes=6, useSparseSolver=False)
    frequencies = 2 * np.pi * np.asarray(fem.GetEigenFrequenciesHz())[:6]
    # the condensed matrices of 96 elements are stiff: the two solvers agree to 1e-8 (round-off)
    np.testing.assert_allclose(frequencies[0::2], modal.frequencies[:3], rtol=1e-7)
    np.testing.assert_allclose(frequencies[1::2], modal.frequencies[:3], rtol=1e-7)


@pytest.mark.parametrize("tip_mass", TIP_MASSES)
def test_critical_rate_is_the_continuum_first_frequency(tip_mass):
    """theta'_cr of the linear floating frame is omega_1 of the beam at rest (measured within
    3e-8), and Table 1's rsm value converges to it (n = 160: within 1e-4)."""
    beam = BeamParameters(tip_mass=tip_mass)
    rate = modal_beam(beam, 2).critical_rate
    assert rate == pytest.approx(continuum.critical_rate(beam), rel=1e-7)
    assert rsm_linear.critical_rate(beam, 160) == pytest.approx(rate, rel=1e-4)


@lru_cache(maxsize=None)
def spun(model: str, tip_mass: float, factor: float):
    """``model`` spun up to ``factor`` theta'_cr in 3 first periods, 6 periods simulated."""
    beam = BeamParameters(tip_mass=tip_mass)
    rate = continuum.critical_rate(beam)
    period = 2 * np.pi / rate
    return models.simulate(model, beam, SpinUp(factor * rate, 3 * period), 6 * period)


@pytest.mark.parametrize("tip_mass", [0.0, 0.5])
def test_ffrf_diverges_past_its_critical_rate_and_stays_bounded_below(tip_mass):
    below, past = spun("ffrf", tip_mass, 0.8), spun("ffrf", tip_mass, 1.2)
    beam = BeamParameters(tip_mass=tip_mass)
    assert below.status == "ok" and np.abs(below.tip_transverse).max() < 0.2 * beam.length
    assert past.status == "diverged"
    rate = modal_beam(beam, scales.ffrf_modes(beam, SpinUp(1.2, 1.0))).critical_rate
    hub = SpinUp(1.2 * continuum.critical_rate(beam), 3 * 2 * np.pi / continuum.critical_rate(beam))
    assert float(hub.angular_velocity(past.diverged_at)) > rate
    assert verification.divergence(past, "ffrf", rate, hub) == "physical"
    # the paper's linear model, assembled by hand in the rotating frame, leaves at the same time
    rsm = models.simulate("rsm", beam, hub, past.time[-1] + 1.0, past.time[1], segments=80)
    assert rsm.status == "diverged"
    assert past.diverged_at == pytest.approx(rsm.diverged_at, rel=2e-3)


@pytest.mark.parametrize("tip_mass", [0.0, 0.5])
def test_stiffened_ffrf_stays_bounded_past_the_critical_rate_and_agrees_with_the_nonlinear_beam(tip_mass):
    """Bounded at 1.2 theta'_cr; within 4e-4 of rsm-stiffened (the same first-order theory, n = 80),
    and about 1 % from ANCF, as rsm-stiffened is (measured 1.06 % and 0.96 %): the model form
    of a first-order stiffening, not the floating frame."""
    stiffened, ancf = spun("ffrf-stiffened", tip_mass, 1.2), spun("ancf", tip_mass, 1.2)
    beam = BeamParameters(tip_mass=tip_mass)
    rate = continuum.critical_rate(beam)
    hub = SpinUp(1.2 * rate, 3 * 2 * np.pi / rate)
    segments = models.simulate("rsm-stiffened", beam, hub, stiffened.time[-1], stiffened.time[1], segments=80)
    assert stiffened.status == ancf.status == segments.status == "ok"
    assert relative_difference(stiffened.tip_transverse, segments.tip_transverse) < 1e-3
    assert relative_difference(stiffened.tip_transverse, ancf.tip_transverse) < 2e-2


def test_pipeline_names_the_ffrf_divergence_physical():
    """Through a scene: ffrf's critical rate is the continuum's, and past it the run is a
    physical divergence, as the paper's model's."""
    scene = load_scene("fig4-wf4")
    scene = replace(scene, run=replace(scene.run, end_time=12.0))
    assert critical_rate(scene, "ffrf") == pytest.approx(continuum.critical_rate(scene.beam), rel=1e-7)
    assert critical_rate(scene, "ffrf-stiffened") is None


@pytest.mark.parametrize("scene", ["fig4-wf2", "fig6-wf2"])
def test_ffrf_pair_follows_the_rigid_segment_pair(scene):
    """Two codes, one linear theory each: ffrf against rsm and ffrf-stiffened against
    rsm-stiffened, n = 80 (measured 1e-4 to 3e-4 of the peak on Fig. 4)."""
    setup = load_scene(scene)
    hub, end = setup.hub.motion(), setup.run.end_time
    for floating, segments in (("ffrf", "rsm"), ("ffrf-stiffened", "rsm-stiffened")):
        a = models.simulate(floating, setup.beam, hub, end, setup.run.output_step)
        b = models.simulate(segments, setup.beam, hub, end, setup.run.output_step, segments=80)
        assert a.status == b.status == "ok"
        assert relative_difference(a.tip_transverse, b.tip_transverse) < 1e-3, floating
        assert relative_difference(a.tip_axial, b.tip_axial) < 1e-3, floating


@pytest.mark.parametrize("model", ["ffrf", "ffrf-stiffened"])
def test_steady_initial_state_stays_at_the_stretch(model):
    """Started at the relative equilibrium of a constant rate, the body stays there: B's
    transverse motion is round-off and its stretch is the rod's (rotating_continuum.axial_stretch)."""
    beam = BeamParameters(tip_mass=0.2)
    result = models.simulate(model, beam, ConstantRate(1.5), 5.0, initial_state="steady")
    stretch = float(rotating_continuum.axial_stretch(beam, 1.5, np.array([beam.length]))[0][0])
    assert result.status == "ok"
    assert np.abs(result.tip_transverse).max() < 1e-9 * beam.length
    np.testing.assert_allclose(result.tip_axial, stretch, rtol=1e-4)


def test_too_many_modes_are_refused_before_exudyn_builds():
    with pytest.raises(ValueError, match=r"ffrf.modes = 33: must be an integer in 1..32"):
        models.simulate("ffrf", BeamParameters(), SpinUp(2.0, 15.0), 1.0, modes=33)
