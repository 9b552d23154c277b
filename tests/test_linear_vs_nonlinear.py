"""The hand-assembled linear model against the Exudyn chain: agreement where stiffening is
negligible, divergence of the linear model (only) beyond theta'_cr."""

from __future__ import annotations

import numpy as np
import pytest

import models
from models import BeamParameters, rsm_linear
from models.hub import SpinUp


def test_slow_spin_up_linear_and_chain_agree():
    """w_f = 0.3 rad/s is a tenth of theta'_cr: the geometric stiffening, of relative size
    (w/omega_1)^2 ~ 1 %, moves eta_B by well under 1 % of its peak (measured 0.69 %)."""
    beam = BeamParameters()  # n = 20, the default
    hub = SpinUp(final_rate=0.3, ramp_time=15.0)
    linear = models.simulate("rsm", beam, hub, 30.0)
    chain = models.simulate("chain", beam, hub, 30.0)
    assert linear.status == chain.status == "ok"
    np.testing.assert_allclose(linear.time, chain.time)
    peak = np.abs(linear.tip_transverse).max()
    assert np.abs(linear.tip_transverse - chain.tip_transverse).max() < 0.01 * peak


def test_linear_model_is_the_small_rate_limit_of_the_chain():
    """Halving w_f quarters the stiffening: the linear-chain difference shrinks with it,
    so the agreement is the linear limit and not a coincidence of one scene."""
    beam = BeamParameters()
    gaps = []
    for w in (0.6, 0.3):
        hub = SpinUp(final_rate=w, ramp_time=15.0)
        linear = models.simulate("rsm", beam, hub, 20.0, segments=10)
        chain = models.simulate("chain", beam, hub, 20.0, segments=10, step=0.0025)
        gaps.append(np.abs(linear.tip_transverse - chain.tip_transverse).max() / np.abs(linear.tip_transverse).max())
    print(f"linear-chain gap at w_f = 0.6, 0.3 rad/s: {gaps}")
    assert gaps[1] < 0.4 * gaps[0], gaps


@pytest.mark.parametrize("final_rate", [4.0, 6.0, 10.0])
def test_linear_model_diverges_beyond_critical_rate(final_rate):
    beam = BeamParameters()
    result = rsm_linear.simulate(beam, SpinUp(final_rate, 15.0), 30.0)
    crossing = rsm_linear.critical_rate(beam, 20)
    assert final_rate > crossing
    assert result.status == "diverged"
    assert np.isfinite(result.tip_transverse).all()
