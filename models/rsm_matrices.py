"""Matrices of the linear rigid segment models, eq. (28) and its geometric stiffness, and the scales of their state.

Equations of motion (28), corrected as in the errata (3: gyroscopic Coriolis term,
4: K from the potential energy (21) joint by joint, 2: mass-centre arms in q_i), with the
geometric stiffness K_G = theta'^2 sum_i n_i H_i of the first-order model (docs/stiffened-model.md, S7):

    M v'' + 2 theta' G v' + (K - theta'^2 M_m + K_G + theta'' G) v = theta'^2 f_c + theta'' f_a

with v = [xi~_1, eta_1, phi_1, ..., xi~_n, eta_n, phi_n] (eq. 29), M = diag(m_i, m_i, J_i)
(eqs. 30-31), M_m = diag(m_i, m_i, 0) (eqs. 37-38), the skew gyroscopic blocks
G_i = [[0, -m_i, 0], [m_i, 0, 0], [0, 0, 0]], f_c = [m_i xi_i(0), 0, 0] (eqs. 43-44) and
f_a = [0, -m_i xi_i(0), -J_i] (the state-free part of eq. 42); the state-dependent part of
eq. (42) is the term theta'' G v. Every matrix is sparse with bandwidth 5, so memory and
cost per step grow linearly with n. The full model (rsm_linear.py) and its reduced basis
(rsm_reduced.py) both build from ``assemble``; ``Equations`` keeps the terms a model keeps
(``TERMS``): the paper's model drops the stiffening, rsm-stiffened keeps all four.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.sparse as sp
from scipy.sparse.linalg import spsolve

from models.beam import BeamParameters
from models.segments import SegmentData, material_points, segment_data

#: Terms of eq. (28) a linear model can keep (option ``terms``): -theta'^2 M_m v
#: (``softening``), 2 theta' G v' (``coriolis``), K_G v (``stiffening``) and
#: theta'' (f_a - G v) (``hub_acceleration``, the Euler force). The centrifugal load
#: theta'^2 f_c and K are always kept.
TERMS = ("softening", "coriolis", "stiffening", "hub_acceleration")


def check_terms(value, key: str = "simulate.terms") -> frozenset[str]:
    """``value`` (a list of names out of ``TERMS``, each at most once) as a frozenset, or a
    one-line ValueError naming ``key``."""
    allowed = ", ".join(TERMS)
    if isinstance(value, str) or not isinstance(value, (list, tuple, set, frozenset)):
        raise ValueError(f"{key} = {value!r}: must be a list of terms out of {allowed}")
    names = list(value)
    for name in names:
        if name not in TERMS:
            raise ValueError(f"{key} = {names!r}: must name terms out of {allowed}; {name!r} is not one")
    if len(set(names)) != len(names):
        raise ValueError(f"{key} = {names!r}: must name each term at most once")
    return frozenset(names)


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
    geometric_stiffness : scipy.sparse.csr_array, (3n, 3n)
        K_G / theta'^2 = sum_i n_i H_i (docs/stiffened-model.md, S6-S7); kg, kg m, kg m^2.
    axial_force : ndarray, (n,)
        n_i = N_i / theta'^2, the steady axial force of joint i per squared hub rate (S5), kg m.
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
    geometric_stiffness: sp.csr_array
    axial_force: np.ndarray

    @property
    def size(self) -> int:
        """Number of coordinates, 3n."""
        return self.mass.size


def _joint_sum(blocks: np.ndarray) -> sp.csr_array:
    """Sum over the joints of the 6 x 6 ``blocks`` (n, 6, 6), each on the coordinates
    [xi~, eta, phi] of segments i-1 and i; joint 1's hub-segment columns are dropped (its
    coordinates are zero, errata 4)."""
    n = blocks.shape[0]
    dofs = 3 * (np.arange(n)[:, None] - 1) + np.arange(6)[None, :]  # segment i-1 first
    rows = np.broadcast_to(dofs[:, :, None], blocks.shape)
    cols = np.broadcast_to(dofs[:, None, :], blocks.shape)
    keep = (rows >= 0) & (cols >= 0)
    return sp.csr_array(
        sp.coo_array((blocks[keep], (rows[keep], cols[keep])), shape=(3 * n, 3 * n))
    )


def _stiffness(seg: SegmentData) -> sp.csr_array:
    """K = sum over joints of B_i^T diag(c_p, c_q, c_r) B_i (eqs. 17-21, errata 2 and 4).

    B_i maps [xi~, eta, phi] of segments i-1 and i to the joint displacements
    (p_i, q_i, r_i) of eqs. (18)-(20) with the mass-centre arms of errata 2.
    """
    n = seg.n
    a, b = seg.arm_left, seg.arm_right
    # B_i rows p, q, r; columns: 3 dofs of segment i-1, then 3 of segment i.
    B = np.zeros((n, 3, 6))
    B[:, 0, 0], B[:, 0, 3] = -1.0, 1.0
    B[:, 1, 1], B[:, 1, 2], B[:, 1, 4], B[:, 1, 5] = -1.0, -a, 1.0, -b
    B[:, 2, 2], B[:, 2, 5] = -1.0, 1.0
    c = np.stack([seg.axial_stiffness, seg.transverse_stiffness, seg.rotational_stiffness], 1)
    return _joint_sum(np.einsum("jri,jr,jrk->jik", B, c, B))


def _axial_force(seg: SegmentData) -> np.ndarray:
    """n_i of eq. (S5): joint i carries the centrifugal load of every segment outboard of it,
    sum_{k >= i} m_k xi_k(0) (statics of the series chain of axial springs), kg m."""
    return np.cumsum((seg.mass * seg.com_position)[::-1])[::-1]


def _geometric_stiffness(seg: SegmentData, axial_force: np.ndarray) -> sp.csr_array:
    """K_G / theta'^2 = sum over joints of n_i H_i, H_i the Hessian of the second-order axial
    joint displacement p_i^(2) of eq. (S3) on [xi~, eta, phi] of segments i-1 and i (S6)."""
    a, b = seg.arm_left, seg.arm_right
    H = np.zeros((seg.n, 6, 6))
    H[:, 2, 2], H[:, 5, 5] = -a, b
    H[:, 2, 1] = H[:, 1, 2] = -1.0
    H[:, 2, 4] = H[:, 4, 2] = 1.0
    H[:, 2, 5] = H[:, 5, 2] = -b
    return _joint_sum(axial_force[:, None, None] * H)


@lru_cache(maxsize=32)
def assemble(beam: BeamParameters, segments: int) -> LinearRSM:
    """Assemble the matrices of eq. (28) for ``beam`` in n = ``segments`` segments (cached per
    parameter set)."""
    seg = segment_data(beam, segments)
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
    axial_force = _axial_force(seg)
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
        geometric_stiffness=_geometric_stiffness(seg, axial_force),
        axial_force=axial_force,
    )


def shape_rows(rsm: LinearRSM, x: np.ndarray) -> np.ndarray:
    """Linear maps v -> [xi~(x_0), eta(x_0), xi~(x_1), ...]: the displacement of the material
    points x (m from the clamp) along and across the beam, (2 len(x), 3n).

    A point at the body-fixed distance d from C_i moves by xi~_i along and eta_i + d phi_i
    across (the linearised rigid-body motion, as the tip row of errata 2); a point on the
    hub's half segment does not move.
    """
    index, offset = material_points(rsm.segments, x)
    rows = np.zeros((2 * index.size, rsm.size))
    for k, (i, d) in enumerate(zip(index, offset)):
        if i >= 0:
            rows[2 * k, 3 * i] = 1.0
            rows[2 * k + 1, 3 * i + 1] = 1.0
            rows[2 * k + 1, 3 * i + 2] = d
    return rows


@dataclass(frozen=True, eq=False)
class Equations:
    """Eq. (28) with the terms a model keeps (``TERMS``), SI units:

        M v'' + 2 c theta' G v' + (K - theta'^2 M_c + h theta'' G) v = theta'^2 f_c + h theta'' f_a,

    M_c = s M_m - g K_G / theta'^2; s, g, c, h are 1 where ``softening``, ``stiffening``, ``coriolis``,
    ``hub_acceleration`` are kept, else 0.

    Attributes
    ----------
    rsm : LinearRSM
    terms : frozenset of str
    centrifugal : scipy.sparse.csr_array, (3n, 3n)
        M_c, kg (the coefficient of theta'^2 on the left, with its sign moved to the right).
    coriolis, hub_acceleration : float
        c and h.
    """

    rsm: LinearRSM
    terms: frozenset[str]
    centrifugal: sp.csr_array
    coriolis: float
    hub_acceleration: float

    def acceleration(self, v: np.ndarray, w: np.ndarray, rate: float, accel: float) -> np.ndarray:
        """v'' for coordinates v, velocities w = v', hub rate theta' (rad/s) and hub
        acceleration theta'' (rad/s^2)."""
        rsm = self.rsm
        euler = self.hub_acceleration * accel
        force = (
            rate**2 * (rsm.centrifugal_load + self.centrifugal @ v)
            + euler * (rsm.inertial_load - rsm.gyroscopic @ v)
            - rsm.stiffness @ v
            - 2.0 * self.coriolis * rate * (rsm.gyroscopic @ w)
        )
        return force / rsm.mass

    def effective_stiffness(self, rate: float) -> sp.csc_array:
        """K - theta'^2 M_c at the constant rate theta' (rad/s)."""
        return sp.csc_array(self.rsm.stiffness - rate**2 * self.centrifugal)

    def steady_state(self, rate: float) -> np.ndarray:
        """v of the relative equilibrium at the constant rate theta' (rad/s):
        (K - theta'^2 M_c) v = theta'^2 f_c, the straight beam stretched by the centrifugal load."""
        return spsolve(self.effective_stiffness(rate), rate**2 * self.rsm.centrifugal_load)


@lru_cache(maxsize=64)
def equations(beam: BeamParameters, segments: int, terms: frozenset[str]) -> Equations:
    """``Equations`` of ``beam`` in n = ``segments`` segments keeping ``terms`` (a frozenset out
    of ``TERMS``; cached)."""
    rsm = assemble(beam, segments)
    centrifugal = sp.csr_array(
        ("softening" in terms) * sp.diags_array(rsm.centrifugal_mass)
        - ("stiffening" in terms) * rsm.geometric_stiffness
    )
    return Equations(rsm=rsm, terms=terms, centrifugal=centrifugal,
                     coriolis=float("coriolis" in terms), hub_acceleration=float("hub_acceleration" in terms))


def tip_stretch(beam: BeamParameters, rate: float) -> float:
    """The static centrifugal tip stretch rho w^2 L (R L / 2 + L^2 / 3) / E of the beam at the
    hub rate w = ``rate`` (rad/s), m."""
    L, R = beam.length, beam.hub_radius
    return beam.density * rate**2 * L * (R * L / 2 + L**2 / 3) / beam.youngs_modulus


def axial_scale(beam: BeamParameters, rate: float) -> float:
    """Scale of the axial coordinates at the velocity scale w = ``rate`` (rad/s), m: the
    ``tip_stretch``, at least 1e-6 L so a hub at rest still has a scale."""
    return max(tip_stretch(beam, rate), 1e-6 * beam.length)


def absolute_tolerance(beam: BeamParameters, rsm: LinearRSM, rtol: float, rate: float) -> np.ndarray:
    """Per-coordinate atol for the state [v, v'] (Radau error control).

    Scales: ``axial_scale`` at the rate w = ``rate`` (rad/s,
    ``models.scales.linear_velocity_scale``) for the axial coordinates, L for the transverse
    ones and 1 rad for the rotations; velocities use the same scales times w.
    """
    L = beam.length
    per_segment = np.array([axial_scale(beam, rate), L, 1.0])
    scale = np.tile(per_segment, rsm.segments.n)
    return rtol * np.concatenate([scale, rate * scale])
