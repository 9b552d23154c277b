"""The linear rigid segment models (RSM), eq. (28), integrated in time: the paper's and the stiffened one.

The matrices come from ``models.rsm_matrices`` (errata 2-4); the terms a model keeps
(``terms``, ``rsm_matrices.TERMS``) set its equations: the paper's model (``rsm``) keeps the
softening, Coriolis and hub-acceleration terms, the first-order model (``rsm-stiffened``,
rsm_stiffened.py) adds the geometric stiffness. Two integrators:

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
``frequencies`` solves the eigenproblem about the steady state at a constant rate (the
Campbell diagram). Design notes and measurements: docs/design.md.
"""

from __future__ import annotations

import time as _time
import warnings
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

import numpy as np
import scipy.sparse as sp
from scipy.integrate import Radau
from scipy.linalg import eigvals_banded
from scipy.sparse.linalg import eigs, eigsh

from models import rsm_free_hub, rsm_reduced, scales
from models._checks import require_range
from models._deprecated import renamed
from models._threads import single_blas_thread
from models.beam import BeamParameters
from models.hub import HubProfile, piece_after
from models.hub_torque import TorqueHub
from models.collocation import ExponentialCollocation, LinearRemainder
from models.exact import COND_LIMIT, Decomposition, ExactLTI
from models.integrators import RK4, LinearOutputs, OdeProblem, integrate, phases
from models.result import SimulationResult
from models.rsm_matrices import Equations, absolute_tolerance, assemble, check_terms, equations, shape_rows
from models.run_options import (
    DEFAULT_SEGMENTS, check_initial_state, check_max_steps, check_segments, divergence_threshold as threshold_of,
    sample_times, shape_coordinates, undeformed_shape,
)

METHODS = ("exact", "radau", "rk4")
DEFAULT_RTOL = 1e-7
DEFAULT_RK4_SAFETY = 0.9
#: Terms the paper's model keeps: it has no geometric stiffness.
DEFAULT_TERMS = frozenset({"softening", "coriolis", "hub_acceleration"})
#: Largest n whose full spectrum ``frequencies`` computes (6n first-order states, a dense
#: eigenproblem whose cost grows as n^3).
DENSE_SEGMENTS = 200
#: Options of ``simulate`` (documented on ``models.simulate``).
OPTIONS = ("segments", "method", "rtol", "rk4_safety", "modes", "terms", "initial_state", "shape_points",
           "divergence_threshold", "max_steps", "step")


def critical_rate(beam: BeamParameters, segments: int, terms=None) -> float | None:
    """Critical hub rate theta'_cr in rad/s where K - theta'^2 M_m is singular (eq. 33 bis).

    M_m is only semidefinite (zero for the rotations), so the problem is solved in the
    form M_m x = mu K x with the positive definite K on the right, and
    theta'_cr = 1/sqrt(mu_max) (errata 5), for the model of n = ``segments`` segments. mu_max is
    well separated from the next eigenvalue (ratio about (omega_2/omega_1)^2 = 39), so Lanczos converges in a few steps.

    ``terms`` (default: the paper's model's): None is returned where the kept terms have no
    such rate, without the softening (K alone) and with the stiffening, whose bending
    stiffness K + theta'^2 (K_G - M_m) stays positive definite (docs/stiffened-model.md, S10).
    """
    kept = DEFAULT_TERMS if terms is None else check_terms(terms)
    if "softening" not in kept or "stiffening" in kept:
        return None
    rsm = assemble(beam, segments)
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


