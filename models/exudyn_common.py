"""Exudyn plumbing shared by the Exudyn models (exudyn_chain.py, exudyn_ancf.py, exudyn_beam2d.py,
exudyn_ffrf.py): prescribed hub drive, tip sensor, solver settings, run and result.

The chain, ANCF and beam2d are geometrically nonlinear and written in inertial coordinates;
the hub (segment 0 of the paper, or the clamp of the continuum beams) is a rigid body whose
rotation is prescribed to theta(t) of the ``HubProfile`` (the floating frame's reference node
is driven the same way, ``drive_node``). The tip point B is sampled at every
accepted step and rotated by -theta(t) into the rotating frame O xi eta (eqs. 10, 11).

Solver settings (``SolverOptions``, ``simulation_settings``, ``newton_tolerance``), each
with its reason; the measurements behind them are in docs/design.md:

* generalized-alpha with index-3 constraints and spectral radius rho_inf = 0.7: the axial
  modes lie far beyond any useful step and must be damped numerically (index-3
  constraints need rho_inf < 1 as well), and 0.7 keeps both models stable at high spin;
* a fixed step, shortened to end exactly at ``end_time``;
* a Newton absolute residual tolerance scaled to the problem: the residual cannot fall
  below the round-off of the stiffest spring force, about eps (R + L) k_max, and
  Exudyn's default 1e-10 N is below it;
* modified Newton with one Jacobian per step: in inertial coordinates the tangent
  stiffness turns with the beam, so a Jacobian kept over several steps is off by about
  c_p * delta theta, more than the transverse stiffness (the floating frame's modal
  coordinates live in the turning frame: its Jacobian is kept until Newton slows,
  ``ExudynModel.jacobian_per_step``);
* sparse LU with the analysed pattern reused (the pattern never changes);
* adaptive step on, at most 10 halvings, so that a hopeless run fails soon instead of
  crawling; each failed Newton solve is counted (``solver_stats``);
* a step budget (``max_steps``, step attempts) kept by the pre-step function, whose False
  ends the run after the step it starts: Exudyn's settings fix the steps only as end time
  over step, which the halvings exceed;
* the hub angle is an index-3 ``ObjectConnectorCoordinate`` whose offset is theta(t) as an
  Exudyn symbolic user function recorded from the profile's own formula
  (``HubProfile.angle_with`` over ``MathOps``: hub.py stays the one source of theta(t)), which
  the solver evaluates without calling Python; for a profile without that formula the
  pre-step function sets the offset to theta(t_{n+1}) (Exudyn passes the step's end time);
* the pre-step function counts the step attempts and checks the divergence every
  ``DIVERGENCE_CHECK_INTERVAL`` attempts (a symbolic function cannot read a sensor, and Exudyn
  has no stop on a sensor's value); the divergence time comes from the stored samples;
* no solution file, no console output, one sensor (B) stored in memory, and one per
  material point of the centre line when ``shape_points`` asks for it; energy diagnostics
  (``exudyn_energy.simulate_with_energy``) add a post-step user function to that run only.

With ``initial_state="steady"`` each builder places the beam at its relative equilibrium at
theta'(0) (straight and stretched, moving with the hub) instead of undeformed.
"""

from __future__ import annotations

import math
import signal
import threading
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, fields, replace

import exudyn as exu
import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import (
    MarkerBodyRigid,
    MarkerNodeCoordinate,
    MarkerNodeRigid,
    NodePointGround,
    NodeRigidBody2D,
    ObjectConnectorCoordinate,
    ObjectJointGeneric,
    ObjectRigidBody2D,
    LoadTorqueVector,
    SensorMarker,
    SensorNode,
)

from models import scales
from models._checks import require_range
from models.beam import BeamParameters
from models.hub import HubProfile, MathOps
from models.exudyn_energy import EnergyRecorder
from models.hub_torque import TorqueHub, balances
from models.result import SimulationResult
from models.run_options import (
    check_max_steps, divergence_threshold as threshold_of, max_steps_message, sample_times, shape_coordinates,
)

# Fraction of the centrifugal load bound accepted as Newton residual, and margin over
# the round-off floor of the residual (measured floors: 3e-8 to 2e-7 N, 3 to 7 times
# below the estimate used in newton_tolerance).
_LOAD_FRACTION = 1e-7
_ROUNDOFF_MARGIN = 10.0
_MAX_HALVINGS = 10


