"""Time integration of the linear model: the paper's Fig. 4 scenes and both integrators."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from models.integrators import solvers
from models import rsm_matrices
from models import BeamParameters, rsm_linear
from models.hub import ConstantRate, SpinUp
from validation.pipeline.summary import crosses_critical_at


@pytest.mark.parametrize("final_rate, status", [(1.0, "ok"), (2.0, "ok"), (4.0, "diverged")])
def test_fig4_bounded_below_critical_and_diverged_above(final_rate, status):
    beam = BeamParameters()
    result = rsm_linear.simulate(beam, SpinUp(final_rate, 15.0), 30.0, output_step=0.01)
    assert result.status == status
    assert np.all(np.isfinite(result.tip_transverse)) and np.all(np.isfinite(result.tip_axial))
    assert np.abs(result.tip_transverse).max() <= beam.length
    if status == "ok":
        assert result.time[-1] == pytest.approx(30.0) and result.time.size == 3001
        assert result.diverged_at is None
        # well below the bound: the response is a few tenths of a metre
        assert np.abs(result.tip_transverse).max() < 0.1 * beam.length
    else:
        # growth starts once the hub rate passes theta'_cr (at t = 9.29 s)
        crossing = crosses_critical_at(SpinUp(final_rate, 15.0), rsm_linear.critical_rate(beam, 20), 30.0)
        assert crossing < result.diverged_at < 15.0
        assert result.time[-1] <= result.diverged_at < result.time[-1] + 0.01


def test_response_grows_with_final_rate():
    beam = BeamParameters()
    peaks = [
        np.abs(rsm_linear.simulate(beam, SpinUp(w, 15.0), 30.0).tip_transverse).max() for w in (1.0, 2.0)
    ]
    assert peaks[1] > 2 * peaks[0]


@pytest.mark.slow
def test_rk4_agrees_with_radau():
    beam = BeamParameters()
    hub = SpinUp(2.0, 15.0)
    fast = rsm_linear.simulate(beam, hub, 2.0, method="radau", rtol=1e-10)
    rk4 = rsm_linear.simulate(beam, hub, 2.0, method="rk4")
    assert rk4.status == "ok"
    assert rk4.solver_stats["step_size"] == pytest.approx(rsm_linear.rk4_step(beam, 20))
    peak = np.abs(fast.tip_transverse).max()
    assert np.abs(rk4.tip_transverse - fast.tip_transverse).max() < 1e-6 * peak
    assert np.abs(rk4.tip_axial - fast.tip_axial).max() < 1e-6 * np.abs(fast.tip_axial).max()


@pytest.mark.slow
def test_rk4_and_radau_diverge_at_the_same_time():
    beam = BeamParameters()
    hub = SpinUp(4.0, 4.0)
    fast = rsm_linear.simulate(beam, hub, 4.0)
    rk4 = rsm_linear.simulate(beam, hub, 4.0, method="rk4")
    assert fast.status == rk4.status == "diverged"
    assert rk4.diverged_at == pytest.approx(fast.diverged_at, abs=1e-4)


def test_rk4_step_is_its_stability_limit():
    """Just below 2 sqrt(2)/omega_max RK4 stays bounded on the free vibration; just above it
    the highest mode blows up."""
    beam, n = BeamParameters(), 4
    limit = rsm_linear.rk4_step(beam, n, safety=1.0)
    rsm = rsm_matrices.assemble(beam, n)
    fun = next(solvers(rsm_linear.ode_problem(beam, n, ConstantRate(0.0), 1.0, method="rk4"))).fun
    N = rsm.size

    def energy(y):  # T + Pi of the free vibration, J
        return 0.5 * (y[N:] @ (rsm.mass * y[N:]) + y[:N] @ (rsm.stiffness @ y[:N]))

    y0 = np.random.default_rng(1).normal(scale=1e-6, size=2 * N)
    growth = {}
    for factor in (0.99, 1.02):
        solver = rsm_linear.RK4(fun, 0.0, y0, np.inf, step=factor * limit)
        for _ in range(300):
            solver.step()
        growth[factor] = energy(solver.y) / energy(y0)
    assert growth[0.99] <= 1.0 and growth[1.02] > 1e6, growth


def test_tip_response_before_any_load_is_zero():
    result = rsm_linear.simulate(BeamParameters(), SpinUp(2.0, 15.0), 0.05, output_step=0.01, segments=3)
    assert result.tip_transverse[0] == 0.0 and result.tip_axial[0] == 0.0


def test_static_centrifugal_stretch_matches_rotating_bar():
    """At a constant rate w the static solution of eq. (28), (K - w^2 M_m) v = w^2 f_c,
    stretches the tip by the closed form of a bar clamped at radius R,
    u(L) = rho w^2 L^2 (R/2 + L/3)/E (up to O(1/n^2) and the centrifugal softening,
    rho w^2 L^2/E ~ 1e-5)."""
    beam = BeamParameters()
    w = 2.0
    rsm = rsm_matrices.assemble(beam, 40)
    A = (rsm.stiffness - w**2 * sp.diags_array(rsm.centrifugal_mass)).tocsc()
    v = spsolve(A, w**2 * rsm.centrifugal_load)
    exact = beam.density * w**2 * beam.length**2 * (beam.hub_radius / 2 + beam.length / 3) / beam.youngs_modulus
    assert rsm.tip_axial_row @ v == pytest.approx(exact, rel=1e-3)
    assert abs(rsm.tip_transverse_row @ v) < 1e-12


def test_a_ramp_of_any_length_is_integrated():
    """SpinUp(2, 1e-14): the ramp is a phase of its own (steps of at most t_f / RAMP_STEPS), so the
    rate jump is not stepped over. The response equals that of a 1e-9 s ramp (the impulsive
    limit; a step there took the hub's whole spin-up as a point, peak 4.7e-5 m instead of
    5.7 m), with both integrators."""
    beam = BeamParameters()
    peaks = {}
    for method, end in (("rk4", 0.3), ("radau", 0.02)):
        runs = [rsm_linear.simulate(beam, SpinUp(2.0, ramp), end, end / 30, segments=10, method=method,
                                    divergence_threshold=100.0)
                for ramp in (1e-14, 1e-9)]
        for run in runs:
            assert run.status == "ok"
        np.testing.assert_allclose(runs[0].tip_transverse, runs[1].tip_transverse, rtol=0, atol=1e-6 * np.abs(runs[1].tip_transverse).max())
        peaks[method] = runs[0]
    # the rigid-body rate jump: B starts moving at -w_f (r + L) in the rotating frame
    early = peaks["radau"]
    slope = (early.tip_transverse[1] - early.tip_transverse[0]) / (early.time[1] - early.time[0])
    assert slope == pytest.approx(-2.0 * (beam.hub_radius + beam.length), rel=2e-2)
    assert np.abs(peaks["rk4"].tip_transverse).max() > 5.0