def frequencies(beam: BeamParameters, segments: int, rate: float, count: int = 3, *, terms=None) -> np.ndarray:
    """omega_1 .. omega_count of in-plane bending of the model of n = ``segments`` segments about
    the steady state at the constant hub rate W = ``rate``, rad/s; NaN for a mode that has gone
    unstable.

    The quadratic eigenvalue problem (M s^2 + 2 c W G s + K_W) x = 0, K_W = K - W^2 M_c, of
    ``rsm_matrices.Equations`` (terms ``terms``, default the paper's model's), as the
    first-order problem s z = [[0, I], [-M^-1 K_W, -2 c W M^-1 G]] z. Its 6n eigenvalues
    make 3n modes: a stable one is a pair +-i omega (frequency omega), an unstable one an
    eigenvalue with Re s > 0 (a real pair +-a, or half of a flutter quadruple +-a +-i b).
    Unstable modes come first, as NaN, so mode 1 of the paper's model is NaN past theta'_cr.

    Where K_W is positive definite (every rate below theta'_cr; tested on its band, linear
    cost in n) the energy z^H diag(K_W, M) z that the motion conserves is positive definite,
    so every mode is stable and sparse shift-invert Arnoldi about s = 0 gives the lowest
    frequencies from the 2 count + 6 eigenvalues of lowest |s| (linear cost in n). Elsewhere
    the unstable modes are counted over the whole, dense, spectrum: a count of the negative
    eigenvalues of K_W is only an upper bound, since the Coriolis term stabilises some modes
    (on the paper's beam at 5000 rad/s 17 modes are unstable, K_W has 23 negative
    eigenvalues). Its cost, (6n)^3, is refused there (ValueError) past ``DENSE_SEGMENTS``.
    Dense too for models too small for Arnoldi.
    """
    eq = equations(beam, segments, DEFAULT_TERMS if terms is None else check_terms(terms))
    N = eq.rsm.size
    stiffness = eq.effective_stiffness(rate)
    Minv = sp.diags_array(1.0 / eq.rsm.mass)
    system = sp.block_array([
        [None, sp.eye_array(N)],
        [-(Minv @ stiffness), -2.0 * eq.coriolis * rate * (Minv @ eq.rsm.gyroscopic)],
    ], format="csc")
    wanted = 2 * count + 6
    definite = _lowest_relative(eq.rsm.mass, stiffness) > 0.0
    if definite and 2 * N >= wanted + 2:  # ARPACK needs k < 2N - 1
        # a Krylov space of 40 at least: ARPACK's default width fails to converge on small models
        s = eigs(system, k=wanted, sigma=0.0, which="LM", return_eigenvectors=False, v0=np.ones(2 * N), tol=1e-13,
                 ncv=min(2 * N, max(2 * wanted + 1, 40)))
        # every eigenvalue is on the imaginary axis: a real part is round-off (up to 1e-9 |s| here)
        unstable, stable = 0, np.sort(s.imag[s.imag > 0])
    elif not definite and segments > DENSE_SEGMENTS:
        raise ValueError(
            f"frequencies: segments = {segments} at the hub rate {rate:g} rad/s, where K - W^2 M_c is not positive "
            f"definite: counting the unstable modes takes the whole spectrum, computed for at most {DENSE_SEGMENTS} "
            f"segments; use fewer segments or a rate below theta'_cr")
    else:
        s = np.linalg.eigvals(system.toarray())
        # LAPACK's eigenvalues are exact to about eps |A|; far below every bending frequency
        noise = 1e-9 * np.abs(s).max()
        unstable = int(np.count_nonzero(s.real > noise))
        stable = np.sort(s.imag[(s.imag > noise) & (np.abs(s.real) <= noise)])
    out = np.concatenate([np.full(unstable, np.nan), stable])[:count]
    return np.pad(out, (0, count - out.size), constant_values=np.nan)


def _lowest_relative(mass: np.ndarray, stiffness: sp.csc_array) -> float:
    """The lowest eigenvalue of the stiffness ``stiffness`` relative to the diagonal mass
    ``mass`` (of M^-1/2 K M^-1/2, which has the inertia of K), 1/s^2; by bisection on its band."""
    scale = sp.diags_array(1.0 / np.sqrt(mass))
    scaled = sp.csr_array(scale @ stiffness @ scale)
    rows, cols = scaled.nonzero()
    width = int(np.abs(rows - cols).max(initial=0))
    band = np.zeros((width + 1, mass.size))
    for d in range(width + 1):
        band[d, : mass.size - d] = scaled.diagonal(-d)
    return float(eigvals_banded(band, lower=True, select="i", select_range=(0, 0))[0])


