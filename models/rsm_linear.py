"""The paper's linear rigid segment model (RSM), assembled by hand.

Equations of motion (28), corrected as in the errata (3: gyroscopic Coriolis term,
4: K from the potential energy (21) joint by joint, 2: mass-centre arms in q_i):

    M v'' + 2 theta' G v' + (K - theta'^2 M_m + theta'' G) v = theta'^2 f_c + theta'' f_a

with v = [xi~_1, eta_1, phi_1, ..., xi~_n, eta_n, phi_n] (eq. 29), M = diag(m_i, m_i, J_i)
(eqs. 30-31), M_m = diag(m_i, m_i, 0) (eqs. 37-38), the skew gyroscopic blocks
G_i = [[0, -m_i, 0], [m_i, 0, 0], [0, 0, 0]], f_c = [m_i xi_i(0), 0, 0] (eqs. 43-44) and
f_a = [0, -m_i xi_i(0), -J_i] (the state-free part of eq. 42); the state-dependent part of
eq. (42) is the term theta'' G v. Every matrix is sparse with bandwidth 5, so memory and
cost per step grow linearly with n.

Two integrators:

* ``method="radau"`` (default): SciPy's Radau IIA (order 5, L-stable) with the exact sparse
  Jacobian. The axial joint springs put eigenfrequencies near 1250 n rad/s, far above the
  bending response (a few rad/s), so the problem is stiff; an L-stable implicit method steps
  over those unexcited modes. Error control: SciPy's embedded local error estimate per
  component, ``|e_k| <= atol_k + rtol |y_k|``, with ``rtol`` (default 1e-7) and ``atol``
  scaled per coordinate from ``rtol`` and the beam's static centrifugal stretch and
  length (see ``_absolute_tolerance``). Dense output gives the requested output times.
* ``method="rk4"``: the paper's fixed-step classical Runge-Kutta method, kept as the
  reproduction of its method. Its step is ``rk4_safety * 2 sqrt(2) / omega_max``, where
  2 sqrt(2) is the RK4 stability bound on the imaginary axis and omega_max the highest
  eigenfrequency sqrt(lambda_max(M^-1 K)) of the model.

Reduced basis (``simulate(..., modes=m)``, ``models/rsm_reduced.py``): the m lowest clamped
modes of (K, M) plus quasi-static correction vectors K^-1 [f_c, f_a, G Phi, M_m Phi], every
coefficient of eq. (28) projected exactly. Why: the full model's axial joint springs ring
undamped after any spin-up (physical: RK4 at its stability step carries the same ringing,
modal energies agree to 4 digits). Measured on SpinUp(0.5, 0.5), n = 20, rtol 1e-7: the
axial modes keep velocity amplitudes ~1e-11 m/s up to 24 900 rad/s, above the axial
velocity atol (8e-13 m/s), so Radau follows them with steps of 2.6e-4 s = 1/omega_max for
ever (13 800 steps for 4 s; 3 960 steps a second after the ramp; 2.3e6 steps for 600 s).
Loosening the atol of the axial velocities by 1e3 cuts the steps 4.5-fold, loosening the
transverse or rotation atol changes nothing. At rtol 1e-10 30 s take 656 654 steps (308 s).
The reduced model has no frequency above omega_m.

Measured (2-core machine, n = 20, 30 s, output every 0.01 s). Error: max_t |x - x_ref| /
max_t |x_ref| for x = eta_B and xi_B - xi_B(0); reference on Fig. 4 (SpinUp(2, 15)): full
Radau rtol 1e-10 (8 297 steps, 16.6 s; differs from full RK4 by 1.2e-9 / 1.3e-10); on
SpinUp(0.5, 0.5): full RK4 (293 942 steps, 57 s).

=========  ====  ==========  ========================  ========================
modes m    size  omega_m     Fig. 4: eta / xi / wall   SpinUp(0.5, 0.5): eta / xi / wall
=========  ====  ==========  ========================  ========================
full       60    24 942      2.6e-6 / 2.5e-7 / 0.14 s  (hours at 600 s: see above)
1          5     2.9         2.8e-6 / 4.9e-6 / 0.12 s  6.1e-3 / 4.4e-3 / 0.25 s
2          8     18.2        2.6e-6 / 2.7e-7 / 0.13 s  2.2e-5 / 3.3e-5 / 0.91 s
3          11    50.8        2.8e-6 / 2.8e-7 / 0.12 s  8.6e-7 / 3.1e-5 / 0.83 s
4          14    99.1        3.1e-6 / 3.2e-7 / 0.13 s  3.0e-7 / 3.1e-5 / 0.86 s
6          20    240.5       3.1e-6 / 3.0e-7 / 0.13 s  1.6e-7 / 3.1e-5 / 0.87 s
8          26    436.5       4.0e-6 / 3.6e-7 / 0.14 s  3.7e-7 / 3.1e-5 / 0.94 s
12         38    957.2       4.2e-6 / 4.0e-7 / 0.15 s  2.0e-7 / 3.1e-5 / 0.83 s
=========  ====  ==========  ========================  ========================

(Radau, rtol 1e-7; size = m + corrections; omega_m in rad/s.) On Fig. 4 the reduced models
sit at the integrator's error, like the full one; at rtol 1e-10 they are within
2.3e-6 / 4.9e-6 (m = 1), 9.7e-8 / 1.5e-7 (m = 2) and 8.5e-8 / 5.5e-8 (m = 4, 8) of it, the
floor of the quasi-static corrections. On the abrupt spin-up the xi_B floor 3.1e-5 is the
axial free ringing the reduced model leaves out; once the first axial mode (980 rad/s,
m >= 13) is retained the error drops to 1e-6 but the ringing is back (m = 16: 1.0e5 steps,
73 s). Dropping the Coriolis force of the quasi-static axial velocity (R5) would leave a
1.0e-5 floor on eta_B (4 theta'^2 / mu_1 ~ 1.7e-5 at 2 rad/s); it is kept.
RK4 on the reduced basis (step 0.9 * 2 sqrt(2) / omega_m): Fig. 4 m = 4: 4.6e-7 / 6.6e-8,
0.72 s, 1 168 steps; m = 8: 8.5e-8 / 5.4e-8, 1.9 s; abrupt m = 8: 4.2e-6 / 3.2e-5, 0.36 s,
m = 12: 2.9e-7 / 3.1e-5, 0.74 s (m = 4: 1.3e-3, too coarse a step). 600 s after
SpinUp(0.5, 0.5) with m = 4, Radau: 74 923 steps, 13-15 s, smallest step after the ramp
4.96e-3 s, free-vibration energy drift 3.8e-7 (``tests/test_hard_cases_rsm.py``).
"""

