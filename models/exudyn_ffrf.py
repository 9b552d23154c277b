"""The beam as a floating frame of reference with linear elastic modes in Exudyn (``ObjectFFRFreducedOrder``).

Component mode synthesis, the way flexible bodies from an FE package enter a multibody code:
the finite-element model and mode basis of models/ffrf_basis.py go into Exudyn's
``FEMinterface`` (nodes, mass and stiffness matrices, mode basis set directly: no mesher is
needed for a beam), and ``ObjectFFRFreducedOrderInterface`` adds the reduced body: a rigid
reference frame (``NodeRigidBodyEP``) with the modal coordinates on it
(``NodeGenericODE2``), whose inertia terms (centrifugal, Coriolis, Euler) Exudyn computes in
C++. The frame is the hub: a ``NodeRigidBodyRxyz`` at the hub centre O whose six coordinates
are constrained to ground (exudyn_common.drive_node), the rotation about z to theta(t); the
clamped modes vanish at the root, so the beam is clamped at radius r. B is the last mesh
node (``MarkerSuperElementPosition``). Why this node: with linear constraints on the frame
and the modal coordinates in it, the tangent stiffness does not turn with the hub, and the
Jacobian is kept over steps (``ExudynModel.jacobian_per_step``); a hub body joined to an
Euler-parameter frame needs one per step.

* ``ffrf``: as Exudyn gives it. Linear modes feel the centrifugal softening and no
  stiffening: past ``ffrf_basis.ModalBeam.critical_rate`` the run diverges, as the paper's
  linear model does (premature linearisation; Kane, Ryan and Banerjee, J. Guidance 10 (1987) 139).
* ``ffrf-stiffened``: the same plus the geometric stiffness of the steady centrifugal
  tension, -theta'(t)^2 K_G,red q as the object's ``forceUserFunction`` (a Python call per
  residual), the way industrial codes mend the floating frame.

``initial_state="steady"`` starts the modal coordinates at the relative equilibrium at
theta'(0) of the model run (``ModalBeam.steady``).
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
from exudyn.FEM import FEMinterface, ObjectFFRFreducedOrderInterface
from exudyn.itemInterface import MarkerSuperElementPosition

from models import scales
from models.beam import BeamParameters
from models.exudyn_common import SOLVER_OPTIONS, ExudynModel, drive_node, finish_model, initial_motion, new_system, \
    simulate_model
from models.ffrf_basis import DEFAULT_ELEMENTS, ModalBeam, modal_beam
from models.hub import HubProfile
from models.hub_torque import TorqueHub
from models.result import SimulationResult
from models.run_options import check_initial_state

#: Coordinates of the reference node (position, Rxyz angles) before the modal ones.
_RIGID = 6


def build(beam: BeamParameters, hub: HubProfile, *, modes: int, stiffening: bool, elements: int = DEFAULT_ELEMENTS,
          initial_state: str = "rest", points: np.ndarray | None = None) -> ExudynModel:
    """Assembled floating-frame body of ``modes`` clamped modes on the driven hub.

    Parameters
    ----------
    beam : BeamParameters
        Beam, hub radius r and tip mass m_T.
    hub : HubProfile
        Prescribed hub motion theta(t).
    modes : int
        Clamped modes m of the basis (``ffrf_basis.modal_beam``).
    elements : int
        Elements of the finite-element mesh the modes come from.
    stiffening : bool
        Add the geometric stiffness of the centrifugal tension (``ffrf-stiffened``).
    initial_state : {"rest", "steady"}
        Undeformed, or at the relative equilibrium at theta'(0).
    points : ndarray or None
        Material coordinates (m from the clamp) of the centre line's sensors.
    """
    modal = modal_beam(beam, modes, elements)
    system, mbs = new_system()
    start = initial_motion(hub)
    fem = FEMinterface()
    fem.nodes = {"Position": modal.positions}
    fem.massMatrix, fem.stiffnessMatrix = modal.mass, modal.stiffness
    fem.modeBasis = {"matrix": modal.basis, "type": "NormalModes"}
    body = ObjectFFRFreducedOrderInterface(fem, rigidBodyNodeType="NodeType.RotationRxyz")
    force = _stiffening_force(modal, hub) if stiffening else 0
    added = body.AddObjectFFRFreducedOrderWithUserFunctions(exu, mbs, UFforce=force, UFmassMatrix=0)
    frame, ffrf = added["nRigidBody"], added["oFFRFreducedOrder"]
    mbs.SetNodeParameter(frame, "initialCoordinates", [0.0] * 5 + [start.angle])
    mbs.SetNodeParameter(frame, "initialVelocities", [0.0] * 5 + [start.rate])
    if check_initial_state(initial_state) == "steady":
        mbs.SetNodeParameter(added["nGenericODE2"], "initialCoordinates", list(modal.steady(start.rate, stiffening)))
    drive = drive_node(mbs, frame, ffrf, hub, coordinates=_RIGID, angle_coordinate=_RIGID - 1)
    tip = _node_marker(mbs, ffrf, [modal.positions.shape[0] - 1], [1.0])
    shape_markers = [] if points is None else _shape_markers(mbs, ffrf, modal, points)
    return finish_model("ffrf-stiffened" if stiffening else "ffrf", system, mbs, drive, tip,
                        beam.hub_radius + beam.length, float(modal.modal_stiffness.max()), None, shape_markers,
                        jacobian_per_step=False)


def _stiffening_force(modal: ModalBeam, hub: HubProfile):
    """The object's ``forceUserFunction``: -theta'(t)^2 K_G,red q on the modal coordinates."""
    geometric = modal.geometric
    out = np.zeros(_RIGID + geometric.shape[0])

    def force(mbs, t, itemNumber, q, q_t):  # Exudyn's signature; it copies the vector returned
        rate = hub.angular_velocity(t)
        out[_RIGID:] = -(rate * rate) * (geometric @ q[_RIGID:])
        return out

    return force


def _node_marker(mbs, body: int, nodes: list[int], weights: list[float]) -> int:
    """Position marker at the weighted mean of the mesh ``nodes`` of ``body``."""
    return mbs.AddMarker(MarkerSuperElementPosition(bodyNumber=body, meshNodeNumbers=nodes, weightingFactors=weights))


def _shape_markers(mbs, body: int, modal: ModalBeam, points: np.ndarray) -> list[int]:
    """Position markers at the material coordinates ``points`` (m), linear between mesh nodes."""
    spacing = modal.positions[1, 0] - modal.positions[0, 0]
    left = np.minimum((points / spacing).astype(int), modal.positions.shape[0] - 2)
    share = points / spacing - left
    return [_node_marker(mbs, body, [int(k), int(k) + 1], [float(1 - a), float(a)]) for k, a in zip(left, share)]


#: Options of ``simulate`` (documented on ``models.simulate``).
OPTIONS = ("modes", "elements", "initial_state", "shape_points", "divergence_threshold", *SOLVER_OPTIONS)


def simulate(beam: BeamParameters, hub: HubProfile, end_time: float, output_step: float | None = None,
             **options) -> SimulationResult:
    """Tip response of the floating-frame body with linear modes (model ``ffrf``); options as
    documented on ``models.simulate``."""
    return simulate_ffrf(False, beam, hub, end_time, output_step, **options)


def simulate_ffrf(stiffening: bool, beam: BeamParameters, hub: HubProfile, end_time: float,
                  output_step: float | None = None, *, modes: int | None = None, elements: int = DEFAULT_ELEMENTS,
                  initial_state: str = "rest", **options) -> SimulationResult:
    """Tip response of the floating-frame body, with the geometric stiffness if ``stiffening``
    (``ffrf-stiffened``); ``modes`` None: ``scales.ffrf_modes``; ``options``: those of
    ``exudyn_common.simulate_model``."""
    check_initial_state(initial_state)
    if isinstance(hub, TorqueHub):
        raise ValueError("simulate: a torque-driven hub (TorqueHub) is not modelled by the floating frame (its "
                         "reference node's angle is prescribed); use chain, ancf, beam2d, rsm or rsm-stiffened")
    count = scales.ffrf_modes(beam, hub) if modes is None else modes
    modal_beam(beam, count, elements)  # a bad count is refused before Exudyn builds anything
    return simulate_model(
        lambda points: build(beam, hub, modes=count, stiffening=stiffening, elements=elements,
                             initial_state=initial_state, points=points),
        beam, hub, end_time, output_step, **options,
    )
