"""In-plane bending frequencies of the rotating continuum beam: a Hermite finite-element reference.

The clamped Euler-Bernoulli beam on a hub of radius r turning at the constant rate W,
bending in the plane of rotation (the paper's eta direction), with a point tip mass m_T:

    rho A w'' + (EI w'')'' - (P w')' - W^2 rho A w = 0,   w(0) = w'(0) = 0,
    P(x) = rho A W^2 (r (L - x) + (L^2 - x^2) / 2) + m_T W^2 (r + L),

the centrifugal tension P stiffening it (geometric stiffness) and -W^2 rho A w the in-plane
centrifugal softening; at x = L the tip mass adds m_T w'' - W^2 m_T w to the shear balance.
The axial motion and its Coriolis coupling are left out (order W^2 / omega_axial^2). With
``stiffening=False`` the tension is dropped: the zero-order (linear) model of the paper,
whose squared frequencies are omega_k(0)^2 - W^2 (singular at W = omega_1(0), eq. 33 bis).

``axial_stretch`` gives the steady axial displacement of the same beam (the rotating rod
EA u'' + rho A W^2 (r + x + u) = 0 with the tip mass), the straight relative equilibrium the
Exudyn ANCF beam starts from with ``initial_state="steady"``.

Discretisation: cubic Hermite elements (w, w' per node), consistent mass, the tension
integrated by 4-point Gauss quadrature (exact for its quadratic P). Eigenvalues converge
from above at order h^4 in the element length for fixed W.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np
import scipy.linalg as sl

from models.beam import BeamParameters

#: Elements of the default discretisation: the first frequency to about 1e-7, the third to
#: about 1e-5 (tests/test_scales.py); ``ELEMENTS_PER_MODE`` per mode asked for beyond the
#: third, so the highest keeps about that accuracy (the error falls as (k h)^4 for mode k).
DEFAULT_ELEMENTS = 24
ELEMENTS_PER_MODE = 8

#: Gauss rule of the tension integral, exact for the quadratic tension times two slopes.
GAUSS_X, GAUSS_W = np.polynomial.legendre.leggauss(4)


def element_matrices(length: float) -> tuple[np.ndarray, np.ndarray]:
    """Consistent mass (per unit rho A) and bending stiffness (per unit EI) of one Hermite
    element of ``length`` (m), dofs [w_0, w'_0, w_1, w'_1]."""
    h = length
    mass = h / 420.0 * np.array([
        [156, 22 * h, 54, -13 * h],
        [22 * h, 4 * h * h, 13 * h, -3 * h * h],
        [54, 13 * h, 156, -22 * h],
        [-13 * h, -3 * h * h, -22 * h, 4 * h * h],
    ])
    bending = 1.0 / h**3 * np.array([
        [12, 6 * h, -12, 6 * h],
        [6 * h, 4 * h * h, -6 * h, 2 * h * h],
        [-12, -6 * h, 12, -6 * h],
        [6 * h, 2 * h * h, -6 * h, 4 * h * h],
    ])
    return mass, bending


def shape_slopes(s: np.ndarray, h: float) -> np.ndarray:
    """dN/dx of the four Hermite shape functions at local coordinates s in [0, 1], (k, 4)."""
    return np.stack([
        (-6 * s + 6 * s**2) / h,
        1 - 4 * s + 3 * s**2,
        (6 * s - 6 * s**2) / h,
        -2 * s + 3 * s**2,
    ], axis=1)


def tension_per_rate_squared(beam: BeamParameters, x: np.ndarray) -> np.ndarray:
    """P(x) / W^2 of the steady centrifugal tension, kg m (P in N for W in rad/s)."""
    L, r = beam.length, beam.hub_radius
    x = np.asarray(x, dtype=float)
    return beam.mass_per_length * (r * (L - x) + 0.5 * (L**2 - x**2)) + beam.tip_mass * (r + L)


@lru_cache(maxsize=64)
def _assembled(beam: BeamParameters, elements: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mass M (tip mass included), bending stiffness K and geometric stiffness per W^2, G,
    of the clamped beam, free dofs only (2 elements ... 2 per node, node 0 removed)."""
    h = beam.length / elements
    me, ke = element_matrices(h)
    size = 2 * (elements + 1)
    M, K, G = (np.zeros((size, size)) for _ in range(3))
    for e in range(elements):
        dofs = slice(2 * e, 2 * e + 4)
        M[dofs, dofs] += beam.mass_per_length * me
        K[dofs, dofs] += beam.bending_stiffness * ke
        s = 0.5 * (GAUSS_X + 1.0)
        slopes = shape_slopes(s, h)
        tension = tension_per_rate_squared(beam, e * h + s * h)
        G[dofs, dofs] += np.einsum("k,k,ki,kj->ij", 0.5 * h * GAUSS_W, tension, slopes, slopes)
    M[-2, -2] += beam.tip_mass
    free = slice(2, None)
    for matrix in (M, K, G):
        matrix.setflags(write=False)
    return M[free, free], K[free, free], G[free, free]


