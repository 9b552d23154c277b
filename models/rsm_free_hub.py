"""The linear rigid segment models on a torque-driven hub: eq. (28) with theta(t) an unknown.

The hub angle is cyclic, so with J(v) = J_r + 2 f_c^T v + v^T M_c v (J_r: the hub, segment 0
and the straight segments about O) and b = f_a - G v the Lagrangian of eq. (28)'s T (16)
and Pi (21) (with the geometric potential for rsm-stiffened) gives (docs/free-hub.md):

    M v'' - b theta''  = theta'^2 (f_c + M_c v) - K v - 2 theta' G v'          (eq. 28)
    -b^T v'' + J(v) theta'' = tau(t) - 2 theta' (f_c + M_c v)^T v'             (hub)

a symmetric mass matrix, solved by its Schur complement J - b^T M^-1 b (> 0: the hub's and
segment 0's inertia). Conserved: H = J(v) theta' + v'^T G v - f_a^T v' changes by the
torque's impulse, E = 1/2 v'^T M v' + theta' (v'^T G v - f_a^T v') + 1/2 theta'^2 J(v)
+ 1/2 v^T K v by its work int tau theta' dt. Integrated by Radau (the equations are
nonlinear in theta') with the exact, dense Jacobian.
"""

from __future__ import annotations

import numpy as np
from scipy.integrate import Radau

from models import scales
from models.beam import BeamParameters
from models.hub_torque import TorqueHub, balances as hub_balances
from models.integrators import OdeProblem, phases
from models.rsm_matrices import Equations, absolute_tolerance, equations
from models.segments import hub_segment_inertia

#: The terms of eq. (28) the hub's equation needs: without one of them the pair is no longer
#: Lagrange's equations of one Lagrangian, and momentum and energy are not conserved.
REQUIRED_TERMS = frozenset({"softening", "coriolis", "hub_acceleration"})


def check_terms(terms: frozenset[str]) -> None:
    """ValueError unless ``terms`` keep ``REQUIRED_TERMS``."""
    missing = sorted(REQUIRED_TERMS - terms)
    if missing:
        raise ValueError(f"simulate.terms = {sorted(terms)!r}: a torque-driven hub needs {', '.join(missing)} too "
                         "(its equation and eq. 28 come from one Lagrangian)")