@dataclass(frozen=True, kw_only=True)
class SolverOptions:
    """Time integration settings of the Exudyn models (see the module docstring).

    Parameters
    ----------
    step : float or None
        Time step h, s (> 0); generalized-alpha with fixed step. None: from the physics of
        the run (``models.scales.exudyn_step``).
    spectral_radius : float
        rho_inf of generalized-alpha, 0 <= rho_inf < 1 (index-3 constraints need < 1).
    newton_tolerance : float or None
        Absolute Newton residual tolerance, N; None: ``newton_tolerance`` of the model.
    adaptive_step : bool
        Halve the step after a failed Newton solve (at most 10 times) instead of failing.
    max_steps : int or None
        Step budget: the run stops (``failed``) before step attempt ``max_steps`` + 1; None: none.
    """

    step: float | None = None
    spectral_radius: float = 0.7
    newton_tolerance: float | None = None
    adaptive_step: bool = True
    max_steps: int | None = None

    def __post_init__(self) -> None:
        check_max_steps(self.max_steps)
        name = type(self).__name__
        if self.step is not None:
            require_range(name, "step", self.step, low=0.0, low_inclusive=False, what="> 0 s")
        radius = require_range(
            name, "spectral_radius", self.spectral_radius, low=0.0, what="in [0, 1)"
        )
        if radius >= 1.0:
            raise ValueError(f"{name}.spectral_radius = {radius!r}: must be in [0, 1)")
        if self.newton_tolerance is not None:
            require_range(
                name, "newton_tolerance", self.newton_tolerance,
                low=0.0, low_inclusive=False, what="> 0 N",
            )


#: Fields of ``SolverOptions``: the solver keywords of the Exudyn models' ``simulate``.
SOLVER_OPTIONS = tuple(f.name for f in fields(SolverOptions))


@dataclass(frozen=True)
class HubDrive:
    """Items of the driven hub: node, body, and the angle constraint on the node's coordinate
    ``angle_coordinate``; ``symbolic``: the constraint's offset is theta(t) as Exudyn's symbolic
    function (``prescribe_angle``), else the pre-step function sets it. A torque-driven hub has
    no angle constraint but a ``torque_load`` (its value set by the pre-step function) and the
    ``TorqueHub`` it stands for."""

    node: int
    body: int
    angle_constraint: int | None
    symbolic: bool
    angle_coordinate: int = 2
    torque_load: int | None = None
    torque_hub: TorqueHub | None = None


@dataclass(frozen=True, eq=False)
class ExudynModel:
    """An assembled Exudyn model of the beam, ready for ``simulate_model``.

    Attributes
    ----------
    name : str
        Model name written into the result (``chain``, ``ancf``).
    system : exudyn.SystemContainer
        Owner of ``mbs`` (kept alive with the model).
    mbs : exudyn.MainSystem
        The assembled multibody system.
    hub : HubDrive
        The prescribed hub.
    tip_marker : int
        Position marker at the free end B.
    tip_sensor : int
        Sensor of the inertial position of B, stored at every step.
    shape_sensors : tuple of int
        Sensors of the inertial positions of the centre line's material points (may be empty).
    tip_position : float
        xi_B(0), undeformed axial coordinate of B, m (R + L).
    stiffest_spring : float
        Largest spring constant of the discretization, N/m (sets the round-off floor).
    energy_terms : callable or None
        ``terms(mbs) -> exudyn_energy.EnergyTerms`` of the current state (item numbers and
        data only; evaluated only when an ``EnergyRecorder`` is attached to the run).
    jacobian_per_step : bool
        Update the Newton Jacobian at every step (coordinates whose tangent stiffness turns
        with the hub); False: only when Newton converges slowly (coordinates in the frame).
    hub_sensors : tuple of int
        A torque-driven hub's node coordinates and velocities, stored at every step (empty
        for a prescribed hub, whose angle and rate are the profile's).
    """

    name: str
    system: exu.SystemContainer
    mbs: exu.MainSystem
    hub: HubDrive
    tip_marker: int
    tip_sensor: int
    shape_sensors: tuple[int, ...]
    tip_position: float
    stiffest_spring: float
    energy_terms: Callable | None = None
    jacobian_per_step: bool = True
    hub_sensors: tuple[int, ...] = ()


