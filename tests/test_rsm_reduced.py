"""Reduced basis of the linear model (models/rsm_reduced.py): accuracy against the full model.

Tolerances come from measurements on Fig. 4 (SpinUp(2, 15), n = 20) against the full model
at Radau rtol 1e-10 (see ``rsm_linear.simulate``): with modes >= 2 the reduced model at
rtol 1e-10 is within 9.7e-8 (eta_B) and 1.5e-7 (xi_B) of the peak, m = 1 within 2.3e-6 and
4.9e-6; at the default rtol 1e-7 both models carry ~3e-6 of integration error.
"""

from __future__ import annotations

import numpy as np
import pytest

from models.integrators import solvers
from models import rsm_matrices
from models import BeamParameters, rsm_linear, simulate
from models.hub import SpinUp
from models.rsm_reduced import reduce

FIG4 = SpinUp(2.0, 15.0)
END = 8.0  # s: the first half of the ramp, past 3 periods of the first bending mode


def _error(result, reference):
    return tuple(
        np.abs(getattr(result, name) - getattr(reference, name)).max() / np.abs(getattr(reference, name)).max()
        for name in ("tip_transverse", "tip_axial")
    )


@pytest.fixture(scope="module")
def reference():
    return rsm_linear.simulate(BeamParameters(), FIG4, END, rtol=1e-10)


def test_reduced_matches_full_model_and_improves_with_modes(reference):
    beam = BeamParameters()
    errors = {m: _error(rsm_linear.simulate(beam, FIG4, END, modes=m, rtol=1e-10), reference) for m in (1, 2, 4)}
    # measured over these 8 s (eta_B / xi_B): m = 1: 2.3e-6 / 2.8e-6; m = 2: 2.1e-8 / 2.1e-7;
    # m = 4: 1.7e-8 / 1.4e-7
    eta4, axial4 = errors[4]
    assert eta4 < 5e-8 and axial4 < 3e-7, errors
    assert errors[1][0] > errors[2][0] > 0 and errors[1][1] > errors[2][1] > errors[4][1], errors
    assert errors[1][0] > 10 * eta4


def test_default_tolerance_reduced_within_integration_error(reference):
    result = simulate("rsm", BeamParameters(), FIG4, END, modes=4)
    assert result.status == "ok" and result.time.size == reference.time.size
    eta, axial = _error(result, reference)
    # measured: 1.3e-6, 3.1e-7 (the full model at rtol 1e-7: 1.2e-6, 1.8e-7)
    assert eta < 5e-6 and axial < 1e-6, (eta, axial)
    stats = result.solver_stats
    assert stats["modes"] == 4 and stats["basis_size"] == 14
    assert stats["highest_frequency"] == pytest.approx(99.07, abs=0.01)


def test_full_basis_reproduces_full_model_to_round_off():
    """modes = 3n is eq. (28) in modal coordinates, a linear change of variables; RK4 at the
    same step is covariant under it, so only round-off separates the two (measured 8.6e-12 and
    1.1e-11 of the peaks after 15 000 steps)."""
    beam = BeamParameters()
    hub = SpinUp(2.0, 1.0)
    full = rsm_linear.simulate(beam, hub, 1.5, segments=6, method="rk4")
    reduced = rsm_linear.simulate(beam, hub, 1.5, segments=6, method="rk4", modes=18)
    assert reduced.solver_stats["basis_size"] == 18  # every correction is in the span
    assert reduced.solver_stats["step_size"] == pytest.approx(full.solver_stats["step_size"], rel=1e-9)
    for name in ("tip_transverse", "tip_axial"):
        a, b = getattr(full, name), getattr(reduced, name)
        assert np.abs(a - b).max() < 1e-10 * np.abs(a).max(), name
    # Radau controls the error in other coordinates, so only to its tolerance
    radau = rsm_linear.simulate(beam, hub, 1.5, segments=6, modes=18)
    assert np.abs(radau.tip_transverse - full.tip_transverse).max() < 1e-5 * np.abs(full.tip_transverse).max()


