"""Energies of the rigid segment model written directly from the paper, for the tests.

Independent of models/rsm_linear.py: T from eq. (16) (free segments 1..n; segment 0 moves
with the hub and is left out on both sides of every balance), Pi from eqs. (17)-(21) with
the joint displacements (18)-(20) and the mass-centre arms of errata 2. Coordinates are
v = [xi~_1, eta_1, phi_1, ...] as in eq. (29).
"""

from __future__ import annotations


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
