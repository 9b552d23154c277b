"""Hard cases for the Exudyn models (chain, ancf) and checks of their energy diagnostics
(models/exudyn_energy.py).

Energy checks independent of the diagnostics' own formulas: the rest state in a rotating
frame (H = -W^2 I_O / 2 with I_O from segment_data or rho A, R, L, m_T), the chain's T, L_z
and V against the paper's eqs. (16), (21) (tests/energies.py), the ANCF strain energy
against closed forms and Exudyn's own strain/curvature outputs, and the balance
dH/dt = -theta_ddot L_z over a spin-up.

Hard cases, each shortened where the issue allows (said at each test); measured values
(2-core machine) are quoted beside the asserts.
"""

from __future__ import annotations

import math
import time
from functools import lru_cache

import exudyn as exu
import numpy as np
import pytest

import energies
from models import exudyn_ancf, exudyn_beam2d, exudyn_chain, rsm_linear, scales, simulate
from models.beam import BeamParameters
from models.exudyn_energy import EnergyRecorder, rest_jacobi_integral, simulate_with_energy
from models.hub import ConstantRate, SpinUp
from models.segments import segment_data

MODELS = ("chain", "ancf", "beam2d")


def relative_difference(a: np.ndarray, b: np.ndarray) -> float:
    """max_t |a - b| / max_t |b|."""
    return float(np.abs(a - b).max() / np.abs(b).max())


# --------------------------------------------------------------------------------------
# Energy diagnostics


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("tip_mass", [0.0, 0.5])
def test_rest_in_rotating_frame_gives_minus_half_w2_io(name, tip_mass):
    """At t = 0 the beam is undeformed and at rest in the frame turning at W:
    T = W^2 I_O / 2, L_z = W I_O, V = 0, T_rel = 0, H = -W^2 I_O / 2."""
    beam, rate = BeamParameters(tip_mass=tip_mass), 1.3
    result, energy = simulate_with_energy(name, beam, ConstantRate(rate), 0.05)
    assert result.status == "ok"
    expected = rest_jacobi_integral(name, beam, rate)
    inertia = -2 * expected / rate**2
    assert energy.jacobi_integral[0] == pytest.approx(expected, rel=1e-12)
    assert energy.kinetic_energy[0] == pytest.approx(0.5 * rate**2 * inertia, rel=1e-12)
    assert energy.angular_momentum[0] == pytest.approx(rate * inertia, rel=1e-12)
    assert abs(energy.relative_kinetic_energy[0]) < 1e-12 * abs(expected)
    assert abs(energy.elastic_energy[0]) < 1e-12 * abs(expected)
    np.testing.assert_array_equal(energy.time, result.time)


def _chain_state(beam: BeamParameters, v: np.ndarray, vdot: np.ndarray, rate: float):
    """Chain model (n = len(v) / 3) at theta = 0 with the paper's coordinates v = [xi~_i, eta_i,
    phi_i] and rates vdot relative to the frame turning at ``rate``, written into Exudyn's state."""
    n = v.size // 3
    model = exudyn_chain.build(beam, n, ConstantRate(0.0))
    mbs, data = model.mbs, segment_data(beam, n)
    q = mbs.systemData.GetODE2Coordinates()
    qdot = mbs.systemData.GetODE2Coordinates_t()
    for i, node in enumerate(model.energy_terms.nodes):
        k = mbs.GetNodeODE2Index(node)
        xi, eta = data.com_position[i] + v[3 * i], v[3 * i + 1]
        q[k : k + 3] = v[3 * i : 3 * i + 3]
        qdot[k] = vdot[3 * i] - eta * rate  # inertial velocity at theta = 0
        qdot[k + 1] = vdot[3 * i + 1] + xi * rate
        qdot[k + 2] = vdot[3 * i + 2] + rate
    mbs.systemData.SetODE2Coordinates(q)
    mbs.systemData.SetODE2Coordinates_t(qdot)
    return model


