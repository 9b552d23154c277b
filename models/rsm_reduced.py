"""Reduced basis of the linear rigid segment models, eq. (28): clamped modes plus static correction.

Why: the full model's axial joint springs ring undamped after any spin-up at up to
omega_max ~ 1250 n rad/s, which an adaptive integrator must follow; the reduced model has
no frequency above the highest retained bending mode. It replaces the 3n coordinates by

    v = Phi q + Psi s,                                                          (R1)

* Phi, (3n, m): the m lowest eigenvectors of K x = omega^2 M x (the non-rotating clamped
  modes), M-orthonormal, so Phi^T M Phi = I and Phi^T K Phi = Lambda = diag(omega_j^2);
* Psi, (3n, c): static correction vectors, the static responses K^-1 f of every load the
  retained motion can feel: the two load vectors, K^-1 f_c and K^-1 f_a, and the
  state-dependent forces of the retained modes, K^-1 G Phi and K^-1 M_c Phi (a first-order
  Krylov block of each time-varying term of eq. 28), M-orthonormalised against Phi and among
  themselves, nearly dependent vectors dropped, then diagonalised by Rayleigh-Ritz
  (Psi^T K Psi = diag(mu_k), Psi^T M Psi = I).

M_c = s M_m - g K_G / theta'^2 is the centrifugal matrix of the kept terms (``rsm_matrices.Equations``);
below it is written M_m, and theta'' and 2 theta' stand for h theta'' and 2 c theta'.
Projecting eq. (28) on B = [Phi, Psi] projects every coefficient matrix exactly
(B^T M_c B, B^T G B, B^T f_c, B^T f_a), and gives for the two blocks

    q'' + 2 theta' (G_qq q' + G_qs s') + (Lambda - theta'^2 M_m,qq + theta'' G_qq) q
        - (theta'^2 M_m,qs - theta'' G_qs) s = theta'^2 f_c,q + theta'' f_a,q        (R2)
    s'' + 2 theta' (G_sq q' + G_ss s') + (diag mu - theta'^2 M_m,ss + theta'' G_ss) s
        - (theta'^2 M_m,sq - theta'' G_sq) q = theta'^2 f_c,s + theta'' f_a,s         (R3)

with X_ab = a^T X b for a, b in {Phi, Psi}. The correction coordinates s are taken
**quasi-static** (the mode-acceleration idea): their inertia s'' and their own velocity
term G_ss s' are dropped, so (R3) becomes the small linear system

    (diag mu - theta'^2 M_m,ss + theta'' G_ss) s
        = theta'^2 f_c,s + theta'' f_a,s + (theta'^2 M_m,sq - theta'' G_sq) q - 2 theta' G_sq q'  (R4)

i.e. s = S0 + Sq q + Sv q' at the current hub state, and its rate

    s' = Sq q' + Sv q'' + 2 theta' theta'' A^-1 f_c,s                                          (R5)

(A the matrix of R4; the d theta''/dt and dA/dt terms are left out) goes into the Coriolis
term G_qs s' of (R2), which then reads (I + 2 theta' G_qs Sv) q'' = ...: the axial
motion that follows the bending adds a gyroscopic mass of relative size ~ 4 theta'^2 / mu_1.
Only (q, q') are integrated.

Why quasi-static: carried as dynamic coordinates, the corrections bring the axial
frequencies and their ringing back. Why K^-1 G Phi: the axial tip motion of the linear
model is the stretch K^-1 f_c plus the axial response to the Coriolis and theta'' G forces
of the bending motion, the columns of G Phi; K^-1 M_m Phi is the static part of the
softening theta'^2 M_m that the retained modes miss. Measurements: docs/design.md.

At m = 3n the modes span everything, Psi is empty and the model is eq. (28) in modal
coordinates, a linear change of variables: with RK4 at the same step it reproduces the full
model to round-off.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg as sl
import scipy.sparse as sp
from scipy.integrate import Radau
from scipy.sparse.linalg import eigsh, splu

from models.beam import BeamParameters
from models.hub import HubProfile
from models import scales
from models.integrators import RK4, OdeProblem, phases
from models.rsm_matrices import Equations, absolute_tolerance, assemble, equations

#: A correction vector is dropped when less than this fraction of its M-norm is left after
#: orthogonalisation: it is then in the span already (always the case at m = 3n), and
#: keeping it would make the correction system (R4) singular to round-off.
DEPENDENCE_TOLERANCE = 1e-8

#: Largest model (3n coordinates) reduced with dense eigensolvers; beyond it, sparse ones.
DENSE_SIZE = 300


@dataclass(frozen=True, eq=False)
class ReducedRSM:
    """Reduced basis of eq. (28) and the projected matrices of (R2)-(R4), SI units.

    Coordinates: q (m modal coordinates, integrated) and s (c correction coordinates,
    quasi-static); both in sqrt(kg) m (M-orthonormal basis vectors carry 1/sqrt(kg)).

    Attributes
    ----------
    modes : int
        m, retained eigenvectors.
    modal_basis : ndarray, (3n, m)
        Phi, M-orthonormal eigenvectors of (K, M), lowest first.
    correction_basis : ndarray, (3n, c)
        Psi, M-orthonormal static correction vectors, K- and M-orthogonal to Phi.
    frequencies : ndarray, (m,)
        omega_j of the retained modes, rad/s.
    correction_stiffness : ndarray, (c,)
        mu_k = Psi_k^T K Psi_k, (rad/s)^2.
    equations : rsm_matrices.Equations
        The full model's equations with the kept terms.
    centrifugal_mass, gyroscopic : ndarray, (m + c, m + c)
        B^T M_c B and B^T G B, B = [Phi, Psi] (dimensionless: M-orthonormal basis).
    centrifugal_load, inertial_load : ndarray, (m + c,)
        B^T f_c and B^T f_a, sqrt(kg) m.
    """

    modes: int
    modal_basis: np.ndarray
    correction_basis: np.ndarray
    frequencies: np.ndarray
    correction_stiffness: np.ndarray
    equations: Equations
    centrifugal_mass: np.ndarray
    gyroscopic: np.ndarray
    centrifugal_load: np.ndarray
    inertial_load: np.ndarray

    @property
    def corrections(self) -> int:
        """c, number of quasi-static correction vectors kept."""
        return self.correction_basis.shape[1]

    @property
    def basis_size(self) -> int:
        """m + c."""
        return self.modes + self.corrections

    @property
    def basis(self) -> np.ndarray:
        """B = [Phi, Psi], (3n, m + c)."""
        return np.column_stack([self.modal_basis, self.correction_basis])


def check_modes(modes: int, size: int) -> int:
    """``modes`` as an int in 1..3n, or ValueError in the project's wording."""
    if isinstance(modes, bool) or not isinstance(modes, (int, np.integer)) or not 1 <= modes <= size:
        raise ValueError(
            f"simulate.modes = {modes!r}: must be None (full model) or an integer in 1..{size} (3n)"
        )
    return int(modes)