@lru_cache(maxsize=64)  # the cost guard asks for it once per key it weighs
def highest_frequency(beam: BeamParameters, segments: int) -> float:
    """omega_max = sqrt(lambda_max(M^-1 K)) of the non-rotating model of n = ``segments``
    segments, rad/s."""
    rsm = assemble(beam, segments)
    scale = sp.diags_array(1.0 / np.sqrt(rsm.mass))
    A = scale @ rsm.stiffness @ scale
    if rsm.size <= 12:
        return float(np.sqrt(np.linalg.eigvalsh(A.toarray()).max()))
    lam = eigsh(A, k=1, which="LA", return_eigenvectors=False, tol=1e-6)
    return float(np.sqrt(lam[0]))


def rk4_step(beam: BeamParameters, segments: int, safety: float = 0.9) -> float:
    """Largest stable RK4 step of the model of n = ``segments`` segments, s:
    safety * 2 sqrt(2) / omega_max."""
    return safety * 2.0 * np.sqrt(2.0) / highest_frequency(beam, segments)


def _rhs(eq: Equations, hub: HubProfile) -> Callable[[float, np.ndarray], np.ndarray]:
    """First-order form y' = [v', v''] of eq. (28) for y = [v, v']."""
    N = eq.rsm.size

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        rate = float(hub.angular_velocity(t))
        accel = float(hub.angular_acceleration(t))
        return np.concatenate([y[N:], eq.acceleration(y[:N], y[N:], rate, accel)])

    return rhs


@dataclass(frozen=True, eq=False)
class Operators:
    """The rate-independent pieces of eq. (28) divided by the mass, M^-1 K, M^-1 M_c and M^-1 G
    (1/s^2, -, -), and the blocks and loads of the exact method's remainder (``_ExactPhases``)."""

    stiffness: sp.csr_array
    centrifugal: sp.csr_array
    gyroscopic: sp.csr_array
    remainder_matrices: tuple[sp.csr_array, ...]
    remainder_loads: tuple[np.ndarray, np.ndarray]


@lru_cache(maxsize=16)
def operators(eq: Equations) -> Operators:
    """``Operators`` of ``eq`` (cached: a sweep's points on one beam and a verification's
    companions share them; each costs as much as a ramp's steps)."""
    rsm = eq.rsm
    N = rsm.size
    Minv = sp.diags_array(1.0 / rsm.mass)
    centrifugal, gyroscopic = sp.csr_array(Minv @ eq.centrifugal), sp.csr_array(Minv @ rsm.gyroscopic)

    def block(lower: sp.csr_array, right: bool) -> sp.csr_array:
        """``lower`` as the lower-left (positions) or lower-right (velocities) block of 2n x 2n."""
        return sp.csr_array(sp.block_array([[sp.csr_array((N, N)), None], [None if right else lower,
                                             lower if right else sp.csr_array((N, N))]]))

    loads = (rsm.centrifugal_load / rsm.mass, eq.hub_acceleration * rsm.inertial_load / rsm.mass)
    return Operators(
        stiffness=sp.csr_array(Minv @ rsm.stiffness), centrifugal=centrifugal, gyroscopic=gyroscopic,
        remainder_matrices=(block(centrifugal, False), block(-2.0 * eq.coriolis * gyroscopic, True),
                            block(-eq.hub_acceleration * gyroscopic, False)),
        remainder_loads=(np.r_[np.zeros(N), loads[0]], np.r_[np.zeros(N), loads[1]]))


def _first_order(eq: Equations) -> Callable[[float, float], sp.csc_array]:
    """A(rate, accel), the sparse first-order matrix of eq. (28) (1/s) at hub rate theta' (rad/s)
    and acceleration theta'' (rad/s^2)."""
    ops = operators(eq)
    eye = sp.eye_array(eq.rsm.size)

    def matrix(rate: float, accel: float) -> sp.csc_array:
        lower_left = rate**2 * ops.centrifugal - ops.stiffness - eq.hub_acceleration * accel * ops.gyroscopic
        return sp.csc_array(sp.block_array([[None, eye], [lower_left, -2.0 * eq.coriolis * rate * ops.gyroscopic]]))

    return matrix


