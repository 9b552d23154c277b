"""The linear rigid segment models on a torque-driven hub: eq. (28) with theta(t) an unknown.

The hub angle is cyclic, so with J(v) = J_r + 2 f_c^T v + v^T M_c v (J_r: the hub, segment 0
and the straight segments about O) and b = f_a - G v the Lagrangian of eq. (28)'s T (16)
and Pi (21) (with the geometric potential for rsm-stiffened) gives (docs/free-hub.md):

    M v'' - b theta''  = theta'^2 (f_c + M_c v) - K v - 2 theta' G v'          (eq. 28)
    -b^T v'' + J(v) theta'' = tau(t) - 2 theta' (f_c + M_c v)^T v'             (hub)

a symmetric mass matrix, solved by its Schur complement J - b^T M^-1 b (> 0: the hub's and
segment 0's inertia). Conserved: H = J(v) theta' + v'^T G v - f_a^T v' changes by the
torque's impulse, E = 1/2 v'^T M v' + theta' (v'^T G v - f_a^T v') + 1/2 theta'^2 J(v)
+ 1/2 v^T K v by its work int tau theta' dt. ``exact_problem`` (method "exact", the default)
integrates them in Routh's form, H a state and theta' = (H - h) / J, by exponential
collocation in each phase's eigen-coordinates, the modes past two periods a step on their
slow manifold plus their free vibration; ``ode_problem`` (method "radau") by Radau with the
exact, dense Jacobian (docs/free-hub.md, "How it is integrated").
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
from scipy.integrate import Radau

from models import scales
from models.beam import BeamParameters
from models.collocation import _LAGRANGE, NODES, ExponentialCollocation
from models.exact import Decomposition, ModalDense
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
        # the reduced form's blocks of states at once: dense products, as dense as its decomposition
        self._dense = tuple(np.asarray(M.toarray()) for M in (eq.centrifugal, rsm.stiffness, rsm.gyroscopic))
        self._stacked = np.vstack([self._dense[0], self._dense[2], self._dense[1]])  # M_c, G, K
        self._inverse_mass, self._fc, self._fa = 1.0 / rsm.mass, rsm.centrifugal_load, rsm.inertial_load

    def split(self, y: np.ndarray):
        N = self.size
        return y[:N], y[N:2 * N], y[2 * N], y[2 * N + 1]

    def inertia(self, v: np.ndarray) -> float:
        """J(v), kg m^2 (of a (3n, k) block: (k,))."""
        return self.rigid_inertia + 2 * self.eq.rsm.centrifugal_load @ v + np.sum(v * (self._dense[0] @ v), axis=0)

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
        return self._jacobian(float(self.hub.torque_at(t)), y)

    def _jacobian(self, torque: float, y: np.ndarray, elastic: bool = True) -> np.ndarray:
        eq, rsm = self.eq, self.eq.rsm
        N, m = self.size, rsm.mass
        v, w, _, rate = self.split(y)
        Mc, K, G = eq.centrifugal, rsm.stiffness, rsm.gyroscopic
        pull = rsm.centrifugal_load + Mc @ v
        force = rate**2 * pull - K @ v - 2.0 * rate * (G @ w)
        b = rsm.inertial_load - G @ v
        bm, fm = b / m, force / m
        hub = torque - 2.0 * rate * (pull @ w)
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
        direct = rate**2 * Mc - K - accel * G if elastic else rate**2 * Mc - accel * G
        jac[N:2 * N, :N] = (direct / m[:, None]).toarray() + np.outer(bm, da_dv)
        jac[N:2 * N, N:2 * N] = (-2.0 * rate * G / m[:, None]).toarray() + np.outer(bm, da_dw)
        jac[N:2 * N, 2 * N + 1] = (2.0 * rate * pull - 2.0 * (G @ w)) / m + bm * da_dr
        jac[2 * N, 2 * N + 1] = 1.0
        jac[2 * N + 1, :N], jac[2 * N + 1, N:2 * N], jac[2 * N + 1, 2 * N + 1] = da_dv, da_dw, da_dr
        return jac

    def rate(self, x: np.ndarray) -> np.ndarray:
        """theta' = (H - h(v, v')) / J(v) of reduced states x = [v, v', theta, H] (or a (size, k)
        block of them), rad/s."""
        rsm, N = self.eq.rsm, self.size
        Mc, _, G = self._dense
        v, w, momentum = x[:N], x[N:2 * N], x[2 * N + 1]
        relative = np.sum(w * (G @ v), axis=0) - rsm.inertial_load @ w
        inertia = self.rigid_inertia + 2 * rsm.centrifugal_load @ v + np.sum(v * (Mc @ v), axis=0)
        return (momentum - relative) / inertia

    def states(self, x: np.ndarray) -> np.ndarray:
        """The states y = [v, v', theta, theta'] of reduced states x (or of a block)."""
        return np.concatenate([x[:2 * self.size + 1], self.rate(x)[None]])

    def reduced(self, y: np.ndarray) -> np.ndarray:
        """The reduced state x = [v, v', theta, H] of a state y."""
        return np.r_[y[:2 * self.size + 1], self.momentum(y)]

    def reduced_rhs(self, torque, x: np.ndarray, elastic: bool = True) -> np.ndarray:
        """x' = [v', v'', theta', tau] of reduced states x under the torques ``torque`` (N m; a
        (size, k) block under k torques, or one state): eq. (28) and the hub's equation with theta'
        from H; without ``elastic``, v'' less its term -M^-1 K v (formed without it, so that
        nothing cancels)."""
        N = self.size
        v, w, momentum = x[:N], x[N:2 * N], x[2 * N + 1]
        column = (slice(None),) + (None,) * (x.ndim - 1)
        inverse_mass, fc, fa = self._inverse_mass[column], self._fc[column], self._fa[column]
        Mcv, Gv, Kv = np.split(self._stacked @ v, 3)
        Gw = self._dense[2] @ w
        inertia = self.rigid_inertia + 2.0 * (fc * v).sum(axis=0) + (v * Mcv).sum(axis=0)
        rate = (momentum - (w * Gv).sum(axis=0) + (fa * w).sum(axis=0)) / inertia
        pull = fc + Mcv
        inertial = rate**2 * pull - 2.0 * rate * Gw
        force = inertial - Kv
        bm = (fa - Gv) * inverse_mass
        hub = torque - 2.0 * rate * (pull * w).sum(axis=0)
        accel = (hub + (bm * force).sum(axis=0)) / (inertia - (bm * (fa - Gv)).sum(axis=0))
        return np.concatenate([w, (force if elastic else inertial) * inverse_mass + bm * accel, rate[None],
                               np.broadcast_to(torque, rate.shape)[None]])

    def reduced_jacobian(self, torque: float, x: np.ndarray, elastic: bool = True) -> np.ndarray:
        """d reduced_rhs / dx, dense: ``jacobian`` with theta' = (H - h) / J by the chain rule
        (d theta'/dv = (G v' - 2 theta' (f_c + M_c v)) / J, d theta'/dv' = b / J, d theta'/dH = 1 / J)."""
        rsm, N = self.eq.rsm, self.size
        y = self.states(x)
        v, w, _, rate = self.split(y)
        full = self._jacobian(torque, y, elastic)
        inertia = self.inertia(v)
        d_rate = np.zeros(2 * N + 2)
        d_rate[:N] = (rsm.gyroscopic @ w - 2.0 * rate * (rsm.centrifugal_load + self.eq.centrifugal @ v)) / inertia
        d_rate[N:2 * N] = (rsm.inertial_load - rsm.gyroscopic @ v) / inertia
        d_rate[2 * N + 1] = 1.0 / inertia
        jac = np.zeros((2 * N + 2, 2 * N + 2))
        jac[:2 * N + 1] = full[:2 * N + 1] + np.outer(full[:2 * N + 1, 2 * N + 1], d_rate)
        jac[:2 * N + 1, 2 * N + 1] = full[:2 * N + 1, 2 * N + 1] / inertia
        return jac

    def momentum(self, y: np.ndarray) -> float:
        """H about the hub axis, kg m^2/s (of a (size, k) block of states: (k,))."""
        rsm = self.eq.rsm
        v, w, _, rate = self.split(y)
        return self.inertia(v) * rate + np.sum(w * (self._dense[2] @ v), axis=0) - rsm.inertial_load @ w

    def energy(self, y: np.ndarray) -> float:
        """E = T + Pi (the hub's kinetic energy included), J (of a block: (k,))."""
        rsm = self.eq.rsm
        _, K, G = self._dense
        v, w, _, rate = self.split(y)
        m = rsm.mass.reshape((-1,) + (1,) * (y.ndim - 1))
        relative = np.sum(w * (G @ v), axis=0) - rsm.inertial_load @ w
        return (0.5 * np.sum(m * w * w, axis=0) + rate * relative + 0.5 * rate**2 * self.inertia(v)
                + 0.5 * np.sum(v * (K @ v), axis=0))


def _piece_end(t_bound: float) -> float:
    """The last time (s) before a phase's end ``t_bound`` at which the torque is the phase's own:
    a step of the torque at a row (switched off at its end, say) belongs to the next phase, and a
    stage at the phase's end takes the torque from the left."""
    return float(np.nextafter(t_bound, -np.inf))


def _phase_torque(hub: TorqueHub, t0: float, t_bound: float):
    """tau(t) (N m) of the phase [t0, t_bound] (s), one linear piece of the table: its value at
    t_bound from the left (``_piece_end``), a formula that costs nothing to evaluate."""
    end = _piece_end(t_bound)
    start, stop = float(hub.torque_at(t0)), float(hub.torque_at(end))
    slope = (stop - start) / (end - t0) if end > t0 else 0.0
    return lambda t: start + slope * (np.asarray(t, dtype=float) - t0)


def _initial(beam: BeamParameters, segments: int, hub: TorqueHub, terms: frozenset[str], initial_state: str
             ) -> tuple[Equations, FreeHub, np.ndarray]:
    """(equations, ``FreeHub``, y(0) = [v, v', theta, theta'] at rest or at the relative
    equilibrium of the hub's initial rate) of a torque-driven run."""
    check_terms(terms)
    eq = equations(beam, segments, terms)
    N = eq.rsm.size
    start = np.zeros(2 * N + 2)
    start[2 * N + 1] = hub.initial_rate
    if initial_state == "steady":
        start[:N] = eq.steady_state(hub.initial_rate)
    return eq, FreeHub(beam, eq, hub), start


def ode_problem(beam: BeamParameters, segments: int, hub: TorqueHub, end_time: float, *, rtol: float,
                terms: frozenset[str], initial_state: str, rows: np.ndarray) -> tuple[OdeProblem, FreeHub]:
    """The integration of the coupled equations from t = 0 (``rows``: the output maps of v, as
    ``rsm_linear.ode_problem`` makes them); its outputs are those rows, then the whole state."""
    eq, free, start = _initial(beam, segments, hub, terms, initial_state)
    N = eq.rsm.size
    velocity = scales.linear_velocity_scale(beam, hub)
    atol = np.r_[absolute_tolerance(beam, eq.rsm, rtol, velocity), rtol, rtol * velocity]
    maps = np.hstack([rows, np.zeros((rows.shape[0], N + 2))])

    def new_solver(t0, y0, t_bound, max_step):
        end = _piece_end(t_bound)
        return Radau(lambda t, y: free.rhs(min(t, end), y), t0, y0, t_bound, max_step=max_step, rtol=rtol,
                     atol=atol, jac=lambda t, y: free.jacobian(min(t, end), y))

    problem = OdeProblem(
        start=start, new_solver=new_solver,
        phases=phases(hub, end_time, scales.RAMP_STEPS),
        outputs=lambda y: np.concatenate([maps @ y, y]),
        state=lambda y: (y[:N], y[N:2 * N]), info={"hub_inertia_total": free.rigid_inertia})
    return problem, free

#: |lambda| h past which a mode of A_ref is taken quasi-static in a collocation step of h: more
#: than two of its periods in a step, eight times the fastest mode the default step resolves
#: (a quarter period per step, ``scales.collocation_step``).
QUASI_STATIC_PHASE = 4 * np.pi


@lru_cache(maxsize=16)
def linearisation(beam: BeamParameters, segments: int, terms: frozenset[str], hub: TorqueHub,
                  t_ref: float) -> tuple[np.ndarray, Decomposition]:
    """A_ref less its elastic block -M^-1 K, and A_ref's eigen-decomposition: the Jacobian of the
    reduced equations in (v, v') at v = v' = 0 with the rigid body's rate and the torque at t_ref
    (s), the rows and columns of theta and H zero (their motion is the remainder's); kept for
    the runs that share it."""
    free = FreeHub(beam, equations(beam, segments, terms), hub)
    N = free.size
    x = np.zeros(2 * N + 2)
    x[2 * N + 1] = free.rigid_inertia * float(hub.rigid_motion(beam).angular_velocity(t_ref))
    torque = float(hub.torque_at(t_ref))
    A, rest = free.reduced_jacobian(torque, x), free.reduced_jacobian(torque, x, elastic=False)
    for matrix in (A, rest):
        matrix[2 * N:], matrix[:, 2 * N:] = 0.0, 0.0
    return rest, Decomposition(A)


class _ReducedCollocation(ExponentialCollocation):
    """``collocation.ExponentialCollocation`` of x' = A_ref x + g(t, x) with the nonlinear
    remainder g = ``remainder``(t, x) of the reduced equations (blocks of k states at k times)."""

    def __init__(self, fun, t0, y0, t_bound, decomposition: Decomposition, remainder, step: float,
                 cutoff: float, **extraneous):
        self._quasi_static = np.flatnonzero(np.abs(decomposition.lam) > cutoff)
        self._own_weights: dict = {}
        super().__init__(fun, t0, y0, t_bound, decomposition, remainder, step, **extraneous)
        # the fast modes' free vibration about their slow manifold, carried exactly and apart:
        # z = -g / lambda - g' / lambda^2 + c exp(lambda (t - t0)), the remainder fed the slow
        # part only (here to zeroth order; the first step's stages set c to first order)
        S, lam = self._quasi_static, decomposition.lam[self._quasi_static]
        slow = -self._g(np.array([[t0]]), self._z[:, None])[S, 0] / lam
        self._free, self._free_old = self._z[S] - slow, None
        self._z[S] = slow

    def _prepare(self, remainder) -> None:
        self._remainder, self._inverse = remainder, self._decomposition.inverse
        self._coefficients = lambda t: np.asarray(t, dtype=float)[None, :]

    def _weights(self, h: float, theta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        # the modes past the cutoff on their slow manifold at every fraction theta of the step,
        # g interpolated through the stages (no exp(theta h lambda): their free vibration is apart)
        key = (h, np.round(theta, 10).tobytes())
        if key not in self._own_weights:
            E, W = super()._weights(h, theta)
            E, W, S = E.copy(), W.copy(), self._quasi_static
            lam = self._decomposition.lam[S][None, None, :]
            powers = np.arange(NODES)
            theta = np.asarray(theta, dtype=float)[:, None]
            basis = theta ** powers @ _LAGRANGE.T  # l_j(theta), (k, s)
            # l_j'(theta) / h, 1/s; none over a sliver of a step (the rounding of t at a phase's end)
            sliver = h <= 1e-6 * self.h
            slope = 0 * basis if sliver else (powers * theta ** np.maximum(powers - 1, 0)) @ _LAGRANGE.T / h
            E[:, S] = 0.0
            # z = -g / lambda - g' / lambda^2: the slow manifold to first order in (rate of g) / lambda
            W[:, :, S] = -basis[:, :, None] / lam - slope[:, :, None] / lam**2
            self._own_weights[key] = E, W
        return self._own_weights[key]

    def _g(self, coefficients: np.ndarray, Z: np.ndarray) -> np.ndarray:
        return self._inverse @ self._remainder(coefficients[0], (self._decomposition.basis @ Z).real)

    def _with_free(self, z: np.ndarray, free: np.ndarray) -> np.ndarray:
        """Carried coordinates z (half, k) plus the fast modes' free vibration ``free`` (fast, k)."""
        out = z.copy()
        out[self._quasi_static] += free
        return out

    def _step_impl(self):
        h, first = min(self.h, self.t_bound - self.t), self._stages is None
        start = self._z[self._quasi_static] + self._free if first else None
        ok, message = super()._step_impl()
        if ok:
            lam = self._decomposition.lam[self._quasi_static]
            if first:  # the free vibration about the slow manifold the first step's stages give at t0
                _, W = self._weights(h, np.zeros(1))
                self._free = start - np.einsum("kjn,nj->nk", W, self._stages)[self._quasi_static, 0]
            self._free_old, self._free = self._free, self._free * np.exp(h * lam)
            self.y = (self._decomposition.basis @ self._with_free(self._z[:, None], self._free[:, None])[:, 0]).real
        return ok, message

    def _dense_output_impl(self):
        t_old, h, z, stages = self._previous
        lam, free = self._decomposition.lam[self._quasi_static], self._free_old

        def coordinates(t: np.ndarray) -> np.ndarray:
            tau = np.asarray(t, dtype=float) - t_old
            E, W = self._weights(h, tau / h)
            slow = E.T * z[:, None] + np.einsum("kjn,nj->nk", W, stages)
            return self._with_free(slow, free[:, None] * np.exp(lam[:, None] * tau[None, :]))

        return ModalDense(t_old, self.t, self._decomposition, coordinates)


def exact_problem(beam: BeamParameters, segments: int, hub: TorqueHub, end_time: float, *, rtol: float,
                  step: float, terms: frozenset[str], initial_state: str, rows: np.ndarray) -> OdeProblem:
    """The reduced equations from t = 0 by exponential collocation in steps of ``step`` (s): each
    phase in the eigen-coordinates of A_ref (``linearisation`` at its middle), the stiff axial
    modes through exp(h Lambda); Radau at ``rtol`` on the same state where A_ref's eigenvectors
    are too ill-conditioned, or for the rest of a phase whose sweeps did not settle. Outputs as
    ``ode_problem``'s (the states y = [v, v', theta, theta'] after ``rows``)."""
    eq, free, start = _initial(beam, segments, hub, terms, initial_state)
    N = eq.rsm.size
    start = free.reduced(start)
    velocity = scales.linear_velocity_scale(beam, hub)
    atol = np.r_[absolute_tolerance(beam, eq.rsm, rtol, velocity), rtol, rtol * velocity * free.rigid_inertia]
    maps = np.hstack([rows, np.zeros((rows.shape[0], N + 2))])
    info = {"hub_inertia_total": free.rigid_inertia, "collocation_step": step}

    def radau(t0, x0, t_bound, max_step):
        torque = _phase_torque(hub, t0, t_bound)
        return Radau(lambda t, x: free.reduced_rhs(torque(t), x), t0, x0, t_bound, max_step=max_step, rtol=rtol,
                     atol=atol, jac=lambda t, x: free.reduced_jacobian(float(torque(t)), x))

    def new_solver(t0, x0, t_bound, max_step):
        rest, decomposition = linearisation(beam, segments, terms, hub, 0.5 * (t0 + t_bound))
        info["exact_condition"] = max(info.get("exact_condition", 0.0), decomposition.condition)
        if not decomposition.usable:
            return radau(t0, x0, t_bound, max_step)
        torque = _phase_torque(hub, t0, t_bound)
        return _ReducedCollocation(free.reduced_rhs, t0, x0, t_bound, decomposition,
                                   lambda t, x: free.reduced_rhs(torque(t), x, elastic=False) - rest @ x,
                                   step=step, cutoff=QUASI_STATIC_PHASE / step)

    def outputs(x):
        y = free.states(x)
        return np.concatenate([maps @ y, y])

    return OdeProblem(start=start, new_solver=new_solver, phases=phases(hub, end_time, scales.RAMP_STEPS),
                      outputs=outputs, state=lambda x: (x[:N], x[N:2 * N]), info=info, fallback=radau)


def balances(free: FreeHub, time: np.ndarray, states: np.ndarray) -> dict[str, float]:
    """``hub_torque.balances`` of the run's output ``time`` (s) and ``states``."""
    H, E = free.momentum(states.T), free.energy(states.T)
    return hub_balances(free.hub, time, states[:, -1], H, E)
