"""The paper's linear rigid segment model (RSM), eq. (28), integrated in time.

The matrices come from ``models.rsm_matrices`` (errata 2-4). Two integrators:

* ``method="radau"`` (default): SciPy's Radau IIA (order 5, L-stable) with the exact sparse
  Jacobian, because the axial joint springs make eq. (28) stiff (eigenfrequencies near
  1250 n rad/s against a bending response of a few rad/s). Error control per component,
  ``|e_k| <= atol_k + rtol |y_k|``, with ``atol`` scaled per coordinate
  (``rsm_matrices.absolute_tolerance``).
* ``method="rk4"``: the paper's fixed-step classical Runge-Kutta method at ``rk4_safety``
  times its stability limit 2 sqrt(2) / omega_max, kept to reproduce the paper's method.

``modes=m`` integrates the reduced basis of ``models.rsm_reduced`` instead of the 3n
coordinates (the m lowest clamped modes plus quasi-static corrections), because the full
model's undamped axial ringing after an abrupt start costs Radau steps of 1/omega_max.
Design notes and measurements: docs/design.md.
"""

from __future__ import annotations

import time as _time
import warnings
from typing import Callable

import numpy as np
import scipy.sparse as sp
from scipy.integrate import Radau
from scipy.sparse.linalg import eigsh

from models import rsm_reduced, scales
from models._checks import require_range
from models.beam import BeamParameters
from models.hub import HubProfile
from models.integrators import RK4, OdeProblem, integrate, phases
from models.result import SimulationResult
from models.rsm_matrices import LinearRSM, absolute_tolerance, assemble
from models.run_options import divergence_threshold as threshold_of, sample_times

METHODS = ("radau", "rk4")
DEFAULT_RTOL = 1e-7
DEFAULT_RK4_SAFETY = 0.9
#: Options of ``simulate`` (documented on ``models.simulate``).
OPTIONS = ("method", "rtol", "rk4_safety", "modes", "divergence_threshold")


def critical_speed(beam: BeamParameters) -> float:
    """Critical hub rate theta'_cr in rad/s where K - theta'^2 M_m is singular (eq. 33 bis).

    M_m is only semidefinite (zero for the rotations), so the problem is solved in the
    form M_m x = mu K x with the positive definite K on the right, and
    theta'_cr = 1/sqrt(mu_max) (errata 5). mu_max is well separated from the next
    eigenvalue (ratio about (omega_2/omega_1)^2 = 39), so Lanczos converges in a few steps.
    """
    rsm = assemble(beam)
    K = sp.csc_array(rsm.stiffness)
    Mm = sp.diags_array(rsm.centrifugal_mass, format="csc")
    if rsm.size <= 12:
        # ARPACK needs a Krylov space wider than tiny problems allow.
        mu = np.linalg.eigvals(np.linalg.solve(K.toarray(), Mm.toarray())).real.max()
    else:
        # a fixed start vector makes the result repeatable to the last digit
        start = np.ones(rsm.size)
        mu = eigsh(Mm, k=1, M=K, which="LA", return_eigenvectors=False, tol=1e-13, v0=start)[0]
    return float(1.0 / np.sqrt(mu))


def highest_frequency(beam: BeamParameters) -> float:
    """omega_max = sqrt(lambda_max(M^-1 K)) of the non-rotating model, rad/s."""
    rsm = assemble(beam)
    scale = sp.diags_array(1.0 / np.sqrt(rsm.mass))
    A = scale @ rsm.stiffness @ scale
    if rsm.size <= 12:
        return float(np.sqrt(np.linalg.eigvalsh(A.toarray()).max()))
    lam = eigsh(A, k=1, which="LA", return_eigenvectors=False, tol=1e-6)
    return float(np.sqrt(lam[0]))


def rk4_step(beam: BeamParameters, safety: float = 0.9) -> float:
    """Largest stable RK4 step of the model, s: safety * 2 sqrt(2) / omega_max."""
    return safety * 2.0 * np.sqrt(2.0) / highest_frequency(beam)


def acceleration(rsm: LinearRSM, v: np.ndarray, w: np.ndarray, rate: float, accel: float) -> np.ndarray:
    """v'' from eq. (28) for coordinates v, velocities w = v', hub rate theta' (rad/s)
    and hub acceleration theta'' (rad/s^2)."""
    force = (
        rate**2 * (rsm.centrifugal_load + rsm.centrifugal_mass * v)
        + accel * (rsm.inertial_load - rsm.gyroscopic @ v)
        - rsm.stiffness @ v
        - 2.0 * rate * (rsm.gyroscopic @ w)
    )
    return force / rsm.mass


def _rhs(rsm: LinearRSM, hub: HubProfile) -> Callable[[float, np.ndarray], np.ndarray]:
    """First-order form y' = [v', v''] of eq. (28) for y = [v, v']."""
    N = rsm.size

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        rate = float(hub.angular_velocity(t))
        accel = float(hub.angular_acceleration(t))
        return np.concatenate([y[N:], acceleration(rsm, y[:N], y[N:], rate, accel)])

    return rhs


def _jacobian(rsm: LinearRSM, hub: HubProfile) -> Callable[[float, np.ndarray], sp.csc_array]:
    """Exact sparse Jacobian d y'/d y of ``_rhs`` (it depends on t only)."""
    N = rsm.size
    Minv = sp.diags_array(1.0 / rsm.mass)
    Mm = sp.diags_array(rsm.centrifugal_mass)
    eye = sp.eye_array(N)
    MinvK, MinvMm, MinvG = Minv @ rsm.stiffness, Minv @ Mm, Minv @ rsm.gyroscopic

    def jac(t: float, y: np.ndarray) -> sp.csc_array:
        rate = float(hub.angular_velocity(t))
        accel = float(hub.angular_acceleration(t))
        lower_left = rate**2 * MinvMm - MinvK - accel * MinvG
        return sp.csc_array(sp.block_array([[None, eye], [lower_left, -2.0 * rate * MinvG]]))

    return jac