def test_chain_terms_equal_the_papers_energies_for_a_small_deformation():
    """T and L_z of eq. (16) exactly; V of the connectors equals Pi of eq. (21) up to the
    second-order geometric terms the linear Pi leaves out (relative size ~ the joint
    rotations, 1e-6 here)."""
    beam, n = BeamParameters(tip_mass=0.3), 6
    rng = np.random.default_rng(1)
    v = 1e-6 * rng.standard_normal(3 * n)
    vdot = 1e-2 * rng.standard_normal(3 * n)
    rate = 0.7
    model = _chain_state(beam, v, vdot, rate)
    terms = model.energy_terms(model.mbs)
    data = segment_data(beam, n)
    assert terms.kinetic_energy == pytest.approx(energies.kinetic_energy(data, v, vdot, rate), rel=1e-12)
    assert terms.angular_momentum == pytest.approx(
        energies.angular_momentum(data, v, vdot, rate), rel=1e-12
    )
    paper = energies.potential_energy(data, v)
    assert terms.elastic_energy == pytest.approx(paper, rel=1e-4)
    assert terms.relative_kinetic_energy(rate) == pytest.approx(
        energies.kinetic_energy(data, v, vdot, 0.0), rel=1e-9
    )


def test_chain_spring_forces_equal_the_connector_force_outputs():
    """Zero damping: (f, m) = k (Delta p, theta) is the connector's ForceLocal/TorqueLocal,
    so V = 1/2 sum f . Delta p + m . theta of the connectors' outputs."""
    beam = BeamParameters()  # n = 5: 15 coordinates
    rng = np.random.default_rng(2)
    model = _chain_state(beam, 1e-3 * rng.standard_normal(15), np.zeros(15), 0.0)
    mbs, terms = model.mbs, model.energy_terms
    deformation = terms.spring_deformation(mbs)
    work = 0.0
    for k, connector in enumerate(terms.connectors):
        force = np.asarray(mbs.GetObjectOutput(connector, exu.OutputVariableType.ForceLocal))
        torque = np.asarray(mbs.GetObjectOutput(connector, exu.OutputVariableType.TorqueLocal))
        np.testing.assert_allclose(force[:2], terms.stiffness[k, :2] * deformation[k, :2], rtol=1e-12)
        assert torque[2] == pytest.approx(terms.stiffness[k, 2] * deformation[k, 2], rel=1e-12)
        work += force[:2] @ deformation[k, :2] + torque[2] * deformation[k, 2]
    assert terms(mbs).elastic_energy == pytest.approx(0.5 * work, rel=1e-12)


def _ancf_state(beam: BeamParameters, elements: int, shape):
    """ANCF model at theta = 0 with node positions and slopes set by ``shape(s)`` ->
    (x, y, x', y') at arc coordinate s from the clamp."""
    model = exudyn_ancf.build(beam, ConstantRate(0.0), elements=elements)
    mbs = model.mbs
    reference = mbs.systemData.GetODE2Coordinates(configuration=exu.ConfigurationType.Reference)
    q = mbs.systemData.GetODE2Coordinates()
    for k, node in enumerate(model.energy_terms.nodes):
        i = mbs.GetNodeODE2Index(node)
        q[i : i + 4] = np.asarray(shape(k * beam.length / elements)) - reference[i : i + 4]
    mbs.systemData.SetODE2Coordinates(q)
    return model


def test_ancf_strain_energy_of_uniform_stretch_and_cubic_bending():
    """eps uniform: V = EA eps^2 L / 2 (to round-off). Cantilever cubic w = a (3 s^2 L - s^3)
    (exact in the cubic elements): V = 6 EI a^2 L^3, up to the axial term of order
    (w')^2 EA / EI relative (< 1e-4 at 1e-4 m tip deflection)."""
    beam = BeamParameters(tip_mass=0.2)
    R, L = beam.hub_radius, beam.length
    stretch = 1e-4
    model = _ancf_state(beam, 4, lambda s: (R + (1 + stretch) * s, 0.0, 1 + stretch, 0.0))
    assert model.energy_terms(model.mbs).elastic_energy == pytest.approx(
        0.5 * beam.axial_stiffness * stretch**2 * L, rel=1e-9
    )
    a = 1e-4 / (2 * L**3)
    model = _ancf_state(
        beam, 4, lambda s: (R + s, a * (3 * s**2 * L - s**3), 1.0, a * (6 * s * L - 3 * s**2))
    )
    bending = 6 * beam.bending_stiffness * a**2 * L**3
    assert model.energy_terms(model.mbs).elastic_energy == pytest.approx(bending, rel=1e-4)


