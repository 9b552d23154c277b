"""The assembled linear models against the paper's energies (16) and (21) and the exact joint kinematics, independently."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from scipy.integrate import cumulative_simpson

from energies import angular_momentum, geometric_potential, kinetic_energy, potential_energy
from models import rsm_matrices
from models import BeamParameters, rotating_continuum, segment_data
from models import rsm_linear, rsm_stiffened
from models.hub import SpinUp
from models.integrators import integrate

#: (beam, n) pairs.
CASES = [
    (BeamParameters(), 1),
    (BeamParameters(), 2),
    (BeamParameters(), 5),
    (BeamParameters(tip_mass=0.7), 5),
    (BeamParameters(tip_mass=0.3, hub_radius=0.0), 3),
]


def _case_id(case) -> str:
    beam, n = case
    return f"n{n}-mT{beam.tip_mass}-R{beam.hub_radius}"


def _hessian_of_quadratic(f, size: int) -> np.ndarray:
    """Hessian of a quadratic form f(x) = x^T H x / 2 by polarization (exact)."""
    eye = np.eye(size)
    diag = np.array([f(eye[i]) for i in range(size)])
    H = np.empty((size, size))
    for i in range(size):
        for j in range(size):
            H[i, j] = f(eye[i] + eye[j]) - diag[i] - diag[j]
    return H


@pytest.mark.parametrize("case", CASES, ids=_case_id)
def test_stiffness_is_hessian_of_potential_energy(case):
    beam, n = case
    seg = segment_data(beam, n)
    rsm = rsm_matrices.assemble(beam, n)
    H = _hessian_of_quadratic(lambda v: potential_energy(seg, v), rsm.size)
    K = rsm.stiffness.toarray()
    assert np.abs(K - H).max() <= 1e-9 * np.abs(H).max()
    assert np.allclose(K, K.T, rtol=0, atol=1e-9 * np.abs(K).max())


def test_interior_blocks_match_printed_eqs_33_34_36():
    beam, n = BeamParameters(), 6
    seg = segment_data(beam, n)
    K = rsm_matrices.assemble(beam, n).stiffness.toarray()
    cp, cq, cr = seg.axial_stiffness[0], seg.transverse_stiffness[0], seg.rotational_stiffness[0]
    l = seg.length[0]  # interior segments: l_{i-1} = l_i, arms l/2
    K11 = np.array([[cp, 0, 0], [0, cq, l / 2 * cq], [0, l / 2 * cq, cr + l**2 / 4 * cq]])
    K12 = np.array([[-cp, 0, 0], [0, -cq, l / 2 * cq], [0, -l / 2 * cq, l**2 / 4 * cq - cr]])
    K22 = np.array([[cp, 0, 0], [0, cq, -l / 2 * cq], [0, -l / 2 * cq, l**2 / 4 * cq + cr]])
    # segment 2 (dofs 3:6) gets K22 from joint 2 and K11 from joint 3; joint 3 couples 2-3
    assert np.allclose(K[3:6, 3:6], K22 + K11, rtol=1e-12)
    assert np.allclose(K[3:6, 6:9], K12, rtol=1e-12)


def _lagrange_residual(seg, v, vd, vdd, rate, accel, h=1e-3, potential=None):
    """d/dt dT/dv' - dT/dv + dPi/dv by central differences; ``potential(v, rate)`` is Pi
    (default eq. 21, free of the rate).

    T is a polynomial of degree <= 2 in each perturbation used below and Pi is
    quadratic, so every central difference is exact up to rounding.
    """
    if potential is None:
        def potential(q, w):
            return potential_energy(seg, q)
    size = v.size
    eye = np.eye(size)

    def momentum(q, qd, w):
        return np.array(
            [(kinetic_energy(seg, q, qd + h * e, w) - kinetic_energy(seg, q, qd - h * e, w)) / (2 * h) for e in eye]
        )

    d = 1e-3
    dp_dt = (momentum(v + d * vd, vd + d * vdd, rate + d * accel) - momentum(v - d * vd, vd - d * vdd, rate - d * accel)) / (2 * d)
    dT_dv = np.array(
        [(kinetic_energy(seg, v + h * e, vd, rate) - kinetic_energy(seg, v - h * e, vd, rate)) / (2 * h) for e in eye]
    )
    dPi_dv = np.array([(potential(v + h * e, rate) - potential(v - h * e, rate)) / (2 * h) for e in eye])
    return dp_dt - dT_dv + dPi_dv


@pytest.mark.parametrize("case", CASES[1:], ids=_case_id)
def test_equations_of_motion_are_lagranges_equations(case):
    """Eq. (28) as assembled gives v'' for which Lagrange's equations (22)-(24) of T and Pi hold."""
    beam, n = case
    seg = segment_data(beam, n)
    rsm = rsm_matrices.assemble(beam, n)
    rng = np.random.default_rng(7)
    for _ in range(4):
        v = rng.normal(scale=1e-2, size=rsm.size)
        vd = rng.normal(scale=1e-1, size=rsm.size)
        rate, accel = rng.uniform(-3, 3), rng.uniform(-2, 2)
        vdd = rsm_matrices.equations(beam, n, rsm_linear.DEFAULT_TERMS).acceleration(v, vd, rate, accel)
        residual = _lagrange_residual(seg, v, vd, vdd, rate, accel)
        scale = np.abs(rsm.stiffness @ v).max()
        assert np.abs(residual).max() <= 1e-7 * scale