class FreeHub:
    """The coupled equations of ``Equations`` ``eq`` on the torque-driven ``hub``.

    State y = [v, v', theta, theta'] (3n, 3n, 1, 1)."""

    def __init__(self, beam: BeamParameters, eq: Equations, hub: TorqueHub) -> None:
        rsm = eq.rsm
        seg = rsm.segments
        self.eq, self.hub, self.size = eq, hub, rsm.size
        self.rigid_inertia = (hub.inertia + hub_segment_inertia(beam, seg.n)
                              + float(np.sum(seg.mass * seg.com_position**2 + seg.inertia)))

    def split(self, y: np.ndarray):
        N = self.size
        return y[:N], y[N:2 * N], y[2 * N], y[2 * N + 1]

    def inertia(self, v: np.ndarray) -> float:
        """J(v), kg m^2."""
        rsm = self.eq.rsm
        return self.rigid_inertia + 2 * rsm.centrifugal_load @ v + v @ (self.eq.centrifugal @ v)

    def rhs(self, t: float, y: np.ndarray) -> np.ndarray:
        eq, rsm = self.eq, self.eq.rsm
        v, w, _, rate = self.split(y)
        pull = rsm.centrifugal_load + eq.centrifugal @ v
        force = rate**2 * pull - rsm.stiffness @ v - 2.0 * rate * (rsm.gyroscopic @ w)
        b = rsm.inertial_load - rsm.gyroscopic @ v
        hub = float(self.hub.torque_at(t)) - 2.0 * rate * (pull @ w)
        accel = (hub + b @ (force / rsm.mass)) / (self.inertia(v) - b @ (b / rsm.mass))
        return np.concatenate([w, (force + b * accel) / rsm.mass, [rate, accel]])

    def jacobian(self, t: float, y: np.ndarray) -> np.ndarray:
        """d rhs / dy, dense: the hub couples every coordinate (a rank-one block through b)."""
        eq, rsm = self.eq, self.eq.rsm
        N, m = self.size, rsm.mass
        v, w, _, rate = self.split(y)
        Mc, K, G = eq.centrifugal, rsm.stiffness, rsm.gyroscopic
        pull = rsm.centrifugal_load + Mc @ v
        force = rate**2 * pull - K @ v - 2.0 * rate * (G @ w)
        b = rsm.inertial_load - G @ v
        bm, fm = b / m, force / m
        hub = float(self.hub.torque_at(t)) - 2.0 * rate * (pull @ w)
        D = self.inertia(v) - b @ bm
        accel = (hub + b @ fm) / D
        # gradients of the numerator N = R + b.F/m and of D = J(v) - b.b/m
        dN_dv = -2.0 * rate * (Mc @ w) + G @ fm + rate**2 * (Mc @ bm) - K @ bm
        dN_dw = -2.0 * rate * pull + 2.0 * rate * (G @ bm)
        dN_dr = -2.0 * pull @ w + (2.0 * rate * pull - 2.0 * (G @ w)) @ bm
        dD_dv = 2.0 * pull - 2.0 * (G @ bm)
        da_dv, da_dw, da_dr = (dN_dv - accel * dD_dv) / D, dN_dw / D, dN_dr / D
        jac = np.zeros((2 * N + 2, 2 * N + 2))
        jac[:N, N:2 * N] = np.eye(N)
        jac[N:2 * N, :N] = ((rate**2 * Mc - K - accel * G) / m[:, None]).toarray() + np.outer(bm, da_dv)
        jac[N:2 * N, N:2 * N] = (-2.0 * rate * G / m[:, None]).toarray() + np.outer(bm, da_dw)
        jac[N:2 * N, 2 * N + 1] = (2.0 * rate * pull - 2.0 * (G @ w)) / m + bm * da_dr
        jac[2 * N, 2 * N + 1] = 1.0
        jac[2 * N + 1, :N], jac[2 * N + 1, N:2 * N], jac[2 * N + 1, 2 * N + 1] = da_dv, da_dw, da_dr
        return jac

    def momentum(self, y: np.ndarray) -> float:
        """H about the hub axis, kg m^2/s."""
        rsm = self.eq.rsm
        v, w, _, rate = self.split(y)
        return self.inertia(v) * rate + w @ (rsm.gyroscopic @ v) - rsm.inertial_load @ w

    def energy(self, y: np.ndarray) -> float:
        """E = T + Pi (the hub's kinetic energy included), J."""
        rsm = self.eq.rsm
        v, w, _, rate = self.split(y)
        relative = w @ (rsm.gyroscopic @ v) - rsm.inertial_load @ w
        return (0.5 * w @ (rsm.mass * w) + rate * relative + 0.5 * rate**2 * self.inertia(v)
                + 0.5 * v @ (rsm.stiffness @ v))


def ode_problem(beam: BeamParameters, segments: int, hub: TorqueHub, end_time: float, *, rtol: float,
                terms: frozenset[str], initial_state: str, rows: np.ndarray) -> tuple[OdeProblem, FreeHub]:
    """The integration of the coupled equations from t = 0 (``rows``: the output maps of v, as
    ``rsm_linear.ode_problem`` makes them); its outputs are those rows, then the whole state."""
    check_terms(terms)
    eq = equations(beam, segments, terms)
    free = FreeHub(beam, eq, hub)
    N = eq.rsm.size
    start = np.zeros(2 * N + 2)
    start[2 * N + 1] = hub.initial_rate
    if initial_state == "steady":
        start[:N] = eq.steady_state(hub.initial_rate)
    velocity = scales.linear_velocity_scale(beam, hub)
    atol = np.r_[absolute_tolerance(beam, eq.rsm, rtol, velocity), rtol, rtol * velocity]
    maps = np.hstack([rows, np.zeros((rows.shape[0], N + 2))])

    def new_solver(t0, y0, t_bound, max_step):
        return Radau(free.rhs, t0, y0, t_bound, max_step=max_step, rtol=rtol, atol=atol, jac=free.jacobian)

    problem = OdeProblem(
        start=start, new_solver=new_solver,
        phases=phases(hub, end_time, scales.RAMP_STEPS),
        outputs=lambda y: np.concatenate([maps @ y, y]),
        state=lambda y: (y[:N], y[N:2 * N]), info={"hub_inertia_total": free.rigid_inertia})
    return problem, free




def balances(free: FreeHub, time: np.ndarray, states: np.ndarray) -> dict[str, float]:
    """``hub_torque.balances`` of the run's output ``time`` (s) and ``states``."""
    H = np.array([free.momentum(y) for y in states])
    E = np.array([free.energy(y) for y in states])
    return hub_balances(free.hub, time, states[:, -1], H, E)
