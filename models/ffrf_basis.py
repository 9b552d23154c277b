"""The beam as the floating frame's finite-element model: matrices, clamped modes, geometric stiffness.

Exudyn's floating frame of reference (``exudyn.FEM``, models/exudyn_ffrf.py) takes a body as
mesh nodes with three translations each and its mass and stiffness matrices, and a mode basis
over those translations. A beam's bending needs the cross-section rotations too, so:

* the beam is assembled as planar Euler-Bernoulli frame elements, [u, v, phi] per node
  (linear axial shape functions, cubic Hermite bending, consistent mass; the tip mass m_T
  on the translations of the last node), with the tension P(x) = W^2 p(x) of the steady
  centrifugal load (``rotating_continuum.tension_per_rate_squared``) as the geometric
  stiffness K_G = W^2 int p w'_i w'_j dx, integrated as ``rotating_continuum`` does;
* the root rotation phi_0 is clamped, and every other phi is condensed out statically
  (Guyan: phi = -K_pp^-1 K_pt t); the translations t get M_c = T^T M T, K_c = T^T K T,
  K_G,c = T^T K_G T, T = [I; -K_pp^-1 K_pt]. The condensed stiffness is exact for static
  loads at the nodes, and the frequencies of the condensed model converge fast in the element
  count (``ELEMENTS_PER_MODE``);
* out of the plane, w has the translational mass and no stiffness: no mode uses it, and the
  frame's rigid-body mass stays the beam's in all three directions;
* the basis (the ``modes`` knob m): the m lowest clamped bending modes (node 0 fixed), the
  first axial one (``AXIAL_MODES``), and the static responses K_c^-1 f of the loads the hub
  applies in its frame: the centrifugal load M_c x_ref (per W^2, axial) and the Euler load of
  the hub's angular acceleration (per theta'', transverse), M-orthogonalised against the
  modes (nearly dependent ones dropped), then diagonalised by Rayleigh-Ritz. Without the statics, a basis of bending modes has no stretch at all, and
  its tip's axial motion would be zero however many modes it keeps. Each vector is scaled to
  a largest nodal displacement of 1, so the modal coordinates are in metres and their
  equations in newtons. The knob, the mesh and the step are what the verification studies;
  the axial modes past the first are not (what they change is measured in
  docs/beam-formulations.md; static corrections of the Coriolis force of each mode, tried,
  made the axial motion converge in m too slowly to estimate).

The linear floating frame feels the centrifugal softening -W^2 Psi^T M Psi (part of its
inertia terms) and no stiffening, so it loses stability where W reaches its first frequency
(``ModalBeam.critical_rate``), as the paper's linear model does at Table 1's theta'_cr.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import scipy.linalg as sl
import scipy.sparse as sp

from models._checks import require_int
from models.beam import BeamParameters
from models.rotating_continuum import GAUSS_W, GAUSS_X, element_matrices, shape_slopes, tension_per_rate_squared

#: Default elements of the mesh, whatever the modes (a mesh that changed with them would
#: make the modes knob change two things): the first three frequencies within 1e-8 of
#: Euler-Bernoulli theory. The loads converge more slowly: the condensed mass acting on a
#: smooth field (the centrifugal and Euler loads Exudyn forms as M_c x_ref) is accurate to
#: O(h^2) only, so the tip response converges at order 2 in the elements (docs/beam-formulations.md),
#: and the verification studies the mesh as a knob of its own. The mesh size does not change
#: the cost of a run, only of building the basis.
DEFAULT_ELEMENTS = 96
#: Most clamped modes, and most elements (dense mesh matrices of 3 (elements + 1) rows: 768
#: elements, 43 MB each).
MAX_MODES = 32
MAX_ELEMENTS = 768
#: Axial modes in every basis: the stretch's own dynamics; taken by frequency among the
#: bending modes instead, the first axial mode would enter the basis only past some m (about
#: 12 on the paper's beam) and change the tip's axial motion there, a jump no study of coarser
#: bases foresees.
AXIAL_MODES = 1
#: A static correction whose part outside the modes has less than this M-norm (relative) is dropped.
DEPENDENT = 1e-10


@dataclass(frozen=True, eq=False)
class ModalBeam:
    """The floating frame's model of the beam (see the module docstring), SI units.

    Attributes
    ----------
    positions : ndarray, (nodes, 3)
        Mesh nodes in the frame: (r + x, 0, 0), m, node 0 at the clamp, the last at B.
    mass, stiffness : scipy.sparse.csr_matrix, (3 nodes, 3 nodes)
        M_c and K_c over [u, v, w] per node, kg and N/m.
    basis : ndarray, (3 nodes, k)
        Ritz vectors (m bending modes, the axial ones and the static corrections), largest entry 1.
    modal_mass, modal_stiffness : ndarray, (k,)
        The diagonals of basis^T M_c basis (kg) and basis^T K_c basis (N/m).
    geometric : ndarray, (k, k)
        basis^T K_G,c basis per W^2, N/m per (rad/s)^2.
    centrifugal : ndarray, (k,)
        basis^T M_c x_ref, the centrifugal load per W^2, N per (rad/s)^2.
    modes : int
        m, the clamped bending modes among the k vectors.
    """

    positions: np.ndarray
    mass: sp.csr_matrix
    stiffness: sp.csr_matrix
    basis: np.ndarray
    modal_mass: np.ndarray
    modal_stiffness: np.ndarray
    geometric: np.ndarray
    centrifugal: np.ndarray
    modes: int

    @property
    def frequencies(self) -> np.ndarray:
        """sqrt(k_i / m_i) of the Ritz vectors at rest, rad/s, ascending."""
        return np.sqrt(self.modal_stiffness / self.modal_mass)

    @property
    def critical_rate(self) -> float:
        """theta'_cr of the linear floating frame, rad/s: its lowest frequency at rest."""
        return float(self.frequencies[0])

    def steady(self, rate: float, stiffening: bool) -> np.ndarray:
        """Modal coordinates (m) of the relative equilibrium at the constant rate W = ``rate``:
        (K - W^2 M + s W^2 K_G) q = W^2 f_c, s = 1 with the stiffening."""
        w2 = rate**2
        matrix = np.diag(self.modal_stiffness - w2 * self.modal_mass) + (w2 * self.geometric if stiffening else 0.0)
        return np.linalg.solve(matrix, w2 * self.centrifugal)


