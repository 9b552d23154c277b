"""Energies of the rigid segment model written directly from the paper, for the tests.

Independent of models/rsm_linear.py: T from eq. (16) (free segments 1..n; segment 0 moves
with the hub and is left out on both sides of every balance), Pi from eqs. (17)-(21) with
the joint displacements (18)-(20) and the mass-centre arms of errata 2, and the geometric
potential of the stiffened model from the exact joint kinematics (docs/stiffened-model.md).
Coordinates are v = [xi~_1, eta_1, phi_1, ...] as in eq. (29).
"""

from __future__ import annotations

import math

from models.segments import SegmentData


def kinetic_energy(seg: SegmentData, v, vdot, rate: float) -> float:
    """T of eq. (16) in J for coordinates v, velocities vdot and hub rate theta' (rad/s)."""
    total = 0.0
    for i in range(seg.n):
        xi = seg.com_position[i] + v[3 * i]
        eta, dxi, deta, dphi = v[3 * i + 1], vdot[3 * i], vdot[3 * i + 1], vdot[3 * i + 2]
        speed2 = dxi**2 + deta**2 + 2 * (xi * deta - eta * dxi) * rate + (xi**2 + eta**2) * rate**2
        total += 0.5 * (seg.mass[i] * speed2 + seg.inertia[i] * (rate + dphi) ** 2)
    return total


def angular_momentum(seg: SegmentData, v, vdot, rate: float) -> float:
    """H = dT/d(theta') about the hub axis, kg m^2/s."""
    total = 0.0
    for i in range(seg.n):
        xi = seg.com_position[i] + v[3 * i]
        eta, dxi, deta, dphi = v[3 * i + 1], vdot[3 * i], vdot[3 * i + 1], vdot[3 * i + 2]
        total += seg.mass[i] * (xi * deta - eta * dxi + (xi**2 + eta**2) * rate)
        total += seg.inertia[i] * (rate + dphi)
    return total


def potential_energy(seg: SegmentData, v) -> float:
    """Pi of eq. (21) in J, joint by joint; segment 0 is undeformed (xi~_0 = eta_0 = phi_0 = 0)."""

    def coords(i: int) -> tuple[float, float, float]:
        return (0.0, 0.0, 0.0) if i == 0 else tuple(v[3 * (i - 1) : 3 * i])

    def right_arm(i: int) -> float:
        # distance from mass centre C_i to joint i+1: l_i - O_iC_i; segment 0 never moves
        return 0.0 if i == 0 else seg.length[i - 1] - seg.com_offset[i - 1]

    total = 0.0
    for i in range(1, seg.n + 1):
        xa, ea, pa = coords(i - 1)
        xb, eb, pb = coords(i)
        p = -xa + xb  # eq. (18)
        q = -ea + eb - right_arm(i - 1) * pa - seg.com_offset[i - 1] * pb  # eq. (19), errata 2
        r = -pa + pb  # eq. (20)
        k = i - 1
        total += 0.5 * (
            seg.axial_stiffness[k] * p**2
            + seg.transverse_stiffness[k] * q**2
            + seg.rotational_stiffness[k] * r**2
        )
    return total


def jacobi_integral(seg: SegmentData, v, vdot, rate: float) -> float:
    """Jacobi integral h = T2 - T0 + Pi in J at a constant hub rate theta' (rad/s).

    T of eq. (16) is T2 + T1 + T0 (quadratic, linear and free of the velocities vdot); for a
    constant rate the rotating-frame Lagrangian T - Pi has no explicit time dependence, so
    h is conserved by the exact solution. T2 = T(v, vdot, 0) and T0 = T(v, 0, theta'), so h
    is written here from ``kinetic_energy`` and ``potential_energy`` alone. Linearised it is
    1/2 v'^T M v' + 1/2 v^T (K - theta'^2 M_m) v - theta'^2 f_c^T v + const.
    """
    zero = [0.0] * len(vdot)
    return (
        kinetic_energy(seg, v, vdot, 0.0)
        - kinetic_energy(seg, v, zero, rate)
        + potential_energy(seg, v)
    )


def axial_joint_displacement(seg: SegmentData, v, joint: int) -> float:
    """Exact axial displacement p_i of joint JE_i (i = ``joint`` = 1..n), m: the separation of
    its two joint points, on V_{i-1} at the arm l_{i-1} - O_{i-1}C_{i-1} ahead of C_{i-1}
    and on V_i at O_iC_i behind C_i, measured along V_{i-1} (as the chain's springs are).

    Written from the rigid-body positions of the paper's coordinates, no expansion; the
    undeformed separation of the mass centres, xi_i(0) - xi_{i-1}(0), is the sum of the two
    arms, so only the displacements enter (1 - cos as 2 sin^2, so that small angles keep
    their digits).
    """
    def coords(i: int) -> tuple[float, float, float]:
        return (0.0, 0.0, 0.0) if i == 0 else tuple(v[3 * (i - 1) : 3 * i])

    xa, ea, pa = coords(joint - 1)
    xb, eb, pb = coords(joint)
    ahead = seg.arm_left[joint - 1]  # C_{i-1} to the joint point on V_{i-1}
    behind = seg.arm_right[joint - 1]  # the joint point on V_i to C_i
    dx = xb - xa + 2 * ahead * math.sin(pa / 2) ** 2 + 2 * behind * math.sin(pb / 2) ** 2
    dy = eb - ea - ahead * math.sin(pa) - behind * math.sin(pb)
    return dx * math.cos(pa) + dy * math.sin(pa)


def geometric_potential(seg: SegmentData, axial_force, v, rate: float, scale: float = 1e-4) -> float:
    """theta'^2 sum_i n_i p_i^(2)(v) in J: the steady axial joint forces N_i = theta'^2 n_i
    (``axial_force``, kg m) times the second-order part of the exact p_i.

    p_i^(2) is the even part of p_i at the small ``scale``, (p(s v) + p(-s v)) / (2 s^2),
    exact up to a relative s^2 (the fourth-order part), so the result is a quadratic form
    in v to that accuracy.
    """
    total = 0.0
    for i in range(1, seg.n + 1):
        even = axial_joint_displacement(seg, scale * v, i) + axial_joint_displacement(seg, -scale * v, i)
        total += axial_force[i - 1] * even / (2 * scale**2)
    return rate**2 * total