def _m_orthonormal_complement(vectors: np.ndarray, basis: np.ndarray, mass: np.ndarray) -> np.ndarray:
    """Columns of ``vectors`` M-orthonormalised against ``basis`` and each other.

    Modified Gram-Schmidt, two passes (one pass loses orthogonality when a vector is
    nearly in the span); M is diagonal (``mass``).
    """
    current = [basis[:, j] for j in range(basis.shape[1])]
    kept = []
    for x in vectors.T:
        norm0 = np.sqrt(x @ (mass * x))
        if norm0 == 0.0:
            continue
        y = x.copy()
        for _ in range(2):
            for b in current:
                y -= (b @ (mass * y)) * b
        norm = np.sqrt(y @ (mass * y))
        if norm <= DEPENDENCE_TOLERANCE * norm0:
            continue
        y /= norm
        current.append(y)
        kept.append(y)
    return np.array(kept).T if kept else np.zeros((basis.shape[0], 0))


@lru_cache(maxsize=32)
def reduce(beam: BeamParameters, segments: int, modes: int, terms: frozenset[str]) -> ReducedRSM:
    """Reduced basis (R1) with ``modes`` eigenvectors for ``beam`` in n = ``segments`` segments
    keeping ``terms``, from ``rsm_matrices.equations(beam, segments, terms)``.

    Dense eigen-decomposition of the 3n x 3n pencil (K, M) up to ``DENSE_SIZE`` coordinates,
    sparse shift-invert Lanczos beyond (dense is O(n^3)); the projection is built from the
    full model's matrices only, no segment data re-derived.
    """
    eq = equations(beam, segments, terms)
    rsm = eq.rsm
    modes = check_modes(modes, rsm.size)
    if rsm.size <= DENSE_SIZE or modes > rsm.size // 4:
        K = rsm.stiffness.toarray()
        lam, phi = sl.eigh(K, np.diag(rsm.mass), subset_by_index=[0, modes - 1])

        def static(loads: np.ndarray) -> np.ndarray:
            return sl.solve(K, loads, assume_a="pos")
    else:
        # Sparse for large n, so the build grows linearly: shift-invert Lanczos about 0 for
        # the lowest modes, one sparse factorisation of K for the static responses.
        K = sp.csc_array(rsm.stiffness)
        factor = splu(K)
        lam, phi = eigsh(K, k=modes, M=sp.diags_array(rsm.mass), sigma=0.0, which="LM",
                         v0=np.ones(rsm.size), tol=0.0)
        order = np.argsort(lam)
        lam, phi = lam[order], phi[:, order]
        static = factor.solve
    # M-normalise exactly (eigh's normalisation is to round-off already; this is cheap)
    phi /= np.sqrt(np.einsum("ij,i,ij->j", phi, rsm.mass, phi))
    loads = np.column_stack([rsm.centrifugal_load, rsm.inertial_load, rsm.gyroscopic @ phi, eq.centrifugal @ phi])
    psi = _m_orthonormal_complement(static(loads), phi, rsm.mass)
    mu = np.zeros(0)
    if psi.shape[1]:
        # Rayleigh-Ritz inside the correction block: (R4) then has a diagonal leading term
        mu, rotation = sl.eigh(psi.T @ (K @ psi))
        psi = psi @ rotation
    basis = np.column_stack([phi, psi])
    return ReducedRSM(
        modes=modes,
        modal_basis=phi,
        correction_basis=psi,
        frequencies=np.sqrt(lam),
        correction_stiffness=mu,
        equations=eq,
        centrifugal_mass=basis.T @ (eq.centrifugal @ basis),
        gyroscopic=basis.T @ (rsm.gyroscopic @ basis),
        centrifugal_load=basis.T @ rsm.centrifugal_load,
        inertial_load=basis.T @ rsm.inertial_load,
    )