@lru_cache(maxsize=32)
def modal_beam(beam: BeamParameters, modes: int, elements: int = DEFAULT_ELEMENTS) -> ModalBeam:
    """The floating frame's model of ``beam`` with ``modes`` clamped bending modes (1..``MAX_MODES``,
    at most the mesh's ``elements`` free transverse coordinates) on ``elements`` elements
    (1..``MAX_ELEMENTS``)."""
    modes = require_int("ffrf", "modes", modes, low=1)
    if modes > MAX_MODES:
        raise ValueError(f"ffrf.modes = {modes!r}: must be an integer in 1..{MAX_MODES}")
    count = require_int("ffrf", "elements", elements, low=1)
    if count > MAX_ELEMENTS:
        raise ValueError(f"ffrf.elements = {count!r}: must be an integer in 1..{MAX_ELEMENTS}")
    if modes > count:
        raise ValueError(f"ffrf.modes = {modes!r}: must be at most {count}, the free transverse coordinates of "
                         f"{count} elements")
    material = np.linspace(0.0, beam.length, count + 1)
    M, K, G = _planar(beam, material)
    translations = np.sort(np.r_[0:3 * (count + 1):3, 1:3 * (count + 1):3])
    rotations = np.arange(5, 3 * (count + 1), 3)  # phi_1 .. phi_n; phi_0 is clamped
    T = np.vstack([np.eye(translations.size), -np.linalg.solve(K[np.ix_(rotations, rotations)],
                                                                K[np.ix_(rotations, translations)])])
    order = np.r_[translations, rotations]
    Mc, Kc, Gc = (T.T @ X[np.ix_(order, order)] @ T for X in (M, K, G))
    x = beam.hub_radius + material
    vectors = _ritz(Mc, Kc, x, modes)
    vectors /= np.abs(vectors).max(axis=0)
    planar = _planar_rows(x.size)
    mass3, stiffness3 = _spatial(Mc, planar, mass=True), _spatial(Kc, planar, mass=False)
    basis = np.zeros((3 * x.size, vectors.shape[1]))
    basis[planar] = vectors
    reference = np.zeros(3 * x.size)
    reference[0::3] = x
    return ModalBeam(
        positions=np.stack([x, np.zeros_like(x), np.zeros_like(x)], axis=1),
        mass=sp.csr_matrix(mass3), stiffness=sp.csr_matrix(stiffness3), basis=basis,
        modal_mass=np.einsum("ik,ij,jk->k", basis, mass3, basis),
        modal_stiffness=np.einsum("ik,ij,jk->k", basis, stiffness3, basis),
        geometric=vectors.T @ Gc @ vectors, centrifugal=basis.T @ (mass3 @ reference), modes=modes,
    )