def test_ancf_strain_and_curvature_equal_exudyn_outputs_at_the_gauss_points():
    beam = BeamParameters()
    elements = 3
    rng = np.random.default_rng(3)
    offsets = 1e-2 * rng.standard_normal((elements + 1, 4))
    R, h = beam.hub_radius, beam.length / elements
    model = _ancf_state(
        beam, elements, lambda s: np.array([R + s, 0.0, 1.0, 0.0]) + offsets[round(s / h)]
    )
    mbs, terms = model.mbs, model.energy_terms
    strain, curvature = terms.strain_and_curvature(mbs)
    bodies = [k for k in range(mbs.systemData.NumberOfObjects())
              if mbs.GetObject(k)["objectType"] == "ANCFCable2D"]
    assert len(bodies) == elements
    for points, values, variable in [
        (terms.AXIAL_POINTS, strain, exu.OutputVariableType.StrainLocal),
        (terms.BENDING_POINTS, curvature, exu.OutputVariableType.CurvatureLocal),
    ]:
        u = (np.polynomial.legendre.leggauss(points)[0] + 1) / 2
        for e, body in enumerate(bodies):
            exudyn = [float(np.ravel(mbs.GetObjectOutputBody(body, variable, [x * h, 0.0, 0.0]))[0])
                      for x in u]
            np.testing.assert_allclose(values[e], exudyn, rtol=1e-9, atol=1e-14)


@pytest.mark.parametrize("name", MODELS)
def test_spin_up_changes_h_by_minus_integral_of_theta_ddot_lz(name):
    """dH/dt = -theta_ddot L_z while the hub accelerates (Fig. 4 ramp, first 20 s):
    measured 1.7e-5 (chain) and 1.8e-5 (ancf) of the integral's peak (83 J).
    The recorder leaves the result bit for bit unchanged."""
    hub, beam = SpinUp(2.0, 15.0), BeamParameters()
    result, energy = simulate_with_energy(name, beam, hub, 20.0)
    plain = simulate(name, beam, hub, 20.0)
    np.testing.assert_array_equal(result.tip_transverse, plain.tip_transverse)
    np.testing.assert_array_equal(result.tip_axial, plain.tip_axial)
    assert result.status == "ok" and len(energy.time) == len(result.time)
    rate = -hub.angular_acceleration(energy.time) * energy.angular_momentum
    work = np.concatenate([[0.0], np.cumsum(0.5 * (rate[1:] + rate[:-1]) * np.diff(energy.time))])
    change = energy.jacobi_integral - energy.jacobi_integral[0]
    assert np.abs(change - work).max() < 1e-4 * np.abs(work).max()


@pytest.mark.parametrize("name", MODELS)
def test_recorder_samples_both_neighbours_of_output_times_off_the_step_grid(name):
    """Step 0.007 s, output every 0.05 s: each output time lies between two evaluated
    steps at most one step apart, and no more than 2 steps per output time are evaluated."""
    recorder = EnergyRecorder()
    step = 0.007
    module = {"chain": exudyn_chain, "ancf": exudyn_ancf, "beam2d": exudyn_beam2d}[name]
    result = module.simulate(BeamParameters(), SpinUp(1.0, 1.0), 1.0, 0.05, step=step, energy_recorder=recorder,
                             **({"segments": 4} if name == "chain" else {}))
    assert result.status == "ok"
    samples = recorder.sample_times
    assert len(samples) <= 2 * len(result.time)
    right = np.searchsorted(samples, result.time - 1e-12)
    assert np.all(right < len(samples))
    exact = np.isclose(samples[right], result.time, rtol=0, atol=1e-9)
    left = np.where(exact, right, right - 1)
    assert np.all(left >= 0)
    assert np.all(samples[right] - samples[left] <= step * (1 + 1e-9))
    energy = recorder.series(result.time)
    assert len(energy.time) == len(result.time)


# --------------------------------------------------------------------------------------
# Abrupt spin-up, then a long undamped run


ABRUPT = SpinUp(final_rate=0.5, ramp_time=0.5)
LONG_END = 600.5