def _jacobian(eq: Equations, hub: HubProfile) -> Callable[[float, np.ndarray], sp.csc_array]:
    """Exact sparse Jacobian d y'/d y of ``_rhs`` (it depends on t only)."""
    matrix = _first_order(eq)
    return lambda t, y: matrix(float(hub.angular_velocity(t)), float(hub.angular_acceleration(t)))


@lru_cache(maxsize=4)
def decomposition(beam: BeamParameters, segments: int, terms: frozenset[str], rate: float,
                  accel: float) -> Decomposition:
    """The eigen-decomposition of A(rate, accel) (``_first_order``) of the model with ``terms``;
    kept for the runs of one beam that share it (a verification's collocation-step companions
    differ in the step only), in the energy-like coordinates sqrt(K_kk) v_k, sqrt(M_kk) v'_k: in SI
    units the eigenvectors of the stiff axial springs and the soft bending modes differ by many
    orders, and cond(V) passes ``exact.COND_LIMIT`` from n = 80 on (8e7 on the paper's beam at
    2 rad/s; 5e4 scaled)."""
    eq = equations(beam, segments, terms)
    scale = np.r_[1.0 / np.sqrt(eq.rsm.stiffness.diagonal()), 1.0 / np.sqrt(eq.rsm.mass)]
    with single_blas_thread():  # the cost guard asks for it too, outside a run (measured: 3.3 s against 24 s, n = 160)
        return Decomposition(_first_order(eq)(rate, accel).toarray(), scale)


def ode_problem(
    beam: BeamParameters,
    segments: int,
    hub: HubProfile,
    end_time: float,
    *,
    method: str | None = None,
    rtol: float = DEFAULT_RTOL,
    rk4_safety: float = DEFAULT_RK4_SAFETY,
    modes: int | None = None,
    terms: frozenset[str] = DEFAULT_TERMS,
    initial_state: str = "rest",
    points: np.ndarray | None = None,
    step: float | None = None,
) -> OdeProblem:
    """The integration of eq. (28) from t = 0 (arguments as in ``simulate``); step it with
    ``models.integrators.solvers`` or run it with ``integrate``.

    Full model: state y = [v, v']; with ``modes``, the reduced state of
    ``models.rsm_reduced.ode_problem``. ``OdeProblem.state`` maps either back to (v, v').
    ``initial_state``: ``rest`` (v = 0) or ``steady`` (``Equations.steady_state`` at
    theta'(0)). The outputs are eta_B, xi_B - xi_B(0) and, at the material points ``points``
    (m), the displacements of ``rsm_matrices.shape_rows``.
    Each piece of the profile is a phase of its own, a varying one with steps of at most t_f / ``scales.RAMP_STEPS``;
    ``step`` is the exponential collocation's step there (``exact``; None:
    ``scales.collocation_step`` off any output grid).
    """
    method = default_method(modes) if method is None else method
    _check_method_and_tolerances(method, rtol, rk4_safety)
    check_initial_state(initial_state)
    rsm = assemble(beam, segments)
    rows = np.stack([rsm.tip_transverse_row, rsm.tip_axial_row])
    if points is not None:
        rows = np.vstack([rows, shape_rows(rsm, points)])
    if isinstance(hub, TorqueHub) or modes is not None:
        return _coupled_or_reduced(beam, segments, hub, end_time, method, rtol, rk4_safety, modes, terms,
                                   initial_state, rows, step)
    eq = equations(beam, segments, terms)
    rhs = _rhs(eq, hub)
    info = {}
    if method in ("exact", "radau"):
        atol = absolute_tolerance(beam, rsm, rtol, scales.linear_velocity_scale(beam, hub))
        jac = _jacobian(eq, hub)
        exact = None
        if method == "exact":
            exact = _ExactPhases(beam, segments, terms, hub, rhs,
                                 scales.collocation_step(beam, hub) if step is None else step, info)

        def radau(t0, y0, t_bound, max_step):
            return Radau(rhs, t0, y0, t_bound, max_step=max_step, rtol=rtol, atol=atol, jac=jac)

        def new_solver(t0, y0, t_bound, max_step):
            solver = exact.solver(t0, y0, t_bound) if exact is not None else None
            return solver or radau(t0, y0, t_bound, max_step)
        fallback = radau if exact is not None else None
    else:
        rk4 = rk4_step(beam, segments, rk4_safety)
        info["step_size"] = rk4  # outside a ramp; a ramp's phase caps it at t_f / RAMP_STEPS

        def new_solver(t0, y0, t_bound, max_step):
            return RK4(rhs, t0, y0, t_bound, step=min(rk4, max_step))
        fallback = None
    N = rsm.size
    start = np.zeros(2 * N)
    if initial_state == "steady":
        start[:N] = eq.steady_state(float(hub.angular_velocity(0.0)))
    return OdeProblem(
        start=start,
        new_solver=new_solver,
        phases=phases(hub, end_time, scales.RAMP_STEPS),
        outputs=LinearOutputs(np.hstack([rows, np.zeros_like(rows)])),
        state=lambda y: (y[:N], y[N:]),
        info=info,
        fallback=fallback,
    )


