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


def test_a_solve_that_returns_success_before_the_end_is_failed_not_ok(monkeypatch):
    """Exudyn can return 'solved' short of the end time (an interrupt it caught itself): such a
    run is ``failed`` with a message saying where it stopped, never an ``ok`` cut short."""
    from models import exudyn_common

    solve = exudyn_common._solve
    monkeypatch.setattr(exudyn_common, "_solve", lambda model, hub, end, *rest: solve(model, hub, end / 2, *rest))
    cut = exudyn_chain.simulate(BeamParameters(), FIG4, 2.0, segments=4)
    assert cut.status == "failed" and "before the end time 2 s" in cut.message, cut.message
    assert cut.time[-1] == pytest.approx(1.0)


class _OwnProfile:
    """A profile with no ``angle_with``: its angle is set by the pre-step function each step."""

    def __init__(self, hub):
        self.angle, self.angular_velocity, self.angular_acceleration = hub.angle, hub.angular_velocity, \
            hub.angular_acceleration
        self.max_rate = hub.max_rate


def test_the_symbolic_hub_angle_is_the_profile_s_and_drives_the_chain_as_the_pre_step_offset_does():
    """theta(t) handed to Exudyn as a symbolic offset (``prescribe_angle``) is hub.py's formula
    (evaluated at the ramp, its end and after it), and a chain driven by it equals one whose
    offset the pre-step function sets (a profile without ``angle_with``)."""
    from models.exudyn_common import SYMBOLIC
    from models.hub import ConstantRate

    import exudyn as exu

    for hub in (FIG4, SpinUp(-1.5, 2.0, 0.4), ConstantRate(0.7)):
        for t in (0.0, 0.3, 2.0, 7.5, 15.0, 15.2, 40.0):
            assert hub.angle_with(exu.symbolic.Real(t), SYMBOLIC).Evaluate() == pytest.approx(hub.angle(t), rel=1e-14,
                                                                                                abs=1e-14)
    beam, hub = BeamParameters(), SpinUp(2.0, 1.0)
    symbolic = exudyn_chain.simulate(beam, hub, 1.5, segments=4)
    # an own profile has no scales for the defaults: the same step, output step and Newton tolerance given
    stats = symbolic.solver_stats
    stepped = exudyn_chain.simulate(beam, _OwnProfile(hub), 1.5, float(symbolic.time[1] - symbolic.time[0]),
                                    segments=4, step=stats["step_size"], newton_tolerance=stats["newton_tolerance"])
    assert symbolic.status == stepped.status == "ok"
    peak = np.abs(stepped.tip_transverse).max()
    np.testing.assert_allclose(symbolic.tip_transverse, stepped.tip_transverse, rtol=0, atol=1e-9 * peak)