from __future__ import annotations

import time as _time
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np
import scipy.sparse as sp
from scipy.integrate import OdeSolver, Radau
from scipy.sparse.linalg import eigsh

from models._checks import require_range
from models.beam import BeamParameters
from models.hub import HubProfile
from models.result import SimulationResult
from models import run_options
from models.run_options import output_times
from models.integrators import RK4, integrate
from models.segments import SegmentData, segment_data

METHODS = ("radau", "rk4")


@dataclass(frozen=True, eq=False)
class LinearRSM:
    """Assembled matrices of eq. (28), SI units; dof order of eq. (29).

    Attributes
    ----------
    segments : SegmentData
        The segment data the matrices were built from.
    mass : ndarray, (3n,)
        Diagonal of M_v (eqs. 30-31): m_i, m_i, J_i; kg, kg, kg m^2.
    centrifugal_mass : ndarray, (3n,)
        Diagonal of M_m (eqs. 37-38): m_i, m_i, 0; kg.
    stiffness : scipy.sparse.csr_array, (3n, 3n)
        K, assembled from the potential energy (21); N/m, N/rad, N m/rad.
    gyroscopic : scipy.sparse.csr_array, (3n, 3n)
        G with skew blocks [[0, -m_i, 0], [m_i, 0, 0], [0, 0, 0]]; kg.
    centrifugal_load : ndarray, (3n,)
        f_c, coefficient of theta'^2 on the right-hand side; kg m.
    inertial_load : ndarray, (3n,)
        f_a, coefficient of theta'' on the right-hand side; kg m, kg m^2.
    tip_axial_row, tip_transverse_row : ndarray, (3n,)
        Linear maps v -> xi_B - xi_B(0) and v -> eta_B of the free end B (errata 2).
    """

    segments: SegmentData
    mass: np.ndarray
    centrifugal_mass: np.ndarray
    stiffness: sp.csr_array
    gyroscopic: sp.csr_array
    centrifugal_load: np.ndarray
    inertial_load: np.ndarray
    tip_axial_row: np.ndarray
    tip_transverse_row: np.ndarray

    @property
    def size(self) -> int:
        """Number of coordinates, 3n."""
        return self.mass.size