def _coupled_or_reduced(beam: BeamParameters, segments: int, hub: HubProfile | TorqueHub, end_time: float,
                        method: str, rtol: float, rk4_safety: float, modes: int | None, terms: frozenset[str],
                        initial_state: str, rows: np.ndarray, step: float | None) -> OdeProblem:
    """``ode_problem`` on a torque-driven hub (``rsm_free_hub``, the full model: ``exact``, its
    collocation, or Radau) or of the reduced basis (``rsm_reduced``, Radau or RK4)."""
    if isinstance(hub, TorqueHub):
        if method == "rk4" or modes is not None:
            raise ValueError(f"simulate.method = {method!r}: a torque-driven hub is integrated by method 'exact' "
                             "or 'radau' on the full model (no modes)")
        if method == "exact":
            return rsm_free_hub.exact_problem(
                beam, segments, hub, end_time, rtol=rtol, terms=terms, initial_state=initial_state, rows=rows,
                step=scales.collocation_step(beam, hub) if step is None else step)
        return rsm_free_hub.ode_problem(beam, segments, hub, end_time, rtol=rtol, terms=terms,
                                        initial_state=initial_state, rows=rows)[0]
    modes = rsm_reduced.check_modes(modes, assemble(beam, segments).size)
    if method == "exact":
        raise ValueError(f"simulate.modes = {modes!r}: the reduced basis is integrated by method 'radau' or "
                         "'rk4', not 'exact' (the full model's constant-rate phases are exact already)")
    return rsm_reduced.ode_problem(beam, segments, hub, end_time, modes, method=method, rtol=rtol,
                                   rk4_safety=rk4_safety, terms=terms, initial_state=initial_state, rows=rows)


def _hub_series(beam: BeamParameters, segments: int, terms: frozenset[str], hub: HubProfile | TorqueHub,
                time: np.ndarray, outputs: np.ndarray, stats: dict) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(tip and shape outputs, hub angle rad, hub rate rad/s) at the output ``time`` (s); a
    torque-driven run's outputs end with its states, whose balances join ``stats``."""
    if not isinstance(hub, TorqueHub):
        return outputs, hub.angle(time), hub.angular_velocity(time)
    free = rsm_free_hub.FreeHub(beam, equations(beam, segments, terms), hub)
    states = outputs[:, -(2 * free.size + 2):]
    stats |= rsm_free_hub.balances(free, time, states)
    return outputs[:, :-(2 * free.size + 2)], states[:, -2], states[:, -1]


def _constant_rate(hub: HubProfile, t0: float) -> bool:
    """The hub rate is constant just after t0 (s): t0 starts a constant piece of the profile."""
    return piece_after(hub, t0).constant