def frequencies(
    beam: BeamParameters,
    rate: float,
    modes: int = 3,
    *,
    stiffening: bool = True,
    elements: int | None = None,
) -> np.ndarray:
    """omega_1 .. omega_modes of in-plane bending at the constant hub rate W = ``rate``, rad/s.

    Parameters
    ----------
    beam : BeamParameters
        Beam, hub radius r and tip mass m_T.
    rate : float
        W, rad/s.
    modes : int
        How many of the lowest frequencies to return.
    stiffening : bool
        Keep the centrifugal tension (the real beam); False: the zero-order linear model.
    elements : int or None
        Hermite elements of the discretisation; None: max(``DEFAULT_ELEMENTS``,
        ``ELEMENTS_PER_MODE`` modes).

    Returns
    -------
    ndarray, (modes,)
        Ascending; NaN where omega^2 <= 0 (the mode has lost its stiffness: unstable).
    """
    M, K, G = _assembled(beam, max(DEFAULT_ELEMENTS, ELEMENTS_PER_MODE * modes) if elements is None else elements)
    stiffness = K + rate**2 * ((G if stiffening else 0.0) - M)
    squared = sl.eigh(stiffness, M, eigvals_only=True, subset_by_index=[0, modes - 1])
    with np.errstate(invalid="ignore"):
        return np.where(squared > 0.0, np.sqrt(np.abs(squared)), np.nan)


def axial_stretch(beam: BeamParameters, rate: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """u(x) (m) and u'(x) of the rotating rod at the constant rate W = ``rate`` (rad/s).

    EA u'' + rho A W^2 (r + x + u) = 0, u(0) = 0, EA u'(L) = m_T W^2 (r + L + u(L)); with
    k^2 = rho W^2 / E the solution is u = r (cos kx - 1) + x (D sin(kx)/(kx) - 1), D fixed by
    the tip condition: D = (1 + r k sin kL + mu r cos kL) / (cos kL - mu sin(kL)/k),
    mu = m_T W^2 / EA. It is singular where the denominator vanishes, the rod's own critical
    rate at its first axial frequency.
    """
    x = np.asarray(x, dtype=float)
    r, L = beam.hub_radius, beam.length
    k = abs(rate) * np.sqrt(beam.density / beam.youngs_modulus)
    mu = beam.tip_mass * rate**2 / beam.axial_stiffness
    sinc_l = np.sinc(k * L / np.pi)  # sin(kL)/(kL), 1 at k = 0
    D = (1 + r * k * np.sin(k * L) + mu * r * np.cos(k * L)) / (np.cos(k * L) - mu * L * sinc_l)
    u = r * (np.cos(k * x) - 1) + x * (D * np.sinc(k * x / np.pi) - 1)
    slope = -r * k * np.sin(k * x) + D * np.cos(k * x) - 1
    return u, slope