def new_system() -> tuple[exu.SystemContainer, exu.MainSystem]:
    """An empty Exudyn system container and its main system."""
    system = exu.SystemContainer()
    return system, system.AddSystem()


@dataclass(frozen=True)
class InitialMotion:
    """Hub state at t = 0: theta(0) (rad), unit vector of the undeformed beam axis,
    theta_dot(0) (rad/s), about which the builders place the beam (undeformed, or stretched to
    its steady state with ``initial_state="steady"``), at rest in the rotating frame."""

    angle: float
    direction: np.ndarray
    rate: float

    def velocity(self, point: np.ndarray) -> list[float]:
        """Velocity theta_dot(0) e_z x p (m/s) of a point p (m) at rest in the rotating frame."""
        return [-self.rate * float(point[1]), self.rate * float(point[0])]


def initial_motion(hub: HubProfile | TorqueHub) -> InitialMotion:
    """The hub state at t = 0 of ``hub`` (a torque-driven hub starts at angle 0)."""
    if isinstance(hub, TorqueHub):
        return InitialMotion(angle=0.0, direction=np.array([1.0, 0.0]), rate=hub.initial_rate)
    angle = float(hub.angle(0.0))
    return InitialMotion(
        angle=angle,
        direction=np.array([math.cos(angle), math.sin(angle)]),
        rate=float(hub.angular_velocity(0.0)),
    )


def clamp(mbs: exu.MainSystem, drive: HubDrive, node: int, radius: float) -> int:
    """Clamp the rigid ``node`` (position and angle, or position and slope) at radius ``radius``
    (m) on the hub: an ``ObjectJointGeneric`` on the two in-plane translations and the rotation
    about z between a marker at [r, 0, 0] on the hub body and the node."""
    return mbs.AddObject(ObjectJointGeneric(
        markerNumbers=[axial_marker(mbs, drive.body, radius), mbs.AddMarker(MarkerNodeRigid(nodeNumber=node))],
        constrainedAxes=[1, 1, 0, 0, 0, 1]))


def axial_marker(mbs: exu.MainSystem, body: int, x: float) -> int:
    """Rigid-body marker (position and orientation) at the body-fixed point (x, 0), m."""
    return mbs.AddMarker(MarkerBodyRigid(bodyNumber=body, localPosition=[x, 0.0, 0.0]))


def add_driven_hub(mbs: exu.MainSystem, hub: HubProfile | TorqueHub, carried_inertia: float = 0.0) -> HubDrive:
    """Add the hub: a rigid body at O with x = y = 0 and angle theta(t) prescribed, or free
    under the torque of a ``TorqueHub``.

    Prescribed: its mass and inertia (1 kg, 1 kg m^2) only change the constraint reactions;
    its angle constraint's offset is theta(t) (``prescribe_angle``). Torque-driven: its inertia
    is J_hub plus ``carried_inertia`` (kg m^2, what the model fixes to the hub: the chain's
    segment 0) and a ``LoadTorqueVector`` turns it, set to tau(t_{n+1}) by the pre-step
    function: generalized-alpha takes its forces at the step's end, and a torque at any other
    time (the step's mean) shifts it by a fraction of h, a first-order error.
    """
    start = initial_motion(hub)
    node = mbs.AddNode(
        NodeRigidBody2D(
            initialCoordinates=[0.0, 0.0, start.angle], initialVelocities=[0.0, 0.0, start.rate]
        )
    )
    if not isinstance(hub, TorqueHub):
        body = mbs.AddObject(ObjectRigidBody2D(mass=1.0, inertia=1.0, nodeNumber=node))
        return drive_node(mbs, node, body, hub, coordinates=3, angle_coordinate=2)
    body = mbs.AddObject(ObjectRigidBody2D(mass=1.0, inertia=hub.inertia + carried_inertia, nodeNumber=node))
    ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()), coordinate=0))
    for k in range(2):
        mbs.AddObject(ObjectConnectorCoordinate(
            markerNumbers=[ground, mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=k))]))
    # the first step's torque is in place before the solver computes the initial accelerations
    load = mbs.AddLoad(LoadTorqueVector(markerNumber=axial_marker(mbs, body, 0.0),
                                        loadVector=[0.0, 0.0, float(hub.torque_at(0.0))]))
    return HubDrive(node=node, body=body, angle_constraint=None, symbolic=False, torque_load=load, torque_hub=hub)