@pytest.mark.slow
@pytest.mark.parametrize("name", MODELS)
def test_abrupt_spin_up_and_long_undamped_run_conserve_the_jacobi_integral(name):
    """t_f = 0.5 s, then 600 s at 0.5 rad/s undamped (eta_B swings ~1.6 m of L = 8 m,
    ~280 periods): no step reduction, and max_{t >= t_f} |H(t) - H(t_f)| over the free
    vibration energy, estimated as max_{t >= t_f} T_rel (the vibration energy at each pass
    through equilibrium; the centrifugal static deflection is small, so this is close but
    the true vibration energy is larger: an overestimate of the drift), below 1 %.

    Generalized-alpha rho_inf = 0.7, h = 0.01 s: measured drift 9.5e-4 (chain n = 20) and
    8.8e-4 (ANCF 8 elements), nearly all of it a slow loss (H(end) - H(t_f) = -9.4e-4 and
    -8.8e-4): the integrator's numerical damping at h omega_1 = 0.03. Output every 0.1 s
    (the energy is sampled there; every step is taken at 0.01 s, the step this drift is quoted for)."""
    result, energy = simulate_with_energy(name, BeamParameters(), ABRUPT, LONG_END, 0.1, step=0.01)
    assert result.status == "ok"
    # 600.5 / 0.01 rounds up to 60051 steps of 0.0099998 s (exudyn_common's step count).
    assert abs(result.steps - round(LONG_END / 0.01)) <= 1
    assert result.solver_stats["step_reductions"] == 0
    assert result.solver_stats["newton_failures"] == 0
    free = energy.time >= ABRUPT.ramp_time - 1e-9
    H, T_rel = energy.jacobi_integral[free], energy.relative_kinetic_energy[free]
    drift = np.abs(H - H[0]).max() / T_rel.max()
    assert drift < 1e-2
    # The vibration does not die out either (undamped): the last 100 s swing as the first.
    late = result.time > LONG_END - 100
    early = (result.time > ABRUPT.ramp_time) & (result.time < ABRUPT.ramp_time + 100)
    late_peak = np.abs(result.tip_transverse[late]).max()
    assert late_peak > 0.98 * np.abs(result.tip_transverse[early]).max()


# --------------------------------------------------------------------------------------
# High spin


@lru_cache(maxsize=None)
def high_spin(name: str, final_rate: float):
    return simulate(name, BeamParameters(), SpinUp(final_rate, 15.0), 30.0)


@pytest.mark.parametrize("final_rate", [10.0, 20.0])
def test_high_spin_chain_and_ancf_stay_bounded_and_agree(final_rate):
    """SpinUp(w_f, 15), 30 s, default discretisations (chain n = 20, ANCF 8 elements).
    Measured max|eta_chain - eta_ancf| / max|eta_ancf|: 0.15 % (w_f = 10), 1.06 % (20);
    axial 0.10 %, 0.19 %; peaks eta_B 1.08 m, 1.60 m; no step reduction."""
    chain, ancf = high_spin("chain", final_rate), high_spin("ancf", final_rate)
    for result in (chain, ancf):
        assert result.status == "ok", f"{result.model}: {result.message}"
        assert result.solver_stats["step_reductions"] == 0
        assert np.abs(result.tip_transverse).max() < BeamParameters().length / 2
    np.testing.assert_array_equal(chain.time, ancf.time)
    assert relative_difference(chain.tip_transverse, ancf.tip_transverse) < 0.02
    assert relative_difference(chain.tip_axial, ancf.tip_axial) < 0.02


# --------------------------------------------------------------------------------------
# Heavy and very light tip mass


@pytest.mark.parametrize("tip_mass", [5.0, 1e-6])
def test_heavy_and_very_light_tip_mass_run_and_agree(tip_mass):
    """SpinUp(0.8 theta'_cr, 15), 30 s, with theta'_cr of the linear model for that tip
    mass (0.786 rad/s at 5 kg, 2.912 at 1e-6 kg). Measured chain vs ANCF: eta_B 0.050 %
    and 0.052 % of its peak (1.56 m, 0.348 m), axial 0.14 % and 0.047 %; asserted with
    a margin of about 4: 0.2 % and 0.5 %."""
    beam = BeamParameters(tip_mass=tip_mass)
    hub = SpinUp(0.8 * rsm_linear.critical_rate(beam, 20), 15.0)
    chain = simulate("chain", beam, hub, 30.0)
    ancf = simulate("ancf", beam, hub, 30.0)
    for result in (chain, ancf):
        assert result.status == "ok", f"{result.model}: {result.message}"
        assert result.solver_stats["step_reductions"] == 0
    assert relative_difference(chain.tip_transverse, ancf.tip_transverse) < 2e-3
    assert relative_difference(chain.tip_axial, ancf.tip_axial) < 5e-3


# --------------------------------------------------------------------------------------
# Fine discretisation


FINE_WINDOW = 5.0  # s of Fig. 4 (SpinUp(2, 15)); the full 30 s would cost 6 times more
FINE_BUDGET = 30.0  # s of solve wall time per fine window (measured 1.2 s and 0.16 s)


