"""Exact propagation of a constant-rate phase y' = A y + b of the linear models, as a SciPy ``OdeSolver``.

At a constant hub rate eq. (28) is linear and time-invariant. With the eigen-decomposition
A = V diag(lambda) V^-1 its solution from y(t0) = y0 is, for tau = t - t0,

    y(t0 + tau) = V [exp(lambda tau) c + tau phi1(lambda tau) g],  c = V^-1 y0,  g = V^-1 b,

phi1(x) = (e^x - 1) / x (phi1(0) = 1): exact at any tau, so the cost of a phase is one
decomposition plus the output samples, whatever the stiffness or the length of the phase, and
the constant centrifugal load needs no steady solution (A may be singular, as at theta'_cr).
Its round-off grows with the condition number of V; past ``COND_LIMIT`` (eigenvectors that
nearly coincide, as near theta'_cr where two eigenvalues meet at 0) the phase is not
propagated this way (``Decomposition.usable``) and the caller integrates it instead.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import scipy.linalg as sl
from scipy.integrate import DenseOutput, OdeSolver

#: Largest (1-norm) condition number of V accepted: the propagated state carries an error of
#: about eps cond(V) of its scale (on the paper's beam, n = 20: cond(V) about 4e5).
COND_LIMIT = 1e7
#: Samples evaluated at once (bounds the memory of a long phase to a few MB per state entry).
BLOCK = 2048


class Decomposition:
    """A = V diag(lambda) V^-1 of a real first-order matrix A (1/s), shared by the phases that use it.

    A real state y has conjugate coordinates on conjugate eigenvalues, so only the half with
    Im lambda >= 0 is carried (``lam``): y = Re(``basis`` z) with the columns of a conjugate
    pair doubled; every product costs half.
    """

    def __init__(self, matrix: np.ndarray) -> None:
        lam, V = sl.eig(np.asarray(matrix, dtype=float))
        inverse = np.linalg.inv(V)
        # the 1-norm condition number: the inverse is at hand, an SVD would cost as much again
        self.condition = float(np.abs(V).sum(axis=0).max() * np.abs(inverse).sum(axis=0).max())
        # LAPACK returns a real matrix's complex eigenvalues in exactly conjugate pairs
        half = np.flatnonzero(lam.imag >= 0)
        self.lam = lam[half]
        self.basis = V[:, half] * np.where(lam.imag[half] > 0, 2.0, 1.0)
        self.inverse = inverse[half]

    @property
    def usable(self) -> bool:
        """The eigenvectors are conditioned well enough (``COND_LIMIT``) to propagate with."""
        return self.condition <= COND_LIMIT

    def coordinates(self, y: np.ndarray) -> np.ndarray:
        """The carried coordinates z of a real state y (or of a (size, k) block)."""
        return self.inverse @ y


def states(decomposition: Decomposition, coordinates: Callable[[np.ndarray], np.ndarray], t) -> np.ndarray:
    """(size, k) states Re(basis z(t)) at the times t (s) from ``coordinates`` z(t); (size,) at a scalar t."""
    with np.errstate(over="ignore", invalid="ignore"):
        y = (decomposition.basis @ coordinates(np.atleast_1d(t))).real
    return y[:, 0] if np.ndim(t) == 0 else y


class ModalDense(DenseOutput):
    """A dense output evaluated in eigen-coordinates: states, or linear outputs without the states."""

    def __init__(self, t_old: float, t: float, decomposition: Decomposition,
                 coordinates: Callable[[np.ndarray], np.ndarray]) -> None:
        super().__init__(t_old, t)
        self._decomposition, self._coordinates = decomposition, coordinates

    def _call_impl(self, t):
        return states(self._decomposition, self._coordinates, t)

    def project(self, t: np.ndarray, rows: np.ndarray) -> np.ndarray:
        """(k, m) values of the linear outputs ``rows`` (m, size) @ y at the times t (s)."""
        mapped = rows @ self._decomposition.basis
        t = np.atleast_1d(t)
        with np.errstate(over="ignore", invalid="ignore"):
            blocks = [(mapped @ self._coordinates(t[i: i + BLOCK])).real.T for i in range(0, t.size, BLOCK)]
        return np.vstack(blocks) if blocks else np.empty((0, rows.shape[0]))


class _Modal:
    """The phase in eigen-coordinates: c = V^-1 y0, g = V^-1 b, from t0."""

    def __init__(self, decomposition: Decomposition, load: np.ndarray, t0: float, y0: np.ndarray) -> None:
        self.lam = decomposition.lam
        self.c = decomposition.coordinates(y0)
        self.g = decomposition.coordinates(load)
        self.t0 = t0

    def coordinates(self, t: np.ndarray) -> np.ndarray:
        """(size, k) eigen-coordinates at the times t (s), k = t.size."""
        tau = np.asarray(t, dtype=float).reshape(1, -1) - self.t0
        x = self.lam[:, None] * tau
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            grow = np.exp(x)
            # tau phi1(lambda tau) = (e^x - 1) / lambda; expm1 where e^x - 1 would cancel, tau at lambda = 0
            forced = (grow - 1.0) / self.lam[:, None]
            near = np.abs(x) < 0.5
            forced[near] = np.where(x[near] == 0, np.broadcast_to(tau, x.shape)[near],
                                    np.expm1(x[near]) / np.broadcast_to(self.lam[:, None], x.shape)[near])
            return grow * self.c[:, None] + forced * self.g[:, None]


class ExactLTI(OdeSolver):
    """The exact solution of y' = A y + b over [t0, t_bound], in steps of at most ``max_step``.

    Parameters
    ----------
    fun, t0, y0, t_bound : see ``scipy.integrate.OdeSolver`` (``fun`` is y' = A y + b itself,
        kept for the interface: it is never called).
    decomposition : Decomposition
        Of A, 1/s.
    load : ndarray, (size,)
        b, in the units of y per second.
    max_step : float
        Longest step, s (inf: the phase in one step; its dense output is exact anywhere).
    """

    def __init__(self, fun, t0, y0, t_bound, decomposition: Decomposition, load: np.ndarray,
                 max_step: float = np.inf, vectorized=False, **extraneous):
        super().__init__(fun, t0, y0, t_bound, vectorized, support_complex=False)
        self._decomposition = decomposition
        self._modal = _Modal(decomposition, np.asarray(load, dtype=float), t0, self.y)
        self.max_step = max_step

    def _step_impl(self):
        self.t = min(self.t + self.max_step, self.t_bound)
        self.y = states(self._decomposition, self._modal.coordinates, self.t)
        return True, None

    def _dense_output_impl(self):
        return ModalDense(self.t_old, self.t, self._decomposition, self._modal.coordinates)
