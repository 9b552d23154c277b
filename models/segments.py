"""Rigid segment data of eqs. (1)-(5) and (7): the one source every model builds from.

Indexing: arrays run over the free segments i = 1..n (array index i - 1) and over the
joints JE_i, i = 1..n, where joint i joins segment i - 1 to segment i. Segment 0 is
rigidly attached to the prescribed hub, so only its length l_0 enters (it places
joint 1); its mass and inertia never affect the prescribed-motion results (errata 6).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from models._checks import require_int
from models.beam import BeamParameters


def _frozen(values: np.ndarray) -> np.ndarray:
    values = np.ascontiguousarray(values, dtype=float)
    values.setflags(write=False)
    return values


@dataclass(frozen=True, eq=False)
class SegmentData:
    """Segment and joint data of the rigid segment model, SI units.

    Attributes
    ----------
    n : int
        Number of elastic segments (= free rigid segments = joints).
    hub_segment_length : float
        l_0 = R + L/(2n), m (eq. 2).
    length : ndarray, (n,)
        l_i, m (eq. 2).
    mass : ndarray, (n,)
        m_i, kg, the tip mass included in m_n (eq. 3).
    inertia : ndarray, (n,)
        J_{C_i zeta}, rotational inertia about the mass centre C_i, kg m^2 (eq. 4).
    com_offset : ndarray, (n,)
        O_iC_i, distance of the mass centre from the segment's left end (joint i), m (eq. 5).
    com_position : ndarray, (n,)
        xi_i(0), undeformed axial mass-centre coordinate in the rotating frame, m (eq. 7).
    joint_position : ndarray, (n,)
        Axial coordinate of joint i in the undeformed beam, m (= xi_i(0) - O_iC_i).
    arm_left : ndarray, (n,)
        Distance from the mass centre of segment i - 1 to joint i, m
        (l_{i-1} - O_{i-1}C_{i-1}; errata 2). Entry 0 belongs to the hub segment.
    arm_right : ndarray, (n,)
        Distance from joint i to the mass centre of segment i, m (O_iC_i; errata 2).
    axial_stiffness, transverse_stiffness, rotational_stiffness : ndarray, (n,)
        c_p = nEA/L (N/m), c_q = 12 n^3 EI/L^3 (N/m), c_r = nEI/L (N m/rad) of joint i
        (eq. 1 with the c_r erratum 1).
    tip_offset : float
        Distance from the mass centre of segment n to the free end B, m (l_n - O_nC_n).
    tip_position : float
        Undeformed axial coordinate of B, m (= R + L).
    """

    n: int
    hub_segment_length: float
    length: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    com_offset: np.ndarray
    com_position: np.ndarray
    joint_position: np.ndarray
    arm_left: np.ndarray
    arm_right: np.ndarray
    axial_stiffness: np.ndarray
    transverse_stiffness: np.ndarray
    rotational_stiffness: np.ndarray
    tip_offset: float
    tip_position: float


@lru_cache(maxsize=64)
def segment_data(beam: BeamParameters, segments: int) -> SegmentData:
    """Segment data of eqs. (1)-(5), (7) for ``beam`` cut into ``segments`` = n elastic segments
    (n >= 1; the model has n + 1 rigid segments, segment 0 on the hub; cached; the arrays are
    read-only)."""
    n = require_int("segment_data", "segments", segments, low=1)
    L, R, mT = beam.length, beam.hub_radius, beam.tip_mass
    rho_a = beam.mass_per_length
    rho_a_l = beam.beam_mass
    half = L / (2 * n)

    length = np.full(n, L / n)
    length[-1] = half
    mass = np.full(n, rho_a_l / n)
    mass[-1] = rho_a_l / (2 * n) + mT
    com_offset = length / 2
    com_offset[-1] = L * (rho_a_l + 4 * n * mT) / (4 * n * (rho_a_l + 2 * n * mT))
    inertia = mass * length**2 / 12
    c_n = com_offset[-1]
    inertia[-1] = (
        rho_a * half**3 / 12
        + rho_a * half * (c_n - L / (4 * n)) ** 2
        + mT * (half - c_n) ** 2
    )

    # Segment 0 (eq. 5 with m_h = 0): only its right arm, l_0 - O_0C_0, is used,
    # and only where phi_0 = 0, so the hub mass cannot matter.
    l0 = R + half
    c0 = R + L / (4 * n)
    joint_position = l0 + np.concatenate(([0.0], np.cumsum(length[:-1])))
    arm_left = np.concatenate(([l0 - c0], (length - com_offset)[:-1]))

    ones = np.ones(n)
    return SegmentData(
        n=n,
        hub_segment_length=l0,
        length=_frozen(length),
        mass=_frozen(mass),
        inertia=_frozen(inertia),
        com_offset=_frozen(com_offset),
        com_position=_frozen(joint_position + com_offset),
        joint_position=_frozen(joint_position),
        arm_left=_frozen(arm_left),
        arm_right=_frozen(com_offset),
        axial_stiffness=_frozen(ones * n * beam.axial_stiffness / L),
        transverse_stiffness=_frozen(ones * 12 * n**3 * beam.bending_stiffness / L**3),
        rotational_stiffness=_frozen(ones * n * beam.bending_stiffness / L),
        tip_offset=float(length[-1] - c_n),
        tip_position=R + L,
    )


def material_points(seg: SegmentData, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The rigid segment carrying each material point x (m from the clamp A, 0 <= x <= L).

    Returns
    -------
    index : ndarray of int
        Free segment i - 1 (0 .. n - 1) whose span [joint i, joint i + 1) holds the point; -1
        for the half segment on the hub (x < L/(2n)); the free end B belongs to segment n.
    offset : ndarray
        Body-fixed distance of the point from the mass centre C_i along the undeformed beam, m
        (for the hub segment: from the hub axis O).
    """
    position = seg.hub_segment_length - seg.length[-1] + np.asarray(x, dtype=float)  # R + x (l_n = L/(2n))
    # a point on a joint belongs to the segment beyond it; round-off must not move it back
    tolerance = 1e-12 * seg.tip_position
    index = np.searchsorted(seg.joint_position, position + tolerance, side="right") - 1
    offset = np.where(index >= 0, position - seg.com_position[np.maximum(index, 0)], position)
    return index, offset


def hub_segment_inertia(beam: BeamParameters, segments: int) -> float:
    """Moment of inertia about the hub axis of segment 0, the beam from r to l_0 = r + L/(2n)
    fixed to the hub, kg m^2: rho A (l_0^3 - r^3) / 3 (what a free hub turns with it)."""
    r, l0 = beam.hub_radius, beam.hub_radius + beam.length / (2 * segments)
    return beam.mass_per_length * (l0**3 - r**3) / 3