def test_basis_is_built_from_the_assembled_model():
    beam = BeamParameters()
    rsm = rsm_matrices.assemble(beam, 8)
    red = reduce(beam, 8, 3, rsm_linear.DEFAULT_TERMS)
    B = red.basis
    M, K = np.diag(rsm.mass), rsm.stiffness.toarray()
    assert np.allclose(B.T @ M @ B, np.eye(red.basis_size), atol=1e-10)
    ritz = B.T @ K @ B
    assert np.allclose(ritz, np.diag(np.diag(ritz)), atol=1e-8 * np.abs(ritz).max())
    assert np.allclose(np.diag(ritz)[:3], red.frequencies**2, rtol=1e-10)
    # the load vectors' static responses are in the span
    for load in (rsm.centrifugal_load, rsm.inertial_load):
        static = np.linalg.solve(K, load)
        coeff = B.T @ M @ static
        assert np.linalg.norm(B @ coeff - static) < 1e-9 * np.linalg.norm(static)


def test_full_state_maps_back_to_eq_28():
    """The reduced problem's state map gives v, v' that satisfy eq. (28)'s kinematics: the tip
    rows of v equal the sampled outputs."""
    beam = BeamParameters()
    problem = rsm_linear.ode_problem(beam, 20, FIG4, 2.0, modes=4)
    for solver in solvers(problem):
        while solver.status == "running":
            solver.step()
    v, vd = problem.state(solver.y)
    rsm = rsm_matrices.assemble(beam, 20)
    eta, xi = problem.outputs(solver.y)
    assert rsm.tip_transverse_row @ v == pytest.approx(eta, rel=1e-12)
    assert rsm.tip_axial_row @ v == pytest.approx(xi, rel=1e-12)
    assert vd.shape == v.shape == (rsm.size,)


@pytest.mark.parametrize("bad", [0, -1, 61, 2.0, True, "4"])
def test_bad_modes_raise_naming_the_field(bad):
    with pytest.raises(ValueError, match=r"simulate\.modes = .*integer in 1\.\.60"):
        rsm_linear.simulate(BeamParameters(), FIG4, 1.0, modes=bad)


def test_modes_none_is_the_full_model_unchanged():
    beam = BeamParameters()
    a = rsm_linear.simulate(beam, FIG4, 2.0, segments=4)
    b = rsm_linear.simulate(beam, FIG4, 2.0, segments=4, modes=None)
    assert np.array_equal(a.tip_transverse, b.tip_transverse) and np.array_equal(a.tip_axial, b.tip_axial)
    assert "modes" not in b.solver_stats


def test_reduced_model_diverges_like_the_full_one():
    beam = BeamParameters()
    hub = SpinUp(4.0, 4.0)
    full = rsm_linear.simulate(beam, hub, 4.0)
    red = rsm_linear.simulate(beam, hub, 4.0, modes=4)
    assert full.status == red.status == "diverged"
    assert red.diverged_at == pytest.approx(full.diverged_at, abs=1e-4)
    assert np.all(np.isfinite(red.tip_transverse)) and np.abs(red.tip_transverse).max() <= beam.length


def test_sparse_and_dense_reductions_agree(monkeypatch):
    """Large n reduces with shift-invert Lanczos and a sparse factorisation (linear cost).

    Its modes satisfy K^-1 M phi = phi / omega^2 to 1e-10 (the shift-inverted form, well
    conditioned for the lowest modes). Dense eigh on the full pencil is accurate only to
    eps |K| / |M| in omega^2, about 2e-6 relative for omega_1 at n = 240 (measured 2.0e-6):
    the two agree to that, and the sparse modes are the accurate ones.
    """
    from scipy.sparse.linalg import splu

    from models import rsm_reduced

    beam, n = BeamParameters(), 240  # 720 coordinates: above DENSE_SIZE (300)
    rsm_reduced.reduce.cache_clear()
    sparse = rsm_reduced.reduce(beam, n, 4, rsm_linear.DEFAULT_TERMS)
    monkeypatch.setattr(rsm_reduced, "DENSE_SIZE", 10**6)
    rsm_reduced.reduce.cache_clear()
    dense = rsm_reduced.reduce(beam, n, 4, rsm_linear.DEFAULT_TERMS)
    rsm_reduced.reduce.cache_clear()
    rsm = rsm_matrices.assemble(beam, n)
    inverse = splu(rsm.stiffness.tocsc()).solve(rsm.mass[:, None] * sparse.modal_basis)
    expected = sparse.modal_basis / sparse.frequencies**2
    assert np.abs(inverse - expected).max() < 1e-10 * np.abs(expected).max()
    np.testing.assert_allclose(sparse.frequencies, dense.frequencies, rtol=1e-5)
    overlap = np.abs(np.einsum("ij,i,ij->j", sparse.modal_basis, rsm.mass, dense.modal_basis))
    np.testing.assert_allclose(overlap, 1.0, atol=1e-6)