class _Equations:
    """(R2) with s from (R4) and s' from (R5), for the state y = [q, q', t] (see ``ode_problem``)."""

    def __init__(self, red: ReducedRSM, hub: HubProfile, rows: np.ndarray) -> None:
        m = red.modes
        self.red, self.hub, self.m = red, hub, m
        self.rows = rows @ red.basis  # the outputs as linear maps of [q, s]
        q_, s_ = slice(0, m), slice(m, None)
        Mm, G = red.centrifugal_mass, red.gyroscopic
        self.lam = red.frequencies**2
        self.Mm_qq, self.Mm_qs, self.Mm_sq, self.Mm_ss = Mm[q_, q_], Mm[q_, s_], Mm[s_, q_], Mm[s_, s_]
        self.G_qq, self.G_qs, self.G_sq, self.G_ss = G[q_, q_], G[q_, s_], G[s_, q_], G[s_, s_]
        self.fc_q, self.fc_s = red.centrifugal_load[q_], red.centrifugal_load[s_]
        self.fa_q, self.fa_s = red.inertial_load[q_], red.inertial_load[s_]
        self.mu = np.diag(red.correction_stiffness)
        self.coriolis, self.euler = red.equations.coriolis, red.equations.hub_acceleration
        self._last_correction: tuple = (None, None)
        self._last_system: tuple = (None, None)

    def hub_state(self, t: float) -> tuple[float, float]:
        return float(self.hub.angular_velocity(t)), float(self.hub.angular_acceleration(t))

    def correction(self, rate: float, accel: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """s of (R4); q, qd may be (m,) or (m, k) at one hub state."""
        S0, Sq, Sv = self._correction_map(rate, accel)
        out = Sq @ q + Sv @ qd
        return out + (S0 if q.ndim == 1 else S0[:, None])

    def _correction_map(self, rate: float, accel: float):
        """(S0, Sq, Sv) with s = S0 + Sq q + Sv q' from (R4); cached for the last hub state
        (a constant-rate phase solves (R4) once)."""
        key = (rate, accel)
        if self._last_correction[0] != key:
            m, c = self.m, self.red.corrections
            if c == 0:
                maps = (np.zeros(0), np.zeros((0, m)), np.zeros((0, m)))
            else:
                euler = self.euler * accel
                rhs = np.column_stack(
                    [rate**2 * self.fc_s + euler * self.fa_s,
                     rate**2 * self.Mm_sq - euler * self.G_sq,
                     -2.0 * self.coriolis * rate * self.G_sq]
                )
                A = self.mu - rate**2 * self.Mm_ss + euler * self.G_ss
                sol = np.linalg.solve(A, rhs)
                maps = (sol[:, 0], sol[:, 1 : m + 1], sol[:, m + 1 :])
            self._last_correction = (key, maps)
        return self._last_correction[1]

    def correction_rate(self, rate: float, accel: float, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """s' of (R5): (R4) differentiated along the motion, d theta''/dt terms left out."""
        _, Sq, Sv = self._correction_map(rate, accel)
        return Sq @ qd + Sv @ qdd + self._stretch_rate(rate, accel)

    def _stretch_rate(self, rate: float, accel: float) -> np.ndarray:
        """2 theta' theta'' A^-1 f_c,s: rate of the centrifugal stretch of (R4) in a ramp."""
        if self.red.corrections == 0 or accel == 0.0:
            return np.zeros(self.red.corrections)
        A = self.mu - rate**2 * self.Mm_ss + self.euler * accel * self.G_ss
        return np.linalg.solve(A, 2.0 * rate * accel * self.fc_s)

    def _system(self, rate: float, accel: float):
        """(J, b) of the linear first-order system y' = J y + b for y = [q, q', t] at one hub
        state: (R2) with s of (R4) and s' of (R5) substituted; cached for the last hub state."""
        key = (rate, accel)
        if self._last_system[0] != key:
            m = self.m
            S0, Sq, Sv = self._correction_map(rate, accel)
            euler, coriolis = self.euler * accel, 2.0 * self.coriolis * rate
            C = rate**2 * self.Mm_qs - euler * self.G_qs  # force of s on the modes
            D = coriolis * self.G_qs  # Coriolis force of s' on the modes
            # (I + D Sv) q'' = (... - D Sq) q' + ...: the quasi-static axial motion adds a
            # (tiny, 4 theta'^2 / mu relative) gyroscopic mass to the modes
            E = np.linalg.inv(np.eye(m) + D @ Sv)
            J = np.zeros((2 * m + 1, 2 * m + 1))
            J[:m, m : 2 * m] = np.eye(m)
            J[m : 2 * m, :m] = E @ (rate**2 * self.Mm_qq - euler * self.G_qq - np.diag(self.lam) + C @ Sq)
            J[m : 2 * m, m : 2 * m] = E @ (-coriolis * self.G_qq + C @ Sv - D @ Sq)
            b = np.zeros(2 * m + 1)
            b[m : 2 * m] = E @ (
                rate**2 * self.fc_q + euler * self.fa_q + C @ S0 - D @ self._stretch_rate(rate, accel)
            )
            b[-1] = 1.0  # the clock
            self._last_system = (key, (J, b))
        return self._last_system[1]

    def acceleration(self, t: float, q: np.ndarray, qd: np.ndarray) -> np.ndarray:
        """q'' of (R2) with s of (R4) and s' of (R5)."""
        m = self.m
        J, b = self._system(*self.hub_state(t))
        return J[m : 2 * m, :m] @ q + J[m : 2 * m, m : 2 * m] @ qd + b[m : 2 * m]

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        J, b = self._system(*self.hub_state(t))
        return J @ y + b

    def jacobian(self, t: float, y: np.ndarray) -> np.ndarray:
        """Exact d rhs / d y; the clock column is left zero (the dependence on t through
        theta'(t) and theta''(t) only slows Newton's convergence a little in a ramp, it
        does not change the solution)."""
        return self._system(*self.hub_state(t))[0]

    def outputs(self, y: np.ndarray) -> np.ndarray:
        """The outputs (``rows`` of v) of a state (2m + 1,) or a block (2m + 1, k)."""
        m = self.m
        if y.ndim == 1:
            return self.rows @ self.coordinates(y)
        rates = np.asarray(self.hub.angular_velocity(y[-1]), dtype=float)
        accels = np.asarray(self.hub.angular_acceleration(y[-1]), dtype=float)
        if np.all(rates == rates[0]) and np.all(accels == accels[0]):
            # one hub state for the whole block (a constant-rate phase): one product
            q, qd = y[:m], y[m : 2 * m]
            s = self.correction(float(rates[0]), float(accels[0]), q, qd)
            return self.rows @ np.vstack([q, s])
        return np.column_stack([self.rows @ self.coordinates(y[:, k]) for k in range(y.shape[1])])

    def full_state(self, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Coordinates v and velocities v' of eq. (28) for a reduced state y.

        v = Phi q + Psi s (R1) with s from (R4); v' = Phi q' + Psi s' with s' from (R5) (exact
        for the quasi-static s in a constant-rate phase; in a ramp it misses the d theta''/dt
        term of the transverse correction, which the Coriolis term of (R2) never sees: f_a
        has no axial rows).
        """
        m, red = self.m, self.red
        t = float(y[-1])
        rate, accel = self.hub_state(t)
        q, qd = y[:m], y[m : 2 * m]
        s = self.correction(rate, accel, q, qd)
        sd = self.correction_rate(rate, accel, qd, self.acceleration(t, q, qd))
        return red.modal_basis @ q + red.correction_basis @ s, red.modal_basis @ qd + red.correction_basis @ sd

    def coordinates(self, y: np.ndarray) -> np.ndarray:
        """[q, s] of a state (2m + 1,)."""
        m = self.m
        rate, accel = self.hub_state(float(y[-1]))
        q, qd = y[:m], y[m : 2 * m]
        return np.concatenate([q, self.correction(rate, accel, q, qd)])


def ode_problem(
    beam: BeamParameters,
    segments: int,
    hub: HubProfile,
    end_time: float,
    modes: int,
    *,
    method: str = "radau",
    rtol: float = 1e-7,
    rk4_safety: float = 0.9,
    terms: frozenset[str],
    initial_state: str = "rest",
    rows: np.ndarray,
) -> OdeProblem:
    """The reduced integration for the state y = [q, q', t] from t = 0, at rest (q = 0) or at
    the steady state of the reduced equations at theta'(0) (``initial_state="steady"``).

    The clock t is carried as the last state component (t' = 1, integrated exactly by
    both methods) because the outputs depend on the hub state through s of (R4), and
    ``models.integrators.integrate`` samples outputs from states alone. Arguments as in
    ``rsm_linear.ode_problem`` (checked there); the outputs are ``rows`` (k, 3n) of v;
    ``OdeProblem.state`` maps y back to eq. (28).

    Radau's absolute tolerance on q_j is the full model's (``rsm_matrices.absolute_tolerance``)
    mapped through the mode: the largest q_j error that moves no coordinate k by more
    than atol_k, min_k atol_k / |Phi_kj|; the same for velocities. RK4's step is
    ``rk4_safety`` 2 sqrt(2) / omega_m, omega_m the highest retained frequency (the
    quasi-static block adds none).
    """
    red = reduce(beam, segments, modes, terms)
    eq = _Equations(red, hub, rows)
    if method == "radau":
        N = red.modal_basis.shape[0]
        full = absolute_tolerance(beam, assemble(beam, segments), rtol, scales.linear_velocity_scale(beam, hub))
        magnitude = np.abs(red.modal_basis)
        with np.errstate(divide="ignore"):
            pos = np.min(full[:N, None] / magnitude, axis=0)
            vel = np.min(full[N:, None] / magnitude, axis=0)
        atol = np.concatenate([pos, vel, [rtol * end_time]])

        def new_solver(t0, y0, t_bound, max_step):
            return Radau(eq.rhs, t0, y0, t_bound, max_step=max_step, rtol=rtol, atol=atol, jac=eq.jacobian)
        stepping = {}
    else:
        step = rk4_safety * 2.0 * np.sqrt(2.0) / red.frequencies.max()
        stepping = {"step_size": step}  # outside a ramp; a ramp's phase caps it at t_f / RAMP_STEPS

        def new_solver(t0, y0, t_bound, max_step):
            return RK4(eq.rhs, t0, y0, t_bound, step=min(step, max_step))
    start = np.zeros(2 * red.modes + 1)
    if initial_state == "steady":
        # q' = 0 and q'' = 0 in (R2) at the constant initial rate: J_qq q = -b_q
        m = red.modes
        J, b = eq._system(float(hub.angular_velocity(0.0)), 0.0)
        start[:m] = np.linalg.solve(J[m : 2 * m, :m], -b[m : 2 * m])
    return OdeProblem(
        start=start,
        new_solver=new_solver,
        phases=phases(hub, end_time, scales.RAMP_STEPS),
        outputs=eq.outputs,
        state=eq.full_state,
        info={"modes": red.modes, "basis_size": red.basis_size,
              "highest_frequency": float(red.frequencies.max())} | stepping,
    )
