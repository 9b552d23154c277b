"""A hub driven by a torque: the linear models' coupled equations against Lagrange's equations
and the conservation laws, and every model against the rigid body and its own balances."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from energies import angular_momentum, geometric_potential, kinetic_energy, potential_energy
from models import BeamParameters, rsm_linear, rsm_stiffened, simulate
from models.hub_torque import TorqueHub
from models.integrators import integrate
from models.rsm_free_hub import FreeHub
from models.rsm_matrices import assemble, equations
from models.segments import segment_data

#: A short smooth pulse: ramped on over 0.5 s, held, ramped off by 2 s (N m).
PULSE = TorqueHub(20.0, (0.0, 0.5, 1.5, 2.0), (0.0, 5.0, 5.0, 0.0))
TORQUE_MODELS = ("rsm", "rsm-stiffened", "chain", "ancf", "beam2d")


def _hub_inertia(beam: BeamParameters, n: int, hub: TorqueHub) -> float:
    """J_hub plus segment 0 (the beam from r to r + L / 2n), written from the beam."""
    r = beam.hub_radius
    return hub.inertia + beam.density * beam.area * ((r + beam.length / (2 * n)) ** 3 - r**3) / 3


@pytest.mark.parametrize("terms", [rsm_linear.DEFAULT_TERMS, rsm_stiffened.DEFAULT_TERMS], ids=["rsm", "stiffened"])
def test_coupled_equations_are_lagranges_equations_in_v_and_theta(terms):
    """d/dt dL/dq' - dL/dq = Q for q = v (Q = 0) and q = theta (Q = tau), L = T (16) + the hub's
    1/2 J theta'^2 - Pi (21) (- the geometric potential for rsm-stiffened), written in
    tests/energies.py; v'' and theta'' from the model, derivatives by central differences."""
    beam, n = BeamParameters(tip_mass=0.1), 4
    seg, rsm = segment_data(beam, n), assemble(beam, n)
    free = FreeHub(beam, equations(beam, n, terms), PULSE)
    J0 = _hub_inertia(beam, n, PULSE)
    stiff = "stiffening" in terms

    def lagrangian(v, vd, rate):
        geometric = geometric_potential(seg, rsm.axial_force, v, rate) if stiff else 0.0
        return kinetic_energy(seg, v, vd, rate) + 0.5 * J0 * rate**2 - potential_energy(seg, v) - geometric

    rng = np.random.default_rng(3)
    N, h, d = rsm.size, 1e-4, 1e-3
    for _ in range(3):
        v, vd = rng.normal(scale=1e-2, size=N), rng.normal(scale=1e-1, size=N)
        rate, t = rng.uniform(0.5, 3.0), 1.0
        y = np.r_[v, vd, 0.0, rate]
        acc = free.rhs(t, y)
        vdd, thdd = acc[N:2 * N], acc[-1]

        def momenta(q, qd, w):
            eye = np.eye(N + 1)
            return np.array([(lagrangian(q, qd + h * e[:N], w + h * e[N]) - lagrangian(q, qd - h * e[:N], w - h * e[N]))
                             / (2 * h) for e in eye])

        dp_dt = (momenta(v + d * vd, vd + d * vdd, rate + d * thdd) - momenta(v - d * vd, vd - d * vdd, rate - d * thdd)) / (2 * d)
        dL_dq = np.array([(lagrangian(v + h * e, vd, rate) - lagrangian(v - h * e, vd, rate)) / (2 * h) for e in np.eye(N)])
        residual = dp_dt - np.r_[dL_dq, float(PULSE.torque_at(t))]
        scale = max(np.abs(rsm.stiffness @ v).max(), abs(float(PULSE.torque_at(t))))
        assert np.abs(residual).max() <= 1e-6 * scale, np.abs(residual).max() / scale


def test_momentum_and_energy_of_the_run_from_the_paper_energies():
    """Along a run of the paper's model, H = dT/d theta' (tests/energies.py plus the hub) changes
    by the torque's impulse and T + Pi by its work, in the energies of the paper, not the model's."""
    beam, n = BeamParameters(), 4
    seg = segment_data(beam, n)
    J0 = _hub_inertia(beam, n, PULSE)
    problem = rsm_linear.ode_problem(beam, n, PULSE, 3.0, method="radau", rtol=1e-9)
    times = np.linspace(0.0, 3.0, 601)
    run = integrate(dataclasses.replace(problem, outputs=lambda y: y), times, bound=np.inf)
    N = 3 * n
    v, vd, rate = run.outputs[:, :N], run.outputs[:, N:2 * N], run.outputs[:, -1]
    H = np.array([angular_momentum(seg, v[k], vd[k], rate[k]) for k in range(times.size)]) + J0 * rate
    E = np.array([kinetic_energy(seg, v[k], vd[k], rate[k]) + potential_energy(seg, v[k])
                  for k in range(times.size)]) + 0.5 * J0 * rate**2
    assert np.abs(H - PULSE.impulse(times)).max() < 1e-8 * np.abs(H).max()
    power = PULSE.torque_at(times) * rate
    work = np.r_[0.0, np.cumsum(0.5 * (power[1:] + power[:-1]) * np.diff(times))]
    assert np.abs(E - work).max() < 1e-5 * np.abs(E).max()


@pytest.mark.parametrize("model", TORQUE_MODELS)
def test_free_hub_conserves_angular_momentum_after_the_torque(model):
    """The linear models integrate H to Radau's tolerance; generalized-alpha does not conserve
    angular momentum exactly, but its drift after the pulse is its integration error: halving
    the step divides it by at least 3 (second order: 4)."""
    result = simulate(model, BeamParameters(), PULSE, 4.0)
    assert result.status == "ok", result.message
    assert result.hub_rate[-1] > 0 and np.all(np.diff(result.hub_angle) >= -1e-12)
    stats = result.solver_stats
    if model.startswith("rsm"):
        assert stats["angular_momentum_drift_free"] < 1e-9 and stats["angular_momentum_drift"] < 1e-9, stats
        return
    finer = simulate(model, BeamParameters(), PULSE, 4.0, step=stats["step_size"] / 2)
    assert 0 < finer.solver_stats["angular_momentum_drift_free"] < stats["angular_momentum_drift_free"] / 3, (
        stats["angular_momentum_drift_free"], finer.solver_stats["angular_momentum_drift_free"])


@pytest.mark.parametrize("model", TORQUE_MODELS)
def test_a_very_stiff_beam_follows_the_rigid_body(model):
    """theta'' = tau / (J_hub + J_beam), J_beam = rho A ((r + L)^3 - r^3) / 3 of the straight
    beam (its cross-section's rotary inertia, 3 k^2 / L^2 of it, is within the bound)."""
    paper = BeamParameters()
    beam = dataclasses.replace(paper, youngs_modulus=1e4 * paper.youngs_modulus)
    r, L = beam.hub_radius, beam.length
    J_beam = beam.density * beam.area * ((r + L) ** 3 - r**3) / 3
    hub = TorqueHub(J_beam, (0.0, 0.5, 1.5, 2.0), (0.0, 5.0, 5.0, 0.0))
    result = simulate(model, beam, hub, 2.0)
    rigid = hub.impulse(result.time) / (hub.inertia + J_beam)
    assert result.status == "ok", result.message
    assert np.abs(result.hub_rate - rigid).max() <= 1e-4 * rigid.max()


def test_floating_frame_refuses_a_torque_driven_hub():
    with pytest.raises(ValueError, match="not modelled by the floating frame"):
        simulate("ffrf", BeamParameters(), PULSE, 1.0)


def test_collocation_agrees_with_radau_within_its_step_estimate_and_floor():
    """The default integrator on a torque-driven hub (exponential collocation of the reduced
    equations) against the coupled equations' Radau at rtol 1e-8, n = 4 on the pulse: each
    output within the estimate of its step study (h, 2 h, 4 h: ``verification``'s knob of the
    collocation step) plus the floor of the fast modes taken on their slow manifold, which no
    step study sees (docs/free-hub.md: measured 1.5e-8 of the peak for eta_B and the hub, 4e-5
    for xi_B here); all within the verification bound; the angular momentum exact."""
    from validation.pipeline.verification import _COLLOCATION_STEP, grid_convergence

    beam, n, end = BeamParameters(), 4, 2.5
    runs = [simulate("rsm", beam, PULSE, end, segments=n, step=h) for h in (0.12, 0.24, 0.48)]
    reference = simulate("rsm", beam, PULSE, end, segments=n, method="radau", rtol=1e-8)
    assert runs[0].solver_stats["collocation_step"] == 0.12 and "radau_after_collocation" not in runs[0].solver_stats
    floor = {"tip_transverse": 1e-7, "tip_axial": 1e-4, "hub_rate": 1e-7, "hub_angle": 1e-7}
    for out, slow_manifold in floor.items():
        f1, f2, f3 = (getattr(r, out) for r in runs)
        peak = np.abs(f1).max()
        estimate, order, reason = grid_convergence(_COLLOCATION_STEP, f2 - f1, f3 - f2, peak)
        error = np.abs(f1 - getattr(reference, out)).max() / peak
        assert reason == "" and error <= estimate + slow_manifold and estimate < 1e-2, (out, error, estimate, order)
    assert runs[0].solver_stats["angular_momentum_drift"] < 1e-12
    # the energy balance is the trapezoidal rule's of the work on the outputs, as Radau's
    energy, radau = runs[0].solver_stats["energy_drift"], reference.solver_stats["energy_drift"]
    assert abs(energy - radau) <= 0.01 * radau and energy < 1e-4, (energy, radau)


def test_a_torque_switched_off_ends_its_phase_with_its_own_torque():
    """A stage at the end of a phase takes the torque from the left: with the torque stepped off
    at t_tau, H after it is the table's impulse to round-off (a stage taking the next row's
    torque would lose tau h of it)."""
    hub = TorqueHub.constant(20.0, 5.0, 1.0)
    result = simulate("rsm", BeamParameters(), hub, 2.0, segments=4)
    stats = result.solver_stats
    assert result.status == "ok" and stats["angular_momentum_drift"] < 1e-12, stats