def _stiffness(seg: SegmentData) -> sp.csr_array:
    """K = sum over joints of B_i^T diag(c_p, c_q, c_r) B_i (eqs. 17-21, errata 2 and 4).

    B_i maps [xi~, eta, phi] of segments i-1 and i to the joint displacements
    (p_i, q_i, r_i) of eqs. (18)-(20) with the mass-centre arms of errata 2.
    Joint 1's first segment is the hub segment 0, whose coordinates are zero,
    so its columns are dropped (errata 4).
    """
    n = seg.n
    a, b = seg.arm_left, seg.arm_right
    # B_i rows p, q, r; columns: 3 dofs of segment i-1, then 3 of segment i.
    B = np.zeros((n, 3, 6))
    B[:, 0, 0], B[:, 0, 3] = -1.0, 1.0
    B[:, 1, 1], B[:, 1, 2], B[:, 1, 4], B[:, 1, 5] = -1.0, -a, 1.0, -b
    B[:, 2, 2], B[:, 2, 5] = -1.0, 1.0
    c = np.stack([seg.axial_stiffness, seg.transverse_stiffness, seg.rotational_stiffness], 1)
    ke = np.einsum("jri,jr,jrk->jik", B, c, B)
    dofs = 3 * (np.arange(n)[:, None] - 1) + np.arange(6)[None, :]  # segment i-1 first
    rows = np.broadcast_to(dofs[:, :, None], ke.shape)
    cols = np.broadcast_to(dofs[:, None, :], ke.shape)
    keep = (rows >= 0) & (cols >= 0)
    return sp.csr_array(
        sp.coo_array((ke[keep], (rows[keep], cols[keep])), shape=(3 * n, 3 * n))
    )


@lru_cache(maxsize=32)
def assemble(beam: BeamParameters) -> LinearRSM:
    """Assemble the matrices of eq. (28) for ``beam`` (cached per parameter set)."""
    seg = segment_data(beam)
    n = seg.n
    m, J = seg.mass, seg.inertia
    mass = np.stack([m, m, J], 1).ravel()
    centrifugal_mass = np.stack([m, m, np.zeros(n)], 1).ravel()
    xi = 3 * np.arange(n)
    gyroscopic = sp.csr_array(
        sp.coo_array(
            (np.concatenate([-m, m]), (np.concatenate([xi, xi + 1]), np.concatenate([xi + 1, xi]))),
            shape=(3 * n, 3 * n),
        )
    )
    centrifugal_load = np.zeros(3 * n)
    centrifugal_load[xi] = m * seg.com_position
    inertial_load = np.zeros(3 * n)
    inertial_load[xi + 1] = -m * seg.com_position
    inertial_load[xi + 2] = -J
    tip_axial_row = np.zeros(3 * n)
    tip_axial_row[3 * n - 3] = 1.0
    tip_transverse_row = np.zeros(3 * n)
    tip_transverse_row[3 * n - 2] = 1.0
    tip_transverse_row[3 * n - 1] = seg.tip_offset
    return LinearRSM(
        segments=seg,
        mass=mass,
        centrifugal_mass=centrifugal_mass,
        stiffness=_stiffness(seg),
        gyroscopic=gyroscopic,
        centrifugal_load=centrifugal_load,
        inertial_load=inertial_load,
        tip_axial_row=tip_axial_row,
        tip_transverse_row=tip_transverse_row,
    )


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


def _absolute_tolerance(beam: BeamParameters, rsm: LinearRSM, rtol: float, max_rate: float) -> np.ndarray:
    """Per-coordinate atol for the state [v, v'] (Radau error control).

    Scales: the static centrifugal tip stretch rho w^2 L^2 (R L/2 + L^2/3)/E for the axial
    coordinates (at least 1e-6 L so a hub at rest still has a scale), L for the transverse
    ones and 1 rad for the rotations; velocities use the same scales times max(w, 1 rad/s).
    """
    L, R = beam.length, beam.hub_radius
    w = max(max_rate, 1.0)
    stretch = beam.density * w**2 * L * (R * L / 2 + L**2 / 3) / beam.youngs_modulus
    per_segment = np.array([max(stretch, 1e-6 * L), L, 1.0])
    scale = np.tile(per_segment, rsm.segments.n)
    return rtol * np.concatenate([scale, w * scale])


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


