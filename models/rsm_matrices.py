"""Matrices of the paper's linear rigid segment model, eq. (28), and the scales of its state.

Equations of motion (28), corrected as in the errata (3: gyroscopic Coriolis term,
4: K from the potential energy (21) joint by joint, 2: mass-centre arms in q_i):

    M v'' + 2 theta' G v' + (K - theta'^2 M_m + theta'' G) v = theta'^2 f_c + theta'' f_a

with v = [xi~_1, eta_1, phi_1, ..., xi~_n, eta_n, phi_n] (eq. 29), M = diag(m_i, m_i, J_i)
(eqs. 30-31), M_m = diag(m_i, m_i, 0) (eqs. 37-38), the skew gyroscopic blocks
G_i = [[0, -m_i, 0], [m_i, 0, 0], [0, 0, 0]], f_c = [m_i xi_i(0), 0, 0] (eqs. 43-44) and
f_a = [0, -m_i xi_i(0), -J_i] (the state-free part of eq. 42); the state-dependent part of
eq. (42) is the term theta'' G v. Every matrix is sparse with bandwidth 5, so memory and
cost per step grow linearly with n. The full model (rsm_linear.py) and its reduced basis
(rsm_reduced.py) both build from ``assemble``.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.sparse as sp

from models.beam import BeamParameters
from models.segments import SegmentData, segment_data


@dataclass(frozen=True, eq=False)
class LinearRSM:
    """Assembled matrices of eq. (28), SI units; dof order of eq. (29).

    Attributes
    ----------
    segments : SegmentData
        The segment data the matrices were built from.
    mass : ndarray, (3n,)
        Diagonal of M_v (eqs. 30-31): m_i, m_i, J_i; kg, kg, kg m^2.
    centrifugal_mass : ndarray, (3n,)
        Diagonal of M_m (eqs. 37-38): m_i, m_i, 0; kg.
    stiffness : scipy.sparse.csr_array, (3n, 3n)
        K, assembled from the potential energy (21); N/m, N/rad, N m/rad.
    gyroscopic : scipy.sparse.csr_array, (3n, 3n)
        G with skew blocks [[0, -m_i, 0], [m_i, 0, 0], [0, 0, 0]]; kg.
    centrifugal_load : ndarray, (3n,)
        f_c, coefficient of theta'^2 on the right-hand side; kg m.
    inertial_load : ndarray, (3n,)
        f_a, coefficient of theta'' on the right-hand side; kg m, kg m^2.
    tip_axial_row, tip_transverse_row : ndarray, (3n,)
        Linear maps v -> xi_B - xi_B(0) and v -> eta_B of the free end B (errata 2).
    """

    segments: SegmentData
    mass: np.ndarray
    centrifugal_mass: np.ndarray
    stiffness: sp.csr_array
    gyroscopic: sp.csr_array
    centrifugal_load: np.ndarray
    inertial_load: np.ndarray
    tip_axial_row: np.ndarray
    tip_transverse_row: np.ndarray

    @property
    def size(self) -> int:
        """Number of coordinates, 3n."""
        return self.mass.size


def _stiffness(seg: SegmentData) -> sp.csr_array:
    """K = sum over joints of B_i^T diag(c_p, c_q, c_r) B_i (eqs. 17-21, errata 2 and 4).

    B_i maps [xi~, eta, phi] of segments i-1 and i to the joint displacements
    (p_i, q_i, r_i) of eqs. (18)-(20) with the mass-centre arms of errata 2.
    Joint 1's first segment is the hub segment 0, whose coordinates are zero,
    so its columns are dropped (errata 4).
    """
    n = seg.n
    a, b = seg.arm_left, seg.arm_right
    # B_i rows p, q, r; columns: 3 dofs of segment i-1, then 3 of segment i.
    B = np.zeros((n, 3, 6))
    B[:, 0, 0], B[:, 0, 3] = -1.0, 1.0
    B[:, 1, 1], B[:, 1, 2], B[:, 1, 4], B[:, 1, 5] = -1.0, -a, 1.0, -b
    B[:, 2, 2], B[:, 2, 5] = -1.0, 1.0
    c = np.stack([seg.axial_stiffness, seg.transverse_stiffness, seg.rotational_stiffness], 1)
    ke = np.einsum("jri,jr,jrk->jik", B, c, B)
    dofs = 3 * (np.arange(n)[:, None] - 1) + np.arange(6)[None, :]  # segment i-1 first
    rows = np.broadcast_to(dofs[:, :, None], ke.shape)
    cols = np.broadcast_to(dofs[:, None, :], ke.shape)
    keep = (rows >= 0) & (cols >= 0)
    return sp.csr_array(
        sp.coo_array((ke[keep], (rows[keep], cols[keep])), shape=(3 * n, 3 * n))
    )


@lru_cache(maxsize=32)
def assemble(beam: BeamParameters) -> LinearRSM:
    """Assemble the matrices of eq. (28) for ``beam`` (cached per parameter set)."""
    seg = segment_data(beam)
    n = seg.n
    m, J = seg.mass, seg.inertia
    mass = np.stack([m, m, J], 1).ravel()
    centrifugal_mass = np.stack([m, m, np.zeros(n)], 1).ravel()
    xi = 3 * np.arange(n)
    gyroscopic = sp.csr_array(
        sp.coo_array(
            (np.concatenate([-m, m]), (np.concatenate([xi, xi + 1]), np.concatenate([xi + 1, xi]))),
            shape=(3 * n, 3 * n),
        )
    )
    centrifugal_load = np.zeros(3 * n)
    centrifugal_load[xi] = m * seg.com_position
    inertial_load = np.zeros(3 * n)
    inertial_load[xi + 1] = -m * seg.com_position
    inertial_load[xi + 2] = -J
    tip_axial_row = np.zeros(3 * n)
    tip_axial_row[3 * n - 3] = 1.0
    tip_transverse_row = np.zeros(3 * n)
    tip_transverse_row[3 * n - 2] = 1.0
    tip_transverse_row[3 * n - 1] = seg.tip_offset
    return LinearRSM(
        segments=seg,
        mass=mass,
        centrifugal_mass=centrifugal_mass,
        stiffness=_stiffness(seg),
        gyroscopic=gyroscopic,
        centrifugal_load=centrifugal_load,
        inertial_load=inertial_load,
        tip_axial_row=tip_axial_row,
        tip_transverse_row=tip_transverse_row,
    )


def absolute_tolerance(beam: BeamParameters, rsm: LinearRSM, rtol: float, rate: float) -> np.ndarray:
    """Per-coordinate atol for the state [v, v'] (Radau error control).

    Scales: the static centrifugal tip stretch rho w^2 L^2 (R L/2 + L^2/3)/E at the rate
    w = ``rate`` (rad/s, ``models.scales.linear_velocity_scale``) for the axial coordinates
    (at least 1e-6 L so a hub at rest still has a scale), L for the transverse ones and
    1 rad for the rotations; velocities use the same scales times w.
    """
    L, R = beam.length, beam.hub_radius
    stretch = beam.density * rate**2 * L * (R * L / 2 + L**2 / 3) / beam.youngs_modulus
    per_segment = np.array([max(stretch, 1e-6 * L), L, 1.0])
    scale = np.tile(per_segment, rsm.segments.n)
    return rtol * np.concatenate([scale, rate * scale])