def drive_node(mbs: exu.MainSystem, node: int, body: int, hub: HubProfile, *, coordinates: int,
               angle_coordinate: int) -> HubDrive:
    """Fix the first ``coordinates`` coordinates of ``node`` (of ``body``) at 0, but coordinate
    ``angle_coordinate``, the rotation about z, at theta(t) (``prescribe_angle``): index-3
    ``ObjectConnectorCoordinate`` constraints to ground."""
    ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=mbs.AddNode(NodePointGround()), coordinate=0))
    constraints = [
        mbs.AddObject(ObjectConnectorCoordinate(
            markerNumbers=[ground, mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node, coordinate=k))],
            offset=float(hub.angle(0.0)) if k == angle_coordinate else 0.0))
        for k in range(coordinates)
    ]
    angle = constraints[angle_coordinate]
    return HubDrive(node=node, body=body, angle_constraint=angle, symbolic=prescribe_angle(mbs, angle, hub),
                    angle_coordinate=angle_coordinate)


#: Exudyn's symbolic functions, for a profile's formulas (``HubProfile.angle_with``).
SYMBOLIC = MathOps(exu.symbolic.cos, exu.symbolic.sin, exu.symbolic.min, exu.symbolic.IfThenElse)


def prescribe_angle(mbs: exu.MainSystem, constraint: int, hub: HubProfile) -> bool:
    """Give the angle ``constraint`` theta(t) of ``hub`` as a symbolic offset, which the solver
    evaluates without calling Python; False for a profile without ``angle_with`` (its offset is
    then set by the pre-step function)."""
    formula = getattr(hub, "angle_with", None)
    if formula is None:
        return False

    def offset(mbs, t, itemNumber, lOffset):  # Exudyn's signature of offsetUserFunction
        return formula(t, SYMBOLIC)

    mbs.SetObjectParameter(constraint, "offsetUserFunction",
                           CreateSymbolicUserFunction(mbs, offset, "offsetUserFunction", constraint))
    return True


def finish_model(
    name: str,
    system: exu.SystemContainer,
    mbs: exu.MainSystem,
    hub: HubDrive,
    tip_marker: int,
    tip_position: float,
    stiffest_spring: float,
    energy_terms: Callable | None = None,
    shape_markers: Sequence[int] = (),
    jacobian_per_step: bool = True,
) -> ExudynModel:
    """Add the sensors of B and of ``shape_markers`` (inertial positions, every step, in
    memory) and assemble.

    ``energy_terms`` (see ``ExudynModel``) is only kept, not evaluated."""
    def sensor(marker: int) -> int:
        return mbs.AddSensor(SensorMarker(markerNumber=marker, outputVariableType=exu.OutputVariableType.Position,
                                          writeToFile=False, storeInternal=True))

    tip_sensor = sensor(tip_marker)
    shape_sensors = tuple(sensor(marker) for marker in shape_markers)
    hub_sensors = ()
    if hub.torque_load is not None:  # the angle is an unknown: sampled as B is
        hub_sensors = tuple(mbs.AddSensor(SensorNode(nodeNumber=hub.node, outputVariableType=kind, writeToFile=False,
                                                     storeInternal=True))
                            for kind in (exu.OutputVariableType.Coordinates, exu.OutputVariableType.Coordinates_t))
    mbs.Assemble()
    return ExudynModel(
        name=name, system=system, mbs=mbs, hub=hub, tip_marker=tip_marker,
        tip_sensor=tip_sensor, shape_sensors=shape_sensors, tip_position=tip_position,
        stiffest_spring=stiffest_spring, energy_terms=energy_terms, jacobian_per_step=jacobian_per_step,
        hub_sensors=hub_sensors,
    )