def _planar(beam: BeamParameters, nodes: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """M, K and K_G per W^2 of the planar frame over [u, v, phi] at the material ``nodes`` (m
    from the clamp; nothing clamped)."""
    size = 3 * nodes.size
    M, K, G = (np.zeros((size, size)) for _ in range(3))
    s = 0.5 * (GAUSS_X + 1.0)
    for e, (a, b) in enumerate(zip(nodes[:-1], nodes[1:])):
        h = b - a
        me, ke = element_matrices(h)
        axial, bending = np.array([3 * e, 3 * e + 3]), np.array([3 * e + 1, 3 * e + 2, 3 * e + 4, 3 * e + 5])
        M[np.ix_(axial, axial)] += beam.mass_per_length * h / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])
        K[np.ix_(axial, axial)] += beam.axial_stiffness / h * np.array([[1.0, -1.0], [-1.0, 1.0]])
        M[np.ix_(bending, bending)] += beam.mass_per_length * me
        K[np.ix_(bending, bending)] += beam.bending_stiffness * ke
        slopes = shape_slopes(s, h)
        G[np.ix_(bending, bending)] += np.einsum("k,k,ki,kj->ij", 0.5 * h * GAUSS_W,
                                                 tension_per_rate_squared(beam, a + s * h), slopes, slopes)
    M[size - 3, size - 3] += beam.tip_mass
    M[size - 2, size - 2] += beam.tip_mass
    return M, K, G


def _ritz(Mc: np.ndarray, Kc: np.ndarray, x: np.ndarray, modes: int) -> np.ndarray:
    """The Ritz vectors over the condensed translations [u_0, v_0, u_1, ...] (node 0 zero): the
    ``modes`` clamped bending modes, ``AXIAL_MODES`` axial ones, and the static corrections of the
    centrifugal and Euler loads."""
    free = slice(2, None)
    Mf, Kf = Mc[free, free], Kc[free, free]
    # u and v decouple on the straight beam: the bending modes and the axial ones apart
    axial, bending = (np.ix_(rows, rows) for rows in (np.arange(0, Mf.shape[0], 2), np.arange(1, Mf.shape[0], 2)))
    phi = np.zeros((Mf.shape[0], modes + AXIAL_MODES))
    phi[1::2, :modes] = sl.eigh(Kf[bending], Mf[bending], subset_by_index=[0, modes - 1])[1]
    phi[0::2, modes:] = sl.eigh(Kf[axial], Mf[axial], subset_by_index=[0, AXIAL_MODES - 1])[1]
    loads = np.zeros((Mf.shape[0], 2))
    loads[0::2, 0] = x[1:]  # centrifugal: rho (r + x) along the axis, per W^2
    loads[1::2, 1] = x[1:]  # Euler: rho (r + x) across it, per theta''
    statics = np.linalg.solve(Kf, Mf @ loads)
    scale = np.sqrt(np.einsum("ik,ij,jk->k", statics, Mf, statics))
    statics -= phi @ (phi.T @ Mf @ statics)
    statics = statics[:, np.sqrt(np.einsum("ik,ij,jk->k", statics, Mf, statics)) > DEPENDENT * scale]
    space = np.hstack([phi, statics])
    _, coefficients = sl.eigh(space.T @ Kf @ space, space.T @ Mf @ space)
    out = np.zeros((Mc.shape[0], space.shape[1]))
    out[free] = space @ coefficients
    return out


def _planar_rows(nodes: int) -> np.ndarray:
    """Rows of u and v in [u, v, w] per node, in the order [u_0, v_0, u_1, ...]."""
    return np.sort(np.r_[0:3 * nodes:3, 1:3 * nodes:3])


def _spatial(matrix: np.ndarray, planar: np.ndarray, mass: bool) -> np.ndarray:
    """A matrix over [u, v] per node as one over [u, v, w] per node; with ``mass`` w gets the
    u-block (the bar's mass, so the rigid-body mass in z is the beam's), else nothing."""
    size = 3 * (planar.size // 2)
    out = np.zeros((size, size))
    out[np.ix_(planar, planar)] = matrix
    if mass:
        out[2::3, 2::3] = matrix[0::2, 0::2]
    return out
