"""The exact propagation of constant-rate phases (models/exact.py) against Radau and closed forms."""

import numpy as np
import pytest

import models
from models import BeamParameters, ConstantRate, SpinUp, exact, rsm_linear

BEAM = BeamParameters()


def _pair(model, hub, end, segments, initial_state):
    """The exact method (its ramp collocated at the output step) and Radau at rtol 1e-10."""
    return [models.simulate(model, BEAM, hub, end, 0.005, segments=segments, initial_state=initial_state, **options)
            for options in ({"step": 0.005}, {"method": "radau", "rtol": 1e-10})]


def _relative(a, b, output):
    count = min(a.time.size, b.time.size)
    x, y = getattr(a, output)[:count], getattr(b, output)[:count]
    return float(np.abs(x - y).max() / np.abs(y).max())


@pytest.mark.parametrize("hub, end, segments, initial_state", [
    (ConstantRate(2.0), 0.1, 2, "rest"),  # a step of the centrifugal load: every axial mode rings
    (SpinUp(-3.0, 0.2, initial_rate=-1.0), 0.6, 4, "steady"),  # a ramp by Radau, then the exact phase
])
def test_the_exact_phase_is_radau_at_its_tightest_tolerance(hub, end, segments, initial_state):
    """Within 1e-9 of the peak of Radau at rtol 1e-10 (the issue's bound), both outputs of
    rsm-stiffened (measured 1e-11 and below)."""
    fast, reference = _pair("rsm-stiffened", hub, end, segments, initial_state)
    assert fast.status == reference.status == "ok"
    assert "exact_condition" in fast.solver_stats and fast.solver_stats["exact_condition"] < exact.COND_LIMIT
    for output in ("tip_transverse", "tip_axial"):
        assert _relative(fast, reference, output) < 1e-9, output
    assert fast.steps < reference.steps / 10  # the constant phase is one step, not the ringing's thousands


def test_past_the_critical_rate_the_divergence_times_agree():
    """The paper's model driven past theta'_cr (2.95 rad/s on this beam at n = 4) from its steady
    state at 2 rad/s: the time the tip passes L in the exact phase after the ramp, a root of
    the propagated state, agrees with Radau's to 1e-9 s (measured 2e-14 s)."""
    hub = SpinUp(3.2, 0.5, initial_rate=2.0)
    assert rsm_linear.critical_rate(BEAM, 4) < 3.2
    fast, reference = _pair("rsm", hub, 30.0, 4, "steady")
    assert fast.status == reference.status == "diverged" and fast.diverged_at > hub.ramp_time
    assert fast.diverged_at == pytest.approx(reference.diverged_at, abs=1e-9)
    assert abs(max(abs(fast.tip_transverse[-1]), abs(fast.tip_axial[-1]))) <= BEAM.length


def test_a_decomposition_past_the_condition_limit_falls_back_to_radau(monkeypatch):
    monkeypatch.setattr(exact, "COND_LIMIT", 1.0)
    run = models.simulate("rsm", BEAM, ConstantRate(1.0), 0.05, 0.01, segments=2, rtol=1e-8)
    radau = models.simulate("rsm", BEAM, ConstantRate(1.0), 0.05, 0.01, segments=2, rtol=1e-8, method="radau")
    assert run.solver_stats["exact_condition"] > 1.0
    np.testing.assert_array_equal(run.tip_transverse, radau.tip_transverse)
    assert run.steps == radau.steps


def test_exact_lti_is_the_closed_form_including_a_singular_matrix():
    """An undamped oscillator with a constant load, and A = 0 (phi1(0) = 1: y = y0 + b t)."""
    omega, load = 3.0, 2.0
    matrix = np.array([[0.0, 1.0], [-omega**2, 0.0]])
    solver = exact.ExactLTI(None, 0.0, np.array([0.5, 0.0]), 2.0, exact.Decomposition(matrix),
                            load=np.array([0.0, load]))
    solver.step()
    t = np.linspace(0.0, 2.0, 7)
    static = load / omega**2
    np.testing.assert_allclose(solver.dense_output()(t)[0], static + (0.5 - static) * np.cos(omega * t),
                               rtol=0, atol=1e-14)
    assert solver.t == 2.0 and solver.status == "finished"
    still = exact.ExactLTI(None, 1.0, np.array([1.0, -1.0]), 3.0, exact.Decomposition(np.zeros((2, 2))),
                           load=np.array([0.5, 2.0]))
    still.step()
    np.testing.assert_allclose(still.y, [2.0, 3.0], rtol=0, atol=1e-15)