def test_energy_balance_along_trajectory():
    """T + Pi changes by the work of the driving hub, W = int theta' dH (Fig. 4, w_f = 2)."""
    beam, n = BeamParameters(), 20
    hub = SpinUp(final_rate=2.0, ramp_time=15.0)
    seg = segment_data(beam, n)
    N = rsm_matrices.assemble(beam, n).size
    times = np.linspace(0.0, 30.0, 3001)
    problem = rsm_linear.ode_problem(beam, n, hub, times[-1], rtol=1e-9)
    run = integrate(dataclasses.replace(problem, outputs=lambda y: y), times, bound=np.inf)
    assert run.status == "ok"
    rate, accel = hub.angular_velocity(times), hub.angular_acceleration(times)
    v, vd = run.outputs[:, :N], run.outputs[:, N:]
    energy = np.array(
        [kinetic_energy(seg, v[k], vd[k], rate[k]) + potential_energy(seg, v[k]) for k in range(times.size)]
    )
    H = np.array([angular_momentum(seg, v[k], vd[k], rate[k]) for k in range(times.size)])
    # int theta' dH, integrated by parts so that only H is needed
    work = rate * H - rate[0] * H[0] - cumulative_simpson(accel * H, x=times, initial=0.0)
    imbalance = np.abs(energy - energy[0] - work).max() / np.abs(work).max()
    assert imbalance < 1e-6, imbalance


@pytest.mark.parametrize("case", CASES, ids=_case_id)
def test_axial_force_is_the_centrifugal_tension(case):
    """n_i (S5): the static axial force of each joint per squared rate equals c_p p_i of the
    stretch K^-1 f_c and the continuum's tension P(x)/W^2 at the joint (exact for the
    piecewise lumped masses)."""
    beam, n = case
    rsm = rsm_matrices.assemble(beam, n)
    seg = rsm.segments
    stretch = np.linalg.solve(rsm.stiffness.toarray(), rsm.centrifugal_load)[0::3]
    springs = seg.axial_stiffness * np.diff(np.r_[0.0, stretch])
    tension = rotating_continuum.tension_per_rate_squared(beam, seg.joint_position - beam.hub_radius)
    np.testing.assert_allclose(rsm.axial_force, springs, rtol=1e-9)
    np.testing.assert_allclose(rsm.axial_force, tension, rtol=1e-12)


@pytest.mark.parametrize("case", CASES, ids=_case_id)
def test_geometric_stiffness_is_hessian_of_the_exact_joint_kinematics(case):
    """K_G / theta'^2 is the Hessian of sum_i n_i p_i(v) with the exact axial joint
    displacement p_i of tests/energies.py (rigid-body positions, no expansion)."""
    beam, n = case
    seg = segment_data(beam, n)
    rsm = rsm_matrices.assemble(beam, n)
    H = _hessian_of_quadratic(lambda v: geometric_potential(seg, rsm.axial_force, v, 1.0), rsm.size)
    KG = rsm.geometric_stiffness.toarray()
    assert np.abs(KG - H).max() <= 1e-6 * np.abs(H).max()
    assert np.allclose(KG, KG.T, rtol=0, atol=1e-12 * np.abs(KG).max())


@pytest.mark.parametrize("case", CASES[1:], ids=_case_id)
def test_stiffened_equations_are_lagranges_equations(case):
    """rsm-stiffened's v'' satisfies Lagrange's equations of T (16) and Pi (21) plus the
    geometric potential theta'^2 sum n_i p_i^(2) of the exact joint kinematics; the check
    is on the scale of the geometric force, which is what the paper's model leaves out."""
    beam, n = case
    seg = segment_data(beam, n)
    rsm = rsm_matrices.assemble(beam, n)
    eq = rsm_matrices.equations(beam, n, rsm_stiffened.DEFAULT_TERMS)

    def potential(q, rate):
        return potential_energy(seg, q) + geometric_potential(seg, rsm.axial_force, q, rate)

    rng = np.random.default_rng(11)
    for _ in range(4):
        v = rng.normal(scale=1e-2, size=rsm.size)
        vd = rng.normal(scale=1e-1, size=rsm.size)
        rate, accel = rng.uniform(1, 4), rng.uniform(-2, 2)
        vdd = eq.acceleration(v, vd, rate, accel)
        residual = _lagrange_residual(seg, v, vd, vdd, rate, accel, potential=potential)
        geometric = rate**2 * np.abs(rsm.geometric_stiffness @ v).max()
        assert np.abs(residual).max() <= 1e-4 * geometric
        # without K_G the residual is the geometric force itself
        paper = rsm_matrices.equations(beam, n, rsm_linear.DEFAULT_TERMS).acceleration(v, vd, rate, accel)
        assert np.abs(_lagrange_residual(seg, v, vd, paper, rate, accel, potential=potential)).max() > 0.5 * geometric