def newton_tolerance(model: ExudynModel, beam: BeamParameters, hub: HubProfile) -> float:
    """Absolute Newton residual tolerance, N.

    max(1e-7 F, 10 eps (R + L) k_max sqrt(N)): F is the run's force scale
    (``models.scales``: the centrifugal load or the bending force EI / L^2); the second term
    is a margin over the round-off floor of N residual entries, each the force of a spring
    k_max between points at distance ~R + L.
    """
    reach = beam.hub_radius + beam.length
    load = scales.scales(beam, hub).force
    size = model.mbs.systemData.ODE2Size() + model.mbs.systemData.AEsize()
    roundoff = np.finfo(float).eps * reach * model.stiffest_spring * math.sqrt(size)
    return max(_LOAD_FRACTION * load, _ROUNDOFF_MARGIN * roundoff)


def simulation_settings(
    options: SolverOptions, end_time: float, tolerance: float, jacobian_per_step: bool = True
) -> exu.SimulationSettings:
    """Exudyn settings for a silent generalized-alpha run to ``end_time`` (s); ``jacobian_per_step``
    as ``ExudynModel``'s."""
    settings = exu.SimulationSettings()
    settings.solution.file.write = False
    settings.solution.sensors.writePeriod = 0.0  # B at every accepted step
    settings.show.globalTimers = False
    settings.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    settings.linearSolver.reuseAnalyzedPattern = True  # the sparsity pattern never changes

    integration = settings.timeIntegration
    integration.verboseMode = 0
    integration.endTime = end_time
    integration.numberOfSteps = math.ceil(end_time / options.step - 1e-9)
    integration.automaticStepSize = False
    integration.adaptiveStep = options.adaptive_step
    integration.minimumStepSize = end_time / integration.numberOfSteps * 0.5**_MAX_HALVINGS
    integration.generalizedAlpha.spectralRadius = options.spectral_radius

    newton = integration.newton
    newton.absoluteTolerance = tolerance
    newton.useModifiedNewton = True
    newton.modifiedNewtonJacUpdatePerStep = jacobian_per_step
    return settings


def simulate_model(
    build: Callable[[np.ndarray | None], ExudynModel],
    beam: BeamParameters,
    hub: HubProfile,
    end_time: float,
    output_step: float | None,
    *,
    shape_points: int | None = None,
    divergence_threshold: float | None = None,
    energy_recorder=None,
    **solver,
) -> SimulationResult:
    """Build a model with ``build(points)`` (timed as ``build_time_s``) and integrate it: the
    ``simulate`` of the Exudyn models, with the options they share (``models.simulate``).

    Parameters
    ----------
    build : callable
        Returns the assembled model of ``beam`` driven by ``hub``, with the centre line's
        sensors at the material coordinates ``points`` (m from the clamp; None: no sensors).
    beam, hub : BeamParameters, HubProfile
        The beam and the prescribed hub motion theta(t).
    end_time, output_step : float
        Simulated time and output interval, s (``run_options.sample_times``).
    shape_points : int or None
        K >= 2: also return the centre line at K material points (``run_options.shape_coordinates``).
    divergence_threshold : float or None
        Divergence bound on |eta_B| and |xi_B - xi_B(0)|, m; None: L.
    energy_recorder : exudyn_energy.EnergyRecorder or None
        If given, records the model's energy terms at the output times (a post-step user
        function; see ``exudyn_energy``). None (default): nothing is added to the run.
    **solver
        The ``SolverOptions`` fields.
    """
    points = shape_coordinates(beam, shape_points)
    options = SolverOptions(**solver)
    times = sample_times(beam, hub, end_time, output_step)
    bound = threshold_of(beam, divergence_threshold)
    if options.step is None:
        options = replace(options, step=scales.exudyn_step(beam, hub))
    start = time.perf_counter()
    model = build(points)
    build_time = time.perf_counter() - start
    tolerance = options.newton_tolerance or newton_tolerance(model, beam, hub)
    caught: list[BaseException] = []
    torque = isinstance(hub, TorqueHub) and model.energy_terms is not None
    recorder = EnergyRecorder() if torque and energy_recorder is None else energy_recorder
    if recorder is not None:
        recorder.attach(model.mbs, model.energy_terms, hub, times, options.step,
                        guard=lambda function: _guarded(function, caught))
    result = _integrate(model, hub, times, bound, tolerance, options, build_time, caught)
    if not torque or not len(recorder.sample_times):
        return result
    # the run's own checks: angular momentum and energy against the torque's impulse and work
    inertia = float(model.mbs.GetObjectParameter(model.hub.body, "inertia"))
    momentum, energy = recorder.totals(result.time, result.hub_rate, inertia)
    return replace(result, solver_stats=result.solver_stats | balances(hub, result.time, result.hub_rate, momentum,
                                                                       energy))


