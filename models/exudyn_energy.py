"""Energy diagnostics of the Exudyn models (chain, ancf, beam2d), sampled at the output times of a run.

For a hub turning at the constant rate W about the axis O z, the Jacobi integral of the beam

    H = T - W L_z + V = T_rel - W^2 I_O(q) / 2 + V

is a constant of motion (the hub's prescribed motion does work, T + V is not constant).
T is the inertial kinetic energy of the beam bodies (the prescribed hub excluded, the tip
mass included), L_z their angular momentum about O, I_O(q) their current moment of
inertia about O, V the elastic energy and T_rel = T - W L_z + W^2 I_O / 2 the kinetic
energy seen in the frame rotating with the hub. While the hub rate changes, W is taken as
theta_dot(t) and H changes by dH/dt = -theta_ddot L_z (the explicit time dependence of the
rotating-frame Lagrangian), which the tests use as a check over a spin-up.

How each term is computed (the model's state at an accepted step, inertial coordinates):

* chain: T = sum 1/2 m_i |v_i|^2 + 1/2 J_i omega_i^2, L_z = sum m_i (x_i vy_i - y_i vx_i)
  + J_i omega_i, I_O = sum m_i |r_i|^2 + J_i over segments 1..n (mass centres and the
  inertias of ``segment_data``; the tip mass is inside segment n). V = 1/2 sum over the
  joints of f . Delta p + m . theta with the connectors' own outputs ``DisplacementLocal``
  (Delta p in the frame of the marker on segment i - 1) and ``Rotation`` (theta), and the
  spring force/torque (f, m) = k (Delta p, theta) of the connector's diagonal stiffness
  (linear springs). With zero damping (f, m) equals the connector's ``ForceLocal`` and
  ``TorqueLocal`` (checked in tests/test_hard_cases_exudyn.py); with damping it is the
  spring part only, as the dampers store no energy.
* ancf: element by element from the nodal coordinates q = [r_0, r_0', r_1, r_1'] (reference
  plus current ODE2 coordinates) and velocities, with the cubic shape functions of
  ``ObjectANCFCable2D``. T = 1/2 qdot^T M qdot, L_z = rho A int (r x rdot)_z dx and
  I_O = rho A int |r|^2 dx by 4-point Gauss quadrature, exact for these degree-6
  polynomials; the tip mass point at the last node adds 1/2 m_T |v_B|^2, m_T (r_B x v_B)_z,
  m_T |r_B|^2. V = int 1/2 EA eps^2 + 1/2 EI K^2 dx with eps = |r'| - 1 and the material
  curvature K = (r' x r'')_z / |r'|^2, integrated with the rules Exudyn uses for the
  elastic forces (useReducedOrderIntegration = 0: 5 Gauss points for the axial term,
  3 for bending). With these rules V is the exact potential of Exudyn's discrete elastic
  forces (dV/dq = Q_e), so H is conserved by the discrete model as far as the time
  integrator conserves energy, not only up to a quadrature error. eps and K agree with the
  element's ``StrainLocal`` / ``CurvatureLocal`` outputs at the Gauss points (tested).
* beam2d: T, L_z and I_O from the nodal positions, angles and their rates with the elements'
  Lagrange shape functions (order + 1 Gauss points, exact for these polynomials), rho A for
  the translations and rho I for the cross-section rotation (T adds 1/2 rho I phi_dot^2,
  L_z adds rho I phi_dot, I_O adds rho I); the tip mass as for ancf. V is the sum of the
  elements' own ``PotentialEnergy`` outputs (Exudyn's strain energy of the elastic forces).

Sampling: a post-step user function (called by Exudyn after the initial state and after
every accepted step, where the tip sensor stores its samples) evaluates the terms at the
steps that bracket an output time; the series are linear in between, as the tip series.
Nothing of this exists in a normal run: no sensor, no file, no user function.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass

import exudyn as exu
import numpy as np

from models.hub import HubProfile
from models.run_options import DEFAULT_SEGMENTS

_CURRENT = exu.ConfigurationType.Current
_REFERENCE = exu.ConfigurationType.Reference
_DISPLACEMENT = exu.OutputVariableType.DisplacementLocal
_ROTATION = exu.OutputVariableType.Rotation

#: Models with energy diagnostics, by name (as in ``models.MODEL_MODULES``).
ENERGY_MODELS = {"chain": "models.exudyn_chain", "ancf": "models.exudyn_ancf", "beam2d": "models.exudyn_beam2d"}


@dataclass(frozen=True, eq=False)
class EnergySeries:
    """Energy diagnostics of a run at its output times (``SimulationResult.time``), SI units.

    Attributes
    ----------
    time : ndarray
        Output times, s (equal to the result's ``time``).
    jacobi_integral : ndarray
        H = T - W L_z + V with W = theta_dot(t), J; constant while W is.
    relative_kinetic_energy : ndarray
        T_rel, kinetic energy in the frame rotating with the hub at theta_dot(t), J.
    kinetic_energy : ndarray
        T, inertial kinetic energy of the beam bodies and the tip mass, J.
    angular_momentum : ndarray
        L_z about the hub axis O, kg m^2/s.
    elastic_energy : ndarray
        V, J.
    hub_rate : ndarray
        W = theta_dot(t), rad/s.
    """

    time: np.ndarray
    jacobi_integral: np.ndarray
    relative_kinetic_energy: np.ndarray
    kinetic_energy: np.ndarray
    angular_momentum: np.ndarray
    elastic_energy: np.ndarray
    hub_rate: np.ndarray


@dataclass(frozen=True)
class EnergyTerms:
    """T (J), L_z (kg m^2/s), I_O (kg m^2) and V (J) of one state."""

    kinetic_energy: float
    angular_momentum: float
    inertia: float
    elastic_energy: float

    def jacobi_integral(self, rate: float) -> float:
        """H = T - W L_z + V for the hub rate W (rad/s), J."""
        return self.kinetic_energy - rate * self.angular_momentum + self.elastic_energy

    def relative_kinetic_energy(self, rate: float) -> float:
        """T_rel = T - W L_z + W^2 I_O / 2 for the hub rate W (rad/s), J."""
        return self.kinetic_energy - rate * self.angular_momentum + 0.5 * rate**2 * self.inertia


def _state(mbs: exu.MainSystem) -> tuple[np.ndarray, np.ndarray]:
    """Total ODE2 coordinates (reference + current) and their velocities."""
    data = mbs.systemData
    q = data.GetODE2Coordinates(configuration=_REFERENCE) + data.GetODE2Coordinates()
    return q, data.GetODE2Coordinates_t()


class ChainEnergy:
    """Energy terms of the rigid segment chain (see the module docstring).

    Parameters
    ----------
    nodes : list of int
        ``NodeRigidBody2D`` of segments 1..n.
    mass, inertia : array_like, (n,)
        m_i (kg) and J_i about the mass centre (kg m^2).
    connectors : list of int
        The joints' ``ObjectConnectorRigidBodySpringDamper``.
    stiffness : array_like, (n, 3)
        Diagonal springs (c_p, c_q, c_r) of each joint: N/m, N/m, N m/rad.
    """

    def __init__(self, nodes, mass, inertia, connectors, stiffness) -> None:
        self.nodes = list(nodes)
        self.mass = np.asarray(mass, dtype=float)
        self.inertia = np.asarray(inertia, dtype=float)
        self.connectors = list(connectors)
        self.stiffness = np.asarray(stiffness, dtype=float)
        self._index: np.ndarray | None = None

    def spring_deformation(self, mbs: exu.MainSystem) -> np.ndarray:
        """(Delta p_x, Delta p_y, theta_z) of every joint from its own outputs, (n, 3)."""
        out = np.empty((len(self.connectors), 3))
        for k, connector in enumerate(self.connectors):
            displacement = mbs.GetObjectOutput(connector, _DISPLACEMENT)
            out[k, 0], out[k, 1] = displacement[0], displacement[1]
            out[k, 2] = mbs.GetObjectOutput(connector, _ROTATION)[2]
        return out

    def __call__(self, mbs: exu.MainSystem) -> EnergyTerms:
        if self._index is None:
            self._index = np.array([mbs.GetNodeODE2Index(node) for node in self.nodes])
        q, v = _state(mbs)
        i = self._index
        x, y, vx, vy, w = q[i], q[i + 1], v[i], v[i + 1], v[i + 2]
        m, J = self.mass, self.inertia
        deformation = self.spring_deformation(mbs)
        return EnergyTerms(
            kinetic_energy=0.5 * float(m @ (vx**2 + vy**2) + J @ w**2),
            angular_momentum=float(m @ (x * vy - y * vx) + J @ w),
            inertia=float(m @ (x**2 + y**2) + J.sum()),
            elastic_energy=0.5 * float(np.sum(self.stiffness * deformation**2)),
        )


def _gauss(count: int) -> tuple[np.ndarray, np.ndarray]:
    """Gauss-Legendre points on [0, 1] and weights summing to 1."""
    points, weights = np.polynomial.legendre.leggauss(count)
    return (points + 1) / 2, weights / 2


def _cable_shapes(u: np.ndarray, length: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """S_1..S_4 of ObjectANCFCable2D and their first and second x-derivatives at x = u L."""
    L = length
    shape = np.stack([1 - 3 * u**2 + 2 * u**3, L * (u - 2 * u**2 + u**3),
                      3 * u**2 - 2 * u**3, L * (-(u**2) + u**3)], axis=1)
    slope = np.stack([(-6 * u + 6 * u**2) / L, 1 - 4 * u + 3 * u**2,
                      (6 * u - 6 * u**2) / L, -2 * u + 3 * u**2], axis=1)
    curve = np.stack([(-6 + 12 * u) / L**2, (-4 + 6 * u) / L,
                      (6 - 12 * u) / L**2, (-2 + 6 * u) / L], axis=1)
    return shape, slope, curve


class AncfEnergy:
    """Energy terms of the ANCF cable beam (see the module docstring).

    Parameters
    ----------
    nodes : list of int
        ``NodePoint2DSlope1`` from the clamp to the free end B.
    element_length : float
        Length of each element, m.
    mass_per_length, axial_stiffness, bending_stiffness : float
        rho A (kg/m), EA (N), EI (N m^2).
    tip_mass : float
        Point mass at the last node, kg.
    """

    #: Gauss points of Exudyn's elastic forces (useReducedOrderIntegration = 0).
    AXIAL_POINTS, BENDING_POINTS, MASS_POINTS = 5, 3, 4

    def __init__(self, nodes, element_length, mass_per_length, axial_stiffness,
                 bending_stiffness, tip_mass) -> None:
        self.nodes = list(nodes)
        self.element_length = float(element_length)
        self.mass_per_length = float(mass_per_length)
        self.axial_stiffness = float(axial_stiffness)
        self.bending_stiffness = float(bending_stiffness)
        self.tip_mass = float(tip_mass)
        L = self.element_length
        u, self._mass_weights = _gauss(self.MASS_POINTS)
        self._shape = _cable_shapes(u, L)[0]
        u, self._axial_weights = _gauss(self.AXIAL_POINTS)
        self._axial_slope = _cable_shapes(u, L)[1]
        u, self._bending_weights = _gauss(self.BENDING_POINTS)
        _, self._bending_slope, self._bending_curve = _cable_shapes(u, L)
        self._index: np.ndarray | None = None

    def strain_and_curvature(self, mbs: exu.MainSystem) -> tuple[np.ndarray, np.ndarray]:
        """eps at the axial and K at the bending Gauss points of every element of the
        current state, (elements, 5) and (elements, 3)."""
        self._set_index(mbs)
        return self._strain_and_curvature(_state(mbs)[0])

    def _strain_and_curvature(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        nodes = self._nodal(q)
        elements = np.concatenate([nodes[:-1], nodes[1:]], axis=1)  # (e, 4, 2)
        slope = np.einsum("gk,ekd->egd", self._axial_slope, elements)
        strain = np.hypot(slope[..., 0], slope[..., 1]) - 1
        slope = np.einsum("gk,ekd->egd", self._bending_slope, elements)
        curve = np.einsum("gk,ekd->egd", self._bending_curve, elements)
        cross = slope[..., 0] * curve[..., 1] - slope[..., 1] * curve[..., 0]
        return strain, cross / (slope[..., 0] ** 2 + slope[..., 1] ** 2)

    def _nodal(self, values: np.ndarray) -> np.ndarray:
        """(nodes, 2, 2): position and slope (or their rates) of every node."""
        return values[self._index].reshape(-1, 2, 2)

    def _set_index(self, mbs: exu.MainSystem) -> None:
        if self._index is None:
            first = np.array([mbs.GetNodeODE2Index(node) for node in self.nodes])
            self._index = first[:, None] + np.arange(4)

    def __call__(self, mbs: exu.MainSystem) -> EnergyTerms:
        self._set_index(mbs)
        q, v = _state(mbs)
        position, velocity = self._nodal(q), self._nodal(v)
        element_q = np.concatenate([position[:-1], position[1:]], axis=1)
        element_v = np.concatenate([velocity[:-1], velocity[1:]], axis=1)
        r = np.einsum("gk,ekd->egd", self._shape, element_q)
        rdot = np.einsum("gk,ekd->egd", self._shape, element_v)
        mass = self.mass_per_length * self.element_length * self._mass_weights  # per point
        kinetic = 0.5 * float(np.sum(mass * np.sum(rdot**2, axis=-1)))
        momentum = float(np.sum(mass * (r[..., 0] * rdot[..., 1] - r[..., 1] * rdot[..., 0])))
        inertia = float(np.sum(mass * np.sum(r**2, axis=-1)))
        strain, curvature = self._strain_and_curvature(q)
        L = self.element_length
        elastic = 0.5 * L * (
            self.axial_stiffness * float(np.sum(self._axial_weights * strain**2))
            + self.bending_stiffness * float(np.sum(self._bending_weights * curvature**2))
        )
        return _with_tip_mass(EnergyTerms(kinetic, momentum, inertia, elastic), self.tip_mass, position[-1, 0],
                              velocity[-1, 0])


class Beam2DEnergy:
    """Energy terms of the geometrically exact beam (see the module docstring).

    Parameters
    ----------
    nodes : list of int
        ``NodeRigidBody2D`` from the clamp to the free end B.
    order : int
        Element order (nodes per element minus one).
    element_length : float
        Length of each element, m.
    mass_per_length, rotary_inertia : float
        rho A (kg/m), rho I (kg m).
    elements : list of int
        The ``ObjectBeamGeometricallyExact2D`` objects (their ``PotentialEnergy`` is V).
    tip_mass : float
        Point mass at the last node, kg.
    """

    def __init__(self, nodes, order, element_length, mass_per_length, rotary_inertia, elements, tip_mass) -> None:
        self.nodes, self.order, self.elements = list(nodes), int(order), list(elements)
        self.mass_per_length, self.rotary_inertia = float(mass_per_length), float(rotary_inertia)
        self.element_length, self.tip_mass = float(element_length), float(tip_mass)
        # Lagrange shape functions at order + 1 Gauss points: exact for the degree-2 order integrands
        u, self._weights = _gauss(self.order + 1)
        nodes_u = np.linspace(0.0, 1.0, self.order + 1)
        self._shape = np.array([[np.prod([(g - nodes_u[m]) / (nodes_u[k] - nodes_u[m])
                                          for m in range(self.order + 1) if m != k]) for k in range(self.order + 1)]
                                for g in u])
        self._index: np.ndarray | None = None

    def __call__(self, mbs: exu.MainSystem) -> EnergyTerms:
        if self._index is None:
            first = np.array([mbs.GetNodeODE2Index(node) for node in self.nodes])
            self._index = first[:, None] + np.arange(3)
        q, v = (values[self._index] for values in _state(mbs))  # (nodes, [x, y, phi])
        p = self.order
        element_q = np.stack([q[k: q.shape[0] - p + k: p] for k in range(p + 1)], axis=1)  # (e, p + 1, 3)
        element_v = np.stack([v[k: v.shape[0] - p + k: p] for k in range(p + 1)], axis=1)
        r = np.einsum("gk,ekd->egd", self._shape, element_q)
        rdot = np.einsum("gk,ekd->egd", self._shape, element_v)
        weight = self.element_length * self._weights  # per point
        mass, rotary = self.mass_per_length * weight, self.rotary_inertia * weight
        kinetic = 0.5 * float(np.sum(mass * (rdot[..., 0] ** 2 + rdot[..., 1] ** 2) + rotary * rdot[..., 2] ** 2))
        momentum = float(np.sum(mass * (r[..., 0] * rdot[..., 1] - r[..., 1] * rdot[..., 0]) + rotary * rdot[..., 2]))
        inertia = float(np.sum(mass * (r[..., 0] ** 2 + r[..., 1] ** 2))) + self.rotary_inertia * self.element_length * len(self.elements)
        elastic = float(sum(mbs.GetObjectOutputBody(e, exu.OutputVariableType.PotentialEnergy, [0.0, 0.0, 0.0])
                            for e in self.elements))
        return _with_tip_mass(EnergyTerms(kinetic, momentum, inertia, elastic), self.tip_mass, q[-1, :2], v[-1, :2])


def _with_tip_mass(terms: EnergyTerms, mass: float, position: np.ndarray, velocity: np.ndarray) -> EnergyTerms:
    """``terms`` plus those of the point mass ``mass`` (kg) at B, position and velocity (m, m/s)."""
    (bx, by), (vx, vy) = position, velocity
    return EnergyTerms(terms.kinetic_energy + 0.5 * mass * (vx**2 + vy**2),
                       terms.angular_momentum + mass * (bx * vy - by * vx),
                       terms.inertia + mass * (bx**2 + by**2), terms.elastic_energy)


class EnergyRecorder:
    """Collects ``EnergyTerms`` during a run; pass it to a model's ``simulate`` as
    ``energy_recorder`` (``simulate_with_energy`` does) and read ``series`` afterwards.

    Only the steps next to an output time are evaluated: the step at t_k is if an output
    time lies in (t_{k-1}, t_k + h] (h: the largest step), so both neighbours of every
    output time are, and an output time that is a step time (the default grid) gets that
    step's value exactly.
    """

    def __init__(self) -> None:
        self._times: list[float] = []
        self._terms: list[EnergyTerms] = []
        self._hub: HubProfile | None = None

    def attach(self, mbs: exu.MainSystem, terms, hub: HubProfile, times: np.ndarray,
               step: float, guard=lambda function: function) -> None:
        """Install the post-step user function on ``mbs`` (called by ``simulate_model``).

        ``terms(mbs) -> EnergyTerms`` evaluates the current state; ``times`` are the
        output times (s), ``step`` the largest time step (s); ``guard`` wraps the user
        function (``exudyn_common`` passes one that stops the run on an exception).
        """
        if terms is None:
            raise ValueError("EnergyRecorder: this model has no energy terms")
        self._hub = hub
        self._times.clear()
        self._terms.clear()
        output = np.asarray(times, dtype=float)
        tolerance = 1e-9 * max(float(output[-1]), 1.0)
        position = 0  # first output time after the previous step

        def post_step(mbs: exu.MainSystem, t: float) -> bool:
            nonlocal position
            # An output time in (t_previous, t] (this step is its right neighbour or hits
            # it) or in (t, t + step] (this step is its left neighbour).
            if position < len(output) and output[position] <= t + step + tolerance:
                self._times.append(t)
                self._terms.append(terms(mbs))
            while position < len(output) and output[position] <= t + tolerance:
                position += 1
            return True

        mbs.SetPostStepUserFunction(guard(post_step))

    def totals(self, times: np.ndarray, rate: np.ndarray, hub_inertia: float) -> tuple[np.ndarray, np.ndarray]:
        """The total angular momentum about O (kg m^2/s) and energy (J) at ``times`` (s) of a run
        whose hub, of inertia ``hub_inertia`` (kg m^2), turns at ``rate`` (rad/s) there: the
        recorded L_z, T, V, linear in between, plus the hub's own."""
        t = self.sample_times
        Lz, T, V = (np.interp(times, t, [getattr(e, name) for e in self._terms])
                    for name in ("angular_momentum", "kinetic_energy", "elastic_energy"))
        return hub_inertia * rate + Lz, 0.5 * hub_inertia * rate**2 + T + V

    @property
    def sample_times(self) -> np.ndarray:
        """Times of the evaluated steps, s."""
        return np.asarray(self._times, dtype=float)

    def series(self, times: np.ndarray) -> EnergySeries:
        """The recorded terms at ``times`` (s, the result's output times), linear in between."""
        times = np.asarray(times, dtype=float)
        hub = self._hub
        t = np.asarray(self._times, dtype=float)
        T = np.array([e.kinetic_energy for e in self._terms], dtype=float)
        Lz = np.array([e.angular_momentum for e in self._terms], dtype=float)
        I_O = np.array([e.inertia for e in self._terms], dtype=float)
        V = np.array([e.elastic_energy for e in self._terms], dtype=float)
        finite = np.isfinite(T) & np.isfinite(Lz) & np.isfinite(I_O) & np.isfinite(V)
        if not finite.all():  # the state became non-finite: keep what came before
            keep = int(np.argmin(finite))
            t, T, Lz, I_O, V = t[:keep], T[:keep], Lz[:keep], I_O[:keep], V[:keep]
        if len(t) == 0 or len(times) == 0:
            empty = np.empty(0)
            return EnergySeries(empty, empty, empty, empty, empty, empty, empty)
        times = times[times <= t[-1] + 1e-9 * max(t[-1], 1.0)]
        W = np.asarray(hub.angular_velocity(t), dtype=float)
        H = T - W * Lz + V
        T_rel = T - W * Lz + 0.5 * W**2 * I_O
        return EnergySeries(
            time=times,
            jacobi_integral=np.interp(times, t, H),
            relative_kinetic_energy=np.interp(times, t, T_rel),
            kinetic_energy=np.interp(times, t, T),
            angular_momentum=np.interp(times, t, Lz),
            elastic_energy=np.interp(times, t, V),
            hub_rate=np.asarray(hub.angular_velocity(times), dtype=float),
        )


def simulate_with_energy(
    name: str,
    beam,
    hub: HubProfile,
    end_time: float,
    output_step: float = 0.01,
    **options,
):
    """Run Exudyn model ``name`` (``chain`` or ``ancf``) as ``models.simulate`` does and
    sample its energy diagnostics.

    Returns
    -------
    (SimulationResult, EnergySeries)
        The result, identical to ``models.simulate(name, ...)``, and the energy series at
        its output times (``result.time``; shorter only if the state became non-finite).
    """
    if name not in ENERGY_MODELS:
        raise ValueError(
            f"simulate_with_energy.name = {name!r}: must be one of {', '.join(ENERGY_MODELS)}"
        )
    if "energy_recorder" in options:
        raise ValueError("simulate_with_energy: energy_recorder is set here, not by the caller")
    recorder = EnergyRecorder()
    module = importlib.import_module(ENERGY_MODELS[name])
    result = module.simulate(beam, hub, end_time, output_step, energy_recorder=recorder, **options)
    return result, recorder.series(result.time)


def rest_jacobi_integral(name: str, beam, rate: float, *, segments: int = DEFAULT_SEGMENTS) -> float:
    """H of the undeformed beam at rest in a frame turning at ``rate`` (rad/s):
    -W^2 I_O / 2, J, with I_O of the model's mass distribution (independent of Exudyn:
    ``segment_data`` of n = ``segments`` (the chain's option, default as ``simulate``'s) for
    the chain, rho A and R, L and m_T for the ANCF beam, and rho I L besides for ``beam2d``)."""
    if name == "chain":
        from models.segments import segment_data

        data = segment_data(beam, segments)
        inertia = float(data.mass @ data.com_position**2 + data.inertia.sum())
    elif name in ("ancf", "beam2d"):
        R, L = beam.hub_radius, beam.length
        inertia = beam.mass_per_length * ((R + L) ** 3 - R**3) / 3 + beam.tip_mass * (R + L) ** 2
        if name == "beam2d":  # the cross sections turn with the hub
            inertia += beam.rotary_inertia * L
    else:
        raise ValueError(f"rest_jacobi_integral.name = {name!r}: must be one of {', '.join(ENERGY_MODELS)}")
    return -0.5 * rate**2 * inertia


__all__ = [
    "AncfEnergy",
    "Beam2DEnergy",
    "ChainEnergy",
    "ENERGY_MODELS",
    "EnergyRecorder",
    "EnergySeries",
    "EnergyTerms",
    "rest_jacobi_integral",
    "simulate_with_energy",
]

