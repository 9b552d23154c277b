"""Hard cases of the linear model: near the critical rate, an abrupt spin-up followed by a
long undamped run, and extreme tip masses."""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from energies import jacobi_integral
from models.integrators import solvers
from models import rsm_matrices
from models import BeamParameters, continuum, rsm_linear
from models.hub import SpinUp

# ---------------------------------------------------------------- near the critical rate

#: 30 s: the ramp (15 s) and 15 s at the final rate. Measured with the full model: the
#: 1.02 theta'_cr runs reach the bound L = 8 m at 14.94 s (m_T = 0) and 15.42 s (0.5 kg),
#: so half of the constant-rate phase is margin; the 0.98 runs peak at 1.36 m and 1.99 m.
NEAR_CRITICAL_END = 30.0


@pytest.mark.parametrize("tip_mass", [0.0, 0.5])
def test_near_critical_bounded_below_diverged_above(tip_mass):
    """w_f = 0.98, 1.02, 1.05, 1.1 theta'_cr on SpinUp(w_f, 15 s), full model (0.1-0.25 s a
    run, no need for the reduced basis). Measured diverged_at, m_T = 0: 14.943, 13.556,
    12.455 s; m_T = 0.5 kg: 15.420, 13.892, 12.715 s."""
    beam = BeamParameters(tip_mass=tip_mass)
    critical = rsm_linear.critical_rate(beam, 20)
    below = rsm_linear.simulate(beam, SpinUp(0.98 * critical, 15.0), NEAR_CRITICAL_END)
    assert below.status == "ok" and below.time[-1] == pytest.approx(NEAR_CRITICAL_END)
    assert np.abs(below.tip_transverse).max() < 0.3 * beam.length
    times = []
    for factor in (1.02, 1.05, 1.1):
        above = rsm_linear.simulate(beam, SpinUp(factor * critical, 15.0), NEAR_CRITICAL_END)
        assert above.status == "diverged", factor
        assert np.all(np.isfinite(above.tip_transverse)) and np.abs(above.tip_transverse).max() <= beam.length
        times.append(above.diverged_at)
    assert times[0] > times[1] > times[2], times


# ---------------------------------------------------- abrupt spin-up and a long free run

ABRUPT = SpinUp(0.5, 0.5)
LONG_END = 600.5  # s: 600 s at the constant rate after the 0.5 s spin-up
LONG_MODES = 4  # the configuration we would choose: eta_B within 3e-7 of the peak (docstring of simulate)


def _long_run():
    """Step the reduced model's solver (the one ``simulate`` uses) and record the step times
    and the free-vibration energy E_vib of the full coordinates every 50 steps."""
    beam = BeamParameters()
    rate = ABRUPT.final_rate
    rsm = rsm_matrices.assemble(beam, 20)
    seg = rsm.segments
    # relative equilibrium (K - W^2 M_m) v_eq = W^2 f_c; K, M_m, f_c are checked against Pi and T
    # by tests/test_rsm_equations.py, and E_vib itself is written from energies.py alone
    v_eq = spsolve(
        (rsm.stiffness - rate**2 * sp.diags_array(rsm.centrifugal_mass)).tocsc(),
        rate**2 * rsm.centrifugal_load,
    )
    h_eq = jacobi_integral(seg, v_eq, np.zeros(rsm.size), rate)
    problem = rsm_linear.ode_problem(beam, 20, ABRUPT, LONG_END, modes=LONG_MODES)
    steps, energies = [0.0], []
    for solver in solvers(problem):  # the ramp, then the constant rate
        while solver.status == "running":
            solver.step()
            steps.append(solver.t)
            if solver.t >= ABRUPT.ramp_time and (not energies or len(steps) % 50 == 0 or solver.status != "running"):
                v, vd = problem.state(solver.y)
                energies.append((solver.t, jacobi_integral(seg, v, vd, rate) - h_eq))
        assert solver.status == "finished"
    return np.array(steps), np.array(energies)


@pytest.fixture(scope="module")
def long_run():
    return _long_run()


