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
are zero. The intrinsic (mid-frame) formulation of the connector changes eta_B on Fig. 4
by 2e-4 of its peak (second order in the joint deformation) at 2.3 times the cost.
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
    ExudynModel,
    SolverOptions,
    add_driven_hub,
    axial_marker,
    finish_model,
    initial_motion,
    new_system,
    simulate_model,
)
from models.exudyn_energy import ChainEnergy, EnergyRecorder
from models.hub import HubProfile
from models.result import SimulationResult
from models.segments import segment_data


def build(beam: BeamParameters, hub: HubProfile, *, damping: float = 0.0) -> ExudynModel:
    """Assembled chain of ``beam.segments`` rigid segments on the driven hub.

    Parameters
    ----------
    beam : BeamParameters
        Beam, hub radius, tip mass and n.
    hub : HubProfile
        Prescribed hub motion theta(t); sets the initial state (at rest in the rotating frame).
    damping : float
        Stiffness-proportional damping time beta, s (>= 0): joint dampers beta c_p,
        beta c_q, beta c_r (a Kelvin-Voigt material, as ``exudyn_ancf``).
    """
    beta = require_range("exudyn_chain", "damping", damping, low=0.0, what=">= 0 s")
    data = segment_data(beam)
    system, mbs = new_system()
    drive = add_driven_hub(mbs, hub)
    start = initial_motion(hub)

    left_body, left_arm = drive.body, data.joint_position[0]
    nodes, connectors = [], []
    for i in range(data.n):
        centre = data.com_position[i] * start.direction
        node = mbs.AddNode(
            NodeRigidBody2D(
                referenceCoordinates=[*centre, start.angle],
                initialVelocities=[*start.velocity(centre), start.rate],
            )
        )
        body = mbs.AddObject(
            ObjectRigidBody2D(mass=data.mass[i], inertia=data.inertia[i], nodeNumber=node)
        )
        nodes.append(node)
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
    stiffest = float(max(data.axial_stiffness.max(), data.transverse_stiffness.max()))
    energy = ChainEnergy(
        nodes, data.mass, data.inertia, connectors,
        np.stack([data.axial_stiffness, data.transverse_stiffness, data.rotational_stiffness], axis=1),
    )
    return finish_model("chain", system, mbs, drive, tip, data.tip_position, stiffest, energy)


def simulate(
    beam: BeamParameters,
    hub: HubProfile,
    end_time: float,
    output_step: float = 0.01,
    *,
    damping: float = 0.0,
    divergence_threshold: float | None = None,
    solver: SolverOptions = SolverOptions(),
    energy_recorder: EnergyRecorder | None = None,
) -> SimulationResult:
    """Tip response of the Exudyn rigid segment chain (model 'chain').

    Parameters
    ----------
    beam, hub : BeamParameters, HubProfile
        Beam with n = ``beam.segments`` and the prescribed hub motion theta(t).
    end_time, output_step : float
        Simulated time and output interval, s (``output_times``).
    damping : float
        Stiffness-proportional damping time beta, s (see ``build``).
    divergence_threshold : float or None
        Bound on |eta_B| and |xi_B - xi_B(0)|, m; default L.
    solver : SolverOptions
        Time integration settings.
    energy_recorder : EnergyRecorder or None
        Records the energy diagnostics (``exudyn_energy.simulate_with_energy``); the
        result is the same with or without it.

    Returns
    -------
    SimulationResult
        eta_B and xi_B - xi_B(0) (m) of the free end B, at distance ``tip_offset`` from
        the mass centre of segment n, in the rotating frame.
    """
    return simulate_model(
        lambda: build(beam, hub, damping=damping),
        beam, hub, end_time, output_step, divergence_threshold, solver, energy_recorder,
    )
