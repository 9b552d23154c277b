"""Exudyn rigid segment chain (models/exudyn_chain.py): the tip point, the divergence stop."""

from __future__ import annotations

import numpy as np
import pytest

from models import exudyn_chain
from models.beam import BeamParameters
from models.hub import SpinUp
from models.segments import segment_data

FIG4 = SpinUp(final_rate=2.0, ramp_time=15.0)


@pytest.mark.parametrize("tip_mass", [0.0, 0.5])
def test_tip_point_starts_at_the_free_end(tip_mass):
    """B sits tip_offset beyond the mass centre of segment n (eq. 5 with m_T, errata 2)."""
    beam = BeamParameters(tip_mass=tip_mass)
    model = exudyn_chain.build(beam, 20, FIG4)
    x, y = model.mbs.GetSensorValues(model.tip_sensor)[:2]
    assert x == pytest.approx(segment_data(beam, 20).tip_position, abs=1e-12)
    assert x == pytest.approx(beam.hub_radius + beam.length, abs=1e-12)
    assert y == 0.0


def test_divergence_threshold_stops_where_eta_crosses_it():
    beam = BeamParameters()  # n = 20, the default
    threshold = 0.01
    full = exudyn_chain.simulate(beam, FIG4, 12.0)
    stopped = exudyn_chain.simulate(beam, FIG4, 12.0, divergence_threshold=threshold)
    first = full.time[np.argmax(np.abs(full.tip_transverse) > threshold)]
    assert full.status == "ok"
    assert stopped.status == "diverged"
    assert stopped.diverged_at == pytest.approx(first, abs=1e-9)
    assert stopped.time[-1] == pytest.approx(first, abs=1e-9)
    assert abs(stopped.tip_transverse[-1]) > threshold
    before = full.tip_transverse[: len(stopped.time)]
    np.testing.assert_allclose(stopped.tip_transverse, before, atol=1e-12)
