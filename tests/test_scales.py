"""Physical scales and the defaults derived from them (models/scales.py, models/rotating_continuum.py)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from models import BeamParameters, ConstantRate, SpinUp, continuum, rotating_continuum, scales


@pytest.mark.parametrize("tip_mass", [0.0, 0.5])
def test_non_rotating_frequency_is_the_closed_form(tip_mass):
    beam = BeamParameters(tip_mass=tip_mass)
    assert rotating_continuum.frequencies(beam, 0.0, 1)[0] == pytest.approx(continuum.critical_rate(beam), rel=1e-7)


def test_zero_order_branch_softens_as_omega_squared_minus_rate_squared():
    """Without the tension the in-plane beam's squared frequencies drop by exactly W^2 (the
    softening -W^2 M of the paper's linear model); it loses its first mode at omega_1(0)."""
    beam = BeamParameters(tip_mass=0.1)
    rest = rotating_continuum.frequencies(beam, 0.0)
    rate = 0.9 * rest[0]
    np.testing.assert_allclose(rotating_continuum.frequencies(beam, rate, stiffening=False),
                               np.sqrt(rest**2 - rate**2), rtol=1e-8)
    assert np.isnan(rotating_continuum.frequencies(beam, 1.01 * rest[0], 1, stiffening=False)[0])


def test_southwell_coefficients_of_the_lead_lag_beam():
    """r = 0, no tip mass: omega^2 = omega_0^2 + (S - 1) W^2 at low rate, S the flapwise
    Southwell coefficients 1.1933, 6.4784, 17.8852 (Wright et al. 1982, Table 1; in-plane
    bending loses one W^2 to the softening)."""
    beam = BeamParameters(hub_radius=0.0)
    rest = rotating_continuum.frequencies(beam, 0.0)
    rate = 0.01 * rest[0]
    southwell = (rotating_continuum.frequencies(beam, rate) ** 2 - rest**2) / rate**2 + 1.0
    np.testing.assert_allclose(southwell, [1.1933, 6.4784, 17.8852], rtol=2e-3)


def test_frequencies_converge_in_the_elements():
    beam = BeamParameters(tip_mass=0.3)
    coarse, fine = (rotating_continuum.frequencies(beam, 3.0, elements=e) for e in (6, 12))
    best = rotating_continuum.frequencies(beam, 3.0, elements=96)
    assert np.all(np.abs(fine - best) < np.abs(coarse - best) / 10)
    assert np.all(np.abs(rotating_continuum.frequencies(beam, 3.0) / best - 1) < [1e-6, 1e-6, 1e-5])


@pytest.mark.parametrize("value, rounded", [(0.0101, 0.01), (0.0099, 0.008), (3.2e-4, 3.15e-4), (1.0, 1.0), (0.0019, 0.0016)])
def test_steps_round_down_to_the_r10_series(value, rounded):
    assert scales.round_down(value) == pytest.approx(rounded)


def test_the_papers_scene_keeps_its_step_and_output_step():
    """Fig. 4, w_f = 2: the stiffened first period 2.03 s over 200 steps rounds to 0.01 s."""
    beam, hub = BeamParameters(), SpinUp(2.0, 15.0)
    assert scales.exudyn_step(beam, hub) == pytest.approx(0.01)
    assert scales.output_step(beam, hub, 30.0) == pytest.approx(0.01)


def test_a_faster_or_more_abrupt_scene_gets_a_finer_step():
    beam = BeamParameters()
    gentle = scales.exudyn_step(beam, SpinUp(2.0, 15.0))
    assert scales.exudyn_step(beam, SpinUp(20.0, 15.0)) < gentle / 2  # stiffened: higher frequency
    abrupt = scales.scales(beam, SpinUp(2.0, 0.1))
    assert abrupt.resolved.size == 3  # a short ramp excites the higher modes
    assert scales.exudyn_step(beam, ConstantRate(2.0)) < gentle / 3  # a step load excites all


def test_scales_follow_the_beam_not_numbers_of_the_paper():
    """The same beam ten times smaller (same dimensionless groups) gets every time scale ten
    times shorter and forces a hundred times smaller."""
    beam, hub = BeamParameters(tip_mass=0.1), SpinUp(2.0, 15.0)
    small = BeamParameters(length=0.8, density=beam.density, area=beam.area / 100,
                           youngs_modulus=beam.youngs_modulus, second_moment=beam.second_moment / 1e4,
                           hub_radius=0.05, tip_mass=1e-4)
    small_hub = SpinUp(20.0, 1.5)
    assert scales.exudyn_step(small, small_hub) == pytest.approx(scales.exudyn_step(beam, hub) / 10)
    assert scales.output_step(small, small_hub, 3.0) == pytest.approx(scales.output_step(beam, hub, 30.0) / 10)
    assert scales.scales(small, small_hub).force == pytest.approx(scales.scales(beam, hub).force / 100)
    assert scales.scales(small, small_hub).omega_s == pytest.approx(10 * scales.scales(beam, hub).omega_s)
    assert math.isinf(scales.excitation_frequency(ConstantRate(1.0)))
