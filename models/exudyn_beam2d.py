"""The beam as Exudyn's geometrically exact 2D beam (``ObjectBeamGeometricallyExact2D``).

A Simo-Reissner beam: the centre line r(x) and the cross-section angle phi(x) are independent
fields, so it has axial strain, shear strain and curvature, each with its own stiffness (EA,
kappa G A, EI; ``BeamParameters.shear_stiffness``) and rotary inertia rho I besides rho A.
The beam of length L is split into ``elements`` equal elements of ``element_order`` + 1
``NodeRigidBody2D`` nodes each (position and angle; Lagrange interpolation of both,
reduced integration of the elastic forces against shear locking). Node 0 is clamped at radius r
on the driven hub body (exudyn_common) as ``ancf`` is: an ``ObjectJointGeneric`` constrains
the two in-plane translations and the rotation about z between a marker at [r, 0, 0] on the
hub and the node. The tip mass m_T is an ``ObjectMassPoint2D`` on the last node, the free end B.

``initial_state="steady"`` moves the nodes to the steady stretch of the rotating rod at
theta'(0) (``rotating_continuum.axial_stretch``), with the cross sections unturned.

Default element order and count (``run_options.BEAM2D_DEFAULT_ORDER``,
``BEAM2D_DEFAULT_ELEMENTS``): measured in docs/beam-formulations.md.
"""

from __future__ import annotations

import numpy as np
from exudyn.itemInterface import (
    MarkerBodyPosition,
    MarkerNodePosition,
    NodeRigidBody2D,
    ObjectBeamGeometricallyExact2D,
    ObjectMassPoint2D,
)

from models._checks import require_int, require_range
from models.beam import BeamParameters
from models.exudyn_common import (
    SOLVER_OPTIONS, ExudynModel, InitialMotion, add_driven_hub, clamp, finish_model, initial_motion, new_system,
    simulate_model,
)
from models.exudyn_energy import Beam2DEnergy
from models.hub import HubProfile
from models.result import SimulationResult
from models.rotating_continuum import axial_stretch
from models.run_options import BEAM2D_DEFAULT_ELEMENTS, BEAM2D_DEFAULT_ORDER, check_initial_state


def build(
    beam: BeamParameters,
    hub: HubProfile,
    *,
    elements: int = BEAM2D_DEFAULT_ELEMENTS,
    element_order: int = BEAM2D_DEFAULT_ORDER,
    damping: float = 0.0,
    initial_state: str = "rest",
    points: np.ndarray | None = None,
) -> ExudynModel:
    """Assembled geometrically exact beam clamped to the driven hub at radius r.

    Parameters
    ----------
    beam : BeamParameters
        Beam (EA, kappa G A, EI, rho A, rho I), hub radius r and tip mass m_T.
    hub : HubProfile
        Prescribed hub motion theta(t); sets the initial state (at rest in the rotating frame).
    elements : int
        Number of equal elements (>= 1).
    element_order : {1, 2}
        Linear (2-node) or quadratic (3-node) elements.
    damping : float
        Stiffness-proportional damping time beta, s (>= 0): axial, shear and bending damping
        beta EA, beta kappa G A, beta EI (a Kelvin-Voigt material, as ``exudyn_ancf``).
    initial_state : {"rest", "steady"}
        Undeformed, or stretched to the steady stretch at theta'(0).
    points : ndarray or None
        Material coordinates (m from the clamp) of the centre line's sensors.
    """
    count = require_int("exudyn_beam2d", "elements", elements, low=1)
    order = require_int("exudyn_beam2d", "element_order", element_order, low=1)
    if order > 2:
        raise ValueError(f"exudyn_beam2d.element_order = {order!r}: must be 1 (linear) or 2 (quadratic)")
    beta = require_range("exudyn_beam2d", "damping", damping, low=0.0, what=">= 0 s")
    system, mbs = new_system()
    drive = add_driven_hub(mbs, hub)
    start = initial_motion(hub)
    element_length = beam.length / count
    x = np.linspace(0.0, beam.length, order * count + 1)
    stretch = np.zeros_like(x)
    if check_initial_state(initial_state) == "steady":
        stretch = axial_stretch(beam, start.rate, x)[0]
    nodes = _add_nodes(mbs, beam, start, x, stretch)
    beams = [
        mbs.AddObject(
            ObjectBeamGeometricallyExact2D(
                nodeNumbers=nodes[order * e: order * (e + 1) + 1],
                length=element_length,
                massPerLength=beam.mass_per_length,
                crossSectionInertia=beam.rotary_inertia,
                bendingStiffness=beam.bending_stiffness,
                axialStiffness=beam.axial_stiffness,
                shearStiffness=beam.shear_stiffness,
                bendingDamping=beta * beam.bending_stiffness,
                axialDamping=beta * beam.axial_stiffness,
                shearDamping=beta * beam.shear_stiffness,
            )
        )
        for e in range(count)
    ]
    if beam.tip_mass > 0:
        mbs.AddObject(ObjectMassPoint2D(mass=beam.tip_mass, nodeNumber=nodes[-1]))
    clamp(mbs, drive, nodes[0], beam.hub_radius)
    tip = mbs.AddMarker(MarkerNodePosition(nodeNumber=nodes[-1]))
    shape_markers = [] if points is None else _shape_markers(mbs, beams, element_length, points)
    energy = Beam2DEnergy(nodes, order, element_length, beam.mass_per_length, beam.rotary_inertia, beams,
                          beam.tip_mass)
    stiffest = max(beam.axial_stiffness, beam.shear_stiffness) / (element_length / order)
    return finish_model("beam2d", system, mbs, drive, tip, beam.hub_radius + beam.length, stiffest, energy,
                        shape_markers)