def _guarded(function: Callable[[exu.MainSystem, float], bool], caught: list[BaseException],
             signals: _DeferredSignals | None = None):
    """``function`` as an Exudyn user function that stops the run on any exception and keeps
    it in ``caught``, so that the caller raises it again once Exudyn has returned: Exudyn
    itself would swallow it (a Ctrl-C would end the run as 'failed' and be stored). A signal
    ``signals`` noted is delivered here first (its handler raises)."""
    def user_function(mbs: exu.MainSystem, t: float) -> bool:
        if caught:
            return False
        try:
            if signals is not None:
                signals.deliver()
            return function(mbs, t)
        except BaseException as error:  # KeyboardInterrupt and termination included
            caught.append(error)
            return False

    return user_function


class _DeferredSignals:
    """While Exudyn solves, SIGINT and SIGTERM (where Python handles them) only note themselves;
    ``deliver`` calls the handler that was in place, from the pre-step function's own Python code.

    Exudyn runs Python's signal handlers wherever its C++ loop calls into Python, and an
    exception raised there is swallowed and the run goes on (seen with the symbolic hub offset:
    a Ctrl-C that never stopped the run); a handler that only notes the signal cannot be lost.
    """

    NUMBERS = (signal.SIGINT, signal.SIGTERM)

    def __init__(self) -> None:
        self.pending: list[int] = []
        self.previous: dict[int, Callable] = {}

    def __enter__(self) -> _DeferredSignals:
        if threading.current_thread() is threading.main_thread():  # handlers: main thread only
            for number in self.NUMBERS:
                handler = signal.getsignal(number)
                if callable(handler):  # SIG_IGN (a worker's SIGINT) and SIG_DFL stay as they are
                    self.previous[number] = handler
                    signal.signal(number, lambda signum, frame: self.pending.append(signum))
        return self

    def deliver(self) -> None:
        """Call the handler of the first noted signal (it raises, as the interrupt it stands for)."""
        if self.pending:
            number = self.pending.pop(0)
            self.previous[number](number, None)

    def __exit__(self, *exc) -> None:
        for number, handler in self.previous.items():
            signal.signal(number, handler)
        if exc[0] is None:
            self.deliver()  # a signal after the last step: raised now, as it would have been


def _resample(times: np.ndarray, t: np.ndarray, values: np.ndarray) -> np.ndarray:
    """``values`` at the step times ``t`` (s), linear in between, at ``times`` (s); empty
    if not even the initial state was stored (Exudyn raised during initialization)."""
    return np.interp(times, t, values) if len(t) else np.empty(0)


