"""Public Python names removed without notice keep working for a release, with a FutureWarning."""

from __future__ import annotations

import dataclasses
import math
import pickle

import numpy as np
import pytest

from models import BeamParameters, SpinUp, continuum, rsm_linear, simulate

HUB = SpinUp(final_rate=1.0, ramp_time=1.0)


def test_beam_segments_warns_and_simulate_uses_it():
    with pytest.warns(FutureWarning, match=r"pass segments=8 to models.simulate"):
        beam = BeamParameters(tip_mass=0.1, segments=8)
    assert beam == BeamParameters(tip_mass=0.1)  # the physics only: the store's key is unchanged
    assert dataclasses.asdict(beam) == dataclasses.asdict(BeamParameters(tip_mass=0.1))
    old = simulate("rsm", beam, HUB, 2.0, output_step=0.1)
    assert old.solver_stats == simulate("rsm", BeamParameters(tip_mass=0.1), HUB, 2.0, output_step=0.1,
                                        segments=8).solver_stats
    np.testing.assert_array_equal(old.tip_transverse, simulate(
        "rsm", BeamParameters(tip_mass=0.1), HUB, 2.0, output_step=0.1, segments=8).tip_transverse)
    default = simulate("rsm", BeamParameters(tip_mass=0.1), HUB, 2.0, output_step=0.1)
    assert not np.array_equal(old.tip_transverse, default.tip_transverse)  # n = 8, not the default 20
    # the caller's own option wins, and the value survives a trip to a worker process
    np.testing.assert_array_equal(simulate("rsm", beam, HUB, 2.0, output_step=0.1, segments=20).tip_transverse,
                                  default.tip_transverse)
    assert pickle.loads(pickle.dumps(beam)).legacy_options == {"segments": 8}


def test_beam_elements_warns_and_is_checked():
    with pytest.warns(FutureWarning, match=r"BeamParameters\(elements=4\) is deprecated"):
        assert BeamParameters(elements=4).legacy_options == {"elements": 4}
    with pytest.raises(ValueError, match=r"BeamParameters.segments = 0: must be an integer >= 1"):
        BeamParameters(segments=0)
    assert BeamParameters().legacy_options == {}


def test_model_without_the_option_ignores_it():
    with pytest.warns(FutureWarning):
        beam = BeamParameters(elements=4)
    # rsm takes no 'elements': the beam's is not passed on (no unknown-option error)
    assert simulate("rsm", beam, HUB, 1.0, output_step=0.1).status == "ok"


def test_renamed_functions_warn_and_agree():
    beam = BeamParameters(tip_mass=0.1)
    with pytest.warns(FutureWarning, match=r"use models.rsm_linear.critical_rate"):
        assert rsm_linear.critical_speed(beam, 20) == rsm_linear.critical_rate(beam, 20)
    with pytest.warns(FutureWarning, match=r"use models.continuum.critical_rate"):
        assert continuum.critical_speed(beam) == continuum.critical_rate(beam)
    with pytest.warns(FutureWarning, match=r"beam.length / math.sqrt"):
        assert beam.slenderness == beam.length / math.sqrt(beam.second_moment / beam.area)