@pytest.mark.slow
def test_abrupt_spin_up_long_run_conserves_free_vibration_energy(long_run):
    """SpinUp(0.5, 0.5) and 600 s at 0.5 rad/s, reduced basis m = 4, Radau rtol 1e-7.

    For a constant rate the Jacobi integral h = T2 - T0 + Pi (tests/energies.py) is
    conserved by the exact solution, so E_vib = h(v, v') - h(v_eq, 0) should stay at its
    value after the spin-up. Measured: E_vib(t_f) = 4.60 J, drift
    max_t |E_vib(t) - E_vib(t_f)| / E_vib(t_f) = 3.8e-7 over 600 s (bound: 1e-2)."""
    _, energies = long_run
    e0 = energies[0, 1]
    drift = np.abs(energies[:, 1] - e0).max() / e0
    print(f"E_vib(t_f) = {e0:.4f} J, relative drift over {energies[-1, 0] - energies[0, 0]:.1f} s: {drift:.2e}")
    assert energies[-1, 0] == pytest.approx(LONG_END)
    assert e0 > 1.0  # the abrupt start leaves a real free vibration (4.6 J)
    assert drift < 1e-5  # measured 3.8e-7: a gross loss would show far before 1 %


@pytest.mark.slow
def test_abrupt_spin_up_long_run_has_no_step_size_collapse(long_run):
    """Smallest accepted step over the constant-rate phase against the periods the reduced
    model contains. The fastest retained motion is mode m = 4, T_4 = 2 pi / 99.07 = 0.063 s;
    an order-5 method following it at rtol 1e-7 needs about a dozen steps a period
    (the test prints the smallest, median and largest step).
    A step below T_4/50 would mean the integrator follows something faster than anything
    the model retains: the full model here steps at 2.6e-4 s = T_4/240, tracking the
    undamped axial ringing at up to 24 900 rad/s. Relative to the first bending period
    T_1 = 2.16 s the bound is T_1/1700. The step must also not shrink as the run goes on."""
    steps, _ = long_run
    h = np.diff(steps)
    start = steps[:-1]
    constant = h[(start >= ABRUPT.ramp_time) & (steps[1:] < LONG_END)]  # the last step is cut to end_time
    period_m = 2 * np.pi / 99.06696826953215
    print(f"constant-rate phase: {constant.size} steps, min {constant.min():.3e} s, median {np.median(constant):.3e} s")
    assert constant.min() > period_m / 50
    first, last = constant[: constant.size // 6], constant[-constant.size // 6 :]
    assert last.min() > 0.5 * first.min() and np.median(last) > 0.8 * np.median(first)


# ------------------------------------------------------------------- extreme tip masses

TIP_MASSES = (1e-6, 0.1, 0.5, 5.0)


def test_critical_rate_follows_continuum_for_extreme_tip_masses():
    """theta'_cr at n = 20 against the clamped-free continuum with a tip mass. Measured
    relative differences +5.6e-4, +4.7e-4, +2.7e-4, +4.7e-5 for 1e-6, 0.1, 0.5, 5 kg (the
    segment model's O(1/n^2) error shrinks as the tip mass dominates the beam's 1.6 kg)."""
    rsm = [rsm_linear.critical_rate(BeamParameters(tip_mass=m), 20) for m in TIP_MASSES]
    cont = [continuum.critical_rate(BeamParameters(tip_mass=m)) for m in TIP_MASSES]
    for mass, a, c in zip(TIP_MASSES, rsm, cont):
        assert a == pytest.approx(c, rel=1e-3), mass
    assert all(x > y for x, y in zip(rsm, rsm[1:])), rsm
    assert all(x > y for x, y in zip(cont, cont[1:])), cont


@pytest.mark.parametrize("tip_mass", [1e-6, 5.0])
def test_extreme_tip_mass_runs_ok_below_critical(tip_mass):
    """SpinUp(0.8 theta'_cr, 30 s), 45 s. The ramp must be slow against the first period:
    with 5 kg that is 2 pi / 0.79 = 8 s, and a 5 s ramp drives the linear model past L
    (measured: diverged). Measured peaks |eta_B|: 0.24 m (1e-6 kg), 0.80 m (5 kg)."""
    beam = BeamParameters(tip_mass=tip_mass)
    critical = rsm_linear.critical_rate(beam, 20)
    result = rsm_linear.simulate(beam, SpinUp(0.8 * critical, 30.0), 45.0)
    assert result.status == "ok" and result.time[-1] == pytest.approx(45.0)
    peak = np.abs(result.tip_transverse).max()
    assert 0 < peak < 0.2 * beam.length