def _reference(hub: HubProfile, t_bound: float) -> tuple[float, float]:
    """(rate rad/s, acceleration rad/s^2) whose A a phase ending at t_bound (s) is decomposed at:
    a phase that ends where the rate turns constant takes the constant rate's (the ramp's formula
    at its end differs in the last bits), so that one decomposition serves both phases."""
    t_ref = np.nextafter(t_bound, np.inf) if _constant_rate(hub, t_bound) else t_bound
    return float(hub.angular_velocity(t_ref)), float(hub.angular_acceleration(t_ref))


def exact_references(hub: HubProfile, end_time: float) -> tuple[tuple[float, float], ...]:
    """The distinct (rate, acceleration) of the decompositions a ``method="exact"`` run to
    ``end_time`` (s) makes, one per phase whose end differs (``_reference``); for its price."""
    return tuple(dict.fromkeys(_reference(hub, end) for end, _ in phases(hub, end_time, scales.RAMP_STEPS)))


class _ExactPhases:
    """The solvers of ``method="exact"``: each phase in the eigen-coordinates of A at the rate it
    ends at (one decomposition per rate, shared by a ramp and the constant phase after it), or
    None where that decomposition is too ill-conditioned (the caller's Radau then)."""

    def __init__(self, beam: BeamParameters, segments: int, terms: frozenset[str], hub: HubProfile, rhs, step: float,
                 info: dict) -> None:
        eq = equations(beam, segments, terms)
        self._beam, self._segments, self._terms = beam, segments, terms
        self._eq, self._hub, self._rhs, self._step, self._info = eq, hub, rhs, step, info

    def solver(self, t0: float, y0: np.ndarray, t_bound: float):
        reference = _reference(self._hub, t_bound)
        found = decomposition(self._beam, self._segments, self._terms, *reference)
        self._info["exact_condition"] = found.condition
        if not found.usable:  # Radau then, said as a fallback is: its step is no level of the method's
            self._info.setdefault("radau_after_collocation", []).append(
                f"from t = {t0:g} s: the eigenvectors at {reference[0]:g} rad/s are too ill-conditioned to "
                f"propagate (cond {found.condition:.2g} > {COND_LIMIT:g})")
            return None
        if _constant_rate(self._hub, t0):
            return ExactLTI(self._rhs, t0, y0, t_bound, found, load=self._rhs(t0, 0.0 * y0))
        self._info["collocation_step"] = self._step
        return ExponentialCollocation(self._rhs, t0, y0, t_bound, found, self._remainder(*reference),
                                      step=self._step)

    def _remainder(self, rate: float, accel: float) -> LinearRemainder:
        """r = (A(t) - A_ref) y + b(t) of eq. (28): the rate-dependent blocks and loads with
        coefficients relative to the rate (rad/s) and acceleration (rad/s^2) of A_ref."""
        hub, ops = self._hub, operators(self._eq)

        def coefficients(t: np.ndarray) -> np.ndarray:
            w, a = hub.angular_velocity(t), hub.angular_acceleration(t)
            return np.stack([w**2 - rate**2, w - rate, a - accel, w**2, a])

        return LinearRemainder(ops.remainder_matrices, ops.remainder_loads, coefficients)


def simulate(beam: BeamParameters, hub: HubProfile, end_time: float, output_step: float | None = None,
             **options) -> SimulationResult:
    """Integrate eq. (28) of the paper's model from t = 0 in the rotating frame; the response of
    B (model ``rsm``). Options as documented on ``models.simulate`` (``simulate_linear``)."""
    return simulate_linear("rsm", DEFAULT_TERMS, beam, hub, end_time, output_step, **options)