def _add_nodes(mbs, beam: BeamParameters, start: InitialMotion, x: np.ndarray, stretch: np.ndarray) -> list[int]:
    """The ``NodeRigidBody2D`` at the material coordinates ``x`` (m), moved by the axial
    ``stretch`` (m) of the initial state, turned and turning with the hub."""
    nodes = []
    for k in range(x.size):
        point = (beam.hub_radius + x[k]) * start.direction
        moved = point + stretch[k] * start.direction
        nodes.append(
            mbs.AddNode(
                NodeRigidBody2D(
                    referenceCoordinates=[*point, start.angle],
                    initialCoordinates=[*(moved - point), 0.0],
                    initialVelocities=[*start.velocity(moved), start.rate],
                )
            )
        )
    return nodes


def _shape_markers(mbs, beams: list[int], element_length: float, points: np.ndarray) -> list[int]:
    """Position markers at the material coordinates ``points`` (m) on the elements carrying them
    (an element's local axial coordinate runs from -l/2 to l/2)."""
    element = np.minimum((points / element_length).astype(int), len(beams) - 1)
    return [
        mbs.AddMarker(MarkerBodyPosition(bodyNumber=beams[e],
                                         localPosition=[float(p - (e + 0.5) * element_length), 0.0, 0.0]))
        for e, p in zip(element, points)
    ]


#: Options of ``simulate`` (documented on ``models.simulate``).
OPTIONS = ("elements", "element_order", "damping", "initial_state", "shape_points", "divergence_threshold",
           "energy_recorder", *SOLVER_OPTIONS)


def simulate(beam: BeamParameters, hub: HubProfile, end_time: float, output_step: float | None = None, *,
             elements: int = BEAM2D_DEFAULT_ELEMENTS, element_order: int = BEAM2D_DEFAULT_ORDER,
             damping: float = 0.0, initial_state: str = "rest", **options) -> SimulationResult:
    """Tip response of Exudyn's geometrically exact beam of ``elements`` elements (model ``beam2d``).

    Options as documented on ``models.simulate``; ``options``: those of
    ``exudyn_common.simulate_model``.
    """
    check_initial_state(initial_state)
    return simulate_model(
        lambda points: build(beam, hub, elements=elements, element_order=element_order, damping=damping,
                             initial_state=initial_state, points=points),
        beam, hub, end_time, output_step, **options,
    )