def _rotating_frame(theta: np.ndarray, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(xi, eta) of inertial points (x, y) (m) in the frame turned by theta (rad), eqs. (10), (11)."""
    c, s = np.cos(theta), np.sin(theta)
    return c * x + s * y, c * y - s * x


@dataclass(frozen=True, eq=False)
class _Solve:
    """What Exudyn's solve of a model left: the solver (its iteration and output records), its
    settings, whether it solved and its error message, the step attempts the pre-step function
    counted, whether the step budget stopped the run, and the wall time of the solve, s."""

    solver: exu.MainSolverImplicitSecondOrder
    settings: exu.SimulationSettings
    solved: bool
    message: str
    attempts: int
    budget_spent: bool
    wall_time: float


def _integrate(
    model: ExudynModel,
    hub: HubProfile,
    times: np.ndarray,
    threshold: float,
    tolerance: float,
    options: SolverOptions,
    build_time_s: float,
    caught: list[BaseException],
) -> SimulationResult:
    """Integrate ``model`` to ``times[-1]`` (s) and return B in the rotating frame.

    A pre-step function sets the hub angle theta(t_{n+1}), counts step attempts (each
    attempt beyond the accepted steps is a failed Newton solve, ``newton_failures``; all
    but a final one were retried with a halved step, ``step_reductions``) and stops the
    run once |eta_B| or |xi_B - xi_B(0)| exceeds ``threshold`` (m), or before the attempt
    past ``options.max_steps``. The status is 'diverged' if a stored sample exceeds it,
    'failed' if Exudyn stopped with an error or at the step budget (``solver_stats``
    ``max_steps_reached``); the series then end at the last computed output time. An
    exception raised in a user function (``caught``, e.g. an interrupt) is raised again: an
    interrupted run is no result.
    """
    end_time = float(times[-1])
    run = _solve(model, hub, end_time, threshold, tolerance, options, caught)
    data, points, message = _stored_samples(model, run.message)
    t = data[:, 0]
    if model.hub_sensors:
        angle, rate = (np.asarray(model.mbs.GetSensorStoredData(k), dtype=float).reshape(-1, 4)[: len(t), 3]
                       for k in model.hub_sensors)
        theta = angle
    else:
        theta = hub.angle(t)
    axial, eta = _rotating_frame(theta, data[:, 1], data[:, 2])
    axial -= model.tip_position

    last_step = end_time - 0.5 * end_time / run.settings.timeIntegration.numberOfSteps
    exceeded = np.flatnonzero((np.abs(eta) > threshold) | (np.abs(axial) > threshold))
    diverged_at = float(t[exceeded[0]]) if exceeded.size else None
    if diverged_at is not None:
        status = "diverged"
        message = f"|eta_B| or |xi_B - xi_B(0)| > {threshold:g} m at t = {diverged_at:g} s"
        t, eta, axial = t[: exceeded[0] + 1], eta[: exceeded[0] + 1], axial[: exceeded[0] + 1]
    elif run.solved and not run.solver.output.simulationStoppedByUserFunction and len(t) and t[-1] >= last_step:
        status = "ok"
    elif run.solved and not run.solver.output.simulationStoppedByUserFunction:
        # a solve that reports success short of the end (an interrupt Exudyn caught itself) is no result
        status = "failed"
        message = (f"Exudyn's solver returned at t = {t[-1] if len(t) else 0.0:g} s, before the end time "
                   f"{end_time:g} s, without an error")
    else:
        status = "failed"
        stop = run.solver.it.currentTime
        message = (max_steps_message(options.max_steps, stop, end_time) if run.budget_spent
                   else f"Exudyn solver stopped at t = {stop:g} s: {message or 'no message'}")
    reached = t[-1] + 1e-9 * end_time if len(t) else -np.inf
    times = times[times <= reached]
    accepted = max(len(data) - 1, 0)
    return SimulationResult(
        model=model.name,
        time=times,
        tip_transverse=_resample(times, t, eta),
        tip_axial=_resample(times, t, axial),
        status=status,
        diverged_at=diverged_at,
        wall_time_s=run.wall_time,
        steps=accepted,
        build_time_s=build_time_s,
        message=message,
        solver_stats=_solver_stats(run, accepted, tolerance, options, end_time),
        shape=None if points is None else _shape(times, t, theta, points),
        hub_angle=_resample(times, t, theta) if model.hub_sensors else hub.angle(times),
        hub_rate=_resample(times, t, rate) if model.hub_sensors else hub.angular_velocity(times),
    )


def _solve(model: ExudynModel, hub: HubProfile, end_time: float, threshold: float, tolerance: float,
           options: SolverOptions, caught: list[BaseException]) -> _Solve:
    """Run Exudyn's implicit solver on ``model`` to ``end_time`` (s) with the pre-step function
    of ``_integrate``; an exception a user function kept in ``caught`` is raised again."""
    mbs, drive = model.mbs, model.hub
    attempts = 0
    budget_spent = False
    last_step_end = end_time * (1 - 1e-9)

    def pre_step(mbs: exu.MainSystem, t: float) -> bool:
        nonlocal attempts, budget_spent
        attempts += 1
        if drive.torque_load is not None:
            mbs.SetLoadParameter(drive.torque_load, "loadVector", [0.0, 0.0, float(drive.torque_hub.torque_at(t))])
        elif not drive.symbolic:
            mbs.SetObjectParameter(drive.angle_constraint, "offset", float(hub.angle(t)))
        # Exudyn stops after the step whose pre-step function returns False (t is its end), so
        # the budget's last attempt still runs; one that ends the run is no stop
        budget_spent = options.max_steps is not None and attempts >= options.max_steps and t < last_step_end
        if budget_spent:
            return False
        if attempts % DIVERGENCE_CHECK_INTERVAL:
            return True
        # State at the start of the step: B and the hub angle reached so far.
        x, y = mbs.GetSensorValues(model.tip_sensor)[:2]
        theta = mbs.GetNodeOutput(drive.node, exu.OutputVariableType.Coordinates)[drive.angle_coordinate]
        c, s = math.cos(theta), math.sin(theta)
        eta, axial = c * y - s * x, c * x + s * y - model.tip_position
        return abs(eta) <= threshold and abs(axial) <= threshold

    settings = simulation_settings(options, end_time, tolerance, model.jacobian_per_step)
    solver = exu.MainSolverImplicitSecondOrder()
    start = time.perf_counter()
    with _DeferredSignals() as signals:
        mbs.SetPreStepUserFunction(_guarded(pre_step, caught, signals))
        try:
            solved = solver.SolveSystem(mbs, settings)
            message = "" if solved else solver.GetErrorString()
        except exu.ExudynError as error:
            solved, message = False, str(error)
        if caught:
            raise caught[0]
    wall_time = time.perf_counter() - start
    return _Solve(solver, settings, solved, message, attempts, budget_spent, wall_time)


#: The pre-step function reads B every this many step attempts: the reading costs about as much
#: as the rest of a step's Python (docs/design.md section 3, `docs/measurements.py exudyn-step`),
#: and a divergence seen that many steps late only runs those steps more (its time comes from
#: the stored samples, exactly).
DIVERGENCE_CHECK_INTERVAL = 8


def _stored_samples(model: ExudynModel, message: str) -> tuple[np.ndarray, np.ndarray | None, str]:
    """The tip sensor's stored rows [t, x, y, z] (s, m), the centre line's inertial points
    (steps, points, [x, y]; None without shape sensors) and ``message``: the rows end before the
    first step with a non-finite value, and the message then says so if it is empty."""
    mbs = model.mbs
    data = np.asarray(mbs.GetSensorStoredData(model.tip_sensor), dtype=float).reshape(-1, 4)
    # (steps, points, [x, y]); the sensors store at the same steps as the tip's
    points = np.stack([np.asarray(mbs.GetSensorStoredData(k), dtype=float).reshape(-1, 4)[:, 1:3]
                       for k in model.shape_sensors], axis=1) if model.shape_sensors else None
    finite = np.isfinite(data).all(axis=1)
    if points is not None:
        finite &= np.isfinite(points).all(axis=(1, 2))
    if not finite.all():
        data = data[: int(np.argmin(finite))]
        message = message or "the state became non-finite"
    return data, points, message


def _shape(times: np.ndarray, t: np.ndarray, theta: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The centre line (times, points, [xi, eta]) in the rotating frame, m, at the output
    ``times`` (s), from the inertial ``points`` at the step times ``t`` (s) and hub angles ``theta``."""
    xi_k, eta_k = _rotating_frame(theta[: t.size, None], points[: t.size, :, 0], points[: t.size, :, 1])
    return np.stack([np.stack([_resample(times, t, xi_k[:, k]), _resample(times, t, eta_k[:, k])], axis=1)
                     for k in range(xi_k.shape[1])], axis=1)


def _solver_stats(run: _Solve, accepted: int, tolerance: float, options: SolverOptions,
                  end_time: float) -> dict[str, float | int | bool]:
    """``SimulationResult.solver_stats`` of a solve with ``accepted`` steps."""
    # The pre-step function runs once per attempt; the last failed attempt of a failed
    # run is not retried with a smaller step.
    newton_failures = max(run.attempts - accepted, 0)
    solver_failed = not run.solved and not run.solver.output.simulationStoppedByUserFunction
    iteration = run.solver.it
    return {
        "newton_iterations": iteration.newtonStepsCount,
        "jacobian_updates": iteration.newtonJacobiCount,
        "newton_failures": newton_failures,
        "step_reductions": max(newton_failures - int(solver_failed), 0),
        "modified_newton_rejections": iteration.rejectedModifiedNewtonSteps,
        "discontinuous_iterations": iteration.discontinuousIterationsCount,
        "step_size": end_time / run.settings.timeIntegration.numberOfSteps,
        "newton_tolerance": tolerance,
        "spectral_radius": options.spectral_radius,
    } | ({"max_steps_reached": True} if run.budget_spent else {})