def test_fine_discretisation_runs_and_converges():
    """Chain n = 320 and ANCF 64 elements on the first 5 s of Fig. 4: both ok, solved well
    within the budget (measured 1.2 s and 0.16 s), and closer to each other than the
    default pair (measured 1.1e-6 against 2.3e-4 of the eta_B peak)."""
    hub = SpinUp(2.0, 15.0)
    coarse_chain = simulate("chain", BeamParameters(), hub, FINE_WINDOW)
    coarse_ancf = simulate("ancf", BeamParameters(), hub, FINE_WINDOW)
    fine_chain = simulate("chain", BeamParameters(), hub, FINE_WINDOW, segments=320)
    fine_ancf = simulate("ancf", BeamParameters(), hub, FINE_WINDOW, elements=64)
    for result in (coarse_chain, coarse_ancf, fine_chain, fine_ancf):
        assert result.status == "ok", f"{result.model}: {result.message}"
        assert result.solver_stats["step_reductions"] == 0
    for result in (fine_chain, fine_ancf):
        assert result.wall_time_s + result.build_time_s < FINE_BUDGET
    coarse = relative_difference(coarse_chain.tip_transverse, coarse_ancf.tip_transverse)
    fine = relative_difference(fine_chain.tip_transverse, fine_ancf.tip_transverse)
    assert fine < coarse / 10
    assert relative_difference(fine_chain.tip_axial, fine_ancf.tip_axial) < relative_difference(
        coarse_chain.tip_axial, coarse_ancf.tip_axial
    )


# --------------------------------------------------------------------------------------
# Runs that cannot proceed


#: The runs below use the step 0.01 s of the paper's beam at 2 rad/s, far too coarse for
#: 200 rad/s, so that they exercise the failure paths (the physics default step would
#: resolve them: ``test_physics_step_resolves_a_fast_spin_up``).
COARSE = 0.01

EXTREME = {
    # case: (hub, end time s, options, the status both models must end with)
    # The tangential load of the 2 s ramp to 200 rad/s folds the beam back: |eta_B| > L.
    "wf200-ramp2": (SpinUp(200.0, 2.0), 3.0, {"step": COARSE}, "diverged"),
    # The same with the divergence check out of the way: Newton fails, 10 halvings, failed.
    "wf200-ramp2-no-threshold": (SpinUp(200.0, 2.0), 3.0, {"step": COARSE, "divergence_threshold": 1e6}, "failed"),
    # A 200 rad/s step load without step reduction: the first step fails.
    "step-200-fixed-step": (ConstantRate(200.0), 1.0, {"step": COARSE, "adaptive_step": False}, "failed"),
    # A 10 s step (the whole spin-up in 1.5 steps).
    "huge-step": (SpinUp(200.0, 15.0), 30.0, {"step": 10.0, "divergence_threshold": 1e6}, "failed"),
}


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("case", list(EXTREME))
def test_extreme_runs_end_with_a_status_finite_series_and_a_reason(name, case):
    hub, end_time, options, status = EXTREME[case]
    start = time.perf_counter()
    result, energy = simulate_with_energy(name, BeamParameters(), hub, end_time, **options)
    assert time.perf_counter() - start < 30.0
    assert result.status == status, result.message
    assert result.message
    assert len(result.time) >= 1 and result.time[-1] < end_time
    for series in (result.tip_transverse, result.tip_axial, energy.jacobi_integral,
                   energy.relative_kinetic_energy):
        assert np.all(np.isfinite(series))
    if status == "diverged":
        assert result.diverged_at is not None and math.isfinite(result.diverged_at)
    else:
        assert "Exudyn solver stopped at t =" in result.message


def test_physics_step_resolves_a_fast_spin_up():
    """The ``wf200-ramp2-no-threshold`` case at the physics default step
    (``models.scales.exudyn_step``: 200 steps of the stiffened first period at 200 rad/s)
    instead of 0.01 s: ANCF runs to the end without a Newton failure. (The chain, whose
    joints then turn by tens of degrees, still fails at this step; at default settings the
    runner refines its step on such a failure.)"""
    hub = SpinUp(200.0, 2.0)
    result = simulate("ancf", BeamParameters(), hub, 3.0, divergence_threshold=1e6)
    assert result.status == "ok", result.message
    assert result.solver_stats["step_size"] == pytest.approx(scales.exudyn_step(BeamParameters(), hub))
    assert result.solver_stats["step_size"] < COARSE / 10
    assert result.solver_stats["newton_failures"] == 0
