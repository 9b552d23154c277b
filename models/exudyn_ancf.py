"""The beam as geometrically exact ANCF cable elements in Exudyn (``ObjectANCFCable2D``).

The beam of length L is split into ``elements`` equal ``ObjectANCFCable2D`` elements
(nodes ``NodePoint2DSlope1``: position and slope) with the beam's rho A, EI and EA and no
reference strain or curvature. Node 0 is clamped at radius r on the driven hub body
(exudyn_common) in position and slope direction: an ``ObjectJointGeneric`` constrains the
two in-plane translations and the rotation about z between a marker at [r, 0, 0] on the
hub and the node (its rotation is the slope angle; the slope length, i.e. the axial
strain at the root, stays free). The tip mass m_T is an ``ObjectMassPoint2D`` on the last
node, the free end B.

``initial_state="steady"`` places the nodes (positions and slopes) on the steady stretch of
the rotating rod at theta'(0) (``rotating_continuum.axial_stretch``), which the cubic
elements reproduce to their discretisation error; the centre line of ``shape_points`` is
sampled at the elements' local axial positions.

Default element count (``run_options.ANCF_DEFAULT_ELEMENTS``): the smallest power of two
whose peak eta_B on Fig. 4, w_f = 2, is within 0.1 % of 32 elements
(``python -m validation convergence``; asserted in tests/test_exudyn_ancf.py).
"""

from __future__ import annotations

import numpy as np
from exudyn.itemInterface import (
    MarkerBodyPosition,
    MarkerNodePosition,
    NodePoint2DSlope1,
    ObjectANCFCable2D,
    ObjectMassPoint2D,
)

from models._checks import require_int, require_range
from models.beam import BeamParameters
from models.exudyn_common import (
    SOLVER_OPTIONS, ExudynModel, InitialMotion, add_driven_hub, clamp, finish_model, initial_motion, new_system,
    simulate_model,
)
from models.exudyn_energy import AncfEnergy
from models.hub import HubProfile
from models.result import SimulationResult
from models.rotating_continuum import axial_stretch
from models.run_options import ANCF_DEFAULT_ELEMENTS, check_initial_state


def build(
    beam: BeamParameters,
    hub: HubProfile,
    *,
    elements: int = ANCF_DEFAULT_ELEMENTS,
    damping: float = 0.0,
    initial_state: str = "rest",
    points: np.ndarray | None = None,
) -> ExudynModel:
    """Assembled ANCF beam clamped to the driven hub at radius r.

    Parameters
    ----------
    beam : BeamParameters
        Beam, hub radius r and tip mass m_T.
    hub : HubProfile
        Prescribed hub motion theta(t); sets the initial state (at rest in the rotating frame).
    elements : int
        Number of equal ANCF elements (>= 1).
    damping : float
        Stiffness-proportional damping time beta, s (>= 0): bending damping beta EI and
        axial damping beta EA (a Kelvin-Voigt material, as ``exudyn_chain``).
    initial_state : {"rest", "steady"}
        Undeformed, or stretched to the steady stretch at theta'(0).
    points : ndarray or None
        Material coordinates (m from the clamp) of the centre line's sensors.
    """
    count = require_int("exudyn_ancf", "elements", elements, low=1)
    beta = require_range("exudyn_ancf", "damping", damping, low=0.0, what=">= 0 s")
    system, mbs = new_system()
    drive = add_driven_hub(mbs, hub)
    start = initial_motion(hub)
    element_length = beam.length / count
    x = element_length * np.arange(count + 1)
    stretch, strain = np.zeros_like(x), np.zeros_like(x)
    if check_initial_state(initial_state) == "steady":
        stretch, strain = axial_stretch(beam, start.rate, x)
    nodes = _add_nodes(mbs, beam, start, x, stretch, strain)
    cables = _add_cables(mbs, beam, nodes, element_length, beta)
    if beam.tip_mass > 0:
        mbs.AddObject(ObjectMassPoint2D(mass=beam.tip_mass, nodeNumber=nodes[-1]))
    clamp(mbs, drive, nodes[0], beam.hub_radius)
    tip = mbs.AddMarker(MarkerNodePosition(nodeNumber=nodes[-1]))
    shape_markers = [] if points is None else _shape_markers(mbs, cables, element_length, points)
    stiffest = beam.axial_stiffness / element_length
    energy = AncfEnergy(
        nodes, element_length, beam.mass_per_length, beam.axial_stiffness,
        beam.bending_stiffness, beam.tip_mass,
    )
    # xi_B(0) = r + L, as segment_data's tip_position: the continuum has no segments
    tip_position = beam.hub_radius + beam.length
    return finish_model("ancf", system, mbs, drive, tip, tip_position, stiffest, energy, shape_markers)