def simulate_linear(
    model: str,
    default_terms: frozenset[str],
    beam: BeamParameters,
    hub: HubProfile,
    end_time: float,
    output_step: float | None = None,
    *,
    segments: int = DEFAULT_SEGMENTS,
    method: str | None = None,
    rtol: float | None = None,
    rk4_safety: float | None = None,
    modes: int | None = None,
    terms=None,
    initial_state: str = "rest",
    shape_points: int | None = None,
    divergence_threshold: float | None = None,
    max_steps: int | None = None,
    step: float | None = None,
) -> SimulationResult:
    """Integrate eq. (28) keeping ``terms`` (default ``default_terms``); the result of ``model``.

    Options as documented on ``models.simulate``: ``segments`` (n), ``method`` ("exact", "radau" or
    "rk4"; default ``default_method``), ``rtol`` (Radau, default 1e-7), ``step`` (the exact
    method's collocation step in a ramp), ``rk4_safety`` (RK4, default 0.9), ``modes`` (reduced
    basis), ``terms``, ``initial_state``, ``shape_points``, ``divergence_threshold`` and
    ``max_steps``. An option the chosen method does not use is warned about.
    """
    method = default_method(modes) if method is None else method
    if method == "rk4" and rtol is not None:
        warnings.warn("simulate: rtol has no effect with method='rk4'", stacklevel=3)
    if method in ("exact", "radau") and rk4_safety is not None:
        warnings.warn(f"simulate: rk4_safety has no effect with method={method!r}", stacklevel=3)
    if method != "exact" and step is not None:
        warnings.warn(f"simulate: step has no effect with method={method!r}", stacklevel=3)
    rtol = DEFAULT_RTOL if rtol is None else rtol
    rk4_safety = DEFAULT_RK4_SAFETY if rk4_safety is None else rk4_safety
    segments = check_segments(segments)
    kept = default_terms if terms is None else check_terms(terms)
    times = sample_times(beam, hub, end_time, output_step)
    bound = threshold_of(beam, divergence_threshold)
    max_steps = check_max_steps(max_steps)
    points = shape_coordinates(beam, shape_points)
    if method == "exact":
        step = scales.collocation_step(beam, hub, float(times[1] - times[0])) if step is None else require_range(
            "simulate", "step", step, low=0.0, low_inclusive=False, what="> 0 s")
    with single_blas_thread():
        start = _time.perf_counter()
        problem = ode_problem(beam, segments, hub, times[-1], method=method, rtol=rtol, rk4_safety=rk4_safety,
                              modes=modes, terms=kept, initial_state=initial_state, points=points, step=step)
        build_time = _time.perf_counter() - start
        start = _time.perf_counter()
        run = integrate(problem, times, bound, max_steps)
        wall = _time.perf_counter() - start
    stats = {"rhs_evaluations": run.evaluations["rhs_evaluations"], "terms": sorted(kept)} | problem.info
    if method != "rk4":
        stats |= {k: run.evaluations[k] for k in ("jacobian_evaluations", "lu_decompositions")}
    if run.max_steps_reached:
        stats["max_steps_reached"] = True
    fallbacks = [*stats.get("radau_after_collocation", ()), *run.fallbacks]
    if fallbacks:
        stats["radau_after_collocation"] = fallbacks
    tip, hub_angle, hub_rate = _hub_series(beam, segments, kept, hub, run.time, run.outputs, stats)
    shape = None if points is None else undeformed_shape(beam, points) + tip[:, 2:].reshape(-1, points.size, 2)
    return SimulationResult(
        model=model,
        time=run.time,
        tip_transverse=tip[:, 0],
        tip_axial=tip[:, 1],
        status=run.status,
        diverged_at=run.diverged_at,
        wall_time_s=wall,
        steps=run.steps,
        build_time_s=build_time,
        message=run.message or (f"|tip| exceeded {bound} m" if run.status == "diverged" else ""),
        solver_stats=stats,
        shape=shape,
        hub_angle=hub_angle,
        hub_rate=hub_rate,
    )


def default_method(modes: int | None) -> str:
    """The integrator of a run that names none: ``exact`` (on a torque-driven hub its
    collocation of the reduced equations, ``rsm_free_hub``), or ``radau`` for a reduced basis of
    ``modes``."""
    return "exact" if modes is None else "radau"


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


#: The former name (before a0cc94b), kept for one release with a FutureWarning.
critical_speed = renamed("models.rsm_linear.critical_speed", critical_rate, "a0cc94b")