def _tip(rsm: LinearRSM, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return v @ rsm.tip_transverse_row, v @ rsm.tip_axial_row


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


def ode_solver(
    beam: BeamParameters,
    hub: HubProfile,
    end_time: float,
    *,
    method: str = "radau",
    rtol: float = 1e-7,
    rk4_safety: float = 0.9,
    modes: int | None = None,
) -> OdeSolver:
    """SciPy ``OdeSolver`` for the state y = [v, v'] of eq. (28), starting at rest at t = 0.

    Arguments as in ``simulate``; used by it and by studies that need the full state.
    With ``modes`` the solver of the reduced model, state y = [q, q', t]
    (``models.rsm_reduced.ode_solver``; ``rsm_reduced.full_state`` maps it back to v, v').
    """
    _check_method_and_tolerances(method, rtol, rk4_safety)
    rsm = assemble(beam)
    if modes is not None:
        from models import rsm_reduced  # it imports this module: resolve at call time

        modes = rsm_reduced.check_modes(modes, rsm.size)
        return rsm_reduced.ode_solver(beam, hub, end_time, modes, method=method, rtol=rtol, rk4_safety=rk4_safety)
    y0 = np.zeros(2 * rsm.size)
    if method == "radau":
        atol = _absolute_tolerance(beam, rsm, rtol, hub.max_rate)
        return Radau(_rhs(rsm, hub), 0.0, y0, end_time, rtol=rtol, atol=atol, jac=_jacobian(rsm, hub))
    return RK4(_rhs(rsm, hub), 0.0, y0, end_time, step=rk4_step(beam, rk4_safety))


def simulate(
    beam: BeamParameters,
    hub: HubProfile,
    end_time: float,
    output_step: float = 0.01,
    *,
    method: str = "radau",
    rtol: float = 1e-7,
    rk4_safety: float = 0.9,
    divergence_threshold: float | None = None,
    modes: int | None = None,
) -> SimulationResult:
    """Integrate eq. (28) from rest in the rotating frame and return the response of B.

    Parameters
    ----------
    beam : BeamParameters
        Beam, hub radius, tip mass and number of segments n.
    hub : HubProfile
        Prescribed hub motion theta(t).
    end_time : float
        Simulated time, s (> 0).
    output_step : float
        Output interval, s (> 0, <= end_time).
    method : {"radau", "rk4"}
        ``radau``: adaptive Radau IIA with relative tolerance ``rtol`` (default);
        ``rk4``: the paper's fixed-step RK4 at ``rk4_safety`` times its stability limit.
    rtol : float
        Relative tolerance of ``radau``, 1e-13 < rtol < 1.
    rk4_safety : float
        Step of ``rk4`` as a fraction of its stability limit, 0 < rk4_safety <= 1.
    divergence_threshold : float, optional
        Bound on |eta_B| and |xi_B - xi_B(0)| in m; default L. Beyond it the run stops
        with status ``diverged``.
    modes : int, optional
        None (default): the full model, 3n coordinates. An integer m in 1..3n: the reduced
        basis of ``models/rsm_reduced.py``, the m lowest clamped modes of (K, M) plus
        quasi-static correction vectors (K^-1 f_c, K^-1 f_a, K^-1 G Phi, K^-1 M_m Phi).
        Same integrators, status and divergence handling; ``solver_stats`` records
        ``modes``, ``basis_size`` (m + corrections) and ``highest_frequency`` (omega_m, rad/s).

    Returns
    -------
    SimulationResult
        Model ``rsm``; eta_B and xi_B - xi_B(0) at the output times reached.
    """
    times = output_times(end_time, output_step)
    bound = run_options.divergence_threshold(beam, divergence_threshold)
    start = _time.perf_counter()
    rsm = assemble(beam)
    if modes is None:
        solver = ode_solver(beam, hub, times[-1], method=method, rtol=rtol, rk4_safety=rk4_safety)
        rows = np.stack([rsm.tip_transverse_row, rsm.tip_axial_row])

        def observe(y: np.ndarray) -> np.ndarray:
            return rows @ y[: rsm.size]

    else:
        solver = ode_solver(beam, hub, times[-1], method=method, rtol=rtol, rk4_safety=rk4_safety, modes=modes)
        observe = solver.reduced_equations.outputs
    build_time = _time.perf_counter() - start

    start = _time.perf_counter()
    run = integrate(solver, observe, times, bound)
    wall = _time.perf_counter() - start
    stats = {"rhs_evaluations": int(solver.nfev)}
    if modes is not None:
        red = solver.reduced_equations.red
        stats |= {
            "modes": red.modes,
            "basis_size": red.basis_size,
            "highest_frequency": float(red.frequencies.max()),
        }
    if method == "radau":
        stats |= {"jacobian_evaluations": int(solver.njev), "lu_decompositions": int(solver.nlu)}
    else:
        stats["step_size"] = solver.h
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