def test_long_phases_are_sampled_in_blocks_and_a_reduced_basis_is_not_exact(monkeypatch):
    run = models.simulate("rsm", BEAM, SpinUp(1.0, 0.5), 50.0, 0.005, segments=2)
    assert run.time.size > 2 * exact.BLOCK and run.solver_stats["exact_condition"] < exact.COND_LIMIT
    monkeypatch.setattr(exact, "BLOCK", run.time.size)
    whole = models.simulate("rsm", BEAM, SpinUp(1.0, 0.5), 50.0, 0.005, segments=2)
    np.testing.assert_allclose(run.tip_transverse, whole.tip_transverse, rtol=0, atol=1e-14 * BEAM.length)
    with pytest.raises(ValueError, match=r"simulate.modes = 4: the reduced basis is integrated by method 'radau' "
                                         r"or 'rk4', not 'exact'"):
        models.simulate("rsm", BEAM, ConstantRate(1.0), 1.0, segments=4, modes=4, method="exact")
    assert models.simulate("rsm", BEAM, ConstantRate(1.0), 0.1, segments=4, modes=4).solver_stats["modes"] == 4


def _relative_both(a, b):
    return max(_relative(a, b, "tip_transverse"), _relative(a, b, "tip_axial"))


def test_the_collocated_ramp_converges_at_its_order_and_meets_radau():
    """The short ramp (t_f = 0.65 s, rsm-stiffened): steps halved from 0.13 s converge with an
    observed order between 4 and 8 on both outputs (measured 4.5 to 7); the default step is
    within 1e-6 of the peak of a fine collocation, and that within 1e-9 of Radau at 1e-10."""
    hub = SpinUp(2.0, 0.65)

    def run(**options):
        return models.simulate("rsm-stiffened", BEAM, hub, 0.65, 0.01, **options)

    levels = [run(step=h) for h in (0.13, 0.065, 0.0325, 0.01625)]
    changes = [_relative_both(coarse, fine) for coarse, fine in zip(levels, levels[1:])]
    orders = [np.log2(a / b) for a, b in zip(changes, changes[1:])]
    assert all(4.0 < p < 8.0 for p in orders), orders
    fine = run(step=0.005)
    default = run()
    assert default.solver_stats["collocation_step"] == pytest.approx(0.08)
    assert _relative_both(default, fine) < 1e-6
    assert _relative_both(fine, run(method="radau", rtol=1e-10)) < 1e-9


def test_a_ramp_the_collocation_cannot_take_goes_on_with_radau_and_says_so():
    """A spin-up to 20 rad/s in 2 s (the remainder's rate terms too large for the sweeps at the
    default step): Radau takes over the ramp, the stats say from when and why, and the run is
    Radau's."""
    hub = SpinUp(20.0, 2.0)
    run = models.simulate("rsm-stiffened", BEAM, hub, 2.5, 0.01, segments=4)
    radau = models.simulate("rsm-stiffened", BEAM, hub, 2.5, 0.01, segments=4, method="radau")
    (why,) = run.solver_stats["radau_after_collocation"]
    assert why.startswith("from t = 0 s: the collocation's fixed-point sweeps did not settle")
    assert run.status == radau.status and run.diverged_at == radau.diverged_at
    with pytest.raises(ValueError, match=r"simulate.step = -1.0: must be > 0 s"):
        models.simulate("rsm", BEAM, SpinUp(2.0, 0.65), 1.0, step=-1.0)


def test_a_bad_collocation_step_is_refused_and_other_methods_warn_of_it():
    with pytest.raises(ValueError, match=r"simulate.step = -1.0: must be > 0 s"):
        models.simulate("rsm", BEAM, SpinUp(2.0, 0.65), 1.0, step=-1.0)
    with pytest.warns(UserWarning, match="step has no effect with method='radau'"):
        models.simulate("rsm", BEAM, ConstantRate(0.5), 0.02, segments=2, method="radau", step=0.1)
