"""The Exudyn step's Python call (models/exudyn_common.py): a hub profile with a closed form drives
the hub through Exudyn's symbolic offset function, one without it from the Python pre-step
function, and both give the same run: results to round-off, the divergence stop, the step budget."""

from __future__ import annotations

import numpy as np
import pytest

import models
from models import exudyn_ancf, exudyn_chain
from models.beam import BeamParameters
from models.exudyn_common import hub_offset_function, new_system
from models.hub import NUMPY, ClosedFormAngle, ConstantRate, SpinUp

#: A short ramp (a third of the first period): it excites the beam within a short run.
SHORT_RAMP = SpinUp(final_rate=2.0, ramp_time=0.65)
OPTIONS = {"chain": {"segments": 20, "step": 0.01}, "ancf": {"elements": 8, "step": 0.01}}


class PythonDriven(SpinUp):
    """``SpinUp`` without its closed form (None blocks a protocol's method): the Python path."""

    angle_expression = None

    def angle(self, t):
        return SpinUp.angle_expression(self, np.asarray(t, dtype=float), NUMPY)


def python_driven(hub: SpinUp) -> PythonDriven:
    return PythonDriven(hub.final_rate, hub.ramp_time, hub.initial_rate)


def test_only_a_profile_with_a_closed_form_gets_a_symbolic_offset():
    _, mbs = new_system()
    assert isinstance(SHORT_RAMP, ClosedFormAngle) and isinstance(ConstantRate(1.0), ClosedFormAngle)
    assert not isinstance(python_driven(SHORT_RAMP), ClosedFormAngle)
    assert hub_offset_function(mbs, python_driven(SHORT_RAMP)) is None
    beam = BeamParameters()
    assert exudyn_chain.build(beam, 4, SHORT_RAMP).hub.offset_function is not None
    assert exudyn_ancf.build(beam, python_driven(SHORT_RAMP), elements=2).hub.offset_function is None


@pytest.mark.parametrize("hub", [SpinUp(2.0, 15.0), SHORT_RAMP, SpinUp(3.0, 2.0, initial_rate=1.0),
                                 SpinUp(-1.5, 4.0), ConstantRate(1.7)], ids=repr)
def test_the_symbolic_offset_is_the_profiles_angle(hub):
    """Exudyn evaluates theta(t) from hub.py's formula: the same numbers (C++'s cos may differ from
    numpy's in the last bit), on the ramp, at its end and after it."""
    _, mbs = new_system()
    offset = hub_offset_function(mbs, hub)
    ramp = getattr(hub, "ramp_time", 1.0)
    times = np.concatenate([np.linspace(0.0, 3 * ramp, 301), [ramp, np.nextafter(ramp, 0.0), 1e-7]])
    symbolic = np.array([offset.Evaluate(mbs, float(t), 0, 0.0) for t in times])
    np.testing.assert_allclose(symbolic, hub.angle(times), rtol=4e-16, atol=1e-300)
    assert symbolic[0] == 0.0


@pytest.mark.parametrize("model", ["chain", "ancf"])
@pytest.mark.parametrize("hub", [SHORT_RAMP, SpinUp(2.0, 15.0)], ids=["short-ramp", "fig4"])
def test_symbolic_and_python_offset_give_the_same_run(model, hub):
    symbolic = models.simulate(model, BeamParameters(), hub, 1.5, 0.01, **OPTIONS[model])
    python = models.simulate(model, BeamParameters(), python_driven(hub), 1.5, 0.01, **OPTIONS[model])
    assert symbolic.status == python.status == "ok"
    assert symbolic.steps == python.steps == 150
    assert symbolic.solver_stats == python.solver_stats
    np.testing.assert_array_equal(symbolic.time, python.time)
    for output in ("tip_transverse", "tip_axial"):
        a, b = getattr(symbolic, output), getattr(python, output)
        assert np.abs(b).max() > 0.0
        assert np.abs(a - b).max() <= 1e-10 * np.abs(b).max(), output


@pytest.mark.parametrize("model", ["chain", "ancf"])
def test_the_divergence_stop_is_that_of_the_python_path(model):
    """A bound the short ramp passes: both stop at the same sample, after the same steps."""
    threshold = 0.02
    runs = [models.simulate(model, BeamParameters(), hub, 3.0, 0.01, divergence_threshold=threshold,
                            **OPTIONS[model]) for hub in (SHORT_RAMP, python_driven(SHORT_RAMP))]
    symbolic, python = runs
    assert symbolic.status == python.status == "diverged"
    assert symbolic.diverged_at == python.diverged_at
    assert 0.0 < symbolic.diverged_at < 3.0
    assert symbolic.message == python.message
    assert symbolic.steps == python.steps
    assert abs(symbolic.tip_transverse[-1]) > threshold >= np.abs(symbolic.tip_transverse[:-1]).max()
    assert symbolic.time[-1] == pytest.approx(symbolic.diverged_at, abs=1e-9)


@pytest.mark.parametrize("model", ["chain", "ancf"])
def test_the_step_budget_is_that_of_the_python_path(model):
    runs = [models.simulate(model, BeamParameters(), hub, 3.0, 0.01, max_steps=40, **OPTIONS[model])
            for hub in (SHORT_RAMP, python_driven(SHORT_RAMP))]
    symbolic, python = runs
    assert symbolic.status == python.status == "failed"
    assert symbolic.steps == python.steps == 40
    assert symbolic.message == python.message
    assert symbolic.message.startswith("stopped after max_steps = 40 steps at t = 0.4 s")
    assert symbolic.solver_stats["max_steps_reached"] is True
    np.testing.assert_allclose(symbolic.tip_transverse, python.tip_transverse, rtol=0, atol=1e-10 * np.abs(
        python.tip_transverse).max())
