"""The rigid segment chain of the paper (Fig. 2) as Exudyn rigid bodies, geometrically nonlinear.

Segments 1..n are ``ObjectRigidBody2D`` with m_i, J_{C_i zeta} and mass-centre positions
xi_i(0) of ``segment_data`` (eqs. 2-5, 7; the tip mass is inside segment n). Segment 0 is
the driven hub body (exudyn_common); joint 1 sits at ``joint_position[0]`` = l_0 on it.
Joint JE_i is one ``ObjectConnectorRigidBodySpringDamper`` between two markers at the
joint, on segment i - 1 (arm ``arm_left``) and on segment i (arm ``arm_right``, errata
2), with the stiffness diag(c_p, c_q, 0, 0, 0, c_r) of eq. (1): relative displacement
and rotation are measured in the frame of the marker on segment i - 1, so the axial and
transverse springs turn with the beam, and for small deformation they are p_i, q_i, r_i
of eqs. (18)-(20). The 2D bodies cannot move in z or rotate about x, y, so those entries
are zero. The connector's intrinsic (mid-frame) formulation differs only at second order
in the joint deformation and costs more (docs/design.md).

``initial_state="steady"`` starts the segments at the chain's exact straight equilibrium at
theta'(0): the axial joint springs stretched by (K - theta'^2 M_m) xi~ = theta'^2 f_c,
the axial rows of eq. (28), which hold exactly for a straight chain
(``rsm_matrices.Equations.steady_state``). The centre line of ``shape_points`` is sampled
at body-fixed points of the segments (``segments.material_points``).
"""

from __future__ import annotations

import numpy as np
from exudyn.itemInterface import (
    MarkerBodyPosition,
    NodeRigidBody2D,
    ObjectConnectorRigidBodySpringDamper,
    ObjectRigidBody2D,
)

from models._checks import require_range
from models.beam import BeamParameters
from models.exudyn_common import (
    SOLVER_OPTIONS, ExudynModel, add_driven_hub, axial_marker, finish_model, initial_motion, new_system, simulate_model,
)
from models.exudyn_energy import ChainEnergy
from models.hub import HubProfile
from models.result import SimulationResult
from models.rsm_matrices import TERMS, equations
from models.run_options import DEFAULT_SEGMENTS, check_initial_state, check_segments
from models.segments import hub_segment_inertia, material_points, segment_data


def build(beam: BeamParameters, segments: int, hub: HubProfile, *, damping: float = 0.0,
          initial_state: str = "rest", points: np.ndarray | None = None) -> ExudynModel:
    """Assembled chain of n = ``segments`` rigid segments on the driven hub.

    Parameters
    ----------
    beam : BeamParameters
        Beam, hub radius and tip mass.
    segments : int
        n, the elastic segments (>= 1; ``segments.segment_data``).
    hub : HubProfile
        Prescribed hub motion theta(t); sets the initial state (at rest in the rotating frame).
    damping : float
        Stiffness-proportional damping time beta, s (>= 0): joint dampers beta c_p,
        beta c_q, beta c_r (a Kelvin-Voigt material, as ``exudyn_ancf``).
    initial_state : {"rest", "steady"}
        Undeformed, or stretched to the straight equilibrium at theta'(0).
    points : ndarray or None
        Material coordinates (m from the clamp) of the centre line's sensors.
    """
    beta = require_range("exudyn_chain", "damping", damping, low=0.0, what=">= 0 s")
    data = segment_data(beam, segments)
    system, mbs = new_system()
    drive = add_driven_hub(mbs, hub, carried_inertia=hub_segment_inertia(beam, segments))
    start = initial_motion(hub)
    stretch = np.zeros(data.n)
    if check_initial_state(initial_state) == "steady":
        stretch = equations(beam, segments, frozenset(TERMS)).steady_state(start.rate)[0::3]

    left_body, left_arm = drive.body, data.joint_position[0]
    nodes, bodies, connectors = [], [], []
    for i in range(data.n):
        centre = data.com_position[i] * start.direction
        moved = (data.com_position[i] + stretch[i]) * start.direction
        node = mbs.AddNode(
            NodeRigidBody2D(
                referenceCoordinates=[*centre, start.angle],
                initialCoordinates=[*(moved - centre), 0.0],
                initialVelocities=[*start.velocity(moved), start.rate],
            )
        )
        body = mbs.AddObject(
            ObjectRigidBody2D(mass=data.mass[i], inertia=data.inertia[i], nodeNumber=node)
        )
        nodes.append(node)
        bodies.append(body)
        springs = np.diag(
            [data.axial_stiffness[i], data.transverse_stiffness[i], 0.0, 0.0, 0.0,
             data.rotational_stiffness[i]]
        )
        connectors.append(mbs.AddObject(
            ObjectConnectorRigidBodySpringDamper(
                markerNumbers=[
                    axial_marker(mbs, left_body, left_arm),
                    axial_marker(mbs, body, -data.arm_right[i]),
                ],
                stiffness=springs,
                damping=beta * springs,
            )
        ))
        if i + 1 < data.n:
            left_body, left_arm = body, data.arm_left[i + 1]

    tip = mbs.AddMarker(
        MarkerBodyPosition(bodyNumber=body, localPosition=[data.tip_offset, 0.0, 0.0])
    )
    shape_markers = []
    if points is not None:
        index, offset = material_points(data, points)
        shape_markers = [
            mbs.AddMarker(MarkerBodyPosition(bodyNumber=bodies[i] if i >= 0 else drive.body,
                                             localPosition=[float(d), 0.0, 0.0]))
            for i, d in zip(index, offset)
        ]
    stiffest = float(max(data.axial_stiffness.max(), data.transverse_stiffness.max()))
    energy = ChainEnergy(
        nodes, data.mass, data.inertia, connectors,
        np.stack([data.axial_stiffness, data.transverse_stiffness, data.rotational_stiffness], axis=1),
    )
    return finish_model("chain", system, mbs, drive, tip, data.tip_position, stiffest, energy, shape_markers)


#: Options of ``simulate`` (documented on ``models.simulate``).
OPTIONS = ("segments", "damping", "initial_state", "shape_points", "divergence_threshold", "energy_recorder",
           *SOLVER_OPTIONS)


def simulate(beam: BeamParameters, hub: HubProfile, end_time: float, output_step: float | None = None, *,
             segments: int = DEFAULT_SEGMENTS, damping: float = 0.0, initial_state: str = "rest",
             **options) -> SimulationResult:
    """Tip response of the Exudyn rigid segment chain of n = ``segments`` segments (model ``chain``).

    Options as documented on ``models.simulate``; ``options``: those of
    ``exudyn_common.simulate_model``.
    """
    segments = check_segments(segments)
    check_initial_state(initial_state)
    return simulate_model(
        lambda points: build(beam, segments, hub, damping=damping, initial_state=initial_state, points=points),
        beam, hub, end_time, output_step, **options,
    )