def ode_problem(
    beam: BeamParameters,
    hub: HubProfile,
    end_time: float,
    *,
    method: str = "radau",
    rtol: float = DEFAULT_RTOL,
    rk4_safety: float = DEFAULT_RK4_SAFETY,
    modes: int | None = None,
) -> OdeProblem:
    """The integration of eq. (28) from rest at t = 0 (arguments as in ``simulate``); step it
    with ``models.integrators.solvers`` or run it with ``integrate``.

    Full model: state y = [v, v']; with ``modes``, the reduced state of
    ``models.rsm_reduced.ode_problem``. ``OdeProblem.state`` maps either back to (v, v').
    A spin-up's ramp is a phase of its own with steps of at most t_f / ``scales.RAMP_STEPS``.
    """
    _check_method_and_tolerances(method, rtol, rk4_safety)
    rsm = assemble(beam)
    if modes is not None:
        modes = rsm_reduced.check_modes(modes, rsm.size)
        return rsm_reduced.ode_problem(beam, hub, end_time, modes, method=method, rtol=rtol, rk4_safety=rk4_safety)
    rhs = _rhs(rsm, hub)
    if method == "radau":
        atol = absolute_tolerance(beam, rsm, rtol, scales.linear_velocity_scale(beam, hub))
        jac = _jacobian(rsm, hub)

        def new_solver(t0, y0, t_bound, max_step):
            return Radau(rhs, t0, y0, t_bound, max_step=max_step, rtol=rtol, atol=atol, jac=jac)
    else:
        step = rk4_step(beam, rk4_safety)

        def new_solver(t0, y0, t_bound, max_step):
            return RK4(rhs, t0, y0, t_bound, step=min(step, max_step))
    rows = np.stack([rsm.tip_transverse_row, rsm.tip_axial_row])
    N = rsm.size
    return OdeProblem(
        start=np.zeros(2 * N),
        new_solver=new_solver,
        phases=phases(scales.ramp_time(hub), end_time, scales.RAMP_STEPS),
        outputs=lambda y: rows @ y[:N],
        state=lambda y: (y[:N], y[N:]),
    )


def simulate(
    beam: BeamParameters,
    hub: HubProfile,
    end_time: float,
    output_step: float | None = None,
    *,
    method: str = "radau",
    rtol: float | None = None,
    rk4_safety: float | None = None,
    modes: int | None = None,
    divergence_threshold: float | None = None,
) -> SimulationResult:
    """Integrate eq. (28) from rest in the rotating frame; the response of B (model ``rsm``).

    Options as documented on ``models.simulate``: ``method`` ("radau" or "rk4"), ``rtol``
    (Radau, default 1e-7), ``rk4_safety`` (RK4, default 0.9), ``modes`` (reduced basis) and
    ``divergence_threshold``. An option the chosen method does not use is warned about.
    """
    if method == "rk4" and rtol is not None:
        warnings.warn("simulate: rtol has no effect with method='rk4'", stacklevel=2)
    if method == "radau" and rk4_safety is not None:
        warnings.warn("simulate: rk4_safety has no effect with method='radau'", stacklevel=2)
    rtol = DEFAULT_RTOL if rtol is None else rtol
    rk4_safety = DEFAULT_RK4_SAFETY if rk4_safety is None else rk4_safety
    times = sample_times(beam, hub, end_time, output_step)
    bound = threshold_of(beam, divergence_threshold)
    start = _time.perf_counter()
    problem = ode_problem(beam, hub, times[-1], method=method, rtol=rtol, rk4_safety=rk4_safety, modes=modes)
    build_time = _time.perf_counter() - start

    start = _time.perf_counter()
    run = integrate(problem, times, bound)
    wall = _time.perf_counter() - start
    stats = {"rhs_evaluations": run.evaluations["rhs_evaluations"]} | problem.info
    if method == "radau":
        stats |= {k: run.evaluations[k] for k in ("jacobian_evaluations", "lu_decompositions")}
    else:
        stats["step_size"] = rk4_step(beam, rk4_safety)
    return SimulationResult(
        model="rsm",
        time=run.time,
        tip_transverse=run.outputs[:, 0],
        tip_axial=run.outputs[:, 1],
        status=run.status,
        diverged_at=run.diverged_at,
        wall_time_s=wall,
        steps=run.steps,
        build_time_s=build_time,
        message=run.message or (f"|tip| exceeded {bound} m" if run.status == "diverged" else ""),
        solver_stats=stats,
    )


def _check_method_and_tolerances(method: str, rtol: float, rk4_safety: float) -> None:
    if method not in METHODS:
        raise ValueError(f"simulate.method = {method!r}: must be one of {', '.join(METHODS)}")
    _check_fraction("rtol", rtol, low=1e-13, high_inclusive=False)
    _check_fraction("rk4_safety", rk4_safety, low=0.0, high_inclusive=True)


def _check_fraction(field: str, value: float, *, low: float, high_inclusive: bool) -> None:
    allowed = f"in ({low:g}, 1{']' if high_inclusive else ')'}"
    value = require_range("simulate", field, value, low=low, low_inclusive=False, what=allowed)
    if value > 1 or (value == 1 and not high_inclusive):
        raise ValueError(f"simulate.{field} = {value!r}: must be {allowed}")