def _add_nodes(mbs, beam: BeamParameters, start: InitialMotion, x: np.ndarray, stretch: np.ndarray,
               strain: np.ndarray) -> list[int]:
    """The ``NodePoint2DSlope1`` at the material coordinates ``x`` (m), moved by the axial
    ``stretch`` (m) and ``strain`` of the initial state, moving with the hub."""
    nodes = []
    # The slope r' = e(theta(0)) turns with the hub as well: dr'/dt = theta_dot e_z x r'.
    for k in range(x.size):
        point = (beam.hub_radius + x[k]) * start.direction
        moved, slope = point + stretch[k] * start.direction, (1.0 + strain[k]) * start.direction
        nodes.append(
            mbs.AddNode(
                NodePoint2DSlope1(
                    referenceCoordinates=[*point, *start.direction],
                    initialCoordinates=[*(moved - point), *(slope - start.direction)],
                    initialVelocities=[*start.velocity(moved), *start.velocity(slope)],
                )
            )
        )
    return nodes


def _add_cables(mbs, beam: BeamParameters, nodes: list[int], element_length: float, beta: float) -> list[int]:
    """The ``ObjectANCFCable2D`` elements between consecutive ``nodes``, with damping time ``beta`` (s)."""
    return [
        mbs.AddObject(
            ObjectANCFCable2D(
                length=element_length,
                massPerLength=beam.mass_per_length,
                bendingStiffness=beam.bending_stiffness,
                axialStiffness=beam.axial_stiffness,
                bendingDamping=beta * beam.bending_stiffness,
                axialDamping=beta * beam.axial_stiffness,
                nodeNumbers=[left, right],
            )
        )
        for left, right in zip(nodes[:-1], nodes[1:])
    ]


def _shape_markers(mbs, cables: list[int], element_length: float, points: np.ndarray) -> list[int]:
    """Position markers at the material coordinates ``points`` (m) on the elements carrying them."""
    # the free end B belongs to the last element
    element = np.minimum((points / element_length).astype(int), len(cables) - 1)
    return [
        mbs.AddMarker(MarkerBodyPosition(bodyNumber=cables[e], localPosition=[float(p - e * element_length), 0.0, 0.0]))
        for e, p in zip(element, points)
    ]


#: Options of ``simulate`` (documented on ``models.simulate``).
OPTIONS = ("elements", "damping", "initial_state", "shape_points", "divergence_threshold", "energy_recorder",
           *SOLVER_OPTIONS)


def simulate(beam: BeamParameters, hub: HubProfile, end_time: float, output_step: float | None = None, *,
             elements: int = ANCF_DEFAULT_ELEMENTS, damping: float = 0.0, initial_state: str = "rest",
             **options) -> SimulationResult:
    """Tip response of the Exudyn ANCF beam of ``elements`` elements (model ``ancf``).

    Options as documented on ``models.simulate``; ``options``: those of
    ``exudyn_common.simulate_model``.
    """
    check_initial_state(initial_state)
    return simulate_model(
        lambda points: build(beam, hub, elements=elements, damping=damping, initial_state=initial_state,
                             points=points),
        beam, hub, end_time, output_step, **options,
    )
